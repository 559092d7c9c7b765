#!/usr/bin/env bash
# The MCAP TypeScript reader (@mcap/core, under Node) on files this project's
# writer made: mcap_sample_writer writes a sample per compression (zstd, lz4,
# none; 14 channels, many chunks) with the counts it wrote, and
# node/validate.mjs must accept each. Then two files it must refuse, so the
# check can fail: a copy with one byte flipped inside a chunk, and the right
# file against wrong expected counts. Last, the other direction: a file from
# the MCAP TypeScript writer (node/write_sample.mjs) read by waco::mcap::Reader.
# Usage: run_node_validate.sh <mcap_sample_writer> <node dir> <work dir>
# Node.js >= 18 and npm are required: without them the test FAILS (it is not skipped).
set -u
writer_exe=$1
node_dir=$2
work=$3

die() { echo "FAIL: $*" >&2; exit 1; }

command -v node >/dev/null 2>&1 || die "node not found on PATH: this test needs Node.js >= 18 and npm (Debian: apt-get install nodejs npm)"
command -v npm >/dev/null 2>&1 || die "npm not found on PATH: this test needs npm to install @mcap/core (Debian: apt-get install npm)"
node_major=$(node -p 'process.versions.node.split(".")[0]')
[ "$node_major" -ge 18 ] || die "node $(node --version) is too old: @mcap/core needs Node.js >= 18"

if [ ! -d "$node_dir/node_modules/@mcap/core" ]; then
  echo "installing the checker's pinned packages (npm ci --prefix $node_dir)"
  npm ci --prefix "$node_dir" --no-audit --no-fund || die "npm ci in $node_dir failed (no network? see package-lock.json)"
fi

rm -rf "$work"
mkdir -p "$work" || die "cannot create $work"
"$writer_exe" "$work" || die "mcap_sample_writer failed"

for c in zstd lz4 none; do
  node "$node_dir/validate.mjs" "$work/sample_$c.mcap" "$work/sample_$c.expected.json" >"$work/$c.json"
  rc=$?
  cat "$work/$c.json"
  [ $rc -eq 0 ] || die "validate.mjs refused sample_$c.mcap (exit $rc)"
done

# One byte flipped in the middle of the zstd file (inside a chunk's data).
cp "$work/sample_zstd.mcap" "$work/corrupt.mcap"
node -e '
  const fs = require("fs"); const p = process.argv[1]; const b = fs.readFileSync(p);
  b[Math.floor(b.length / 2)] ^= 0x10; fs.writeFileSync(p, b);' "$work/corrupt.mcap"
node "$node_dir/validate.mjs" "$work/corrupt.mcap" >"$work/corrupt.json"
rc=$?
cat "$work/corrupt.json"
[ $rc -eq 1 ] || die "validate.mjs accepted a corrupted file (exit $rc)"

# The right file, the wrong counts: one topic's count off by one.
node -e '
  const fs = require("fs"); const e = JSON.parse(fs.readFileSync(process.argv[1]));
  e["/sample/topic_5"] += 1; fs.writeFileSync(process.argv[2], JSON.stringify(e));' \
  "$work/sample_lz4.expected.json" "$work/wrong.expected.json"
node "$node_dir/validate.mjs" "$work/sample_lz4.mcap" "$work/wrong.expected.json" >"$work/wrong.json"
rc=$?
cat "$work/wrong.json"
[ $rc -eq 1 ] || die "validate.mjs accepted wrong expected counts (exit $rc)"
grep -q 'topic /sample/topic_5' "$work/wrong.json" || die "validate.mjs did not name the topic whose count is wrong"
# The other direction: the MCAP TypeScript writer's file, read by this project's reader.
node "$node_dir/write_sample.mjs" "$work/typescript.mcap" "$work/typescript.expected.json" ||
  die "write_sample.mjs failed"
"$writer_exe" --read "$work/typescript.mcap" "$work/typescript.expected.json" ||
  die "waco::mcap::Reader did not read the TypeScript writer's file as written"
echo "PASS"
