"""Trajectory figures: top view (x-y) and side view (x-z) of a scene.

Uses matplotlib's object API with the Agg canvas (no pyplot, no display
needed), so it is safe in tests, CI and worker threads.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from sarpath.loop import FlightResult
    from .scenario import Scene

__all__ = ["PathLayer", "plot_paths", "plot_trajectory", "plot_scene", "plot_scene_3d", "plot_scene_overview", "plot_map", "convex_hull_2d"]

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


def _bounds(scene: "Scene") -> tuple[np.ndarray, np.ndarray]:
    """The flight volume's min and max corners as float arrays."""
    return np.asarray(scene.bounds.min, dtype=np.float64), np.asarray(scene.bounds.max, dtype=np.float64)


def _panel_view(scene: "Scene", paths=()) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(lo, hi, view_lo, view_hi)``: the flight volume and the 2D panels'
    view of it, padded by the vehicle radius (at least 3 % of the longer
    horizontal side) and grown to take in the (N, 3) ``paths`` (``None`` or
    empty ones are skipped)."""
    lo, hi = _bounds(scene)
    pad = max(scene.vehicle.radius, 0.03 * float((hi - lo)[:2].max()))
    view_lo, view_hi = lo - pad, hi + pad
    for arr in paths:
        if arr is not None and len(arr):
            view_lo = np.minimum(view_lo, arr.min(axis=0) - pad)
            view_hi = np.maximum(view_hi, arr.max(axis=0) + pad)
    return lo, hi, view_lo, view_hi


def _geometry(scene: "Scene"):
    """The scene's obstacle geometry and its boxes' corners (B, 8, 3)."""
    geo = scene.obstacle_geometry()
    return geo, geo.box_corners() if geo.n_boxes else np.zeros((0, 8, 3))


@dataclass(frozen=True)
class PathLayer:
    """One set of paths drawn in the same style (e.g. a planner's flights)."""

    paths: tuple[np.ndarray, ...]
    label: str
    color: str
    style: str = "-"
    width: float = 1.5
    marker: str | None = None
    alpha: float = 1.0


def plot_trajectory(
    scene: "Scene",
    trajectory: "np.ndarray | FlightResult | None",
    path: str | Path,
    title: str = "",
    planned: np.ndarray | None = None,
) -> Path:
    """Save a two-panel PNG (top view x-y, side view x-z) and return its path.

    ``trajectory`` is a flight (:class:`sarpath.FlightResult`: the title
    then says whether it reached the goal or why it failed, and a collision
    is marked where the hull first touched an obstacle) or the flown path as
    an (N, 3) array of waypoints in metres (extra columns, e.g. time, are
    ignored); ``planned`` an optional planned path (dashed); either may be
    ``None``.
    """
    flight = trajectory if hasattr(trajectory, "success") else None
    if flight is not None:
        trajectory = flight.trajectory
        outcome = "reached the goal" if flight.success else f"FAILED: {flight.reason}"
        title = f"{title or f'{flight.scene}: {flight.planner}, seed {flight.seed}'}\n{outcome}"
    layers = []
    plan = _as_path_array(planned, "planned")
    if plan is not None:
        layers.append(PathLayer((plan,), "planned path", "tab:orange", "--", 1.3))
    flown = _as_path_array(trajectory, "trajectory")
    if flown is not None:
        layers.append(PathLayer((flown,), "flown path", "tab:blue" if flight is None or flight.success else
                                "tab:purple", "-", 1.5, "o"))
    marks = []
    if flight is not None and flight.collision_point is not None:
        marks.append((np.asarray(flight.collision_point), "collision"))
    return plot_paths(scene, layers, path, title, marks)


def plot_paths(scene: "Scene", layers: list[PathLayer], path: str | Path, title: str = "",
               marks: list[tuple[np.ndarray, str]] = ()) -> Path:
    """Top view (x-y) above side view (x-z) of the scene with each layer's
    paths, drawn in order, one legend entry per layer, and `marks` (a point
    and its label, e.g. a collision) as red crosses."""
    from matplotlib.collections import PolyCollection
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Rectangle

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    drawn = [_as_path_array(a, f"{layer.label} path") for layer in layers for a in layer.paths]
    lo, hi, view_lo, view_hi = _panel_view(scene, drawn)
    ext, view = hi - lo, view_hi - view_lo

    geo, corners = _geometry(scene)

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
        for z, layer in enumerate(layers):
            for a in layer.paths:
                arr = _as_path_array(a, layer.label)
                if len(arr):
                    ax.plot(arr[:, i], arr[:, j], ls=layer.style, marker=layer.marker, color=layer.color,
                            lw=layer.width, ms=3, alpha=layer.alpha, zorder=4 + z / max(len(layers), 1))
        for point, _ in marks:
            ax.plot(point[i], point[j], "X", color="red", ms=13, mec="k", mew=0.8, zorder=7)
        s, g = scene.start, scene.goal
        ax.plot(s[i], s[j], "o", color="tab:green", ms=9, mec="k", mew=0.8, zorder=6)
        ax.plot(g[i], g[j], "*", color="tab:red", ms=14, mec="k", mew=0.8, zorder=6)
        # the goal region is a sphere, so its outline is a circle in both views
        ax.add_patch(Circle((g[i], g[j]), scene.goal_tolerance, fill=False, ec="tab:red", lw=1.0, zorder=6))

    handles = _legend(scene, layers, marks)
    fig.legend(handles=handles, loc="outside lower center", ncol=min(4, len(handles)), fontsize=8, frameon=False)
    fig.suptitle(title or scene.name, fontsize=11)
    fig.savefig(out, dpi=120, format="png")
    return out


def _legend(scene: "Scene", layers: list[PathLayer], marks: list[tuple[np.ndarray, str]]) -> list:
    """The legend of :func:`plot_paths`: the volume, the obstacles, each
    labelled layer, start, goal and its tolerance, the marks."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Rectangle

    handles = [
        Rectangle((0, 0), 1, 1, fill=False, ec="k", ls="--", label="flight volume (vehicle centre)"),
        Patch(fc=_OBSTACLE_FACE, ec=_OBSTACLE_EDGE, label="obstacles"),
    ]
    # a layer without a label (e.g. the other seeds of a planner) has no legend entry
    handles += [Line2D([], [], color=layer.color, ls=layer.style, marker=layer.marker, ms=3, label=layer.label)
                for layer in reversed(layers) if layer.label]
    handles += [
        Line2D([], [], ls="", marker="o", color="tab:green", mec="k", ms=8, label="start"),
        Line2D([], [], ls="", marker="*", color="tab:red", mec="k", ms=12, label="goal"),
        Line2D([], [], ls="", marker="o", mfc="none", mec="tab:red", ms=10,
               label=f"goal tolerance ({scene.goal_tolerance:g} m)"),
    ]
    return handles + [Line2D([], [], ls="", marker="X", color="red", mec="k", ms=11, label=label)
                      for _, label in marks]


def plot_scene(scene: "Scene", path: str | Path, title: str = "") -> Path:
    """Same figure as :func:`plot_trajectory` without any path (for docs)."""
    return plot_trajectory(scene, None, path, title=title)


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

    lo, hi = _bounds(scene)
    r = scene.vehicle.radius
    view_lo, view_hi = lo - r, hi + r
    view_lo[2] = min(view_lo[2], 0.0)
    polys = _obstacle_polys_3d(scene)
    if polys:
        # clip the drawing to the volume around the flight space (walls often reach beyond it)
        clipped = [np.clip(p, view_lo, view_hi) for p in polys]
        ax.add_collection3d(Poly3DCollection(clipped, facecolors=_OBSTACLE_FACE, edgecolors=_OBSTACLE_EDGE,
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

    flown = _as_path_array(trajectory, "trajectory")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(8.0, 6.5), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    _draw_3d(ax, scene, flown, True, elev, azim)
    fig.suptitle(title or scene.name, fontsize=11)
    fig.savefig(out, dpi=120, format="png")
    return out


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

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    lo, hi, vlo, vhi = _panel_view(scene)
    vlo[2] = min(vlo[2], 0.0)
    ext, view = hi - lo, vhi - vlo
    geo, corners = _geometry(scene)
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
            ax.add_collection(PolyCollection(polys, facecolors=_OBSTACLE_FACE, edgecolors=_OBSTACLE_EDGE,
                                             linewidths=0.5, alpha=0.35, zorder=2))
        for verts, tris in zip(geo.mesh_vertices, geo.mesh_triangles):
            proj = verts[:, [i, j]][tris.astype(np.intp)]
            ax.add_collection(PolyCollection(list(proj), facecolors=_MESH_FACE, edgecolors=_OBSTACLE_EDGE,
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
    fig.savefig(out, dpi=100, format="png")
    return out


def plot_map(scene: "Scene", occupied: np.ndarray, trajectory: np.ndarray | None, path: str | Path,
             title: str = "", elev: float = 35.0, azim: float = -60.0) -> Path:
    """The map built in flight (like the thesis' fig. 5.5): the occupied
    voxel centres coloured by height, the flown path, start and goal, in 3D
    beside a top view."""
    from matplotlib.figure import Figure

    occ = np.asarray(occupied, dtype=np.float64).reshape(-1, 3)
    flown = _as_path_array(trajectory, "trajectory")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(12.0, 6.0), layout="constrained")
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    top = fig.add_subplot(1, 2, 2)
    lo, hi = _bounds(scene)
    # Thin out very dense maps for drawing only.
    shown = occ[:: max(1, len(occ) // 60_000)]
    if len(shown):
        ax3.scatter(shown[:, 0], shown[:, 1], shown[:, 2], c=shown[:, 2], cmap="viridis", s=1.0, marker="s",
                    depthshade=False)
        top.scatter(shown[:, 0], shown[:, 1], c=shown[:, 2], cmap="viridis", s=0.6, marker="s")
    for ax in (ax3, top):
        if flown is not None and len(flown):
            cols = flown.T if ax is ax3 else flown[:, :2].T
            ax.plot(*cols, "-", color="tab:red", lw=1.6, label="flown path")
    s, g = scene.start, scene.goal
    ax3.scatter([s[0]], [s[1]], [s[2]], color="tab:green", s=50, edgecolors="k", depthshade=False)
    ax3.scatter([g[0]], [g[1]], [g[2]], color="tab:red", marker="*", s=140, edgecolors="k", depthshade=False)
    top.plot([s[0]], [s[1]], "o", color="tab:green", mec="k", ms=8, label="start")
    top.plot([g[0]], [g[1]], "*", color="tab:red", mec="k", ms=13, label="goal")
    _frame_3d_and_top(ax3, top, lo, hi, elev, azim, "top view (occupied voxels coloured by height)")
    top.legend(loc="best", fontsize=8)
    fig.suptitle(title or f"{scene.name}: map built in flight ({len(occ)} occupied voxels)", fontsize=11)
    fig.savefig(out, dpi=120, format="png")
    return out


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
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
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
    lo, hi = _bounds(scene)
    _frame_3d_and_top(ax3, top, lo, hi, elev, azim, "top view: clusters and their oriented boxes")
    fig.suptitle(title or f"{scene.name}: {clusters.n_clusters} clusters ({clusters.method})", fontsize=11)
    fig.savefig(out, dpi=120, format="png")
    return out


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
