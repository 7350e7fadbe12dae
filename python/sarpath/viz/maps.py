"""Maps built in flight and their clusters: the occupied voxels in 3D
beside a top view (like the thesis' fig. 5.5)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from sarpath.viz.common import as_path_array, bounds, save

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from sarpath.scenario import Scene


def plot_map(scene: "Scene", occupied: np.ndarray, trajectory: np.ndarray | None, path: str | Path,
             title: str = "", elev: float = 35.0, azim: float = -60.0) -> Path:
    """Save :func:`map_figure` as a PNG and return its path."""
    return save(map_figure(scene, occupied, trajectory, title, elev, azim), path)


def map_figure(scene: "Scene", occupied: np.ndarray, trajectory: np.ndarray | None, title: str = "",
               elev: float = 35.0, azim: float = -60.0) -> "Figure":
    """The map built in flight (like the thesis' fig. 5.5): the occupied
    voxel centres coloured by height (a colour bar in metres beside them),
    the flown path, start and goal, in 3D beside a top view."""
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    occ = np.asarray(occupied, dtype=np.float64).reshape(-1, 3)
    flown = as_path_array(trajectory, "trajectory")
    fig = Figure(figsize=(12.5, 6.0), layout="constrained")
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    top = fig.add_subplot(1, 2, 2)
    lo, hi = bounds(scene)
    # thinned for drawing only; drawn from the lowest up, so the top view shows the highest voxel of each column
    shown = occ[:: max(1, len(occ) // 60_000)]
    shown = shown[np.argsort(shown[:, 2], kind="stable")]
    heights = np.concatenate([[lo[2], hi[2]], shown[:, 2]])
    height = Normalize(heights.min(), heights.max())
    if len(shown):
        ax3.scatter(shown[:, 0], shown[:, 1], shown[:, 2], c=shown[:, 2], cmap="viridis", norm=height, s=1.0,
                    marker="s", depthshade=False)
    voxels = top.scatter(shown[:, 0], shown[:, 1], c=shown[:, 2], cmap="viridis", norm=height, s=0.6, marker="s")
    for ax in (ax3, top):
        if flown is not None and len(flown):
            cols = flown.T if ax is ax3 else flown[:, :2].T
            ax.plot(*cols, "-", color="tab:red", lw=1.6, label="flown path")
    s, g = scene.start, scene.goal
    ax3.scatter([s[0]], [s[1]], [s[2]], color="tab:green", s=50, edgecolors="k", depthshade=False)
    ax3.scatter([g[0]], [g[1]], [g[2]], color="tab:red", marker="*", s=140, edgecolors="k", depthshade=False)
    top.plot([s[0]], [s[1]], "o", color="tab:green", mec="k", ms=8, label="start")
    top.plot([g[0]], [g[1]], "*", color="tab:red", mec="k", ms=13, label="goal")
    _frame_3d_and_top(ax3, top, lo, hi, elev, azim, "top view (the highest occupied voxel of each column)")
    fig.colorbar(voxels, ax=top, label="height of the occupied voxel, z [m]", shrink=0.8)
    top.legend(loc="best", fontsize=8)
    fig.suptitle(title or f"{scene.name}: map built in flight ({len(occ)} occupied voxels)", fontsize=11)
    return fig


def plot_clusters(scene: "Scene", points: np.ndarray, clusters, path: str | Path, title: str = "",
                  elev: float = 35.0, azim: float = -60.0) -> Path:
    """The map's voxel centres coloured by cluster, like the thesis' fig. 5.5
    (the thesis colours five clusters cyan, red, magenta, yellow, green and
    the rest dark blue; here every cluster gets its own colour, dropped points
    grey), in 3D beside a top view with each cluster's oriented box."""
    from matplotlib import colormaps
    from matplotlib.figure import Figure

    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    labels = np.asarray(clusters.labels)
    fig = Figure(figsize=(12.0, 6.0), layout="constrained")
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    top = fig.add_subplot(1, 2, 2)
    cmap = colormaps["tab20"]
    colours = np.array([cmap(k % 20) for k in range(max(clusters.n_clusters, 1))])
    dropped = labels < 0
    if dropped.any():
        d = pts[dropped]
        ax3.scatter(d[:, 0], d[:, 1], d[:, 2], color="0.7", s=1.0, marker="s", depthshade=False)
        top.scatter(d[:, 0], d[:, 1], color="0.7", s=1.0, marker="s", label="dropped")
    kept = ~dropped
    if kept.any():
        k = pts[kept]
        c = colours[labels[kept]]
        ax3.scatter(k[:, 0], k[:, 1], k[:, 2], c=c, s=2.0, marker="s", depthshade=False)
        top.scatter(k[:, 0], k[:, 1], c=c, s=2.0, marker="s")
    for m in range(clusters.n_clusters):
        corners = clusters.obb_corners[m][[0, 1, 3, 2, 0], :2]  # bottom rectangle of the box, seen from above
        top.plot(corners[:, 0], corners[:, 1], "-", color=colours[m], lw=0.8)
        cx, cy = clusters.centroids[m][:2]
        top.annotate(str(m), (cx, cy), fontsize=6, color="k")
    lo, hi = bounds(scene)
    _frame_3d_and_top(ax3, top, lo, hi, elev, azim, "top view: clusters and their oriented boxes")
    fig.suptitle(title or f"{scene.name}: {clusters.n_clusters} clusters ({clusters.method})", fontsize=11)
    return save(fig, path)


def _frame_3d_and_top(ax3, top, lo, hi, elev: float, azim: float, top_title: str) -> None:
    """Limits, aspect and labels of a 3D view (from the ground up) beside a top view."""
    floor = np.minimum(lo, [np.inf, np.inf, 0.0])
    ax3.set_xlim(lo[0], hi[0])
    ax3.set_ylim(lo[1], hi[1])
    ax3.set_zlim(floor[2], hi[2])
    ax3.set_box_aspect(tuple(float(e) for e in (hi - floor)))
    ax3.view_init(elev=elev, azim=azim)
    for axis, name in zip((ax3.set_xlabel, ax3.set_ylabel, ax3.set_zlabel), "xyz"):
        axis(f"{name} [m]", fontsize=8)
    top.set_xlim(lo[0], hi[0])
    top.set_ylim(lo[1], hi[1])
    top.set_aspect("equal")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_title(top_title, fontsize=9, loc="left")
