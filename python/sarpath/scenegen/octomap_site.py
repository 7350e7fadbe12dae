"""Scenes over real OctoMap files (``map: {octomap: ...}``, as the built-in
``fr079`` is), their start and goal picked automatically.

The obstacles are the map's occupied leaves (:mod:`sarpath.octomap_scene`);
start and goal are drawn from ``numpy.random.default_rng(seed)`` among
voxels of the planners' inflated grid that are

* free in the grid with all six neighbours (clear of occupied space by the
  vehicle radius, with a voxel to spare for the file's rounding), and
* *known* free: inside a free leaf of the tree. The ground truth takes
  unknown space as free, but a site's ends should be where the sensor saw
  free space, not outside the walls it scanned;

and the pair is

* far apart: at least :data:`FAR` of the span of those voxels,
* out of each other's sight: the straight line between them, and four
  lines beside it a vehicle radius away, hit an occupied leaf (rays cast
  against the map's boxes), so the laser does not see the goal from the
  start and the flight cannot be a straight line,
* in the same connected part of the grid's free space (the core's flood
  fill, the reference path's model).

A start is drawn and the goal is the farthest candidate in its connected
part that passes; when none does, the next start is drawn in another part,
for a few parts.

The default flight volume is the box of the map's known free space, a
vehicle radius inside (:func:`known_box`).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from sarpath import _core
from sarpath.mapping import ground_truth_grid
from sarpath.octomap_scene import load_octomap_boxes
from sarpath.scenario import DATA_PREFIX, Scene, SceneError, data_root, parse_scene
from sarpath.scenegen.common import site_data, with_reference
from sarpath.sim import GroundTruth

#: start and goal are at least this fraction of the span of the candidate voxels apart
FAR = 0.4
#: candidate voxels whose known state is asked of the tree
CANDIDATES = 20_000
#: points of a lattice over the map whose known state sets the default flight volume
PROBES = 200_000
#: connected parts of the free space tried (a flood fill each), from random starts
PARTS = 8
RADIUS = 0.3


def parse_bounds(text: str) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """``"x0,y0,z0,x1,y1,z1"`` -> ((x0, y0, z0), (x1, y1, z1)); ValueError otherwise."""
    try:
        v = [float(p) for p in str(text).split(",")]
    except ValueError:
        v = []
    if len(v) != 6 or not all(math.isfinite(x) for x in v) or not all(v[i + 3] > v[i] for i in range(3)):
        raise ValueError(f"bounds must be six numbers x0,y0,z0,x1,y1,z1 (metres) with x1 > x0, y1 > y0 and "
                         f"z1 > z0, got {text!r}")
    return (v[0], v[1], v[2]), (v[3], v[4], v[5])


def map_reference(path: Path) -> str:
    """How a scene file names the map: ``data:...`` under the data root, else the absolute path."""
    path = Path(path).resolve()
    try:
        return DATA_PREFIX + path.relative_to(data_root().resolve()).as_posix()
    except ValueError:
        return path.as_posix()


def read_tree(path: Path):
    """The OctoMap tree of the file, read by the library: asked whether
    points lie in free leaves (``getLabels``: -1 unknown, 0 free, 1
    occupied). :mod:`sarpath.octomap_scene` reads only the occupied leaves,
    so the file is read here once more, without a walk over its leaves."""
    import octomap  # the octomap-python binding of the OctoMap library

    tree = octomap.OcTree(0.1)
    if not tree.readBinary(str(path).encode()):
        raise ValueError(f"could not read OctoMap file {path}")
    return tree


def known_free(tree, points: np.ndarray) -> np.ndarray:
    """Whether each point (N, 3) lies in a free leaf of ``tree``."""
    return tree.getLabels(np.ascontiguousarray(points, dtype=np.float64)) == 0


def known_box(tree, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """The box around the known free space of the tree within lo..hi
    (free leaves at :data:`PROBES` lattice points). The ground truth takes
    unknown space as free: over the map's whole extent paths would run
    outside the scanned walls or under the floor; a vehicle radius inside
    this box they neither dip through the gaps of a scanned floor nor lean
    out of the building."""
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    step = (np.prod(hi - lo) / PROBES) ** (1 / 3)
    axes = [np.arange(a + step / 2, b, step) for a, b in zip(lo, hi)]
    points = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    free = points[known_free(tree, points)]
    if not len(free):
        return lo, hi
    return np.maximum(free.min(axis=0) - step / 2, lo), np.minimum(free.max(axis=0) + step / 2, hi)


def _inner_free(grid: _core.VoxelGrid, rng: np.random.Generator, most: int) -> np.ndarray:
    """Indices (N, 3) x, y, z of the free voxels whose six neighbours are
    free too, `most` of them drawn by `rng` where there are more. They are
    drawn by flat index: on a large map (fr_campus at 0.2 m, 1.6e8 voxels)
    three coordinates of every free voxel would be gigabytes."""
    free = grid.occupancy() == 0  # [z, y, x]
    inner = free[1:-1, 1:-1, 1:-1].copy()
    for axis in range(3):
        for step in (0, 2):
            inner &= free[tuple(slice(step, step + n) if a == axis else slice(1, 1 + n)
                                for a, n in enumerate(inner.shape))]
    del free
    flat = np.flatnonzero(inner)
    if len(flat) > most:
        flat = flat[np.sort(rng.choice(len(flat), most, replace=False))]
    z, y, x = np.unravel_index(flat, inner.shape)
    return np.stack([x, y, z], axis=1) + 1


def octomap_site(path: str | Path, bounds=None, seed: int = 0, radius: float = RADIUS,
                 resolution: float | None = None) -> Scene:
    """A scene over the OctoMap file at ``path``: the flight volume
    ``bounds`` ((x0, y0, z0), (x1, y1, z1); default the box of the map's
    known free space, :func:`known_box`), start
    and goal picked from ``seed`` (see the module docs), the grid at
    ``resolution`` (default the map's), its reference length computed.
    :class:`SceneError` when no pair qualifies."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"OctoMap file not found: {path}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    for name, v in (("radius", radius), ("resolution", resolution)):
        if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive number of metres, got {v!r}")
    boxes = load_octomap_boxes(path)
    tree = read_tree(path)
    if bounds is None:
        lo, hi = known_box(tree, boxes.metric_min, boxes.metric_max)
        lo, hi = np.ceil((lo + radius) * 100) / 100, np.floor((hi - radius) * 100) / 100  # to the cm, inwards
    else:
        lo, hi = np.asarray(bounds[0], dtype=np.float64), np.asarray(bounds[1], dtype=np.float64)
    res = float(resolution if resolution is not None else boxes.resolution)
    label = re.sub(r"[^a-z0-9_-]+", "-", path.stem.lower())
    middle = (lo + hi) / 2
    data = site_data(f"{label}-{seed}", "", lo.tolist(), hi.tolist(), middle, middle, [],
                     {"prm": {"n_samples": 1000, "k_neighbours": 15}}, radius=radius, resolution=res,
                     octomap=map_reference(path), digits=3)
    where = f"{path.name} within {np.round(lo, 3).tolist()} to {np.round(hi, 3).tolist()}"
    draft = parse_scene(data, label=path.name)
    truth = GroundTruth.of(draft)
    grid = ground_truth_grid(truth)
    rng = np.random.default_rng(int(seed))
    cells = _inner_free(grid, rng, CANDIDATES)
    points = np.asarray(grid.origin) + (cells + 0.5) * res
    points = points[known_free(tree, points)] if len(points) else points
    if len(points) < 2:
        raise SceneError(f"{where}: no known free space (free leaves clear of occupied space by the vehicle "
                         f"radius {radius:g} m on the {res:g} m grid)")
    start, goal = _pick(rng, points, grid, _core.RayScene(truth.obstacles), radius, where)
    d = float(np.linalg.norm(goal - start))
    data["start"], data["goal"] = np.round(start, 3).tolist(), np.round(goal, 3).tolist()
    data["description"] = (f"Real OctoMap {path.name} ({boxes.resolution:g} m leaves): start and goal drawn with "
                           f"seed {seed} from its known free space, {d:.1f} m apart, out of each other's sight")
    scene = parse_scene(data, label=path.name)
    return with_reference(scene, _reference(scene, truth, grid))


def _pick(rng: np.random.Generator, points: np.ndarray, grid: _core.VoxelGrid, rays: _core.RayScene,
          radius: float, where: str) -> tuple[np.ndarray, np.ndarray]:
    far = FAR * float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    x, y, z = np.floor((points - np.asarray(grid.origin)) / grid.resolution).astype(np.int64).T
    seen = np.zeros(len(points), dtype=bool)  # in a connected part already tried
    parts = 0
    for s in rng.permutation(len(points)):
        if seen[s]:
            continue
        if parts == PARTS:
            break
        parts += 1
        start = points[s]
        joined = _core.grid_component(grid, start.tolist())[z, y, x] == 1
        seen |= joined
        dist = np.linalg.norm(points - start, axis=1)
        goals = np.flatnonzero(joined & (dist >= far))
        goals = goals[np.argsort(-dist[goals], kind="stable")]
        hidden = goals[_hidden(rays, start, points[goals], radius)] if len(goals) else goals
        if len(hidden):
            return start, points[hidden[0]]
    raise SceneError(f"{where}: found no start and goal in known free space at least {far:.1f} m apart, out of "
                     f"each other's sight and joined through free space ({parts} connected "
                     f"part{'s' if parts != 1 else ''} tried); try another seed or other bounds")


def _hidden(rays: _core.RayScene, start: np.ndarray, goals: np.ndarray, width: float) -> np.ndarray:
    """Whether each goal is out of sight of the start: the ray between them,
    and four beside it ``width`` (the vehicle radius) away, above, below and
    to both sides, all hit an occupied leaf before the far end: no point of
    the vehicle sees the goal, and a lamp or a door edge that only grazes
    the line is no wall between them."""
    gap = goals - start
    dist = np.linalg.norm(gap, axis=1)
    d = gap / dist[:, None]
    side = np.cross(d, np.where(np.abs(d[:, 2:3]) > 0.9, [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]))
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    up = np.cross(d, side)
    hidden = np.ones(len(goals), dtype=bool)
    for offset in (0.0 * side, width * side, -width * side, width * up, -width * up):
        origins = np.ascontiguousarray(start + offset)
        hidden &= rays.cast(origins, np.ascontiguousarray(d), float(dist.max())) < dist
    return hidden


def _reference(scene: Scene, truth: GroundTruth, grid: _core.VoxelGrid):
    """The reference path on the grid already built for the picking (the
    obstacles and the flight volume are the draft's)."""
    from sarpath.reference import reference_path

    return reference_path(scene, GroundTruth(scene, truth.obstacles, truth.checker), grid)
