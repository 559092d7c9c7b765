#!/usr/bin/env bash
# Installs what is missing, builds everything, and runs the tests with ctest.
# Exits non-zero when any test fails.
#
#   ./scripts/test.sh              the default set (everything but the label `long`)
#   ./scripts/test.sh -L long      the long runs only (the paper's full 30-run
#                                  experiments, about 10 minutes each)
#   ./scripts/test.sh -R smoke     any other ctest selection
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
cd "$root/build"
selection=(-LE long)
for a in "$@"; do
  case "$a" in -L|-LE|-R|-E|-I|--label-regex|--label-exclude|--tests-regex|--exclude-regex) selection=() ;; esac
done
ctest --output-on-failure -j "${WACO_JOBS:-2}" --timeout 900 "${selection[@]}" "$@"
