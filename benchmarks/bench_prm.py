"""One PRM planning iteration (400 samples, k = 15) in the cluttered
30 x 30 x 6 m scene of about 100 boxes, on one core.

    .venv/bin/python benchmarks/bench_prm.py [--repeats 200]
"""

from __future__ import annotations

import argparse
import os

# One core, as the target is stated; must be set before the core loads.
os.environ.setdefault("RAYON_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from common import describe, machine, timings, yardstick  # noqa: E402
from sarpath.mapping import ground_truth_grid  # noqa: E402
from sarpath.planning import PrmParams  # noqa: E402
from sarpath.scenario import load_scene  # noqa: E402
from sarpath.sim import GroundTruth  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=200)
    args = ap.parse_args()
    scene = load_scene("cluttered")
    truth = GroundTruth.of(scene)
    grid = ground_truth_grid(truth)
    planner = PrmParams(n_samples=400, k_neighbours=15).build(seed=0)
    start, goal = list(scene.start), list(scene.goal)
    results = []
    t = timings(lambda: results.append(planner.plan(start, goal, grid)), repeats=args.repeats)
    ref = yardstick(grid)
    ok = np.mean([r["ok"] for r in results])
    phase = {k: np.median([r["stats"][k] for r in results]) * 1e3 for k in ("sampling_s", "roadmap_s", "search_s")}
    edges = np.median([r["stats"]["edges_tried"] for r in results])
    print(f"machine: {machine()}, RAYON_NUM_THREADS={os.environ['RAYON_NUM_THREADS']}")
    print(f"scene: {scene.name}, {len(scene.obstacles)} obstacles, grid {grid.dims} at {grid.resolution} m")
    print(describe("PRM plan (400 samples, k=15)", t))
    print(f"  phases (median ms): sampling {phase['sampling_s']:.3f}, roadmap {phase['roadmap_s']:.3f}, "
          f"search {phase['search_s']:.3f}; edges tried {edges:.0f}; plans found {ok:.0%}")
    print(describe("reference: 1e6 grid point queries", ref))
    print(f"ratio plan / reference: {np.median(t) / np.median(ref):.3f}")
    print("target: median <= 1 ms; thesis (Matlab, i7-4700HQ): 9.2 s per iteration at this size")


if __name__ == "__main__":
    main()
