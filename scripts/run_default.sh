#!/usr/bin/env bash
# The main job: installs what is missing, builds `waco`, and runs the default
# scenario with its report into out/default (results.json, log/, pictures).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh" waco
scenario="${1:-$root/scenarios/e2e_short.yaml}"
"$root/build/apps/waco" run "$scenario" --out "$root/out/default"
