"""The frontier rule (`loop.frontier`) flown blind with unknown space
occupied: `straight` against `round`, `gprm_route`, per scene and seed, and
over scenes the median of each scene's distance ratio round / straight
(seeds' geometric mean) with its bootstrap interval, and per kind.

    .venv/bin/python benchmarks/frontier_rule.py SCENE [SCENE ...] [--seeds 0]
        [--jobs 2] [--planner gprm_route] [--rules straight,round]
    .venv/bin/python benchmarks/frontier_rule.py --store OUT/bench.db

The second form reads the runs of `sarpath bench ... --frontier
straight,round` instead of flying.

Each flight is judged against the true obstacles by the loop's exact
checker; CPU time is the flight's own process time.
"""

from __future__ import annotations

import argparse
import json
import sqlite3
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
    ap.add_argument("scenes", nargs="*")
    ap.add_argument("--store", type=Path, help="a bench.db to read instead of flying")
    ap.add_argument("--seeds", default="0", help="comma-separated")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--planner", default="gprm_route")
    ap.add_argument("--rules", default=",".join(RULES), help="comma-separated: the frontier rules to fly")
    args = ap.parse_args()
    if args.store is not None:
        summarise(stored(args.store))
        return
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


def stored(db: Path) -> list[dict]:
    """The runs of a bench store as `flight` gives them."""
    with sqlite3.connect(db) as c:
        got = c.execute("select scene, loop, seed, success, collisions, distance_m, iterations, reason, plan_median_s, "
                        "code_commit, code_dirty from runs").fetchall()
    print("flown at", ", ".join(sorted({f"{r[9][:7]}{' (dirty)' if r[10] else ''}" for r in got})))
    return [{"scene": r[0], "rule": json.loads(r[1]).get("frontier", "straight"), "seed": r[2], "success": bool(r[3]),
             "collided": r[4] > 0, "distance": r[5], "iterations": r[6], "reason": r[7],
             "plan_median": 1e3 * r[8], "cpu": float("nan")} for r in got]


def summarise(rows: list[dict]) -> None:
    print()
    for rule in dict.fromkeys(r["rule"] for r in rows):
        mine = [r for r in rows if r["rule"] == rule]
        cpu = sum(r["cpu"] for r in mine)
        print(f"{rule:8s}: {sum(r['success'] for r in mine)} of {len(mine)} reached, "
              f"{sum(r['collided'] for r in mine)} collided, " + (f"CPU {cpu:.0f} s, " if np.isfinite(cpu) else "") +
              f"planning median of medians {np.median([r['plan_median'] for r in mine]):.1f} ms")
    ratios: dict[str, float] = {}
    flown: dict[str, tuple[float, float]] = {}
    for scene in dict.fromkeys(r["scene"] for r in rows):
        pairs = [(a, b) for a in rows for b in rows if a["scene"] == b["scene"] == scene and a["seed"] == b["seed"]
                 and a["rule"] == "straight" and b["rule"] == "round" and a["success"] and b["success"]]
        if pairs:
            ratios[scene] = float(np.exp(np.mean([np.log(b["distance"] / a["distance"]) for a, b in pairs])))
            flown[scene] = (sum(a["distance"] for a, _ in pairs), sum(b["distance"] for _, b in pairs))
    if not ratios:
        return
    mid, lo, hi = median_ci(np.asarray(list(ratios.values())))
    print(f"distance round / straight over {len(ratios)} scenes both reached: median {mid:.3f} [{lo:.3f}, {hi:.3f}], "
          f"shorter on {sum(r < 1 for r in ratios.values())}, longer on {sum(r > 1 for r in ratios.values())}")
    print("\n| kind | scenes | distance flown, straight (m, sum) | round | median of the scenes' ratios | shorter |")
    print("|---|---:|---:|---:|---:|---:|")
    for kind in dict.fromkeys(s.split("-")[0] for s in ratios):
        mine = [s for s in ratios if s.split("-")[0] == kind]
        r = np.array([ratios[s] for s in mine])
        print(f"| {kind} | {len(mine)} | {sum(flown[s][0] for s in mine):,.0f} | {sum(flown[s][1] for s in mine):,.0f} "
              f"| {np.median(r):.3f} | {(r < 1).sum()} of {len(mine)} |")


if __name__ == "__main__":
    main()
