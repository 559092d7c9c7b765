#!/usr/bin/env bash
# Configures (once) and builds waco-twin in ./build with -O2 and ccache.
# Usage: scripts/build.sh [cmake --build target...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs="${WACO_JOBS:-2}"
# ccache hashes paths relative to the source root, so another clone of the tree
# (CI's) reuses this machine's cache.
export CCACHE_BASEDIR="$root"
if [ ! -f "$root/build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release
fi
if [ $# -gt 0 ]; then
  for t in "$@"; do cmake --build "$root/build" --target "$t" -j "$jobs"; done
else
  cmake --build "$root/build" -j "$jobs"
fi
