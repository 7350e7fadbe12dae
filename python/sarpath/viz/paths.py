"""Flown and planned paths over the scene: a top view per storey above a
side view, the site's longer side to the right.

Uses matplotlib's object API with the Agg canvas (no pyplot, no display
needed), so it is safe in tests, CI and worker threads.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from sarpath.viz.common import (DPI, MAX_HEIGHT_PX, OBSTACLE_EDGE, OBSTACLE_FACE, SLAB_FACE, PathLayer,
                                as_path_array, panel_view, save)
from sarpath.viz.obstacles import Panel, Solids, draw_solids, solids, top_views

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from sarpath.loop import FlightResult
    from sarpath.scenario import Scene

_WIDTH_IN = 9.0
_LEGEND_COLUMNS = 4
_DATA_SHARE = 0.88


def plot_trajectory(
    scene: "Scene",
    trajectory: "np.ndarray | FlightResult | None",
    path: str | Path,
    title: str = "",
    planned: np.ndarray | None = None,
) -> Path:
    """Save the figure of :func:`paths_figure` with one flight and return its path.

    ``trajectory`` is a flight (:class:`sarpath.FlightResult`: the title
    then says whether it reached the goal or why it failed, and a failed
    flight is marked with an X where it ended: for a collision, where the
    hull first touched an obstacle, the path cut there) or the flown path as
    an (N, 3) array of waypoints
    in metres (extra columns, e.g. time, are ignored); ``planned`` an
    optional planned path (dashed); either may be ``None``.
    """
    flight = trajectory if hasattr(trajectory, "success") else None
    failed = flight is not None and not flight.success
    if flight is not None:
        trajectory = flight.trajectory
        outcome = f"FAILED: {flight.reason}" if failed else "reached the goal"
        title = f"{title or f'{flight.scene}: {flight.planner}, seed {flight.seed}'}\n{outcome}"
    collision = None if flight is None or flight.collision_point is None else np.asarray(flight.collision_point)
    layers = []
    plan = as_path_array(planned, "planned")
    if plan is not None:
        layers.append(PathLayer((plan,), "planned path", "tab:orange", "--", 1.3))
    flown = as_path_array(trajectory, "trajectory")
    if flown is not None and collision is not None:
        layers.append(PathLayer((_cut_at(flown, collision),), "flown path, failed (ended in the collision)",
                                "tab:purple", "-", 1.5, "o"))
    elif flown is not None:
        layers.append(PathLayer((flown,), "flown path, failed (X: where it ended)" if failed else "flown path",
                                "tab:purple" if failed else "tab:blue", "-", 1.5, "o", end="X" if failed else None))
    marks = [] if collision is None else [(collision, "collision")]
    return plot_paths(scene, layers, path, title, marks)


def _cut_at(path: np.ndarray, point: np.ndarray) -> np.ndarray:
    """The path up to `point`, on the segment nearest to it: where the flight ended."""
    if len(path) < 2:
        return path
    a, b = path[:-1], path[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", point - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-18), 0.0, 1.0)
    k = int(np.argmin(np.linalg.norm(a + t[:, None] * ab - point, axis=1)))
    return np.vstack([path[: k + 1], point])


def plot_scene(scene: "Scene", path: str | Path, title: str = "") -> Path:
    """Same figure as :func:`plot_trajectory` without any path (for docs)."""
    return plot_trajectory(scene, None, path, title=title)


def plot_paths(scene: "Scene", layers: list[PathLayer], path: str | Path, title: str = "",
               marks: list[tuple[np.ndarray, str]] = ()) -> Path:
    """Save :func:`paths_figure` as a PNG and return its path."""
    return save(paths_figure(scene, layers, title, marks), path)


def _panels(scene: "Scene", solid: Solids, lo: np.ndarray, hi: np.ndarray, paths: list[np.ndarray]) -> list[Panel]:
    """The top views (one per storey) and the side view, the site's longer
    horizontal side to the right (seen from above with y to the right, x
    points down). The side view is a section through what the paths cross
    (the whole volume without paths): the walls beside them would hide them."""
    along = 1 if hi[1] - lo[1] > hi[0] - lo[0] else 0
    across = 1 - along
    r = scene.vehicle.radius
    points = np.concatenate([a for a in paths if len(a)] or [np.zeros((0, 3))])
    span = (points[:, across].min(), points[:, across].max()) if len(points) else (lo[across], hi[across])
    reach = (span[0] - r, span[1] + r)
    side = Panel(along, 2, reach, f"side view ({'xyz'[along]}-z), obstacles within {'xyz'[across]} "
                                  f"{reach[0]:.1f} to {reach[1]:.1f} m")
    return [*top_views(scene, solid.corners, along, across, along == 1), side]


def _columns(handles: list, width: float) -> int:
    """As many legend columns, up to _LEGEND_COLUMNS, as the longest label
    fits across the width (about 17 characters of 8 pt text an inch, a
    handle 7 more), so that no entry is cut at the figure's edge."""
    longest = max(len(h.get_label()) for h in handles) + 7
    return max(1, min(_LEGEND_COLUMNS, len(handles), int(17 * width) // longest))


def _size(panels: list[Panel], view: np.ndarray, legend_rows: int) -> tuple[float, float]:
    """Width and height (in) from the panels' aspect (their axes take about
    _DATA_SHARE of the width; titles, ticks and labels the fixed rest), the
    width cut so that the figure is at most MAX_HEIGHT_PX tall."""
    ratios = sum(float(view[p.v] / view[p.h]) for p in panels)
    fixed = 0.6 + 0.8 * len(panels) + 0.25 * legend_rows
    width = min(_WIDTH_IN, (MAX_HEIGHT_PX / DPI - fixed) / (_DATA_SHARE * ratios))
    width = max(width, 4.0)
    return width, min(MAX_HEIGHT_PX / DPI, fixed + _DATA_SHARE * width * ratios)


def paths_figure(scene: "Scene", layers: list[PathLayer], title: str = "",
                 marks: list[tuple[np.ndarray, str]] = ()) -> "Figure":
    """Top views above a side view of the scene with each layer's paths,
    drawn in order, one legend entry per labelled layer, and `marks` (a
    point and its label, e.g. a collision) as red crosses. A site with floor
    slabs gets one top view per storey, the paths within it bold and the
    rest faint."""
    from matplotlib.figure import Figure

    drawn = [[as_path_array(a, f"{layer.label} path") for a in layer.paths] for layer in layers]
    flat = [a for arrs in drawn for a in arrs]
    lo, hi, view_lo, view_hi = panel_view(scene, flat)
    solid = solids(scene)
    panels = _panels(scene, solid, lo, hi, flat)
    handles = _legend(scene, layers, marks, solid, panels)
    view = view_hi - view_lo
    columns = _columns(handles, _WIDTH_IN)
    width, height = _size(panels, view, math.ceil(len(handles) / columns))
    columns = min(columns, _columns(handles, width))
    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(len(panels), 1, squeeze=False,
                        gridspec_kw={"height_ratios": [float(view[p.v] / view[p.h]) for p in panels]})[:, 0]
    for ax, panel in zip(axes, panels):
        _frame(ax, panel, view_lo, view_hi)
        draw_solids(ax, scene, solid, panel, view_lo, view_hi)
        _draw_volume_and_ends(ax, scene, panel, lo, hi)
        for z, (layer, arrs) in enumerate(zip(layers, drawn)):
            for arr in arrs:
                _draw_path(ax, panel, layer, arr, 4 + z / max(len(layers), 1))
        for point, _ in marks:
            if _kept(panel, point):
                ax.plot(point[panel.h], point[panel.v], "X", color="red", ms=13, mec="k", mew=0.8, zorder=7)
    fig.legend(handles=handles, loc="outside lower center", ncol=columns, fontsize=8, frameon=False)
    fig.suptitle(title or scene.name, fontsize=11)
    return fig


def _frame(ax, panel: Panel, view_lo: np.ndarray, view_hi: np.ndarray) -> None:
    h, v = panel.h, panel.v
    ax.set_title(panel.title, fontsize=9, loc="left")
    ax.set_xlabel(f"{'xyz'[h]} [m]")
    ax.set_ylabel(f"{'xyz'[v]} [m]")
    ax.set_aspect("equal")
    ax.set_xlim(view_lo[h], view_hi[h])
    ax.set_ylim(*((view_hi[v], view_lo[v]) if panel.flip else (view_lo[v], view_hi[v])))
    ax.grid(True, lw=0.3, alpha=0.5)


def _kept(panel: Panel, point) -> bool:
    return panel.keep[0] <= point[panel.depth] <= panel.keep[1]


def _draw_volume_and_ends(ax, scene: "Scene", panel: Panel, lo: np.ndarray, hi: np.ndarray) -> None:
    from matplotlib.patches import Circle, Rectangle

    h, v = panel.h, panel.v
    ax.add_patch(Rectangle((lo[h], lo[v]), hi[h] - lo[h], hi[v] - lo[v], fill=False, ec="k", ls="--", lw=0.9,
                           zorder=3))
    s, g = scene.start, scene.goal
    if _kept(panel, s):
        ax.plot(s[h], s[v], "o", color="tab:green", ms=9, mec="k", mew=0.8, zorder=6)
    if _kept(panel, g):
        ax.plot(g[h], g[v], "*", color="tab:red", ms=14, mec="k", mew=0.8, zorder=6)
        # the goal region is a sphere, so its outline is a circle in every view
        ax.add_patch(Circle((g[h], g[v]), scene.goal_tolerance, fill=False, ec="tab:red", lw=1.0, zorder=6))


def _pieces(arr: np.ndarray, depth: int, keep: tuple[float, float]) -> list[np.ndarray]:
    """The runs of the path within `keep` along `depth`, each segment cut
    where it crosses the ends of `keep`."""
    pieces: list[list[np.ndarray]] = []
    current: list[np.ndarray] = []
    for a, b in zip(arr[:-1], arr[1:]):
        da, db = a[depth], b[depth]
        if da == db:
            t0, t1 = (0.0, 1.0) if keep[0] <= da <= keep[1] else (1.0, 0.0)
        else:
            ta, tb = sorted(((keep[0] - da) / (db - da), (keep[1] - da) / (db - da)))
            t0, t1 = max(ta, 0.0), min(tb, 1.0)
        if current and (t0 > t1 or t0 > 0.0):
            pieces.append(current)
            current = []
        if t0 > t1:
            continue
        current = current or [a + t0 * (b - a)]
        current.append(a + t1 * (b - a))
        if t1 < 1.0:
            pieces.append(current)
            current = []
    if current:
        pieces.append(current)
    if len(arr) == 1 and keep[0] <= arr[0, depth] <= keep[1]:
        pieces.append([arr[0]])
    return [np.array(p) for p in pieces]


def _draw_path(ax, panel: Panel, layer: PathLayer, arr: np.ndarray, z: float) -> None:
    h, v, d = panel.h, panel.v, panel.depth
    if not len(arr):
        return
    whole = math.isinf(panel.keep[0]) and math.isinf(panel.keep[1])
    if not whole:  # the path on the other storeys, faint, so that it reads as one flight
        ax.plot(arr[:, h], arr[:, v], ls=layer.style, color=layer.color, lw=0.6 * layer.width,
                alpha=0.25 * layer.alpha, zorder=z)
    for piece in [arr] if whole else _pieces(arr, d, panel.keep):
        ax.plot(piece[:, h], piece[:, v], ls=layer.style, color=layer.color, lw=layer.width, alpha=layer.alpha,
                zorder=z)
    if layer.marker:
        kept = arr[(arr[:, d] >= panel.keep[0]) & (arr[:, d] <= panel.keep[1])]
        ax.plot(kept[:, h], kept[:, v], ls="", marker=layer.marker, color=layer.color, ms=3, alpha=layer.alpha,
                zorder=z)
    if layer.end and _kept(panel, arr[-1]):
        ax.plot(arr[-1, h], arr[-1, v], ls="", marker=layer.end, color=layer.color, ms=10, mec="k", mew=0.8,
                zorder=6.5)


def _legend(scene: "Scene", layers: list[PathLayer], marks: list[tuple[np.ndarray, str]], solid: Solids,
            panels: list[Panel]) -> list:
    """The legend of :func:`paths_figure`: the volume, the obstacles as
    drawn, each labelled layer, start, goal and its tolerance, the marks."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Rectangle

    handles = [Rectangle((0, 0), 1, 1, fill=False, ec="k", ls="--", label="flight volume (vehicle centre)")]
    if len(solid.corners) or solid.triangles:
        handles.append(Patch(fc=OBSTACLE_FACE, ec=OBSTACLE_EDGE, alpha=0.5, label="obstacles within reach"))
    if any(p.slabs for p in panels):
        handles.append(Patch(fc=SLAB_FACE, alpha=0.3, label="floor slabs (openings clear)"))
    if solid.voxels is not None:
        handles.append(Patch(fc="0.15", alpha=0.6, label="occupied voxels (darker: deeper along the view)"))
    # a layer without a label (e.g. the other seeds of a planner) has no legend entry
    handles += [Line2D([], [], color=layer.color, ls=layer.style, marker=layer.end or layer.marker,
                       ms=8 if layer.end else 3, mec="k" if layer.end else layer.color, label=layer.label)
                for layer in reversed(layers) if layer.label]
    handles += [
        Line2D([], [], ls="", marker="o", color="tab:green", mec="k", ms=8, label="start"),
        Line2D([], [], ls="", marker="*", color="tab:red", mec="k", ms=12, label="goal"),
        Line2D([], [], ls="", marker="o", mfc="none", mec="tab:red", ms=10,
               label=f"goal tolerance ({scene.goal_tolerance:g} m)"),
    ]
    return handles + [Line2D([], [], ls="", marker="X", color="red", mec="k", ms=11, label=label)
                      for _, label in marks]
