#!/usr/bin/env python3
"""Measures how a scenario's reference figures spread over seeds.

Runs `waco run` on the scenario with its own seed and N others, then prints, for
every check of its reference (scenarios/reference/<name>.json), the value at the
scenario's seed and the spread over all seeds. For `value` checks it proposes the
tolerance the project uses: the largest deviation from the scenario-seed value
seen over the seeds (at least 1e-4 of the value), rounded up to two significant
digits (docs/testing.md). Seeds whose run ends with another status are reported
and left out.
With --write it stores those values and tolerances in the reference (keeping
every other key); a tolerance as wide as its value is reported, never written
without a tol_why that a person supplies.

  scripts/reference_spread.py e2e_short --seeds 6 --jobs 2
  scripts/reference_spread.py paper_experiment_short --scenario paper_experiment \
      --set experiment.runs=6 --seeds 4
"""
import argparse
import concurrent.futures
import json
import math
import os
import pathlib
import statistics
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent


def lookup(obj, path):
    cur = obj
    for part in path.replace("[", ".[").split("."):
        if not part:
            continue
        if part.startswith("["):
            idx = int(part[1:-1])
            if not isinstance(cur, list) or idx >= len(cur):
                return None
            cur = cur[idx]
        else:
            if not isinstance(cur, dict) or part not in cur:
                return None
            cur = cur[part]
    return cur


def round_up(x):
    if x <= 0:
        return 0.0
    digits = 1 - int(math.floor(math.log10(x)))
    factor = 10 ** digits
    return math.ceil(x * factor) / factor


def run(waco, scenario, seed, out, sets):
    cmd = [waco, "run", str(scenario), "--out", str(out), "-q", "--no-render", "--seed", str(seed)]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    path = out / "results.json"
    return json.loads(path.read_text()) if path.exists() else None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("reference", help="reference name (scenarios/reference/<name>.json)")
    ap.add_argument("--scenario", help="scenario file stem (default: the reference name)")
    ap.add_argument("--seeds", type=int, default=5, help="seeds besides the scenario's own")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--set", action="append", default=[], help="scenario override, as waco run --set")
    ap.add_argument("--waco", default=str(ROOT / "build/apps/waco"))
    ap.add_argument("--out", default="/tmp/reference_spread")
    ap.add_argument("--write", action="store_true", help="store the values and tolerances in the reference")
    args = ap.parse_args()

    ref_path = ROOT / "scenarios/reference" / f"{args.reference}.json"
    reference = json.loads(ref_path.read_text())
    scenario = ROOT / "scenarios" / f"{args.scenario or args.reference}.yaml"
    own = next((c["equals"] for c in reference["checks"] if c["path"] == "seed"), None)
    if own is None:
        sys.exit(f"{ref_path}: no 'seed' equals check: cannot tell the scenario's own seed")
    seeds = [own] + [s for s in range(1, args.seeds + 10) if s != own][: args.seeds]
    out = pathlib.Path(args.out) / args.reference
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        runs = list(pool.map(lambda s: (s, run(args.waco, scenario, s, out / f"seed{s}", args.set)), seeds))
    results = {s: r for s, r in runs if r is not None}
    if own not in results:
        sys.exit(f"the run with the scenario's own seed {own} wrote no results.json")
    print(f"{args.reference}: seeds {seeds}; status " + ", ".join(f"{s}:{r.get('status')}" for s, r in results.items()))
    # A seed whose run ends otherwise than the scenario's own is a failure to look
    # into, not spread: it is reported and left out of the tolerances.
    failed = [s for s, r in results.items() if r.get("status") != results[own].get("status")]
    if failed:
        print(f"  LEFT OUT (status differs from seed {own}'s): seeds {failed}")
    spread = {s: r for s, r in results.items() if s not in failed}
    # The seed check holds for the scenario's own seed only.
    for c in reference["checks"]:
        if c["path"] == "seed":
            continue
        values = [lookup(r, c["path"]) for r in spread.values()]
        mine = lookup(results[own], c["path"])
        nums = [v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)]
        if "value" in c and isinstance(mine, (int, float)) and len(nums) == len(values):
            # A figure the seed does not move still gets a tolerance: 1e-4 of itself.
            dev = max(max(abs(v - mine) for v in nums), 1e-4 * abs(mine))
            tol = round_up(dev) if dev > 0 else c["tol"]
            wide = mine != 0 and tol >= abs(mine)
            print(f"  {c['path']}: ref {c['value']} +- {c['tol']}; seed {own}: {mine:.6g}; "
                  f"over seeds {min(nums):.6g}..{max(nums):.6g} (sd {statistics.pstdev(nums):.3g}); "
                  f"proposed tol {tol:.3g}{'  WIDER THAN THE VALUE: needs tol_why' if wide else ''}")
            if args.write and (not wide or "tol_why" in c):
                c["value"] = round(mine, 6)
                c["tol"] = tol
        else:
            shown = ", ".join(json.dumps(v) for v in values)
            cond = {k: c[k] for k in ("equals", "min", "max") if k in c}
            print(f"  {c['path']} {json.dumps(cond)}: seed {own}: {json.dumps(mine)}; all: {shown}")
    if args.write:
        head = {k: v for k, v in reference.items() if k != "checks"}
        lines = ["{"] + [f"  {json.dumps(k)}: {json.dumps(v)}," for k, v in head.items()] + ['  "checks": [']
        lines += [f"    {json.dumps(c)}," for c in reference["checks"]]
        lines[-1] = lines[-1].rstrip(",")
        ref_path.write_text("\n".join(lines + ["  ]", "}"]) + "\n")
        print(f"wrote {ref_path}")


if __name__ == "__main__":
    main()
