"""The mission made of a blind flight (issue 31's target: Rescue's becomes
at most 30 waypoints, every leg cleared by the exact checker).

    .venv/bin/python benchmarks/bench_mission.py [--scenes rescue] [--seeds 0,1,2]

Each flight is `sarpath.fly(SCENE, map_mode="sensor", seed=SEED)` with the
recommended planner. Printed per flight: whether it reached the goal, the
flown path's points, the mission's waypoints (the reduced path, the start
included), whether every leg of the mission (start, takeoff climb,
waypoints, the move over the goal) is free on the true scene, and the time
`mission_from_flight` took (the exact checker built, the path reduced).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from sarpath import fly
from sarpath.export.mission import mission_from_flight
from sarpath.scenario import load_scene
from sarpath.sim import GroundTruth

#: any point on the Earth does; the mission's shape does not depend on it
_ORIGIN = {"lat": 41.178, "lon": -8.608, "alt": 100.0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="rescue")
    ap.add_argument("--seeds", default="0,1,2")
    args = ap.parse_args()
    print(f"{'scene':8} {'seed':>4} {'goal':>5} {'flown':>6} {'mission':>8} {'legs free':>9} {'mission s':>9}")
    for name in args.scenes.split(","):
        scene = load_scene(name).replace(origin=_ORIGIN)
        truth = GroundTruth.of(scene)
        for seed in (int(s) for s in args.seeds.split(",")):
            result = fly(scene, map_mode="sensor", seed=seed)
            t0 = time.perf_counter()
            mission = mission_from_flight(result, scene)
            took = time.perf_counter() - t0
            legs = np.vstack([scene.start, mission.items_enu])
            free = bool(np.all(truth.segments_free(legs[:-1], legs[1:])))
            print(f"{name:8} {seed:>4} {str(result.success):>5} {mission.flown_count:>6} "
                  f"{mission.reduced_count:>8} {str(free):>9} {took:>9.3f}")


if __name__ == "__main__":
    main()
