"""Flights of the thesis planners whose results must not change when the
code is reorganised: trajectories and roadmap statistics, stored exactly."""
import json, sys
import sarpath
from sarpath.loop import LoopLimits

RUNS = [(s, p, seed, "ground_truth") for s in ("window", "maze", "rescue", "demo") for p in ("prm", "gprm", "pprm") for seed in (0, 1)]
RUNS += [("window", p, 0, "sensor") for p in ("prm", "gprm", "pprm")]
out = []
for scene, planner, seed, mode in RUNS:
    r = sarpath.fly(scene, planner=planner, seed=seed, map_mode=mode, limits=LoopLimits(max_iterations=60))
    out.append({"scene": scene, "planner": planner, "seed": seed, "map_mode": mode, "success": r.success,
                "iterations": r.iterations, "trajectory": r.trajectory.tolist(),
                "stats": [[it.stats.get(k) for k in ("samples_kept", "nodes", "edges_tried", "edges_kept")] for it in r.log]})
    print(scene, planner, seed, mode, r.success, r.iterations, file=sys.stderr)
json.dump(out, open(sys.argv[1], "w"))
