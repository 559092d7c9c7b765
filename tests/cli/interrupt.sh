#!/usr/bin/env bash
# interrupt.sh <waco> <out-dir> <run args...>: starts `waco run`, sends SIGTERM
# after 4 s, and requires that the run exits with code 3 and status
# "interrupted", its results.json written and no emulator child left behind
# (scenario.fault_killed then checks those results against their reference).
set -u
waco="$1"; shift
out="$1"; shift
rm -rf "$out"
"$waco" run "$@" --out "$out" -q &
pid=$!
sleep 4
children="$(pgrep -P "$pid" || true)"
kill -TERM "$pid"
wait "$pid"
code=$?
echo "exit code $code"
if [ "$code" -ne 3 ]; then
  echo "interrupt.sh: exit code $code, expected 3 (a run that did not end ok)"; exit 1
fi
if ! grep -q '"status": "interrupted"' "$out/results.json" 2>/dev/null; then
  echo "interrupt.sh: no results.json with status interrupted in $out"; exit 1
fi
for c in $children; do
  if kill -0 "$c" 2>/dev/null; then echo "interrupt.sh: child $c is still running"; exit 1; fi
done
echo "interrupted, results written"
exit 0
