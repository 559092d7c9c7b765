#!/usr/bin/env bash
# `cmake --install` lays out a prefix whose waco runs without the source tree:
# installs into a temporary prefix, moves the prefix (relocatable), validates and
# runs the smoke scenario from it, and requires the data to come from the prefix.
# Usage: install_test.sh <build dir> <work dir>
set -euo pipefail
build="$1"; work="$2"
rm -rf "$work"; mkdir -p "$work"
cmake --install "$build" --prefix "$work/first" > "$work/install.log"
mv "$work/first" "$work/moved"
prefix="$work/moved"
out=$("$prefix/bin/waco" validate "$prefix/share/waco-twin/scenarios/smoke.yaml")
echo "$out"
case "$out" in *"data from $prefix/share/waco-twin"*) ;; *) echo "FAIL: data not read from the prefix"; exit 1 ;; esac
"$prefix/bin/waco" run "$prefix/share/waco-twin/scenarios/smoke.yaml" --out "$work/run" --no-render -q \
  --set record.mcap=false
grep -q '"status": *"ok"' "$work/run/results.json" || { echo "FAIL: smoke from the prefix did not end ok"; exit 1; }
# An explicit WACO_DATA_DIR that holds no data is refused, naming it.
if WACO_DATA_DIR="$work/nowhere" "$prefix/bin/waco" validate "$prefix/share/waco-twin/scenarios/smoke.yaml" 2> "$work/err.txt"; then
  echo "FAIL: a WACO_DATA_DIR without data was accepted"; exit 1
fi
grep -q "WACO_DATA_DIR = '$work/nowhere'" "$work/err.txt" || { cat "$work/err.txt"; echo "FAIL: the error does not name WACO_DATA_DIR"; exit 1; }
echo "install: ok"
