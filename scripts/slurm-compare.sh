#!/usr/bin/env bash
# The same tuning through `--backend slurm` on a fresh single-node cluster
# (scripts/slurm-local.sh, in a temporary folder of its own) and through
# `--backend local`, with the timings: the ctest tune.slurm_matches_local checks
# the two results are equal, and these are the Slurm backend's benchmark figures
# (docs/tuning.md).
#
#   scripts/slurm-compare.sh WACO TUNING.yaml WORK_DIR
#
# Writes WORK_DIR/{slurm,local}/ (the two tunings' --out) and prints one JSON
# object on stdout:
#   slurm, local            each tuning's --json object, plus wall_s
#   cluster_up_s            `slurm-local.sh up` until it returned (node idle)
#   up_to_first_run_s       `up` started until the first array task started its run
#   overhead_per_run_s      (slurm wall - local wall) / runs, both with the same
#                           number of runs at once (the node's CPUs = local workers)
# The cluster is taken down on every exit (trap), also when a tuning fails.
# Ports: WACO_SLURM_CTLD_PORT / WACO_SLURM_NODE_PORT (default 16927/16928 here,
# away from Slurm's own 6817/6818 and from the gtest's cluster).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
die() { echo "slurm-compare: $*" >&2; exit 1; }
[ $# -eq 3 ] || die "usage: $0 WACO TUNING.yaml WORK_DIR"
waco="$1" tuning="$2" work="$3"
[ -x "$waco" ] || die "$waco is not an executable"
[ -f "$tuning" ] || die "$tuning: no such tuning file"
command -v python3 >/dev/null || die "python3 is needed to read the tunings' JSON"
export WACO_SLURM_CTLD_PORT="${WACO_SLURM_CTLD_PORT:-16927}"
export WACO_SLURM_NODE_PORT="${WACO_SLURM_NODE_PORT:-16928}"
cpus="$(nproc)"
export WACO_SLURM_CPUS="$cpus"

rm -rf "$work"
mkdir -p "$work"
work="$(cd "$work" && pwd)"
# A short path: munged's socket path must fit in 108 bytes.
cluster="$(mktemp -d /tmp/waco-slurm-cmp.XXXXXX)"
cleanup() {
  "$here/slurm-local.sh" down "$cluster" >&2 || echo "slurm-compare: slurm-local.sh down failed" >&2
  rm -rf "$cluster"
}
trap cleanup EXIT

now() { date +%s.%N; }
t_up="$(now)"
eval "$("$here/slurm-local.sh" up "$cluster")"
t_ready="$(now)"
# The tunings' progress and logs go to stderr; stdout ends with the --json object.
"$waco" tune "$tuning" --backend slurm --out "$work/slurm" --json >"$work/slurm.stdout" ||
  die "waco tune --backend slurm failed (exit $?); its batches: $work/slurm/slurm/"
t_slurm="$(now)"
"$waco" tune "$tuning" --backend local --workers "$cpus" --out "$work/local" --json >"$work/local.stdout" ||
  die "waco tune --backend local failed (exit $?)"
t_local="$(now)"

python3 - "$work" "$t_up" "$t_ready" "$t_slurm" "$t_local" <<'EOF'
import glob, json, sys
work, t_up, t_ready, t_slurm, t_local = sys.argv[1], *map(float, sys.argv[2:])

def last_json(path):
    text = open(path).read()
    for at in [i for i, c in enumerate(text) if c == "{" and (i == 0 or text[i - 1] == "\n")][::-1]:
        try:
            return json.loads(text[at:])
        except ValueError:
            continue
    sys.exit(f"slurm-compare: no JSON object at the end of {path}")

# Markers: "<exit code> <wall s> <host> <start, Unix s>" (apps/tune/src/slurm_backend.cpp).
starts = [float(open(m).read().split()[3]) for m in glob.glob(f"{work}/slurm/slurm/batch-*/exit_*") if not m.endswith(".tmp")]
if not starts:
    sys.exit(f"slurm-compare: no task markers under {work}/slurm/slurm/batch-*")
slurm, local = last_json(f"{work}/slurm.stdout"), last_json(f"{work}/local.stdout")
slurm["wall_s"], local["wall_s"] = round(t_slurm - t_ready, 3), round(t_local - t_slurm, 3)
runs = max(int(local.get("runs", 0)), 1)
print(json.dumps({
    "slurm": slurm,
    "local": local,
    "cluster_up_s": round(t_ready - t_up, 3),
    "up_to_first_run_s": round(min(starts) - t_up, 3),
    "overhead_per_run_s": round((slurm["wall_s"] - local["wall_s"]) / runs, 3),
}, indent=2))
EOF
