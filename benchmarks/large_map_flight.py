"""One flight of the recommended planner over a large real map, in this fresh
process: wall and CPU time, peak RSS (VmHWM), the flight's outcome.

    .venv/bin/python benchmarks/large_map_flight.py SCENE.yaml [RESOLUTION] [--map sensor] [--iterations N]

SCENE.yaml is a scene over an OctoMap (`sarpath scene from-octomap
data:freiburg-octomap/fr_campus.bt -o campus.yaml` makes fr_campus's at its
own 0.2 m); RESOLUTION overrides its grid. The figures go in
docs/performance.md ("Large maps").
"""

import argparse
import json
import time

from sarpath import LoopLimits, fly
from sarpath.scenario import load_scene

from load_map import rss_mb


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("resolution", nargs="?", type=float)
    ap.add_argument("--map", default="ground_truth")
    ap.add_argument("--iterations", type=int, default=LoopLimits().max_iterations)
    a = ap.parse_args()
    wall, cpu = time.perf_counter(), time.process_time()
    scene = load_scene(a.scene)
    if a.resolution is not None:
        scene = scene.replace(grid={"resolution": a.resolution})
    loaded = time.perf_counter() - wall
    r = fly(scene, seed=0, map_mode=a.map, limits=LoopLimits(max_iterations=a.iterations))
    print(json.dumps({"resolution": scene.grid.resolution, "map": a.map, "success": r.success,
                      "reason": r.reason, "distance_m": round(r.distance_m, 2), "load_s": round(loaded, 2),
                      "wall_s": round(time.perf_counter() - wall, 2), "cpu_s": round(time.process_time() - cpu, 2),
                      "peak_rss_mb": round(rss_mb("VmHWM"))}))


if __name__ == "__main__":
    main()
