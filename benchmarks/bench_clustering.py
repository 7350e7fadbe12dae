"""Clustering of voxel centres into faces (thesis ch. 5).

    .venv/bin/python benchmarks/bench_clustering.py [--points 100000] [--repeats 30] [--no-scene]

1. Clustering ~100,000 voxel centres (the surface voxels, 0.1 m, of a field
   of axis-aligned and rotated boxes): medians of the thesis method (the core
   on points already in scan-line order, and `cluster()` with the scan-line
   sort) and of the components method. Target: <= 10 ms for the thesis method.
2. Scores on the `polygons` scene (map from its survey flight), as
   `sarpath clusters polygons` prints them.
"""

from __future__ import annotations

import argparse
import statistics

import numpy as np

from common import describe, machine, timings
from sarpath import _core
from sarpath.clustering import cluster, score_faces
from sarpath.mapping import survey_map
from sarpath.scenario import load_scene

RES = 0.1


def box_field(n_points: int, seed: int = 0) -> np.ndarray:
    """Surface voxel centres of boxes (some rotated about z) on a 6 m grid,
    until there are about ``n_points``."""
    rng = np.random.default_rng(seed)
    out, total, k = [], 0, 0
    while total < n_points:
        size = rng.uniform(1.0, 2.5, 3)
        g = [np.arange(0.0, s + 1e-9, RES) for s in size]
        x, y, z = np.meshgrid(*g, indexing="ij")
        p = np.stack([x, y, z], axis=-1).reshape(-1, 3)
        on = np.zeros(len(p), dtype=bool)
        for a in range(3):
            on |= (np.abs(p[:, a]) < 1e-9) | (np.abs(p[:, a] - g[a][-1]) < 1e-9)
        p = p[on] - size / 2
        yaw = rng.choice([0.0, rng.uniform(0, np.pi)])
        c, s = np.cos(yaw), np.sin(yaw)
        p = p @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]).T
        centre = np.array([6.0 * (k % 20), 6.0 * (k // 20), size[2] / 2])
        # on the 0.1 m lattice, as OctoMap's voxel centres are
        p = np.unique(np.round((p + centre) / RES - 0.5), axis=0)
        out.append((p + 0.5) * RES)
        total += len(p)
        k += 1
    return np.concatenate(out)[:n_points]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--no-scene", action="store_true", help="skip the polygons scores")
    a = ap.parse_args()
    print(machine())
    pts = box_field(a.points)
    order = _core.scanline_order(pts, RES)
    ordered = np.ascontiguousarray(pts[order])
    n = len(pts)
    cl = cluster(pts, "thesis")
    print(f"{n} voxel centres; thesis: {cl.n_clusters} clusters, "
          f"components: {cluster(pts, 'components').n_clusters} clusters")
    rows = [
        ("thesis, core on scan-line ordered points", lambda: _core.cluster_thesis(ordered, 0.15, 45.0, 10)),
        ("thesis, cluster() incl. scan-line sort", lambda: cluster(pts, "thesis")),
        ("scan-line sort alone", lambda: _core.scanline_order(pts, RES)),
        ("components, cluster()", lambda: cluster(pts, "components")),
    ]
    medians = {}
    for name, fn in rows:
        t = timings(fn, a.repeats)
        medians[name] = statistics.median(t) * 1e3
        print(describe(name, t))
    if not a.no_scene:
        scene = load_scene("polygons")
        p = survey_map(scene)
        print(f"polygons: {len(p)} occupied voxels from the survey flight")
        for m in ("thesis", "components"):
            s = score_faces(p, cluster(p, m), scene.faces)
            print(f"  {m:<10} clusters {s.n_clusters:3d}  matched {s.matched}/{s.faces_observed} observed "
                  f"({s.faces} faces)  recall {s.recall_observed:.3f} (all {s.recall:.3f})  "
                  f"purity {s.purity:.3f}  {1e3 * s.time_s:.2f} ms")


if __name__ == "__main__":
    main()
