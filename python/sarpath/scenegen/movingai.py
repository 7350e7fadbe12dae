"""Scenes from the Moving AI Lab 3D voxel benchmark (Brewer & Sturtevant,
"Benchmarks for Pathfinding in 3D Voxel Space", SoCS 2018; data ODC-By).

A ``.3dmap`` lists the blocked voxels of a grid; each line of its
``.3dscen`` is a query: a start voxel, a goal voxel and the optimal cost
under the benchmark's movement model (26-connected, steps of 1, sqrt 2 and
sqrt 3, no corner cutting, outside the grid blocked), which is the model of
the planners' reference A* (:func:`sarpath._core.grid_astar`).

:func:`crop_scene` makes a scene of one query: the voxels of the box
around start and goal grown by a margin (clipped to the map), the blocked
ones merged into boxes, the flight volume that box. Why the scene
reproduces the benchmark's optimal cost:

* the planners' grid has the benchmark's voxels: its resolution is the
  voxel size and its lattice starts at the crop's corner;
* its occupied voxels are exactly the blocked ones: the grid marks a voxel
  whose centre lies within the vehicle radius plus half a voxel diagonal
  (0.87 voxel) of an obstacle, so a blocked voxel's box would mark its
  neighbours too (their centres are half a voxel away). Each merged box is
  therefore shrunk to its voxel centres grown by :data:`CORE` voxel, and
  the vehicle radius is :data:`RADIUS` voxel: a blocked centre is inside
  its box, a free centre at least 0.95 voxel from every box, beyond the
  0.92 voxel reach;
* the crop holds every optimal path. A voxel ``p`` on an optimal path of
  cost ``C`` has ``|s_a - p_a| + |p_a - g_a| <= C`` on each axis ``a`` (a
  path's cost is at least its number of steps, and a step changes a
  coordinate by one at most), so ``p`` lies at most ``(C - |s_a - g_a|) / 2``
  beyond the box of start and goal: that (rounded down) is the default
  margin, per axis. The moves' mixed voxels lie between two voxels of the
  path, inside the crop too. Outside the crop is blocked, as outside the
  map is in the benchmark, so the A* on the crop finds exactly ``C``.

A smaller ``margin`` may cut the optimal paths off: the crop's cost is
then larger.

The cores are for the true map: a laser hardly ever hits a 0.1-voxel cube,
and rays through a blocked voxel past its core mark it free, so a map built
in flight would not see the benchmark's walls. ``solid=True`` makes the crop
a laser sees: the blocked voxels as solid cubes, shut against each other,
set back :data:`SET_BACK` voxel on every axis from every free voxel, so that
a scan's hits (laser noise 0.01 m) land in a blocked voxel and never in the
free one beside it, even in a notch between two walls. Its grid has :data:`SOLID_CELLS`
cells per voxel on each axis: a free voxel between two walls keeps two free
cells across (the ring beside a wall is within the vehicle's reach, as on
the map built in flight, which inflates a hit cell by one ring). Its
reference is its own shortest path, not the benchmark's cost.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sarpath.scenario import Scene, SceneError, parse_scene
from sarpath.scenegen.common import site_data, with_reference

#: the boxes of the blocked voxels reach this far (in voxels) beyond their voxel centres
CORE = 0.05
#: the vehicle radius, in voxels (CORE + RADIUS + half a voxel diagonal < 1)
RADIUS = 0.05
#: how far (voxels, on every axis) a solid crop keeps from the free voxels:
#: beyond the laser noise, and within the reach of the grid's first ring of cells beside it
#: (half a cell + SET_BACK <= RADIUS + half a cell diagonal)
SET_BACK = 0.1
#: a solid crop's grid cells per voxel, on each axis
SOLID_CELLS = 4

_INT = r"[-+]?\d+"
_FLOAT = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def _row(*fields: str) -> str:
    return r"[ \t]*" + r"[ \t]+".join(fields) + r"[ \t]*\r?"


def _numbers(path: Path, body: str, first_line: int, row: str, what: str, n: int, dtype) -> np.ndarray:
    """The numbers of the lines of ``body`` (file lines from ``first_line``),
    each ``n`` of them matching ``row``; a line that does not is an error
    naming the file, its line number and its text. Blank lines are skipped."""
    bad = re.search(rf"^(?![ \t]*\r?$)(?!{row}$).*$", body, flags=re.MULTILINE)
    if bad is not None:
        line = first_line + body.count("\n", 0, bad.start())
        raise ValueError(f"{path.name} line {line}: expected {what}, got {bad.group(0).strip()!r}")
    return np.array(body.split(), dtype=dtype).reshape(-1, n)


def _text(path: Path, what: str) -> str:
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{what} not found: {path}")
    try:
        return path.read_text(encoding="ascii")
    except (OSError, UnicodeDecodeError) as e:
        raise ValueError(f"could not read {what} {path}: {e}") from None


def read_3dmap(path: str | Path) -> tuple[tuple[int, int, int], np.ndarray]:
    """(dims, blocked voxels (N,3) int64) of a ``.3dmap`` file."""
    path = Path(path)
    head, _, body = _text(path, "Moving AI map").partition("\n")
    if not re.fullmatch(r"voxel" + r"[ \t]+\d+" * 3 + r"[ \t]*\r?", head):
        raise ValueError(f"{path.name} line 1: expected 'voxel X Y Z', got {head.strip()!r}")
    dims = tuple(int(v) for v in head.split()[1:])
    blocked = _numbers(path, body, 2, _row(_INT, _INT, _INT), "a blocked voxel 'x y z'", 3, np.int64)
    outside = np.nonzero(np.any((blocked < 0) | (blocked >= np.asarray(dims)), axis=1))[0]
    if len(outside):
        line = 2 + _data_line(body, outside[0])
        raise ValueError(f"{path.name} line {line}: voxel {blocked[outside[0]].tolist()} is outside the map's "
                         f"{dims[0]} x {dims[1]} x {dims[2]} voxels")
    return dims, blocked  # type: ignore[return-value]


def read_3dscen(path: str | Path) -> tuple[str, np.ndarray]:
    """(map name, queries (N,8) float64: sx sy sz gx gy gz cost ratio) of a ``.3dscen`` file."""
    path = Path(path)
    version, _, rest = _text(path, "Moving AI scenario file").partition("\n")
    if version.split() != ["version", "1"]:
        raise ValueError(f"{path.name} line 1: expected 'version 1', got {version.strip()!r}")
    map_name, _, body = rest.partition("\n")
    row = _row(*[_INT] * 6, _FLOAT, _FLOAT)
    queries = _numbers(path, body, 3, row, "a query 'sx sy sz gx gy gz cost ratio'", 8, np.float64)
    return map_name.strip(), queries


def _data_line(body: str, k: int) -> int:
    """Offset from the first data line of the ``k``-th non-blank line."""
    lines = np.array(body.split("\n"))
    return int(np.flatnonzero(np.char.str_len(np.char.strip(lines)) > 0)[k])


def query_line(rows: np.ndarray, query: int, path: Path) -> np.ndarray:
    """Query number ``query`` (0 is the first, line 3 of the file)."""
    if isinstance(query, bool) or not isinstance(query, (int, np.integer)) or not 0 <= query < len(rows):
        raise ValueError(f"{path.name}: query {query!r} is out of range: the file has {len(rows):,} queries, "
                         f"0 to {len(rows) - 1}")
    return rows[query]


def auto_margin(start: np.ndarray, goal: np.ndarray, cost: float) -> np.ndarray:
    """Per axis, how far beyond the box of start and goal (voxels) an optimal
    path of ``cost`` can go (see the module docs)."""
    return np.floor((cost - np.abs(np.asarray(goal) - np.asarray(start))) / 2.0 + 1e-9).clip(0).astype(np.int64)


@dataclass(frozen=True)
class Crop:
    """A query's scene and what it reproduces."""

    scene: Scene
    #: the benchmark's optimal cost, in voxels
    optimal_cost: float
    #: the cost of the A* on the scene's grid, in voxels (equal to the
    #: optimal cost when the crop holds the optimal paths and is not solid)
    astar_cost: float
    #: crop corners, voxels (max exclusive)
    lo: tuple[int, int, int]
    hi: tuple[int, int, int]


