#!/usr/bin/env bash
# The real-client tests: starts the robot side (rosbridge_e2e_server) on an
# ephemeral port and runs a Node client against it: client/client.mjs (the
# operator API through roslib), or with `security` client/security.mjs (origin
# allow-list, token, limits) against a server with a token file and fixed,
# small limits, after checking that the server refuses to start on a
# non-loopback address without a token or with a token file others can read.
# Usage: run_node_client.sh <rosbridge_e2e_server> <client dir> [security]
# Node.js >= 20 and npm are required: without them the test FAILS (it is not skipped).
set -u
server_exe=$1
client_dir=$2
mode=${3:-operator_api}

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

# Refusals at start: exit 3 and the field named.
expect_refused() {   # <what the output must contain> <server flags...>
  local want=$1
  shift
  local out rc
  out=$("$server_exe" "$@" 2>&1)
  rc=$?
  [ $rc -eq 3 ] || die "the server started (exit $rc) with $*: $out"
  case "$out" in *"$want"*) echo "ok: refused to start with $*: $out" ;; *) die "refused with $*, but not naming '$want': $out" ;; esac
}

server_args=(--timeout-s 60)
client_args=()
client_script=client.mjs
if [ "$mode" = security ]; then
  token_file="$work/token"
  (umask 077 && printf 'waco-e2e-token-%s\n' "$$" >"$token_file")
  cp "$token_file" "$work/token_shared" && chmod 644 "$work/token_shared"
  expect_refused "token_file: host '0.0.0.0' is not a loopback address" --host 0.0.0.0
  expect_refused "mode 0644 lets group or others at the token" --token-file "$work/token_shared"
  # Fixed, small limits; the client's checks are counted against exactly these.
  server_args+=(--security --token-file "$token_file" --allowed-origin http://console.test:8080 --max-clients 4
                --max-message-bytes 4096 --max-messages-per-s 0.001 --message-burst 20 --auth-timeout-s 60)
  client_args=("$token_file")
  client_script=security.mjs
elif [ "$mode" != operator_api ]; then
  die "unknown mode '$mode' (operator_api or security)"
fi

"$server_exe" "${server_args[@]}" >"$work/server.log" 2>&1 &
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

node "$client_dir/$client_script" "ws://127.0.0.1:$port" "${client_args[@]}"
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
