"""Mapping in flight, in the Rescue scene with the scene's laser (the
Hokuyo on its spinning mount; `--sensor hokuyo` for the level one).

    .venv/bin/python benchmarks/bench_mapping.py [--scans 200] [--seeds 3] [--sensor hokuyo]
        [--native-scans 200] [--lidar-scans 30] [--lidar-ranges 6,30]

1. One mapping update (OctoMap insert plus the derived planning grid)
   divided by OctoMap's bare insert of the same scan: target ratio <= 1.3.
2. Whole Rescue flights with GPRM on the map built in flight: wall time, the
   process CPU time per second of simulated flight (target <= 0.1) and,
   per iteration, sensing + mapping + planning: target < 25 ms (one Hokuyo
   period at 40 Hz). The process CPU time per scan (all threads) is printed
   too: on a shared machine it is the steadier figure.
3. The native map (`_core.SensorMap`: map and planning grid in one pass)
   against OctoMap's bare `insertPointCloud` of the same scans, in the same
   run, one scan after the other: per scan CPU time (`time.process_time`)
   and wall time, medians and ratio (target <= 0.25), for the spinning
   Hokuyo with 6 m beams and for the lidar3d (16 x 1800 = 28,800 beams) at
   each of `--lidar-ranges`; the lidar3d's native update alone: target
   <= 25 ms on one core (run with RAYON_NUM_THREADS=1).
4. `fr_campus.bt` (0.2 m, 4.46 M leaves) read into a native map plus the
   planning grid over the whole map (radius 0.5 m), in a fresh process:
   load time and peak RSS (targets <= 5 s, <= 1 GB).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import subprocess
import sys
import time

import numpy as np
import octomap

from common import machine
from sarpath import fly
from sarpath import _core
from sarpath.mapping import FlightMap
from sarpath.perception import Scanner
from sarpath.scenario import SensorSpec, data_root, load_scene
from sarpath.sim import GroundTruth

SPINNING_HOKUYO = {"type": "hokuyo", "mount": {"spin": {"axis": [1, 0, 0], "rate_hz": 1}}}
LIDAR3D = {"type": "lidar3d"}


def scans_along(scene, n: int, sensor=None):
    truth = GroundTruth.of(scene)
    scanner = Scanner(truth, scene.sensor if sensor is None else sensor, seed=0, threads=1)
    start, goal = np.asarray(scene.start), np.asarray(scene.goal)
    heading = float(np.degrees(np.arctan2(*(goal - start)[1::-1])))
    # Along the first metres of the entrance hall, as a flight would.
    return [scanner.scan(start + (goal - start) * (0.002 * k), heading) for k in range(n)]


def insert_times(scene, scans) -> tuple[np.ndarray, np.ndarray]:
    bare = octomap.OcTree(scene.grid.resolution)
    mapper = FlightMap(scene)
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


def flights(scene, seeds: int) -> None:
    per_iteration, walls, cpu_per_scan, cpu_per_flight_s, ok = [], [], [], [], 0
    sensing, mapping, planning = [], [], []
    for seed in range(seeds):
        t, cpu = time.perf_counter(), time.process_time()
        r = fly(scene, "gprm", seed=seed, map_mode="sensor")
        walls.append(time.perf_counter() - t)
        cpu_per_scan.append((time.process_time() - cpu) / r.scans)
        cpu_per_flight_s.append((time.process_time() - cpu) / r.sim_time_s)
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
              f"process CPU {1e3 * cpu_per_scan[-1]:.2f} ms per scan, {cpu_per_flight_s[-1]:.3f} s per second flown")
    print(f"Rescue, GPRM, sensor map: {ok}/{seeds} reached, median wall time {np.median(walls):.1f} s, "
          f"process CPU per second of simulated flight {np.median(cpu_per_flight_s):.3f} (target <= 0.1)")
    print(f"per iteration sensing + mapping + planning: median {1e3 * np.median(per_iteration):.2f} ms, "
          f"p95 {1e3 * np.percentile(per_iteration, 95):.2f} ms (target < 25 ms)")
    print(f"  medians: sensing {1e3 * np.median(sensing):.2f} ms, mapping {1e3 * np.median(mapping):.2f} ms per scan, "
          f"planning {1e3 * np.median(planning):.2f} ms; process CPU per scan {1e3 * np.median(cpu_per_scan):.2f} ms")



def octomap_beams(scan) -> tuple[np.ndarray, np.ndarray]:
    """The scan as FlightMap inserts it: no-return beams pushed past the range."""
    points = np.where(scan.hit[:, None], scan.points, scan.origin + (scan.points - scan.origin) * 1.05)[scan.valid]
    return points, np.asarray(scan.origin, dtype=np.float64)


def native_against_octomap(scene, scans, max_range: float) -> dict[str, np.ndarray]:
    """Per scan CPU and wall time of OctoMap's bare insert and of the native
    map + planning grid, the same scans one after the other."""
    tree = octomap.OcTree(scene.grid.resolution)
    native = _core.SensorMap(list(scene.bounds.min), list(scene.bounds.max), scene.grid.resolution,
                             scene.vehicle.radius)  # OctoMap's defaults, as the tree's
    t = {k: [] for k in ("octomap_cpu", "octomap_wall", "native_cpu", "native_wall")}
    for scan in scans:
        points, origin = octomap_beams(scan)
        for name, insert in (("octomap", lambda: tree.insertPointCloud(points, origin, maxrange=max_range,
                                                                       lazy_eval=True)),
                             ("native", lambda: native.insert(points, origin, max_range))):
            wall, cpu = time.perf_counter(), time.process_time()
            insert()
            t[f"{name}_cpu"].append(time.process_time() - cpu)
            t[f"{name}_wall"].append(time.perf_counter() - wall)
    return {k: np.array(v) for k, v in t.items()}


def print_native(label: str, n_beams: int, t: dict[str, np.ndarray]) -> None:
    med = {k: 1e3 * np.median(v) for k, v in t.items()}
    print(f"{label}, {n_beams} beams, {len(t['native_cpu'])} scans (medians per scan):")
    print(f"  OctoMap insertPointCloud, bare   CPU {med['octomap_cpu']:8.2f} ms   wall {med['octomap_wall']:8.2f} ms")
    print(f"  native map + planning grid       CPU {med['native_cpu']:8.2f} ms   wall {med['native_wall']:8.2f} ms"
          f"   (p95 CPU {1e3 * np.percentile(t['native_cpu'], 95):.2f} ms)")
    print(f"  ratio native / OctoMap (target <= 0.25)   CPU {med['native_cpu'] / med['octomap_cpu']:.3f}"
          f"   wall {med['native_wall'] / med['octomap_wall']:.3f}")


def campus_load() -> None:
    path = data_root() / "freiburg-octomap" / "fr_campus.bt"
    if not path.is_file():
        print(f"fr_campus.bt: skipped ({path} not found)")
        return
    out = subprocess.run([sys.executable, str(Path(__file__).with_name("load_map.py")), str(path), "0.2"],
                         check=True, capture_output=True, text=True)
    r = json.loads(out.stdout)
    print(f"fr_campus.bt into map + planning grid over the whole map ({r['dims']} voxels at 0.2 m, radius 0.5 m):")
    print(f"  load wall {r['wall_s']:.2f} s, CPU {r['cpu_s']:.2f} s (target <= 5 s); peak RSS {r['peak_rss_mb']:.0f} MB "
          f"(target <= 1 GB; {r['rss_before_mb']:.0f} MB before the load); {r['occupied_in_volume']} occupied cells")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scans", type=int, default=200)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--sensor", help="the sensor entry to use instead of the scene's, e.g. hokuyo or a JSON mapping")
    ap.add_argument("--native-scans", type=int, default=200, help="spinning Hokuyo scans for part 3")
    ap.add_argument("--lidar-scans", type=int, default=30, help="lidar3d scans for part 3, per range")
    ap.add_argument("--lidar-ranges", default="6,30", help="lidar3d max ranges (m) for part 3")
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
    if args.seeds > 0:
        flights(scene, args.seeds)
    hokuyo = scans_along(scene, args.native_scans, SPINNING_HOKUYO)
    print_native("spinning Hokuyo, 6 m", len(octomap_beams(hokuyo[0])[0]), native_against_octomap(scene, hokuyo, 6.0))
    lidar = scans_along(scene, args.lidar_scans, LIDAR3D)
    for r in (float(v) for v in args.lidar_ranges.split(",")):
        print_native(f"lidar3d, {r:g} m", len(octomap_beams(lidar[0])[0]), native_against_octomap(scene, lidar, r))
    campus_load()


if __name__ == "__main__":
    main()
