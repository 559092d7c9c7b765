#!/usr/bin/env bash
# Runs the libFuzzer targets (tests/fuzz; docs/testing.md, "Fuzzing"): builds
# them first (scripts/build.sh waco_fuzz: the clang tree build/fuzz), then runs
# one target or all of them, one after the other, for SECONDS each, and prints
# per target the inputs executed and the coverage reached (libFuzzer's cov and
# ft). Exits non-zero when a target crashed, leaked, hung or ran out of memory.
#
#   scripts/fuzz.sh [TARGET|all] [SECONDS] [--keep] [--no-build] [-- LIBFUZZER_FLAGS...]
#
#   TARGET      one of tests/fuzz/corpus/*/ (default: all)
#   SECONDS     per target (default 60)
#   --keep      merge the inputs that added coverage into tests/fuzz/corpus/TARGET
#               (libFuzzer -merge=1); without it the source tree is only read
#   --no-build  use the binaries as they are
#
# Every run works in build/fuzz/long/TARGET/: new/ holds the inputs it found
# (kept between runs, so a long campaign can be resumed), artifacts/ the input of
# a crash, leak or timeout, log.txt libFuzzer's output. A crash input belongs in
# the corpus with its fix: tests/fuzz/corpus/TARGET/crash-<what>.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target=all seconds=60 keep=0 build=1 extra=()
positional=0
while [ $# -gt 0 ]; do
  case "$1" in
    --keep) keep=1 ;;
    --no-build) build=0 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) if [ $positional -eq 0 ]; then target=$1; else seconds=$1; fi; positional=$((positional + 1)) ;;
  esac
  shift
done
[[ "$seconds" =~ ^[0-9]+$ ]] && [ "$seconds" -gt 0 ] || { echo "fuzz.sh: SECONDS must be a whole number > 0, not '$seconds'" >&2; exit 2; }

corpora="$root/tests/fuzz/corpus"
if [ "$target" = all ]; then
  mapfile -t targets < <(find "$corpora" -mindepth 1 -maxdepth 1 -type d -printf '%f\n' | sort)
else
  [ -d "$corpora/$target" ] || { echo "fuzz.sh: no target '$target' (one of: $(ls "$corpora" | tr '\n' ' '))" >&2; exit 2; }
  targets=("$target")
fi
[ $build -eq 1 ] && "$root/scripts/build.sh" waco_fuzz

# Leaks inside third-party parsers (assimp, urdfdom) are suppressed: tests/fuzz/lsan.supp.
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
failed=0
printf '%-24s %12s %8s %8s %8s  %s\n' target executions exec/s cov ft result
for t in "${targets[@]}"; do
  binary="$root/build/fuzz/tests/fuzz/fuzz_$t"
  [ -x "$binary" ] || { echo "fuzz.sh: $binary is not built" >&2; exit 2; }
  work="$root/build/fuzz/long/$t"
  mkdir -p "$work/new" "$work/artifacts"
  result=ok
  "$binary" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/artifacts/" "${extra[@]}" "$work/new" "$corpora/$t" > "$work/log.txt" 2>&1 || result="FAILED (see $work/log.txt and $work/artifacts/)"
  [ "$result" = ok ] || failed=1
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log.txt" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/log.txt" | tail -1)
  cov=$(grep -oE 'cov: [0-9]+' "$work/log.txt" | tail -1 | cut -d' ' -f2)
  ft=$(grep -oE 'ft: [0-9]+' "$work/log.txt" | tail -1 | cut -d' ' -f2)
  printf '%-24s %12s %8s %8s %8s  %s\n' "$t" "${execs:--}" "${rate:--}" "${cov:--}" "${ft:--}" "$result"
  if [ $keep -eq 1 ] && [ "$result" = ok ]; then
    "$binary" -merge=1 "$corpora/$t" "$work/new" >> "$work/log.txt" 2>&1
  fi
done
exit $failed
