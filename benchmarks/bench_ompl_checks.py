"""How many state and motion checks OMPL's BIT* makes in its 0.1 s.

    .venv/bin/python benchmarks/bench_ompl_checks.py [--time-limit 0.1] [--repeats 4]

The generalization suite flies BIT* twice: under its clock (`time_limit`
0.1 s, as the issue's peers) and stopped by a budget of checks instead
(`max_checks`), whose flights are the same under any load. For the budget
to stand for the clock it should be what the clock buys on this machine
with nothing else running: this plans start to goal on the true map of one
suite scene of each kind, `--repeats` times each (the first of each scene
left out: it pays OMPL's set-up), and prints the checks per plan, per
scene and their median (the budget of `sarpath.bench.generalization`).
The suite's scene files are made in `out/generalization/scenes` if missing.
"""

from __future__ import annotations

import argparse
import os

# One core, as each of the campaign's workers; set before the core loads.
os.environ.setdefault("RAYON_NUM_THREADS", "1")

from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from common import machine  # noqa: E402
from sarpath.bench.generalization import suite_scenes  # noqa: E402
from sarpath.mapping import ground_truth_grid  # noqa: E402
from sarpath.planners import planner_params  # noqa: E402
from sarpath.planners.ompl import OmplPlanner  # noqa: E402
from sarpath.scenario import load_scene  # noqa: E402
from sarpath.sim import GroundTruth  # noqa: E402

#: one scene of each kind of the suite
SCENES = ("building-s0", "cave-s0", "forest-s0", "maze-narrow-s0", "maze-levels-wide-s0", "movingai-simple-q2",
          "octomap-geb079-s0", "rooms-s0", "rubble-s0")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time-limit", type=float, default=0.1)
    ap.add_argument("--repeats", type=int, default=4)
    args = ap.parse_args()
    print(machine())
    files, _ = suite_scenes(Path("out/generalization/scenes"), list(SCENES))
    every = []
    for file in files:
        scene = load_scene(file)
        grid = ground_truth_grid(GroundTruth.of(scene))
        params = planner_params("ompl:BITstar", scene.preset("ompl:BITstar"), {"time_limit": str(args.time_limit)})
        planner = OmplPlanner(params, seed=0)
        checks = []
        for _ in range(args.repeats):
            stats = planner.plan(list(scene.start), list(scene.goal), grid).stats
            checks.append(stats.samples_drawn + stats.edges_tried)
        every += checks[1:]
        print(f"{scene.name:24s} checks per plan: {', '.join(f'{c:,}' for c in checks[1:])}")
    print(f"median over {len(every)} plans: {np.median(every):,.0f} checks "
          f"(p25 {np.percentile(every, 25):,.0f}, p75 {np.percentile(every, 75):,.0f}) in {args.time_limit:g} s")


if __name__ == "__main__":
    main()
