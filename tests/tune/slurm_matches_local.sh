#!/usr/bin/env bash
# tests/tune/slurm_matches_local.sh WACO SOURCE_DIR WORK_DIR
# ctest tune.slurm_matches_local: tuning/smoke.yaml through `--backend slurm` on
# a fresh single-node Slurm (scripts/slurm-compare.sh brings it up in a new
# temporary folder and takes it down on every exit, also when this fails) and
# through `--backend local`; the best objectives, the evaluations and the runs
# must be equal (every run is deterministic, so exactly equal).
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: $0 WACO SOURCE_DIR WORK_DIR" >&2; exit 2; }
waco="$1" src="$2" work="$3"
fail() { echo "tune.slurm_matches_local: FAIL: $*" >&2; exit 1; }

"$src/scripts/slurm-compare.sh" "$waco" "$src/tuning/smoke.yaml" "$work" >"$work.json" ||
  fail "scripts/slurm-compare.sh exited $? (see above)"
cat "$work.json"
python3 - "$work.json" <<'EOF' || fail "the two backends disagree (above)"
import json, sys
r = json.load(open(sys.argv[1]))
bad = []
for field in ("best_objective", "evaluations", "runs"):
    s, l = r["slurm"].get(field), r["local"].get(field)
    if s is None or l is None:
        bad.append(f"{field}: missing (slurm {s}, local {l})")
    elif s != l:
        bad.append(f"{field}: slurm {s!r} != local {l!r}")
if r["slurm"]["evaluations"] < 2:
    bad.append("fewer than 2 evaluations: not a tuning")
for b in bad:
    print("tune.slurm_matches_local:", b, file=sys.stderr)
sys.exit(1 if bad else 0)
EOF
echo "tune.slurm_matches_local: ok"
