"""What a plan anew of `gprm_route` spends, flying blind: over the flight's
plans made anew (not kept), median, p95 and max of the whole plan and of its
parts (the coarse map and its A*, sampling, the roadmap, sealing the fine map
in the route's cells, shortening), and how many coarse sizes each tried.

    .venv/bin/python benchmarks/plan_breakdown.py SCENE [--seed 0]
        [--unknown free|occupied] [--set key=value ...]

The parts come from the planner's own stats and details; what is left is the
world's own (building the roadmap's k-d tree, checks outside the parts).
"""

from __future__ import annotations

import argparse
import collections

import numpy as np

from blind_planning import spread
from common import machine
from sarpath.loop import fly
from sarpath.planners import parse_assignments
from sarpath.scenario import load_scene


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--unknown", default="free", choices=("free", "occupied"))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a planner parameter")
    args = ap.parse_args()
    print(machine())
    scene = load_scene(args.scene)
    scene = scene.replace(mapping={**scene.mapping.model_dump(), "unknown": args.unknown})
    result = fly(scene, "gprm_route", parse_assignments(args.set), seed=args.seed, map_mode="sensor")
    anew = [it for it in result.log if it.planned and not it.recovered and not (it.details or {}).get("reused")]
    print(f"{scene.name} seed {args.seed}, unknown {args.unknown}: "
          f"{'reached' if result.success else result.reason}, {len(anew)} plans anew")
    parts = {
        "whole plan": [it.planning_time_s for it in anew],
        "coarse map + A*": [it.stats.search_s for it in anew],
        "sampling": [it.stats.sampling_s for it in anew],
        "roadmap": [it.stats.roadmap_s for it in anew],
        "sealing": [it.details["seal_s"] for it in anew],
        "shortening": [it.details["shorten_s"] for it in anew],
    }
    for name, seconds in parts.items():
        print(f"  {name:16s} {spread(np.asarray(seconds) * 1e3)}")
    rounds = collections.Counter(it.details["rounds"] for it in anew)
    print("  coarse sizes tried:", ", ".join(f"{n} in {k}" for k, n in sorted(rounds.items())),
          f"({sum(bool(it.details.get('held')) for it in anew)} held)")


if __name__ == "__main__":
    main()
