"""The frontier rule (`loop.frontier`) flown blind with unknown space
occupied: `straight` against `round`, `gprm_route`, per scene and seed, and
over scenes the median of each scene's distance ratio round / straight
(seeds' geometric mean) with its bootstrap interval.

    .venv/bin/python benchmarks/frontier_rule.py SCENE [SCENE ...] [--seeds 0]
        [--jobs 2] [--planner gprm_route] [--rules straight,round]

Each flight is judged against the true obstacles by the loop's exact
checker; CPU time is the flight's own process time.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from common import machine
from sarpath.bench.significance import median_ci
from sarpath.loop import fly
from sarpath.scenario import load_scene

RULES = ("straight", "round")


def flight(job: tuple[str, str, str, int]) -> dict:
    path, planner, rule, seed = job
    scene = load_scene(path)
    scene = scene.replace(mapping={**scene.mapping.model_dump(), "unknown": "occupied"})
    cpu = time.process_time()
    r = fly(scene, planner, seed=seed, map_mode="sensor", loop={"frontier": rule})
    plans = np.array([it.planning_time_s for it in r.log if not it.recovered], float) * 1e3
    return {"scene": scene.name, "rule": rule, "seed": seed, "success": r.success, "collided": r.collision_point is not None,
            "distance": r.distance_m, "iterations": len(r.log), "reason": r.reason,
            "plan_median": float(np.median(plans)) if plans.size else float("nan"),
            "plan_p95": float(np.percentile(plans, 95)) if plans.size else float("nan"),
            "cpu": time.process_time() - cpu}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="+")
    ap.add_argument("--seeds", default="0", help="comma-separated")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--planner", default="gprm_route")
    ap.add_argument("--rules", default=",".join(RULES), help="comma-separated: the frontier rules to fly")
    args = ap.parse_args()
    print(machine())
    seeds = [int(s) for s in args.seeds.split(",")]
    rules = args.rules.split(",")
    jobs = [(str(Path(p)), args.planner, rule, seed) for p in args.scenes for seed in seeds for rule in rules]
    rows = []
    with ProcessPoolExecutor(args.jobs) as pool:
        for row in pool.map(flight, jobs):
            rows.append(row)
            print(f"{row['scene']:30s} s{row['seed']} {row['rule']:8s} {'ok ' if row['success'] else 'FAIL'}"
                  f"{' COLLIDED' if row['collided'] else ''} {row['distance']:8.2f} m {row['iterations']:5d} it"
                  f"  plan median {row['plan_median']:6.1f} p95 {row['plan_p95']:6.1f} ms  cpu {row['cpu']:6.1f} s"
                  f"  {'' if row['success'] else row['reason'][:70]}", flush=True)
    summarise(rows)


def summarise(rows: list[dict]) -> None:
    print()
    for rule in dict.fromkeys(r["rule"] for r in rows):
        mine = [r for r in rows if r["rule"] == rule]
        print(f"{rule:8s}: {sum(r['success'] for r in mine)} of {len(mine)} reached, "
              f"{sum(r['collided'] for r in mine)} collided, CPU {sum(r['cpu'] for r in mine):.0f} s, "
              f"planning median of medians {np.median([r['plan_median'] for r in mine]):.1f} ms")
    ratios = []
    for scene in dict.fromkeys(r["scene"] for r in rows):
        pairs = [(a, b) for a in rows for b in rows if a["scene"] == b["scene"] == scene and a["seed"] == b["seed"]
                 and a["rule"] == "straight" and b["rule"] == "round" and a["success"] and b["success"]]
        if pairs:
            ratios.append(float(np.exp(np.mean([np.log(b["distance"] / a["distance"]) for a, b in pairs]))))
    if ratios:
        mid, lo, hi = median_ci(np.asarray(ratios))
        print(f"distance round / straight over {len(ratios)} scenes both reached: median {mid:.3f} "
              f"[{lo:.3f}, {hi:.3f}], shorter on {sum(r < 1 for r in ratios)}, longer on {sum(r > 1 for r in ratios)}")


if __name__ == "__main__":
    main()
