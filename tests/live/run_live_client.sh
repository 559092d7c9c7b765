#!/usr/bin/env bash
# live.foxglove_client: installs the pinned @foxglove/ws-protocol client the
# first time (npm ci from the committed package-lock.json) and runs
# node/client.mjs against `waco run --live` in a temporary folder, removed at
# the end. Node.js >= 20 and npm are required: without them the test FAILS.
# Usage: run_live_client.sh <waco> <scenario.yaml> [waco run args...]
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
die() { echo "FAIL: $*" >&2; exit 1; }
command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 ||
  die "node and npm are needed on PATH (Debian: apt-get install nodejs npm)"
[ "$(node -p 'process.versions.node.split(".")[0]')" -ge 20 ] || die "node $(node --version) is older than 20"
if [ ! -d "$here/node/node_modules/@foxglove/ws-protocol" ]; then
  npm ci --prefix "$here/node" --no-audit --no-fund || die "npm ci in $here/node failed (no network? see package-lock.json)"
fi
[ $# -ge 2 ] || die "usage: run_live_client.sh <waco> <scenario.yaml> [waco run args...]"
waco=$1 scenario=$2
shift 2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
node "$here/node/client.mjs" "$waco" "$scenario" "$work" "$@"
