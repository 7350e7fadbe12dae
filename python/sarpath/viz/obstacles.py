"""A scene's obstacles in a 2D panel, drawn so that they read.

A panel shows only what lies within its reach along the line of sight: the
flight volume widened by the vehicle radius, so floors, roofs and walls the
vehicle can never touch do not hide the rest. Obstacles are filled as one
translucent shape (overlaps not darker, so a wall behind a wall does not
turn black) and outlined one by one; an obstacle whose outline covers the
whole flight volume (a wall the view looks straight through) is left out,
as it would only grey everything. Floor slabs that span most of the site
cut it into storeys, each drawn as a top view of its own with its slabs
faint, their openings clear. An OctoMap's occupied voxels are shaded by how
much of them lies along the line of sight, like an X-ray.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from sarpath.viz.common import OBSTACLE_EDGE, OBSTACLE_FACE, SLAB_FACE, bounds, convex_hull_2d

if TYPE_CHECKING:  # pragma: no cover
    from sarpath.octomap_scene import OctomapBoxes
    from sarpath.scenario import Scene

#: m: a box no thicker than this may be a floor slab
_SLAB_THICKNESS = 0.6
#: slabs within this height of each other are one floor (m)
_SLAB_LEVEL = 0.3
#: share of the site's footprint a floor's slabs cover, at least
_SLAB_SHARE = 0.4
#: m of voxels along the line of sight that shade a pixel to 63 % (Beer-Lambert)
_VOXEL_DEPTH = 0.5


@dataclass(frozen=True)
class Solids:
    """The scene's obstacles as the figures draw them: its boxes' corners
    (B, 8, 3), its meshes' triangles (each (F, 3, 3)) and, for a scene over
    an OctoMap, the map's occupied voxels merged into boxes."""

    corners: np.ndarray
    triangles: tuple[np.ndarray, ...]
    voxels: "OctomapBoxes | None"


def solids(scene: "Scene") -> Solids:
    from sarpath.octomap_scene import load_octomap_boxes

    geo = scene.obstacle_geometry()
    corners = geo.box_corners() if geo.n_boxes else np.zeros((0, 8, 3))
    triangles = tuple(v[t.astype(np.intp)] for v, t in zip(geo.mesh_vertices, geo.mesh_triangles))
    path = scene.octomap_path()
    return Solids(corners, triangles, load_octomap_boxes(path) if path is not None else None)


@dataclass(frozen=True)
class Panel:
    """A 2D view: world coordinate ``h`` to the right, ``v`` up (down when
    ``flip``), seen along the third; obstacles overlapping ``reach`` along
    the line of sight are drawn, path points within ``keep`` bold, the boxes
    ``slabs`` as the floor and ceiling of a storey."""

    h: int
    v: int
    reach: tuple[float, float]
    title: str
    keep: tuple[float, float] = (-math.inf, math.inf)
    slabs: tuple[int, ...] = ()
    flip: bool = False

    @property
    def depth(self) -> int:
        return 3 - self.h - self.v


def floors(scene: "Scene", corners: np.ndarray) -> list[np.ndarray]:
    """The floor slabs inside the flight volume, lowest first: per floor the
    indices of its boxes (thin, level, together covering most of the site)."""
    lo, hi = bounds(scene)
    z0, z1 = corners[:, :, 2].min(axis=1), corners[:, :, 2].max(axis=1)
    mid = (z0 + z1) / 2
    candidates = np.flatnonzero((z1 - z0 <= _SLAB_THICKNESS) & (mid > lo[2]) & (mid < hi[2]))
    levels: list[list[int]] = []
    for i in candidates[np.argsort(mid[candidates], kind="stable")]:
        if levels and mid[i] - mid[levels[-1][-1]] <= _SLAB_LEVEL:
            levels[-1].append(int(i))
        else:
            levels.append([int(i)])

    def covered(i: int) -> float:
        a = np.clip(corners[i, :, :2].min(axis=0), lo[:2], hi[:2])
        b = np.clip(corners[i, :, :2].max(axis=0), lo[:2], hi[:2])
        return float(np.prod(b - a))

    footprint = float(np.prod((hi - lo)[:2]))
    return [np.array(k) for k in levels if sum(covered(i) for i in k) >= _SLAB_SHARE * footprint]


def top_views(scene: "Scene", corners: np.ndarray, h: int, v: int, flip: bool) -> list[Panel]:
    """One top view per storey, the highest first; a single one when no
    floor slab divides the site."""
    lo, hi = bounds(scene)
    r = scene.vehicle.radius
    found = floors(scene, corners)
    z = corners[:, :, 2]
    under = [lo[2] - r] + [float(z[k].max()) for k in found]  # each storey's floor, top of its slab
    over = [float(z[k].min()) for k in found] + [hi[2] + r]
    split = [-math.inf] + [float(z[k].mean()) for k in found] + [math.inf]
    slabs = [()] + [tuple(int(i) for i in k) for k in found] + [()]
    name = "top view (y to the right, x down)" if flip else "top view (x-y)"
    panels = []
    for s in range(len(found) + 1):
        title = name if not found else f"storey {s + 1} of {len(found) + 1}, z {under[s]:.1f} to {over[s]:.1f} m: {name}"
        panels.append(Panel(h, v, (under[s], over[s]), title, (split[s], split[s + 1]), slabs[s] + slabs[s + 1], flip))
    return panels[::-1]


