"""The 3D view of a scene and the docs' overview figure (a top view, a side
view and the 3D view)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from sarpath.viz.common import as_path_array, bounds, convex_hull_2d, panel_view, save

if TYPE_CHECKING:  # pragma: no cover
    from sarpath.scenario import Scene

_FACE, _EDGE, _MESH_FACE = "0.62", "0.35", "0.55"
# --------------------------------------------------------------------------
# 3D view and the docs' overview figure
# --------------------------------------------------------------------------

# the 6 quads of a box as indices into ObstacleGeometry.box_corners() (corner k = signs (sx, sy, sz),
# k = 4 * (sx > 0) + 2 * (sy > 0) + (sz > 0))
_BOX_QUADS = np.array([[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]])


def _obstacle_polys_3d(scene: "Scene") -> list[np.ndarray]:
    geo = scene.obstacle_geometry()
    polys: list[np.ndarray] = []
    if geo.n_boxes:
        for c in geo.box_corners():
            polys.extend(c[q] for q in _BOX_QUADS)
    for verts, tris in zip(geo.mesh_vertices, geo.mesh_triangles):
        polys.extend(verts[tris.astype(np.intp)])
    return polys


def _draw_3d(ax, scene: "Scene", flown: np.ndarray | None, survey: bool, elev: float, azim: float) -> None:
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    lo, hi = bounds(scene)
    r = scene.vehicle.radius
    view_lo, view_hi = lo - r, hi + r
    view_lo[2] = min(view_lo[2], 0.0)
    polys = _obstacle_polys_3d(scene)
    if polys:
        # clip the drawing to the volume around the flight space (walls often reach beyond it)
        clipped = [np.clip(p, view_lo, view_hi) for p in polys]
        ax.add_collection3d(Poly3DCollection(clipped, facecolors=_FACE, edgecolors=_EDGE,
                                             linewidths=0.25, alpha=0.45))
    # the flight volume as a wire box
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    edges = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]
    ax.add_collection3d(Line3DCollection([corners[[a, b]] for a, b in edges], colors="k", linestyles="--",
                                         linewidths=0.6))
    if survey and scene.survey:
        sv = np.asarray(scene.survey)
        ax.plot(sv[:, 0], sv[:, 1], sv[:, 2], "-", color="tab:purple", lw=1.4, label="survey")
    if flown is not None and len(flown):
        ax.plot(flown[:, 0], flown[:, 1], flown[:, 2], "-o", color="tab:blue", lw=1.5, ms=2.5)
    s, g = scene.start, scene.goal
    ax.scatter([s[0]], [s[1]], [s[2]], color="tab:green", s=50, edgecolors="k", depthshade=False)
    ax.scatter([g[0]], [g[1]], [g[2]], color="tab:red", marker="*", s=140, edgecolors="k", depthshade=False)
    ax.set_xlim(view_lo[0], view_hi[0])
    ax.set_ylim(view_lo[1], view_hi[1])
    ax.set_zlim(view_lo[2], view_hi[2])
    ax.set_box_aspect(tuple(float(e) for e in (view_hi - view_lo)))
    ax.set_xlabel("x [m]", fontsize=8)
    ax.set_ylabel("y [m]", fontsize=8)
    ax.set_zlabel("z [m]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.view_init(elev=elev, azim=azim)


def plot_scene_3d(
    scene: "Scene",
    path: str | Path,
    title: str = "",
    trajectory: np.ndarray | None = None,
    elev: float = 35.0,
    azim: float = -60.0,
) -> Path:
    """Save a 3D view (obstacles as translucent faces, the flight volume as a
    dashed box, start, goal, the ``survey`` path if any, and an optional flown
    ``trajectory``) as a PNG and return its path."""
    from matplotlib.figure import Figure

    flown = as_path_array(trajectory, "trajectory")
    fig = Figure(figsize=(8.0, 6.5), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    _draw_3d(ax, scene, flown, True, elev, azim)
    fig.suptitle(title or scene.name, fontsize=11)
    return save(fig, path)


def plot_scene_overview(scene: "Scene", path: str | Path, title: str = "", elev: float = 35.0,
                        azim: float = -60.0) -> Path:
    """Docs figure: a top view, a side view and a 3D view of the scene.

    For a scene much longer in y than in x (the thesis' scenes travel along
    +y) the three panels are stacked, the top view drawn with y to the right
    (x then points down) and the side view in y-z; otherwise the top view
    (x-y) and side view (x-z) are on the left and the 3D view on the right.
    Obstacles are translucent, so overlapping ones show darker.
    """
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Rectangle

    lo, hi, vlo, vhi = panel_view(scene)
    vlo[2] = min(vlo[2], 0.0)
    ext, view = hi - lo, vhi - vlo
    geo = scene.obstacle_geometry()
    corners = geo.box_corners() if geo.n_boxes else np.zeros((0, 8, 3))
    along_y = ext[1] > 1.5 * ext[0]

    if along_y:
        width = 12.0
        h_top, h_side = width * 0.8 * view[0] / view[1], width * 0.8 * view[2] / view[1]
        fig = Figure(figsize=(width, h_top + h_side + 6.5), layout="constrained")
        gs = fig.add_gridspec(3, 1, height_ratios=[h_top + 0.6, h_side + 0.6, 6.0])
        axes = [fig.add_subplot(gs[0]), fig.add_subplot(gs[1])]
        ax3 = fig.add_subplot(gs[2], projection="3d")
        panels = [(axes[0], (1, 0), "top view (y to the right, x down)"), (axes[1], (1, 2), "side view (y-z)")]
    else:
        fig = Figure(figsize=(13.0, 6.5), layout="constrained")
        gs = fig.add_gridspec(2, 2, width_ratios=[1.0, 1.15], height_ratios=[float(view[1]), float(view[2]) + 1.0])
        axes = [fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[1, 0])]
        ax3 = fig.add_subplot(gs[:, 1], projection="3d")
        panels = [(axes[0], (0, 1), "top view (x-y)"), (axes[1], (0, 2), "side view (x-z)")]
    for ax, (i, j), label in panels:
        ax.set_title(label, fontsize=9, loc="left")
        ax.set_xlabel("xyz"[i] + " [m]")
        ax.set_ylabel("xyz"[j] + " [m]")
        ax.set_aspect("equal")
        ax.set_xlim(vlo[i], vhi[i])
        ax.set_ylim(vlo[j], vhi[j])
        if (i, j) == (1, 0):
            ax.invert_yaxis()  # seen from above with y to the right, x points down
        ax.grid(True, lw=0.3, alpha=0.5)
        polys = [convex_hull_2d(c[:, [i, j]]) for c in corners]
        if polys:
            ax.add_collection(PolyCollection(polys, facecolors=_FACE, edgecolors=_EDGE,
                                             linewidths=0.5, alpha=0.35, zorder=2))
        for verts, tris in zip(geo.mesh_vertices, geo.mesh_triangles):
            proj = verts[:, [i, j]][tris.astype(np.intp)]
            ax.add_collection(PolyCollection(list(proj), facecolors=_MESH_FACE, edgecolors=_EDGE,
                                             linewidths=0.2, alpha=0.35, zorder=2))
        ax.add_patch(Rectangle((lo[i], lo[j]), ext[i], ext[j], fill=False, ec="k", ls="--", lw=0.9, zorder=3))
        if scene.survey:
            sv = np.asarray(scene.survey)
            ax.plot(sv[:, i], sv[:, j], "-", color="tab:purple", lw=1.3, zorder=4)
        s, g = scene.start, scene.goal
        ax.plot(s[i], s[j], "o", color="tab:green", ms=8, mec="k", mew=0.8, zorder=6)
        ax.plot(g[i], g[j], "*", color="tab:red", ms=13, mec="k", mew=0.8, zorder=6)
        ax.add_patch(Circle((g[i], g[j]), scene.goal_tolerance, fill=False, ec="tab:red", lw=1.0, zorder=6))
    _draw_3d(ax3, scene, None, True, elev, azim)
    fig.suptitle(title or scene.name, fontsize=11)
    return save(fig, path, dpi=100)