def crop_scene(map_path: str | Path, scen_path: str | Path | None = None, query: int = 0,
               margin: int | None = None, voxel: float = 1.0, solid: bool = False) -> Crop:
    """The scene of line ``query`` of ``scen_path`` (default: the map's
    ``.3dscen`` beside it) on the map ``map_path``: see the module docs.
    ``margin`` (voxels, every axis) defaults to the one that holds every
    optimal path; ``voxel`` is the voxel size in metres; ``solid`` makes
    the crop a laser sees (module docs)."""
    map_path = Path(map_path)
    scen_path = Path(scen_path) if scen_path is not None else map_path.with_name(map_path.name + ".3dscen")
    if isinstance(voxel, bool) or not isinstance(voxel, (int, float)) or not math.isfinite(voxel) or voxel <= 0:
        raise ValueError(f"voxel must be a positive size in metres, got {voxel!r}")
    if margin is not None and (isinstance(margin, bool) or not isinstance(margin, (int, np.integer)) or margin < 0):
        raise ValueError(f"margin must be a whole number of voxels >= 0, got {margin!r}")
    if not isinstance(solid, bool):
        raise ValueError(f"solid must be true or false, got {solid!r}")
    dims, blocked = read_3dmap(map_path)
    name, rows = read_3dscen(scen_path)
    if name != map_path.name:
        raise ValueError(f"{scen_path.name} line 2: its queries are for the map {name!r}, not {map_path.name!r}")
    row = query_line(rows, query, scen_path)
    start, goal, cost = row[:3].astype(np.int64), row[3:6].astype(np.int64), float(row[6])
    for what, v in (("start", start), ("goal", goal)):
        if np.any(v < 0) or np.any(v >= np.asarray(dims)):
            raise ValueError(f"{scen_path.name} line {query + 3}: {what} voxel {v.tolist()} is outside the map's "
                             f"{dims[0]} x {dims[1]} x {dims[2]} voxels")
        if np.any(np.all(blocked == v, axis=1)):
            raise ValueError(f"{scen_path.name} line {query + 3}: {what} voxel {v.tolist()} is blocked in "
                             f"{map_path.name}")
    grow = auto_margin(start, goal, cost) if margin is None else np.full(3, int(margin))
    lo = np.maximum(np.minimum(start, goal) - grow, 0)
    hi = np.minimum(np.maximum(start, goal) + grow + 1, dims)
    inside = blocked[np.all((blocked >= lo) & (blocked < hi), axis=1)]
    obstacles = _solid_boxes(inside - lo, hi - lo, voxel, lo) if solid else _core_boxes(inside, voxel)
    label = re.sub(r"[^a-z0-9_-]+", "-", map_path.name.removesuffix(".3dmap").lower())
    made = (f"Moving AI 3D benchmark {map_path.name} (Brewer & Sturtevant, SoCS 2018), query {query}: voxel "
            f"{start.tolist()} to {goal.tolist()}, optimal cost {cost:.8g}; crop {lo.tolist()} to {hi.tolist()} "
            f"({'margin ' + str(margin) if margin is not None else 'margin holding every optimal path'}), "
            f"{voxel:g} m voxels, " + ("blocked voxels as solid boxes a laser sees" if solid else
                                        "blocked voxels as boxes"))
    data = site_data(f"{label}-q{query}" + ("-solid" if solid else ""), made, (lo * voxel).tolist(),
                     (hi * voxel).tolist(), (start + 0.5) * voxel, (goal + 0.5) * voxel, obstacles,
                     {"prm": {"n_samples": 400, "k_neighbours": 15}}, radius=RADIUS * voxel,
                     resolution=voxel / SOLID_CELLS if solid else voxel, digits=4)
    scene = parse_scene(data, label=scen_path.name)
    from sarpath.reference import reference_path

    try:
        ref = reference_path(scene)
    except SceneError as e:
        if margin is None:
            raise
        raise SceneError(f"{e}: the crop with margin {margin} cuts every path off; use a larger margin or the "
                         "default") from None
    return Crop(with_reference(scene, ref), cost, ref.astar_length / voxel, tuple(lo.tolist()), tuple(hi.tolist()))


