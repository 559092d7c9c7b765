#!/usr/bin/env bash
# One bounded libFuzzer run of a fuzz target on its committed corpus (the ctest
# tests fuzz.<name>, cmake/WacoFuzz.cmake). The corpus folder in the source tree
# is only read: new inputs go to a fresh scratch folder in the build tree, and so
# do crash, leak and timeout inputs (the failure message names them).
#   run_target.sh BINARY CORPUS SCRATCH SECONDS RSS_LIMIT_MB TIMEOUT_S
# SECONDS 0: only replay the corpus, each input once.
set -euo pipefail
[ $# -eq 6 ] || { echo "usage: $0 BINARY CORPUS SCRATCH SECONDS RSS_LIMIT_MB TIMEOUT_S" >&2; exit 2; }
binary=$1 corpus=$2 scratch=$3 seconds=$4 rss=$5 timeout=$6
[ -x "$binary" ] || { echo "$binary: not built (build the target waco_fuzz)" >&2; exit 2; }
[ -d "$corpus" ] || { echo "$corpus: no corpus folder" >&2; exit 2; }
# Leaks inside third-party parsers (assimp, urdfdom) are suppressed: tests/fuzz/lsan.supp.
export LSAN_OPTIONS="suppressions=$(dirname "$0")/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
rm -rf "$scratch"
mkdir -p "$scratch/new" "$scratch/artifacts"
if [ "$seconds" -eq 0 ]; then   # replay: every corpus input once, no mutation
  exec "$binary" -rss_limit_mb="$rss" -timeout="$timeout" -artifact_prefix="$scratch/artifacts/" "$corpus"/*
fi
exec "$binary" -max_total_time="$seconds" -rss_limit_mb="$rss" -timeout="$timeout" -print_final_stats=1 \
  -artifact_prefix="$scratch/artifacts/" "$scratch/new" "$corpus"
