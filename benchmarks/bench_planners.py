"""One planning iteration of PRM, GPRM and PPRM with the thesis' Rescue
parameters, in the cluttered 30 x 30 x 6 m benchmark scene (about 100 boxes),
on one core.

    .venv/bin/python benchmarks/bench_planners.py [--repeats 200]

PRM and GPRM plan from the start each time with fresh samples. PPRM is
timed twice: a first iteration (400 fresh particles, as after a resample)
and its steady state along a flight, where it plans on carried particles.
"""

from __future__ import annotations

import argparse
import os

# One core, as the targets are stated; must be set before the core loads.
os.environ.setdefault("RAYON_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from common import describe, machine, timings, yardstick  # noqa: E402
from sarpath import fly  # noqa: E402
from sarpath.mapping import ground_truth_grid  # noqa: E402
from sarpath.planners.native import GprmParams, PprmParams, PrmParams  # noqa: E402
from sarpath.scenario import load_scene  # noqa: E402
from sarpath.sim import GroundTruth  # noqa: E402

CASES = {
    "PRM (400 samples, k=15)": (PrmParams(n_samples=400, k_neighbours=15), 1.0),
    "GPRM (12x24 cells, 1 per cell, k=15)": (GprmParams(grid_cells=(12, 24), k_neighbours=15), 0.5),
    "PPRM first iteration (400, k=15, 2 paths)": (
        PprmParams(initial_samples=400, k_neighbours=15, n_paths=2, accept_probability=0.25), 1.5),
}


def phases(results) -> str:
    med = {k: np.median([getattr(r.stats, k) for r in results]) * 1e3 for k in ("sampling_s", "roadmap_s", "search_s")}
    ok = np.mean([r.ok for r in results])
    edges = np.median([r.stats.edges_tried for r in results])
    return (f"    phases (median ms): sampling {med['sampling_s']:.3f}, roadmap {med['roadmap_s']:.3f}, "
            f"search {med['search_s']:.3f}; edges tried {edges:.0f}; plans found {ok:.0%}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=200)
    args = ap.parse_args()
    scene = load_scene("cluttered")
    grid = ground_truth_grid(GroundTruth.of(scene))
    start, goal = list(scene.start), list(scene.goal)
    print(f"machine: {machine()}, RAYON_NUM_THREADS={os.environ['RAYON_NUM_THREADS']}")
    print(f"scene: {scene.name}, {len(scene.obstacles)} obstacles, grid {grid.dims} at {grid.resolution} m")
    ref = yardstick(grid)
    print(describe("reference: 1e6 grid point queries", ref))
    for name, (params, target_ms) in CASES.items():
        results = []
        if isinstance(params, PprmParams):
            # A fresh planner each time: every call is a first iteration.
            seeds = iter(range(10**6))
            t = timings(lambda: results.append(params.build(next(seeds)).plan(start, goal, grid)), args.repeats)
        else:
            planner = params.build(seed=0)
            t = timings(lambda: results.append(planner.plan(start, goal, grid)), args.repeats)
        print(describe(name, t) + f"   target <= {target_ms} ms   ratio to reference {np.median(t) / np.median(ref):.4f}")
        print(phases(results))
    pprm = CASES["PPRM first iteration (400, k=15, 2 paths)"][0]
    steady = []
    for seed in range(10):
        r = fly(scene, "pprm", pprm, seed=seed)
        steady += [it.planning_time_s for it in r.log[1:] if it.details and not it.details["resampled"]]
    if steady:
        print(describe("PPRM steady state (carried particles)", np.array(steady)))
    print("thesis (Matlab, i7-4700HQ), Rescue mean per iteration: PRM 9.218 s, GPRM 2.877 s, PPRM 9.425 s")


if __name__ == "__main__":
    main()
