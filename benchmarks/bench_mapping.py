"""Mapping in flight, in the Rescue scene with the scene's laser (the
Hokuyo on its spinning mount; `--sensor hokuyo` for the level one).

    .venv/bin/python benchmarks/bench_mapping.py [--scans 200] [--seeds 3] [--sensor hokuyo]

1. One mapping update (OctoMap insert plus the derived planning grid)
   divided by OctoMap's bare insert of the same scan: target ratio <= 1.3.
2. Whole Rescue flights with GPRM on the map built in flight: wall time and,
   per iteration, sensing + mapping + planning: target < 25 ms (one Hokuyo
   period at 40 Hz). The process CPU time per scan (all threads) is printed
   too: on a shared machine it is the steadier figure.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import octomap

from common import machine
from sarpath import fly
from sarpath.mapping import OctoMapper
from sarpath.perception import Scanner
from sarpath.scenario import SensorSpec
from sarpath.scenario import load_scene
from sarpath.sim import GroundTruth


def scans_along(scene, n: int):
    truth = GroundTruth.of(scene)
    scanner = Scanner(truth, scene.sensor, seed=0)
    start, goal = np.asarray(scene.start), np.asarray(scene.goal)
    heading = float(np.degrees(np.arctan2(*(goal - start)[1::-1])))
    # Along the first metres of the entrance hall, as a flight would.
    return [scanner.scan(start + (goal - start) * (0.002 * k), heading) for k in range(n)]


def insert_times(scene, scans) -> tuple[np.ndarray, np.ndarray]:
    bare = octomap.OcTree(scene.grid.resolution)
    mapper = OctoMapper(scene)
    t_bare, t_full = [], []
    for scan in scans:
        points = np.where(scan.hit[:, None], scan.points, scan.origin + (scan.points - scan.origin) * 1.05)[scan.valid]
        origin = np.asarray(scan.origin, dtype=np.float64)
        t = time.perf_counter()
        bare.insertPointCloud(points, origin, maxrange=mapper.max_range or scan.max_range, lazy_eval=True)
        t_bare.append(time.perf_counter() - t)
        t = time.perf_counter()
        mapper.insert(scan)
        t_full.append(time.perf_counter() - t)
    return np.array(t_bare), np.array(t_full)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scans", type=int, default=200)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--sensor", help="the sensor entry to use instead of the scene's, e.g. hokuyo or a JSON mapping")
    args = ap.parse_args()
    scene = load_scene("rescue")
    if args.sensor:
        spec = json.loads(args.sensor) if args.sensor.lstrip().startswith("{") else args.sensor
        scene = scene.model_copy(update={"sensor": SensorSpec.model_validate(spec)})
    print(f"machine: {machine()}")
    print(f"scene: {scene.name}, sensor {scene.sensor.params.model_dump(exclude_defaults=True) or scene.sensor.type}, "
          f"{scene.sensor.params.beam_count} beams, beams inserted up to {scene.mapping.max_range} m")
    bare, full = insert_times(scene, scans_along(scene, args.scans))
    print(f"OctoMap bare insert          median {1e3 * np.median(bare):7.3f} ms")
    print(f"OctoMap + planning grid      median {1e3 * np.median(full):7.3f} ms")
    print(f"ratio (target <= 1.3)        {np.median(full) / np.median(bare):.3f}")
    per_iteration, walls, cpu_per_scan, ok = [], [], [], 0
    sensing, mapping, planning = [], [], []
    for seed in range(args.seeds):
        t, cpu = time.perf_counter(), time.process_time()
        r = fly(scene, "gprm", seed=seed, map_mode="sensor")
        walls.append(time.perf_counter() - t)
        cpu_per_scan.append((time.process_time() - cpu) / r.scans)
        ok += r.success
        for it in r.log:
            # The iteration's own scan: the first of its scans.
            share = 1.0 / max(it.scans, 1)
            per_iteration.append(share * (it.sensing_s + it.mapping_s) + it.planning_time_s)
            sensing.append(share * it.sensing_s)
            mapping.append(share * it.mapping_s)
            planning.append(it.planning_time_s)
        print(f"  seed {seed}: {'reached' if r.success else 'FAILED: ' + r.reason}, {r.iterations} iterations, "
              f"{r.scans} scans, {r.distance_m:.1f} m, wall {walls[-1]:.1f} s, "
              f"process CPU {1e3 * cpu_per_scan[-1]:.2f} ms per scan")
    print(f"Rescue, GPRM, sensor map: {ok}/{args.seeds} reached, median wall time {np.median(walls):.1f} s")
    print(f"per iteration sensing + mapping + planning: median {1e3 * np.median(per_iteration):.2f} ms, "
          f"p95 {1e3 * np.percentile(per_iteration, 95):.2f} ms (target < 25 ms)")
    print(f"  medians: sensing {1e3 * np.median(sensing):.2f} ms, mapping {1e3 * np.median(mapping):.2f} ms per scan, "
          f"planning {1e3 * np.median(planning):.2f} ms; process CPU per scan {1e3 * np.median(cpu_per_scan):.2f} ms")


if __name__ == "__main__":
    main()