def _core_boxes(blocked: np.ndarray, voxel: float) -> list[dict]:
    """The blocked voxels merged into boxes, each shrunk to its voxel centres
    grown by :data:`CORE` voxel."""
    from sarpath import _core

    if len(blocked) == 0:
        return []
    a, b = _core.merge_voxel_cells(np.ascontiguousarray(blocked, dtype=np.int64))
    return _boxes((a + 0.5 - CORE) * voxel, (b - 0.5 + CORE) * voxel)


def _solid_boxes(blocked: np.ndarray, dims: np.ndarray, voxel: float, offset: np.ndarray) -> list[dict]:
    """The blocked voxels (crop indices in a crop of ``dims`` voxels,
    outside it blocked, as in the benchmark) as solid boxes that keep
    :data:`SET_BACK` voxel (on every axis) from every free voxel, merged, in
    metres of the map (``offset`` is the crop's corner voxel).

    Each voxel is split into three slabs per axis: a set-back band at
    either side and the middle. A piece of a blocked voxel is solid when
    every voxel it touches is blocked: on each axis the voxel itself, and
    the neighbour on that side for a band."""
    from sarpath import _core

    if len(blocked) == 0:
        return []
    dims = tuple(int(d) for d in dims)
    padded = np.ones(tuple(d + 2 for d in dims), dtype=bool)  # [x, y, z], outside blocked
    padded[tuple(slice(1, d + 1) for d in dims)] = False
    padded[tuple((blocked + 1).T)] = True

    def shifted(o) -> np.ndarray:
        return padded[tuple(slice(1 + o[a], 1 + o[a] + dims[a]) for a in range(3))]

    touched = ((-1, 0), (0,), (0, 1))  # per slab: the neighbours it touches along its axis
    solid = np.zeros(dims + (3, 3, 3), dtype=bool)  # [x, y, z, slab x, slab y, slab z]
    for i, j, k in np.ndindex(3, 3, 3):
        piece = np.ones(dims, dtype=bool)
        for o in [(a, b, c) for a in touched[i] for b in touched[j] for c in touched[k]]:
            piece &= shifted(o)
        solid[..., i, j, k] = piece
    cells = np.argwhere(solid)
    fine = cells[:, :3] * 3 + cells[:, 3:]
    a, b = _core.merge_voxel_cells(np.ascontiguousarray(fine, dtype=np.int64))
    edge = np.array([0.0, SET_BACK, 1.0 - SET_BACK])

    def metres(r: np.ndarray) -> np.ndarray:
        return (offset + r // 3 + edge[r % 3]) * voxel

    return _boxes(metres(a), metres(b))


def _boxes(lo: np.ndarray, hi: np.ndarray) -> list[dict]:
    """Scene-file boxes from their corners (metres, one row per box)."""
    centers = np.round((lo + hi) / 2.0, 4).tolist()
    sizes = np.round(hi - lo, 4).tolist()
    return [{"type": "box", "center": c, "size": s} for c, s in zip(centers, sizes)]
