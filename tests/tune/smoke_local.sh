#!/usr/bin/env bash
# tests/tune/smoke_local.sh WACO SOURCE_DIR WORK_DIR
# ctest tune.smoke_local: tuning/smoke.yaml through `--backend local --json`,
# checked (a JSON object with best_objective <= the initial objective, the
# budget's evaluations, runs; the store, best.override.yaml usable by
# `waco run --set-file`, report.html), then the same with `--resume`: it must
# start no run and give exactly the same best objective.
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: $0 WACO SOURCE_DIR WORK_DIR" >&2; exit 2; }
waco="$1" src="$2" work="$3"
fail() { echo "tune.smoke_local: FAIL: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"

"$waco" tune "$src/tuning/smoke.yaml" --backend local --out "$work/out" --json >"$work/first.json" ||
  fail "waco tune exited $?"
"$waco" tune "$src/tuning/smoke.yaml" --backend local --out "$work/out" --json --resume >"$work/resumed.json" ||
  fail "waco tune --resume exited $?"
cat "$work/first.json" "$work/resumed.json"
for f in tuning.sqlite best.override.yaml report.html; do
  [ -s "$work/out/$f" ] || fail "no $work/out/$f"
done
python3 - "$work/first.json" "$work/resumed.json" "$src/tuning/smoke.yaml" <<'PY' || fail "the JSON results are wrong (above)"
import json, sys
first, resumed = (json.loads(open(p).read().strip().splitlines()[-1]) for p in sys.argv[1:3])
bad = []
for r, name in ((first, "first"), (resumed, "resumed")):
    for field in ("best_objective", "evaluations", "runs"):
        if field not in r:
            bad.append(f"{name}: no {field}")
if not bad:
    if first["evaluations"] != 6:
        bad.append(f"evaluations {first['evaluations']}, the budget is 6")
    if not first["best_objective"] <= first["initial_objective"]:
        bad.append("the best objective is above the initial one")
    if first["runs"] < 2 or first["runs_executed"] != first["runs"]:
        bad.append(f"runs {first['runs']}, executed {first['runs_executed']}")
    if resumed["runs_executed"] != 0:
        bad.append(f"--resume started {resumed['runs_executed']} run(s)")
    for field in ("best_objective", "evaluations", "runs", "best"):
        if resumed[field] != first[field]:
            bad.append(f"--resume: {field} {resumed[field]!r} != {first[field]!r}")
for b in bad:
    print("tune.smoke_local:", b, file=sys.stderr)
sys.exit(1 if bad else 0)
PY
# The tuned values as `waco run` takes them.
"$waco" run "$src/scenarios/mpc_reach_wall.yaml" --set-file "$work/out/best.override.yaml" --set duration_s=1.0 \
  --out "$work/with_best" --no-render --quiet || [ $? -eq 3 ] || fail "waco run --set-file best.override.yaml"
echo "tune.smoke_local: ok"
