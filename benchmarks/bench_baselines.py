"""The native baselines' speed, on one core, in the Rescue scene.

    .venv/bin/python benchmarks/bench_baselines.py [--repeats 15] [--scans 150] [--seeds 10] [--time-limits 0.5,1] [--flights]

1. A*, Theta* and Lazy Theta* from start to goal on Rescue's 0.1 m
   ground-truth grid (130 x 395 x 50 voxels): target <= 20 ms per plan.
2. D* Lite replanning after one scan of the scene's laser (the Hokuyo on
   its spinning mount) into the map built in flight, the vehicle moving one
   scan spacing towards P(2) between scans: target <= 2 ms median; a fresh
   A* on the same maps for comparison.
3. Our RRT* against OMPL's `ompl:RRTstar` in the same run, at equal time per
   plan (ours stops on `budget_ms`, its sample cap out of reach; OMPL on
   `time_limit`; both raw, unsimplified paths, the same step / range):
   path length (target: ours within 5 %) and time to the first solution
   (target: ours faster). OMPL checks states and motions through the same
   world, one Python callback each.

With `--flights`, also every baseline flying Window, Maze and Rescue on the
known map, seed 1 (as `tests/test_baselines.py` does), as a markdown table
(the one in `docs/planners.md`).

Prints medians (and p95) and the same-run yardstick (one million batched
grid point queries, `common.yardstick`).
"""

from __future__ import annotations

import argparse
import os

# One core, as the targets are stated; must be set before the core loads.
os.environ.setdefault("RAYON_NUM_THREADS", "1")

import re  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from common import describe, machine, timings, yardstick  # noqa: E402
from sarpath.mapping import OctoMapper, ground_truth_grid  # noqa: E402
from sarpath.perception import Scanner  # noqa: E402
from sarpath.planners import planner_params  # noqa: E402
from sarpath.scenario import load_scene  # noqa: E402
from sarpath.sim import GroundTruth  # noqa: E402


def grid_searches(scene, grid, repeats: int) -> None:
    start, goal = list(scene.start), list(scene.goal)
    for name in ("astar", "theta_star", "lazy_theta_star"):
        planner = planner_params(name).build(0)
        results = []
        t = timings(lambda: results.append(planner.plan(start, goal, grid)), repeats, warmup=1)
        r = results[-1]
        print(describe(f"{name}, start to goal", t) + "   target <= 20 ms")
        print(f"    expanded {r.stats.expanded:,} voxels, path {r.length:.2f} m, "
              f"grid cost {r.details['grid_cost_m']:.2f} m")


def dstar_after_scans(scene, truth, n_scans: int) -> None:
    start, goal = np.asarray(scene.start, dtype=np.float64), np.asarray(scene.goal, dtype=np.float64)
    scanner = Scanner(truth, scene.sensor, seed=0)
    mapper = OctoMapper(scene)
    dstar = planner_params("dstar_lite").build(0)
    astar = planner_params("astar").build(0)
    spacing = scene.vehicle.speed / scanner.rate_hz
    position = start.copy()
    heading = float(np.degrees(np.arctan2(*(goal - start)[1::-1])))
    mapper.insert(scanner.scan(position, heading))
    first = time.perf_counter()
    plan = dstar.plan(position.tolist(), goal.tolist(), mapper.grid)
    first = time.perf_counter() - first
    replans, fresh, details = [], [], []
    for _ in range(n_scans):
        if not plan.ok or np.linalg.norm(goal - position) <= scene.goal_tolerance:
            break
        step = plan.path[1] - position
        d = float(np.linalg.norm(step))
        ahead = plan.path[1] if d <= spacing else position + step * (spacing / d)
        if d > 1e-9 and np.linalg.norm(step[:2]) > 1e-9:
            heading = float(np.degrees(np.arctan2(step[1], step[0])))
        position = ahead
        mapper.insert(scanner.scan(position, heading))
        t = time.perf_counter()
        plan = dstar.plan(position.tolist(), goal.tolist(), mapper.grid)
        replans.append(time.perf_counter() - t)
        details.append(plan.details)
        t = time.perf_counter()
        astar.plan(position.tolist(), goal.tolist(), mapper.grid)
        fresh.append(time.perf_counter() - t)
    print(f"D* Lite first search on the first scan: {first * 1e3:.1f} ms")
    print(describe(f"D* Lite replan after one scan ({len(replans)} scans)", np.array(replans)) + "   target <= 2 ms")
    print(describe("fresh A* on the same maps", np.array(fresh)))
    changed = [d["changed_voxels"] for d in details]
    expanded = [d["expanded"] for d in details]
    print(f"    per scan, median: {np.median(changed):.0f} voxels changed, {np.median(expanded):.0f} vertices "
          f"expanded (max {max(expanded):,}); scans that changed nothing: {sum(c == 0 for c in changed)}")


