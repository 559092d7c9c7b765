#!/usr/bin/env bash
# The real-client test: starts the robot side (rosbridge_e2e_server) on an
# ephemeral port and runs the roslib client (client/client.mjs) against it.
# Usage: run_node_client.sh <rosbridge_e2e_server> <client dir>
# Node.js >= 20 and npm are required: without them the test FAILS (it is not skipped).
set -u
server_exe=$1
client_dir=$2

die() { echo "FAIL: $*" >&2; exit 1; }

command -v node >/dev/null 2>&1 || die "node not found on PATH: this test needs Node.js >= 20 and npm (Debian: apt-get install nodejs npm)"
command -v npm >/dev/null 2>&1 || die "npm not found on PATH: this test needs npm to install roslib (Debian: apt-get install npm)"
node_major=$(node -p 'process.versions.node.split(".")[0]')
[ "$node_major" -ge 20 ] || die "node $(node --version) is too old: roslib 2 needs Node.js >= 20"

if [ ! -d "$client_dir/node_modules/roslib" ]; then
  echo "installing the client's pinned packages (npm ci --prefix $client_dir)"
  npm ci --prefix "$client_dir" --no-audit --no-fund || die "npm ci in $client_dir failed (no network? see package-lock.json)"
fi

work=$(mktemp -d)
server_pid=
cleanup() {
  if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then kill "$server_pid" 2>/dev/null; fi
  rm -rf "$work"
}
trap cleanup EXIT

"$server_exe" --timeout-s 60 >"$work/server.log" 2>&1 &
server_pid=$!

port=
for _ in $(seq 1 100); do
  port=$(sed -n 's/^PORT \([0-9][0-9]*\)$/\1/p' "$work/server.log")
  [ -n "$port" ] && break
  kill -0 "$server_pid" 2>/dev/null || break
  sleep 0.1
done
if [ -z "$port" ]; then
  cat "$work/server.log" >&2
  die "the server did not report its port"
fi

node "$client_dir/client.mjs" "ws://127.0.0.1:$port"
client_rc=$?
if [ $client_rc -ne 0 ]; then
  echo "--- server log" >&2
  cat "$work/server.log" >&2
  die "the roslib client failed (exit $client_rc)"
fi
wait "$server_pid"
server_rc=$?
server_pid=
echo "--- server log"
cat "$work/server.log"
[ $server_rc -eq 0 ] || die "the server side failed (exit $server_rc)"
echo "PASS"
