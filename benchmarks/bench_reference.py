"""Reference paths (26-connected A* + string pulling on the ground-truth
grid) on `cluttered` and on the real map `fr079`, with the phases timed
separately: loading the map, rasterising the grid, A*, shortening, the
exact check of the result, and the flood-fill solvability check.

    .venv/bin/python benchmarks/bench_reference.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from common import machine
from sarpath import _core
from sarpath.mapping import ground_truth_grid
from sarpath.reference import reference_path
from sarpath.scenario import SceneError, load_scene
from sarpath.sim import GroundTruth


def median_ms(fn, repeats: int) -> tuple[float, object]:
    out, times = None, []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e3, out


def bench(name: str, repeats: int) -> None:
    try:
        scene = load_scene(name)
        if scene.map.octomap is not None:
            scene.octomap_path()
    except SceneError as e:
        print(f"{name}: skipped ({e})")
        return
    if scene.map.octomap is not None:
        from sarpath.octomap_scene import _load_cached

        def load():
            _load_cached.cache_clear()
            return GroundTruth.of(scene)
        t_truth, truth = median_ms(load, repeats)
    else:
        t_truth, truth = median_ms(lambda: GroundTruth.of(scene), repeats)
    t_grid, grid = median_ms(lambda: ground_truth_grid(truth), repeats)
    s, g = list(scene.start), list(scene.goal)
    t_plan, out = median_ms(lambda: _core.grid_plan(grid, s, g), repeats)
    t_conn, _ = median_ms(lambda: _core.grid_connected(grid, s, g), repeats)
    p = out["path"]
    t_exact, free = median_ms(lambda: truth.segments_free(p[:-1], p[1:]), repeats)
    t_total, ref = median_ms(lambda: reference_path(scene, truth), repeats)
    n = int(np.prod(grid.dims))
    print(f"{name}: {len(truth.obstacles)} obstacles, grid {grid.dims} = {n / 1e6:.2f} M voxels at "
          f"{grid.resolution} m, radius {scene.vehicle.radius} m")
    print(f"  ground truth (load + exact checker) {t_truth:9.1f} ms")
    print(f"  grid rasterisation                 {t_grid:9.1f} ms")
    print(f"  A* + shortening (grid_plan)        {t_plan:9.1f} ms   (A* {out['search_s'] * 1e3:.1f} ms, "
          f"{out['expanded']} expanded; shortening {out['shorten_s'] * 1e3:.1f} ms)")
    print(f"  connectivity (flood fill)          {t_conn:9.1f} ms")
    print(f"  exact check of the path            {t_exact:9.3f} ms   ({len(p) - 1} legs, free: {bool(free.all())})")
    print(f"  reference_path() incl. grid        {t_total:9.1f} ms")
    print(f"  length {ref.length:.3f} m, A* {ref.astar_length:.3f} m, stored {scene.reference_length}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    print(machine(), f"- medians of {args.repeats}")
    for name in ("cluttered", "fr079"):
        bench(name, args.repeats)


if __name__ == "__main__":
    main()
