"""Simulated sensor scans in a built-in scene: a full `lidar3d` sweep
(16 x 1800 = 28,800 rays) and a Hokuyo sweep (1081 rays), cast against the
true obstacles through the core's BVH, on one thread and on all threads.

    .venv/bin/python benchmarks/bench_sensors.py [--scene rescue] [--repeats 50]

The scene is `rescue` (falls back to `cluttered` when it does not load).
Each timed call is one whole `Scanner.scan` (casting, noise, world-frame
points, numpy out); the poses cycle over points on the start-goal line.
Besides the wall-clock median, the median process CPU time per scan is
printed: on a shared machine it is the steadier figure, and CPU / wall
shows how many cores a scan kept busy.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from common import describe, machine
from sarpath.perception import Scanner, ray_scene
from sarpath.scenario import load_scene


def load(name: str):
    try:
        return load_scene(name)
    except Exception as e:  # noqa: BLE001 - a scene in progress may fail in any way
        print(f"scene {name!r} does not load ({type(e).__name__}: {str(e).splitlines()[0]}); using 'cluttered'")
        return load_scene("cluttered")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="rescue")
    ap.add_argument("--repeats", type=int, default=50)
    args = ap.parse_args()

    scene = load(args.scene)
    t = time.perf_counter()
    rs = ray_scene(scene)
    build_ms = (time.perf_counter() - t) * 1e3
    print(f"machine: {machine()}")
    print(f"scene {scene.name}: {len(rs)} obstacles; ray scene (obstacles + BVH) built in {build_ms:.1f} ms")

    start, goal = np.asarray(scene.start), np.asarray(scene.goal)
    poses = [start + f * (goal - start) for f in np.linspace(0.0, 1.0, 7)]
    yaw = float(np.degrees(np.arctan2(*(goal - start)[[1, 0]])))

    for label, spec in (("lidar3d", {"type": "lidar3d"}), ("hokuyo", {"type": "hokuyo"})):
        for threads, tlabel in ((1, "1 thread"), (None, f"all threads ({os.cpu_count()})")):
            scanner = Scanner(rs, spec, seed=0, threads=threads)
            k = iter(range(10**9))
            hits = []

            def one():
                scan = scanner.scan(poses[next(k) % len(poses)], yaw)
                hits.append(scan.hit.mean())

            wall, cpu = timed(one, args.repeats)
            med = statistics.median(wall)
            print(describe(f"{label} scan ({scanner.beam_count} rays), {tlabel}", wall)
                  + f"   best {wall.min() * 1e3:7.3f} ms   cpu {statistics.median(cpu) * 1e3:7.3f} ms"
                  + f"   {scanner.beam_count / med / 1e6:5.2f} Mrays/s"
                  + f"   hit {100 * np.mean(hits):4.1f}%")


def timed(fn, repeats: int, warmup: int = 3) -> tuple[np.ndarray, np.ndarray]:
    for _ in range(warmup):
        fn()
    wall, cpu = np.empty(repeats), np.empty(repeats)
    for i in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        fn()
        cpu[i] = time.process_time() - c
        wall[i] = time.perf_counter() - w
    return wall, cpu

if __name__ == "__main__":
    main()
