"""Trajectory figures: top view (x-y) and side view (x-z) of a scene.

Uses matplotlib's object API with the Agg canvas (no pyplot, no display
needed), so it is safe in tests, CI and worker threads.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from .scenario import Scene

__all__ = ["plot_trajectory", "plot_scene", "convex_hull_2d"]

_OBSTACLE_FACE = "0.62"
_OBSTACLE_EDGE = "0.35"
_MESH_FACE = "0.55"


def convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """Convex hull of 2D points (Andrew's monotone chain), counter-clockwise, (H, 2)."""
    pts = np.unique(np.asarray(points, dtype=np.float64).reshape(-1, 2), axis=0)  # sorted by x, then y
    if len(pts) <= 2:
        return pts

    def half(seq: np.ndarray) -> list[np.ndarray]:
        out: list[np.ndarray] = []
        for p in seq:
            while len(out) >= 2:
                a, b = out[-2], out[-1]
                cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
                if cross > 1e-12:
                    break
                out.pop()
            out.append(p)
        return out

    lower = half(pts)
    upper = half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def _as_path_array(a: np.ndarray | None, what: str) -> np.ndarray | None:
    if a is None:
        return None
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] < 3:
        raise ValueError(f"{what} must be an (N, 3) array of waypoints, got shape {arr.shape}")
    return arr[:, :3]


def plot_trajectory(
    scene: "Scene",
    trajectory: np.ndarray | None,
    path: str | Path,
    title: str = "",
    planned: np.ndarray | None = None,
) -> Path:
    """Save a two-panel PNG (top view x-y, side view x-z) and return its path.

    ``trajectory`` is the flown path, ``planned`` an optional planned path
    (dashed); both are (N, 3) arrays of waypoints in metres (extra columns,
    e.g. time, are ignored) or ``None``.
    """
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch, Rectangle

    flown = _as_path_array(trajectory, "trajectory")
    plan = _as_path_array(planned, "planned")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)

    lo = np.asarray(scene.bounds.min, dtype=np.float64)
    hi = np.asarray(scene.bounds.max, dtype=np.float64)
    ext = hi - lo
    pad = max(scene.vehicle.radius, 0.03 * float(ext[:2].max()))
    view_lo, view_hi = lo - pad, hi + pad
    for arr in (flown, plan):
        if arr is not None and len(arr):
            view_lo = np.minimum(view_lo, arr.min(axis=0) - pad)
            view_hi = np.maximum(view_hi, arr.max(axis=0) + pad)
    view = view_hi - view_lo

    geo = scene.obstacle_geometry()
    corners = geo.box_corners() if geo.n_boxes else np.zeros((0, 8, 3))

    # figure size from the data aspect: top panel x by y, side panel x by z
    width_in = 9.0
    heights = [float(view[1]), float(view[2])]
    panel_h = [width_in * 0.78 * h / float(view[0]) for h in heights]
    fig = Figure(figsize=(width_in, max(3.0, sum(panel_h) + 1.4)), layout="constrained")
    axes = fig.subplots(2, 1, gridspec_kw={"height_ratios": heights})

    panels = [(axes[0], (0, 1), "top view (x-y)", "y [m]"), (axes[1], (0, 2), "side view (x-z)", "z [m]")]
    for ax, (i, j), label, ylabel in panels:
        ax.set_title(label, fontsize=9, loc="left")
        ax.set_xlabel("x [m]")
        ax.set_ylabel(ylabel)
        ax.set_aspect("equal")
        ax.set_xlim(view_lo[i], view_hi[i])
        ax.set_ylim(view_lo[j], view_hi[j])
        ax.grid(True, lw=0.3, alpha=0.5)

        polys = [convex_hull_2d(c[:, [i, j]]) for c in corners]
        if polys:
            ax.add_collection(
                PolyCollection(polys, facecolors=_OBSTACLE_FACE, edgecolors=_OBSTACLE_EDGE, linewidths=0.5,
                               alpha=0.85, zorder=2)
            )
        for verts, tris in zip(geo.mesh_vertices, geo.mesh_triangles):
            proj = verts[:, [i, j]][tris.astype(np.intp)]  # (F, 3, 2)
            ax.add_collection(
                PolyCollection(list(proj), facecolors=_MESH_FACE, edgecolors=_OBSTACLE_EDGE, linewidths=0.2,
                               alpha=0.85, zorder=2)
            )
        ax.add_patch(
            Rectangle((lo[i], lo[j]), ext[i], ext[j], fill=False, ec="k", ls="--", lw=0.9, zorder=3)
        )
        if plan is not None and len(plan):
            ax.plot(plan[:, i], plan[:, j], ls="--", color="tab:orange", lw=1.3, zorder=4)
        if flown is not None and len(flown):
            ax.plot(flown[:, i], flown[:, j], "-o", color="tab:blue", lw=1.5, ms=3, zorder=5)
        s, g = scene.start, scene.goal
        ax.plot(s[i], s[j], "o", color="tab:green", ms=9, mec="k", mew=0.8, zorder=6)
        ax.plot(g[i], g[j], "*", color="tab:red", ms=14, mec="k", mew=0.8, zorder=6)
        # the goal region is a sphere, so its outline is a circle in both views
        ax.add_patch(Circle((g[i], g[j]), scene.goal_tolerance, fill=False, ec="tab:red", lw=1.0, zorder=6))

    handles = [
        Rectangle((0, 0), 1, 1, fill=False, ec="k", ls="--", label="flight volume (vehicle centre)"),
        Patch(fc=_OBSTACLE_FACE, ec=_OBSTACLE_EDGE, label="obstacles"),
    ]
    if flown is not None:
        handles.append(Line2D([], [], color="tab:blue", marker="o", ms=3, label="flown path"))
    if plan is not None:
        handles.append(Line2D([], [], color="tab:orange", ls="--", label="planned path"))
    handles += [
        Line2D([], [], ls="", marker="o", color="tab:green", mec="k", ms=8, label="start"),
        Line2D([], [], ls="", marker="*", color="tab:red", mec="k", ms=12, label="goal"),
        Line2D([], [], ls="", marker="o", mfc="none", mec="tab:red", ms=10,
               label=f"goal tolerance ({scene.goal_tolerance:g} m)"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncol=min(4, len(handles)), fontsize=8, frameon=False)
    fig.suptitle(title or scene.name, fontsize=11)
    fig.savefig(out, dpi=120, format="png")
    return out


def plot_scene(scene: "Scene", path: str | Path, title: str = "") -> Path:
    """Same figure as :func:`plot_trajectory` without any path (for docs)."""
    return plot_trajectory(scene, None, path, title=title)
