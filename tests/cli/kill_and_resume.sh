#!/usr/bin/env bash
# kill_and_resume.sh <waco> <out-dir> <reference> <run args...>: starts a
# mission with `waco run`, kills it with SIGKILL (no chance to clean up) as
# soon as its task journal shows the first task ended, and requires:
#   - the out folder was not touched (the run wrote only into out.partial);
#   - the staging folder's logs and journal were on disk up to the kill;
#   - `waco run --resume` runs the remaining tasks to the end, and its
#     results.json passes `waco check` against <reference>.
set -u
waco="$1"; out="$2"; reference="$3"; shift 3
staging="$out.partial"
journal="$staging/task_journal.jsonl"
fail() { echo "kill_and_resume.sh: $*"; exit 1; }
rm -rf "$out" "$staging"
"$waco" run "$@" --out "$out" -q &
pid=$!
for _ in $(seq 1 3000); do   # up to 10 minutes: the first task is about 30 s simulated
  grep -q '"task":' "$journal" 2>/dev/null && break
  kill -0 "$pid" 2>/dev/null || fail "the run ended before its first task did"
  sleep 0.2
done
grep -q '"task":' "$journal" 2>/dev/null || fail "no task ended in time"
kill -KILL "$pid"
wait "$pid" 2>/dev/null
[ -e "$out" ] && fail "$out exists: the killed run wrote outside its staging folder"
# Flushed up to the kill: ground truth reaches past the first task's end.
t_task=$(grep -o '"t_s":[0-9.]*,"task"' "$journal" | head -1 | grep -o '[0-9.]*')
t_log=$(tail -n 2 "$staging/log/ground_truth.csv" | head -1 | cut -d, -f1)
awk -v a="$t_log" -v b="$t_task" 'BEGIN { exit !(a + 0 >= b - 1.0) }' ||
  fail "ground_truth.csv ends at $t_log s, the first task at $t_task s: the log was not flushed"
echo "killed after the first task (t = $t_task s); ground truth logged to $t_log s"
"$waco" run "$@" --out "$out" -q --resume || fail "the resumed run failed (exit $?)"
[ -e "$staging" ] && fail "$staging is still there after the resumed run finished"
exec "$waco" check "$out/results.json" -r "$reference"
