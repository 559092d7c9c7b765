#!/usr/bin/env bash
# Installs what is missing, builds everything, and runs every test with ctest.
# Exits non-zero when any test fails.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
cd "$root/build"
ctest --output-on-failure -j "${WACO_JOBS:-2}" --timeout 900 "$@"