def _covers(poly: np.ndarray, rect: np.ndarray) -> bool:
    """Whether the convex counter-clockwise polygon holds every corner of `rect` (2, 2)."""
    if len(poly) < 3:
        return False
    corners = np.array([[x, y] for x in rect[:, 0] for y in rect[:, 1]])
    edges = np.roll(poly, -1, axis=0) - poly
    rel = corners[:, None, :] - poly[None, :, :]
    cross = edges[None, :, 0] * rel[..., 1] - edges[None, :, 1] * rel[..., 0]
    return bool((cross >= -1e-9).all())


def _union(ax, polys: list[np.ndarray], colour: str, alpha: float) -> None:
    """The polygons (counter-clockwise) filled as one shape: by the non-zero
    rule their overlaps are filled once, at the same shade."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    if not polys:
        return
    verts = np.concatenate([np.vstack([p, p[:1]]) for p in polys])
    codes = np.concatenate([[MplPath.MOVETO] + [MplPath.LINETO] * (len(p) - 1) + [MplPath.CLOSEPOLY] for p in polys])
    ax.add_patch(PathPatch(MplPath(verts, codes), fc=colour, ec="none", alpha=alpha, zorder=2))


def _within(values: np.ndarray, reach: tuple[float, float]) -> np.ndarray:
    return (values.max(axis=1) > reach[0]) & (values.min(axis=1) < reach[1])


def draw_solids(ax, scene: "Scene", solid: Solids, panel: Panel, view_lo: np.ndarray, view_hi: np.ndarray) -> None:
    """The obstacles within the panel's reach, translucent and outlined."""
    from matplotlib.collections import PolyCollection

    lo, hi = bounds(scene)
    h, v, d = panel.h, panel.v, panel.depth
    volume = np.array([[lo[h], lo[v]], [hi[h], hi[v]]])
    c = solid.corners
    slab = np.zeros(len(c), dtype=bool)
    slab[list(panel.slabs)] = True
    shown = np.flatnonzero(_within(c[:, :, d], panel.reach) & ~slab) if len(c) else []
    hulls = [convex_hull_2d(c[i][:, [h, v]]) for i in shown]
    hulls = [p for p in hulls if len(p) >= 3 and not _covers(p, volume)]
    facets = []
    for tris in solid.triangles:
        flat = tris[_within(tris[:, :, d], panel.reach)][:, :, [h, v]]
        e1, e2 = flat[:, 1] - flat[:, 0], flat[:, 2] - flat[:, 0]
        area = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        flat[area < 0] = flat[area < 0][:, ::-1]  # counter-clockwise, for the non-zero fill
        facets += list(flat[np.abs(area) > 1e-12])
    _union(ax, hulls + facets, OBSTACLE_FACE, 0.3)
    if hulls:
        ax.add_collection(PolyCollection(hulls, facecolors="none", edgecolors=OBSTACLE_EDGE, linewidths=0.6, zorder=2))
    if facets:
        ax.add_collection(PolyCollection(facets, facecolors="none", edgecolors=OBSTACLE_EDGE, linewidths=0.15,
                                         alpha=0.5, zorder=2))
    _union(ax, [convex_hull_2d(c[i][:, [h, v]]) for i in panel.slabs], SLAB_FACE, 0.15)
    if solid.voxels is not None:
        _draw_voxels(ax, solid.voxels, panel, view_lo, view_hi)


def _draw_voxels(ax, voxels: "OctomapBoxes", panel: Panel, view_lo: np.ndarray, view_hi: np.ndarray) -> None:
    """Each pixel (one voxel wide) shaded by the length of occupied voxels
    within reach along its line of sight, summed exactly from the merged
    boxes by adding each box at its corners and integrating."""
    h, v, d = panel.h, panel.v, panel.depth
    res = voxels.resolution
    weight = np.clip(voxels.maxs[:, d], *panel.reach) - np.clip(voxels.mins[:, d], *panel.reach)
    n = np.ceil((view_hi[[h, v]] - view_lo[[h, v]]) / res).astype(int)

    def cell(x: np.ndarray, axis: int, k: int) -> np.ndarray:
        return np.clip(np.round((x - view_lo[axis]) / res).astype(int), 0, n[k])

    i0, i1 = cell(voxels.mins[:, h], h, 0), cell(voxels.maxs[:, h], h, 0)
    j0, j1 = cell(voxels.mins[:, v], v, 1), cell(voxels.maxs[:, v], v, 1)
    acc = np.zeros((n[1] + 1, n[0] + 1))
    for jj, ii, sign in ((j0, i0, 1), (j0, i1, -1), (j1, i0, -1), (j1, i1, 1)):
        np.add.at(acc, (jj, ii), sign * weight)
    depth = acc.cumsum(axis=0).cumsum(axis=1)[: n[1], : n[0]]
    image = np.zeros((*depth.shape, 4))
    image[..., :3] = 0.15
    image[..., 3] = 0.9 * (1.0 - np.exp(-np.maximum(depth, 0.0) / _VOXEL_DEPTH))
    extent = (view_lo[h], view_lo[h] + n[0] * res, view_lo[v], view_lo[v] + n[1] * res)
    ax.imshow(image, origin="lower", extent=extent, interpolation="nearest", zorder=2)
