#!/usr/bin/env bash
# A real run's run.mcap, as Foxglove and the MCAP TypeScript reader see it
# (issue #24, docs/logs.md): given the folder of a finished `waco run` (the
# scenario.e2e_short.run fixture), its run.mcap must
#   1. pass tests/mcap/node/validate.mjs (every record parses, CRCs verify,
#      the summary's statistics agree) with per-topic message counts equal to
#      results.json's recording.mcap.messages_per_topic;
#   2. pass check_topics.mjs: every topic of <topics.json> present with its
#      schema name, JSON messages and schemas, each message with its schema's
#      required fields. It prints messages and bytes per topic.
# Then the checker must refuse a topic the file lacks (so the check can fail).
# Usage: run_mcap_check.sh <run dir> <tests/mcap/node> <topics.json> <work dir>
# Node.js >= 18 and npm are required: without them the test FAILS (it is not skipped).
set -u
run_dir=$1
node_dir=$2
topics=$3
work=$4
here=$(cd "$(dirname "$0")" && pwd)

die() { echo "FAIL: $*" >&2; exit 1; }

command -v node >/dev/null 2>&1 || die "node not found on PATH: this test needs Node.js >= 18 and npm"
[ -f "$run_dir/results.json" ] || die "$run_dir/results.json is missing: the run it checks did not finish"
[ -f "$run_dir/run.mcap" ] || die "$run_dir/run.mcap is missing (record.mcap off?)"
if [ ! -d "$node_dir/node_modules/@mcap/core" ]; then
  echo "installing the checker's pinned packages (npm ci --prefix $node_dir)"
  npm ci --prefix "$node_dir" --no-audit --no-fund || die "npm ci in $node_dir failed (no network? see package-lock.json)"
fi
rm -rf "$work"
mkdir -p "$work" || die "cannot create $work"

# The counts the run recorded, as validate.mjs wants them.
node -e '
  const fs = require("fs");
  const r = JSON.parse(fs.readFileSync(process.argv[1]));
  const counts = r.recording && r.recording.mcap && r.recording.mcap.messages_per_topic;
  if (!counts) { console.error("results.json has no recording.mcap.messages_per_topic"); process.exit(1); }
  fs.writeFileSync(process.argv[2], JSON.stringify(counts));' "$run_dir/results.json" "$work/expected.json" ||
  die "cannot read the recorded counts from $run_dir/results.json"

node "$node_dir/validate.mjs" "$run_dir/run.mcap" "$work/expected.json" >"$work/validate.json"
rc=$?
cat "$work/validate.json"
[ $rc -eq 0 ] || die "validate.mjs refused $run_dir/run.mcap (exit $rc)"

node "$here/check_topics.mjs" "$node_dir/node_modules" "$run_dir/run.mcap" "$topics" >"$work/topics.json"
rc=$?
cat "$work/topics.json"
[ $rc -eq 0 ] || die "check_topics.mjs refused $run_dir/run.mcap (exit $rc)"

# A topic the file does not have must be refused, by name.
node -e '
  const fs = require("fs"); const t = JSON.parse(fs.readFileSync(process.argv[1]));
  t["/no/such/topic"] = "waco.Nothing"; fs.writeFileSync(process.argv[2], JSON.stringify(t));' "$topics" "$work/wrong_topics.json"
node "$here/check_topics.mjs" "$node_dir/node_modules" "$run_dir/run.mcap" "$work/wrong_topics.json" >"$work/wrong.json"
rc=$?
[ $rc -eq 1 ] || die "check_topics.mjs accepted a topic the file lacks (exit $rc)"
grep -q '/no/such/topic: no such channel' "$work/wrong.json" || die "check_topics.mjs did not name the missing topic"
echo "PASS"