def rrt_star_vs_ompl(scene, grid, seeds: int, limits: list[float]) -> None:
    start, goal = list(scene.start), list(scene.goal)
    step = 1.0
    for limit in limits:
        ours = planner_params("rrt_star", None, {"budget_ms": limit * 1e3, "max_samples": 1_000_000,
                                                 "step_size": step, "shorten": False})
        theirs = planner_params("ompl:RRTstar", None, {"time_limit": limit, "range": step, "simplify": False})
        first = planner_params("ompl:RRTstar", None, {"time_limit": 10.0, "range": step, "simplify": False,
                                                      "first_solution": True})
        rows = []
        for seed in range(seeds):
            a = ours.build(seed).plan(start, goal, grid)
            b = theirs.build(seed).plan(start, goal, grid)
            t = time.perf_counter()
            c = first.build(seed).plan(start, goal, grid)
            ompl_first = time.perf_counter() - t if c.ok else np.nan
            rows.append((a.length if a.ok else np.nan, b.length if b.ok else np.nan,
                         a.details["first_solution_s"] if a.ok else np.nan, ompl_first,
                         a.stats.edges_tried, b.stats.edges_tried))
        r = np.array(rows, dtype=np.float64)
        ratio = r[:, 0] / r[:, 1]
        print(f"RRT* at {limit:g} s per plan, {seeds} seeds (medians): ours {np.nanmedian(r[:, 0]):.2f} m, "
              f"OMPL {np.nanmedian(r[:, 1]):.2f} m, ours / OMPL {np.nanmedian(ratio):.3f} "
              f"(worst {np.nanmax(ratio):.3f})   target <= 1.05")
        print(f"    first solution: ours {np.nanmedian(r[:, 2]) * 1e3:.1f} ms, OMPL {np.nanmedian(r[:, 3]) * 1e3:.1f} ms"
              f"   target: ours faster;  motions checked: ours {np.median(r[:, 4]):,.0f}, OMPL {np.median(r[:, 5]):,.0f};"
              f"  solved: ours {np.isfinite(r[:, 0]).sum()}/{seeds}, OMPL {np.isfinite(r[:, 1]).sum()}/{seeds}")


def flights() -> None:
    from sarpath import fly
    from sarpath.planners.native import native_planners

    print("| planner | Window | Maze | Rescue |\n|---|---|---|---|")
    for cls in (c for c in native_planners() if c.kind == "baseline"):
        cells = []
        for name in ("window", "maze", "rescue"):
            r = fly(name, planner=cls.name, seed=1, map_mode="ground_truth")
            if r.success:
                cells.append(f"{r.distance_m:.1f} m, {r.iterations} it., {r.mean_planning_time_s * 1e3:.0f} ms")
            else:
                # The planner's own reason, without coordinates.
                why = next(it.reason for it in reversed(r.log) if it.reason) if r.log else r.reason
                cells.append("fails: " + re.sub(r" at \(.*?\)", "", why))
        print(f"| `{cls.name}` | " + " | ".join(cells) + " |")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--scans", type=int, default=150)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--time-limits", default="0.5,1")
    ap.add_argument("--flights", action="store_true", help="also fly the thesis scenes with every baseline")
    args = ap.parse_args()
    scene = load_scene("rescue")
    truth = GroundTruth.of(scene)
    grid = ground_truth_grid(truth)
    print(f"machine: {machine()}, RAYON_NUM_THREADS={os.environ['RAYON_NUM_THREADS']}")
    print(f"scene: {scene.name}, grid {grid.dims} at {grid.resolution} m, {grid.occupied_count():,} occupied")
    print(describe("reference: 1e6 grid point queries", yardstick(grid)))
    grid_searches(scene, grid, args.repeats)
    dstar_after_scans(scene, truth, args.scans)
    rrt_star_vs_ompl(scene, grid, args.seeds, [float(v) for v in args.time_limits.split(",")])
    if args.flights:
        flights()


if __name__ == "__main__":
    main()
