"""Flight time of `smooth` over `stop`, with and without planning again on
the move (`loop.replan_every_s`), flying blind with both unknown-space
policies: per scene the median over its seeds of each flight's ratio, then
the median over the scenes (the scene is the unit), with every flight's
success, smallest clearance and peak speed checked.

    .venv/bin/python benchmarks/replan_on_the_move.py SCENE [SCENE ...] [--seeds 0,1] [--every 1.0] [--jobs 2]

Every flight is flown at the commit printed first, in this run.
"""

from __future__ import annotations

import argparse
import statistics
from collections import defaultdict
from multiprocessing import Pool

from common import machine
from sarpath.bench.provenance import code_version
from sarpath.loop import fly
from sarpath.scenario import load_scene

UNKNOWN = ("free", "occupied")


def flown(job: tuple[str, int, str, dict]) -> tuple[str, int, str, str, bool, float, float, float]:
    path, seed, unknown, loop = job
    scene = load_scene(path)
    scene = scene.replace(mapping={**scene.mapping.model_dump(), "unknown": unknown})
    r = fly(scene, seed=seed, map_mode="sensor", loop=loop)
    label = loop["motion"] + (f" + replan {loop['replan_every_s']:g} s" if loop.get("replan_every_s") else "")
    return path, seed, unknown, label, r.success, r.sim_time_s, r.min_clearance_m, r.motion.peaks().speed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="+")
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--every", type=float, default=1.0, help="loop.replan_every_s (s)")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    code, dirty = code_version()
    print(f"{machine()}; commit {code}{' (dirty)' if dirty else ''}")
    seeds = [int(s) for s in args.seeds.split(",")]
    loops = [{"motion": "stop"}, {"motion": "smooth"}, {"motion": "smooth", "replan_every_s": args.every}]
    jobs = [(p, s, u, loop) for p in args.scenes for s in seeds for u in UNKNOWN for loop in loops]
    with Pool(args.jobs) as pool:
        runs = pool.map(flown, jobs, chunksize=1)
    by = {(p, s, u, label): r for p, s, u, label, *r in runs}
    labels = sorted({label for *_, label in by if label != "stop"})
    limit = {p: load_scene(p).vehicle.speed for p in args.scenes}
    for unknown in UNKNOWN:
        for label in labels:
            per: dict[str, list[float]] = defaultdict(list)
            mine = [(k, r) for k, r in by.items() if k[2] == unknown and k[3] == label]
            for (p, s, u, _), (ok, t, _, _) in mine:
                stop_ok, stop_t, _, _ = by[(p, s, u, "stop")]
                if ok and stop_ok:
                    per[p].append(t / stop_t)
            scene_medians = [statistics.median(v) for v in per.values()]
            reached = sum(r[0] for _, r in mine)
            stop_reached = sum(r[0] for k, r in by.items() if k[2] == unknown and k[3] == "stop")
            colliding = sum(r[2] < 0 for _, r in mine)
            fastest = max(r[3] / limit[k[0]] for k, r in mine)
            print(f"unknown {unknown:8s} {label:22s} / stop: median over {len(scene_medians)} scenes "
                  f"{statistics.median(scene_medians):.3f} ({min(scene_medians):.2f}-{max(scene_medians):.2f}); "
                  f"reached {reached}/{len(mine)} (stop {stop_reached}); colliding {colliding}; "
                  f"peak speed / limit {fastest:.9f}")


if __name__ == "__main__":
    main()
