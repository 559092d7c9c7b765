#!/usr/bin/env bash
# run_case.sh <gen-dir> <timeout-s> [<setup step>...] -- <expect.sh> <exit-code> <regex> <command...>
#
# One case of the bad-input corpus (tests/bad_inputs/cases.cmake): makes an
# empty <gen-dir>, writes the inputs that are generated rather than committed
# (huge, binary, FIFOs, deep nesting), then runs the command through expect.sh
# under `timeout`, so a hang fails with exit code 124 instead of blocking ctest.
#
# Setup steps, each one argument "<kind> <args>", paths relative to <gen-dir>:
#   fifo NAME                a named pipe (a reader that opens it blocks forever)
#   sparse NAME BYTES        a file of BYTES zero bytes (sparse: costs no disk)
#   bytes NAME COUNT SEED    COUNT pseudo-random bytes from a seeded generator
#   deepjson NAME DEPTH      DEPTH '[' then DEPTH ']'
#   deepyaml NAME DEPTH      a YAML mapping nested DEPTH levels by indentation
#   text NAME TEXT           TEXT with \n escapes (printf %b)
#   copy SRC NAME            a copy of a committed file
#   mkdir NAME               a directory
#   datadir URDF             a data root (WACO_DATA_DIR) holding URDF as the robot
#                            model, beside the shipped drives.yaml and stack configs
set -u
gen="$1"; limit_s="$2"; shift 2
rm -rf "$gen" && mkdir -p "$gen" || exit 1
here="$(cd "$(dirname "$0")" && pwd)"
source_root="$(cd "$here/../.." && pwd)"

# Deterministic bytes: a linear congruential generator seeded by the case (no
# unseeded randomness in tests).
seeded_bytes() {
  awk -v n="$1" -v seed="$2" 'BEGIN {
    x = seed; for (i = 0; i < n; i++) { x = (1103515245 * x + 12345) % 2147483648; printf "%c", int(x / 65536) % 256 } }'
}

setup() {
  local kind="$1"; shift
  case "$kind" in
    fifo) mkfifo "$gen/$1" ;;
    sparse) truncate -s "$2" "$gen/$1" ;;
    bytes) LC_ALL=C seeded_bytes "$2" "$3" > "$gen/$1" ;;
    deepjson) { printf "%$2s" | tr ' ' '['; printf "%$2s" | tr ' ' ']'; } > "$gen/$1" ;;
    deepyaml) awk -v n="$2" 'BEGIN { print "name: deep"; for (i = 0; i < n; i++) { printf "%" (2 * i) "s", ""; print "k" i ":" } }' > "$gen/$1" ;;
    text) local name="$1"; shift; printf '%b' "$*" > "$gen/$name" ;;
    copy) cp "$1" "$gen/$2" ;;
    mkdir) mkdir -p "$gen/$1" ;;
    datadir)
      mkdir -p "$gen/data/robot_models/waco" &&
        cp "$1" "$gen/data/robot_models/waco/waco.urdf" &&
        cp "$source_root/robot_models/waco/drives.yaml" "$gen/data/robot_models/waco/" &&
        ln -s "$source_root/stack" "$gen/data/stack" ;;
    *) echo "run_case.sh: unknown setup step '$kind'"; return 1 ;;
  esac
}

set -f   # no globbing of the steps' words
while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do
  # shellcheck disable=SC2086  # a step's words are its arguments
  setup $1 || { echo "run_case.sh: setup '$1' failed"; exit 1; }
  shift
done
shift   # --
expect="$1"; code="$2"; regex="$3"; shift 3
start_ns=$(date +%s%N)
"$expect" "$code" "$regex" timeout -k 5 "$limit_s" "$@"
result=$?
echo "run_case.sh: $(( ($(date +%s%N) - start_ns) / 1000000 )) ms"
# FIFOs left behind would block a later `ls -R` or `grep -r` of the build tree.
find "$gen" -type p -delete 2>/dev/null
exit "$result"
