#!/usr/bin/env bash
# replay_reproduces.sh <waco> <work-dir> <scenario> [run args...]: runs the
# mission with `waco run` (which records DIR/run.mcap), replays the log with
# `waco replay` in lockstep, the estimator alone and then the whole stack, and
# requires the replayed estimate (and, for the whole stack, every command the
# manager wrote) to equal the recorded ones message for message, bit for bit
# (results.json replay.estimate / replay.commands .bit_identical, with more
# than a hundred compared). Then a
# truncated copy of the log (a killed run) must still replay its complete
# chunks, and a corrupted copy must be refused with the file and byte named.
# On success the logs are removed (about 1.3 GB); a failure keeps them.
set -u
waco="$1"; work="$2"; scenario="$3"; shift 3
fail() { echo "replay_reproduces.sh: $*"; exit 1; }
rm -rf "$work"; mkdir -p "$work"
"$waco" run "$scenario" --out "$work/run" --no-render -q "$@" || fail "waco run failed (exit $?)"
log="$work/run/run.mcap"
[ -s "$log" ] || fail "$log was not written"
"$waco" replay "$log" --out "$work/replay" -q || fail "waco replay failed (exit $?)"
python3 - "$work/replay/results.json" <<'PY' || exit 1
import json, sys
r = json.load(open(sys.argv[1]))["replay"]
e = r["estimate"]
print(f"replayed {r['sim_time_s']:.2f} s in {r['wall_time_s']:.2f} s ({r['speed_sim_s_per_wall_s']:.1f}x), "
      f"{r['reads']} reads, {r['lidar_sweeps']} sweeps; estimates compared {e['compared']}, identical {e['identical']}")
if e["compared"] < 100: sys.exit("too few estimates compared: %d" % e["compared"])
if not e["bit_identical"]: sys.exit("the replayed estimate differs: %s" % json.dumps(e["first_difference"])[:2000])
PY
"$waco" replay "$log" --stack full --out "$work/replay_full" -q || fail "waco replay --stack full failed (exit $?)"
python3 - "$work/replay_full/results.json" <<'PY' || exit 1
import json, sys
r = json.load(open(sys.argv[1]))["replay"]
for what in ("estimate", "commands"):
    c = r[what]
    print(f"full stack: {what} compared {c['compared']}, identical {c['identical']}")
    if c["compared"] < 100: sys.exit("too few %s compared: %d" % (what, c["compared"]))
    if not c["bit_identical"]: sys.exit("the replayed %s differ: %s" % (what, json.dumps(c)[:2000]))
if any(t["status"] != "done" for t in r["tasks"]): sys.exit("a replayed task did not end done: %s" % r["tasks"])
PY
# A killed run's log: its complete chunks replay, the rest is reported as truncated.
size=$(stat -c %s "$log")
head -c $((size * 2 / 3)) "$log" > "$work/truncated.mcap"
"$waco" replay "$work/truncated.mcap" --out "$work/replay_truncated" -q || fail "the truncated log did not replay"
grep -q '"log_truncated": true' "$work/replay_truncated/results.json" || fail "the truncated log was not reported as such"
rm -f "$work/truncated.mcap"
# A flipped byte inside the data: refused, naming the file and the byte offset.
cp "$log" "$work/corrupt.mcap"
printf '\xff\xfe\xfd\xfc' | dd of="$work/corrupt.mcap" bs=1 seek=$((size / 2)) conv=notrunc status=none
out=$("$waco" replay "$work/corrupt.mcap" --out "$work/replay_corrupt" -q 2>&1) && fail "a corrupted log replayed: $out"
echo "$out" | grep -q "corrupt.mcap: byte [0-9]*" || fail "the corrupted log's error names no byte: $out"
# Passed: the half-gigabyte logs go (a failure keeps them to look at).
rm -f "$work/corrupt.mcap" "$log"
echo "ok"
