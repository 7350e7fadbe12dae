"""Planning time of the recommended planner flying blind: fresh plans (the
planner planned anew) and every iteration, median, p95 and max, with the
flight's CPU time beside its wall time.

    .venv/bin/python benchmarks/blind_planning.py SCENE [SCENE ...] [--seeds 0,1]
        [--unknown free|occupied] [--planner gprm_route] [--set key=value ...]

Run it from two checkouts in turn, one after the other and twice each, to
compare a change as a same-run ratio (docs/performance.md quotes it so).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from common import machine
from sarpath.loop import fly
from sarpath.planners import parse_assignments
from sarpath.scenario import load_scene


def times_ms(result) -> tuple[np.ndarray, np.ndarray]:
    # as the suites' reports count them: a recovery's move plans nothing
    plans = [it for it in result.log if not it.recovered]
    every = np.array([it.planning_time_s for it in plans], float) * 1e3
    fresh = np.array([it.planning_time_s for it in plans if not (it.details or {}).get("reused", False)], float) * 1e3
    return fresh, every


def spread(ms: np.ndarray) -> str:
    if ms.size == 0:
        return "none"
    return f"median {np.median(ms):7.1f}  p95 {np.percentile(ms, 95):7.1f}  max {ms.max():7.1f} ms (n={ms.size})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="+")
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--unknown", default="free", choices=("free", "occupied"))
    ap.add_argument("--planner", default="gprm_route")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a planner parameter")
    args = ap.parse_args()
    overrides = parse_assignments(args.set)
    print(machine())
    for path in args.scenes:
        scene = load_scene(path)
        scene = scene.replace(mapping={**scene.mapping.model_dump(), "unknown": args.unknown})
        for seed in (int(s) for s in args.seeds.split(",")):
            wall, cpu = time.perf_counter(), time.process_time()
            result = fly(scene, args.planner, overrides, seed=seed, map_mode="sensor")
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            fresh, every = times_ms(result)
            print(f"{scene.name} seed {seed}: {'reached' if result.success else result.reason}, "
                  f"{result.distance_m:.2f} m, {result.iterations} iterations, "
                  f"flight {wall:.1f} s wall / {cpu:.1f} s CPU")
            print(f"  fresh plans     {spread(fresh)}")
            print(f"  every iteration {spread(every)}")


if __name__ == "__main__":
    main()
