"""What every kind of generated scene shares: sizes, rounding, the geometry
helpers (boxes, slabs with holes, keeping start and goal clear), the kind
and option descriptions, the scene file's content, the reference length and
the solvability test."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, NamedTuple

import numpy as np

from sarpath.scenario import Scene, rpy_to_matrix

Size = tuple[float, float, float]

RADIUS = 0.5
#: the planners' voxels in generated scenes (m)
RESOLUTION = 0.1
#: free space kept around start and goal beyond the vehicle radius (m)
CLEAR = 1.0
MIN_SIZE = (8.0, 8.0, 2.5)
#: the largest generated site: 5e7 planning voxels of RESOLUTION (the
#: suite's largest is 20 x 40 x 7 m, 5.6e6), so that making its scene and
#: its reference path stays a matter of seconds to a minute, not hours
MAX_VOLUME = 50_000.0
#: The thesis scenes' laser, so that every generated site can be flown
#: blind: the Hokuyo on a mount turned once a second about the forward axis
#: sees low debris and overhangs a rigid level one never sees; beams are
#: inserted up to 6 m (half of them go to the sky, see docs/scenes.md).
SENSOR = {"type": "hokuyo", "mount": {"spin": {"axis": [1.0, 0.0, 0.0], "rate_hz": 1.0}}}
MAPPING = {"max_range": 6.0}


def rounded(v: float, nd: int = 2) -> float:
    return float(round(float(v), nd)) + 0.0  # + 0.0 turns -0.0 into 0.0


def rounded_vec(v, nd: int = 2) -> list[float]:
    return [rounded(x, nd) for x in v]


def parse_size(text: str) -> Size:
    """``"40x20x6"`` -> ``(40.0, 20.0, 6.0)``; :class:`ValueError` with a clear message otherwise."""
    parts = str(text).lower().replace("*", "x").split("x")
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        vals = ()
    if len(vals) != 3 or not all(math.isfinite(v) and v > 0 for v in vals):
        raise ValueError(f"size must be three positive numbers X x Y x Z in metres, e.g. 40x20x6, got {text!r}")
    return vals  # type: ignore[return-value]


def check_size(size: Any, kind: str) -> Size:
    try:
        vals = tuple(float(v) for v in size)
    except (TypeError, ValueError):
        vals = ()
    if len(vals) != 3 or not all(math.isfinite(v) and v > 0 for v in vals):
        raise ValueError(f"size must be three positive numbers (x, y, z) in metres, got {size!r}")
    if any(v < m for v, m in zip(vals, MIN_SIZE)):
        raise ValueError(f"a {kind} site must be at least {MIN_SIZE[0]:g} x {MIN_SIZE[1]:g} x {MIN_SIZE[2]:g} m, "
                         f"got {vals[0]:g} x {vals[1]:g} x {vals[2]:g}")
    volume = vals[0] * vals[1] * vals[2]
    if volume > MAX_VOLUME:
        raise ValueError(f"size {vals[0]:g} x {vals[1]:g} x {vals[2]:g} m is {volume:,.0f} m^3, over the limit of "
                         f"{MAX_VOLUME:,.0f} m^3 for a generated site ({MAX_VOLUME / RESOLUTION ** 3:.0e} planning "
                         f"voxels of {RESOLUTION:g} m)")
    return vals  # type: ignore[return-value]


# --------------------------------------------------------------------------
# geometry helpers
# --------------------------------------------------------------------------


def box_distance(points: np.ndarray, o: dict) -> np.ndarray:
    """Exact distance from points (..., 3) to a (possibly rotated) solid box obstacle dict."""
    rot = rpy_to_matrix(o.get("rpy", (0.0, 0.0, 0.0)))
    local = (np.asarray(points, dtype=np.float64) - np.asarray(o["center"])) @ rot
    q = np.maximum(np.abs(local) - np.asarray(o["size"]) / 2.0, 0.0)
    return np.sqrt((q * q).sum(axis=-1))


def vertical_extent(size, rpy) -> float:
    """Half height of a rotated box (for resting it on the ground)."""
    rot = rpy_to_matrix(rpy)
    return float(np.abs(rot[2]) @ (np.asarray(size) / 2.0))


def layout(size, along_y: bool):
    """(start, goal) at the two ends of the travel axis, 1.5 m high (lower in low sites)."""
    x, y, z = size
    h = min(1.5, 0.5 + (z - 1.0) / 2.0)
    if along_y:
        return (x / 2.0, 2.0, h), (x / 2.0, y - 2.0, h)
    return (2.0, y / 2.0, h), (x - 2.0, y / 2.0, h)


def keep_clear(o: dict, points: np.ndarray, clear: float = CLEAR + RADIUS) -> bool:
    return bool(box_distance(points, o).min() >= clear)


def oriented_box(center, size, rpy) -> dict:
    """The oriented box obstacle: centre and size to the centimetre, angles
    to a tenth of a degree (as the files write them)."""
    return {"type": "oriented_box", "center": rounded_vec(center), "size": rounded_vec(size),
            "rpy": rounded_vec(rpy, 1)}


def first_clear(draw: Callable[[], dict], ends: np.ndarray, tries: int) -> list[dict]:
    """The first of at most ``tries`` obstacles ``draw()`` makes that keeps
    clear of start and goal, as a list of it (empty when none does)."""
    for _ in range(tries):
        o = draw()
        if keep_clear(o, ends):
            return [o]
    return []


def aligned_box(lo, hi) -> dict | None:
    """The axis-aligned box obstacle between corners ``lo`` and ``hi``, or
    None when it is empty along some axis."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    if np.all(hi - lo > 1e-6):
        return {"type": "box", "center": rounded_vec((lo + hi) / 2.0), "size": rounded_vec(hi - lo)}
    return None


def level_height(floor: float, ceiling: float) -> float:
    """Where start and goal fly between a floor and a ceiling: 1.5 m up, or
    half way in a low space."""
    return min(floor + 1.5, (floor + ceiling) / 2.0)


def slab(lo, hi, holes) -> list[dict]:
    """Axis-aligned boxes covering the horizontal slab between corners
    ``lo`` and ``hi`` but for the rectangular ``holes`` ``(x0, y0, x1, y1)``
    (stairwells, shafts, collapsed parts): the slab is cut along every hole
    edge and the pieces outside the holes merged into a few boxes."""
    from sarpath import _core

    holes = np.asarray(holes, dtype=np.float64).reshape(-1, 4)
    xs = np.unique(np.clip(np.concatenate([[lo[0], hi[0]], holes[:, [0, 2]].ravel()]), lo[0], hi[0]))
    ys = np.unique(np.clip(np.concatenate([[lo[1], hi[1]], holes[:, [1, 3]].ravel()]), lo[1], hi[1]))
    cx, cy = (xs[:-1] + xs[1:]) / 2.0, (ys[:-1] + ys[1:]) / 2.0
    in_hole = ((cx[:, None, None] > holes[:, 0]) & (cx[:, None, None] < holes[:, 2])
               & (cy[None, :, None] > holes[:, 1]) & (cy[None, :, None] < holes[:, 3])).any(axis=-1)
    i, j = np.nonzero(~in_hole)
    cells = np.ascontiguousarray(np.stack([i, j, np.zeros_like(i)], axis=1), dtype=np.int64)
    a, b = _core.merge_voxel_cells(cells)
    boxes = (aligned_box((xs[p[0]], ys[p[1]], lo[2]), (xs[q[0]], ys[q[1]], hi[2])) for p, q in zip(a, b))
    return [o for o in boxes if o is not None]


# --------------------------------------------------------------------------
# kinds and their options
# --------------------------------------------------------------------------


class Site(NamedTuple):
    """What a kind draws: obstacle dicts, start and goal."""

    obstacles: list[dict]
    start: tuple[float, float, float]
    goal: tuple[float, float, float]


def _number_text(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


@dataclass(frozen=True)
class Option:
    """One option of a kind: its name, default, what it means, and how a
    value (text from the command line, or a Python value) is read; ``read``
    raises :class:`ValueError` naming the option and the value."""

    name: str
    default: Any
    help: str
    #: (label such as "maze option corridor", raw value) -> value
    read: Callable[[str, Any], Any]
    #: the value as ``--option`` takes it back
    show: Callable[[Any], str] = _number_text


def metres(minimum: float = 0.0) -> Callable[[str, Any], float]:
    """Reader of a length in metres greater than ``minimum``."""

    def read(label: str, raw: Any) -> float:
        try:
            v = float(raw)
        except (TypeError, ValueError):
            v = math.nan
        if isinstance(raw, bool) or not math.isfinite(v):
            raise ValueError(f"{label} must be a number of metres, got {raw!r}")
        if v <= minimum:
            raise ValueError(f"{label} must be greater than {minimum:g} m, got {raw!r}")
        return v

    return read


def whole(minimum: int, maximum: int) -> Callable[[str, Any], int]:
    """Reader of a whole number from ``minimum`` to ``maximum``."""

    def read(label: str, raw: Any) -> int:
        try:
            v = int(raw) if isinstance(raw, (int, np.integer)) else int(str(raw).strip())
        except ValueError:
            v = None
        if v is None or isinstance(raw, bool):
            raise ValueError(f"{label} must be a whole number, got {raw!r}")
        if not minimum <= v <= maximum:
            raise ValueError(f"{label} must be from {minimum} to {maximum}, got {raw!r}")
        return v

    return read


@dataclass(frozen=True)
class Kind:
    """A kind of generated site: its default size, what its description
    says, its planner presets, its options and how a site is drawn from a
    random stream."""

    name: str
    size: Size
    what: str
    presets: dict
    #: (rng, size, options) -> Site
    draw: Callable[[np.random.Generator, Size, dict[str, Any]], Site]
    options: tuple[Option, ...] = ()
    #: (size, options read) -> the options the site is drawn with, checked
    #: against each other and the size (ValueError naming the option)
    fit: Callable[[Size, dict[str, Any]], dict[str, Any]] | None = None

    def read_options(self, given: dict[str, Any] | None, size: Size) -> dict[str, Any]:
        """Every option's value: the given ones read, the others default."""
        given = dict(given or {})
        known = {o.name: o for o in self.options}
        for key in given:
            if key not in known:
                if not known:
                    raise ValueError(f"kind {self.name} takes no options, got {key!r}")
                raise ValueError(f"unknown option {key!r} for kind {self.name} "
                                 f"(its options: {', '.join(known)})")
        values = {o.name: o.read(f"{self.name} option {o.name}", given[o.name]) if o.name in given else o.default
                  for o in self.options}
        return self.fit(size, values) if self.fit is not None else values

    def show_options(self, values: dict[str, Any]) -> str:
        """``key=value`` pairs as ``--option`` takes them back."""
        return " ".join(f"{o.name}={o.show(values[o.name])}" for o in self.options)


# --------------------------------------------------------------------------
# the scene file and its solvability
# --------------------------------------------------------------------------


def min_passage(radius: float = RADIUS, resolution: float = RESOLUTION) -> float:
    """The narrowest gap (m) between two walls that the planners' grid is
    sure to leave open: the grid marks a voxel whose centre is within the
    radius plus half a voxel diagonal of a wall, and a free voxel centre
    must fit between the two inflated walls wherever the lattice falls."""
    return 2.0 * (radius + resolution * math.sqrt(3.0) / 2.0) + resolution


def site_data(name: str, description: str, bounds_min, bounds_max, start, goal, obstacles: list[dict],
              presets: dict, *, radius: float = RADIUS, resolution: float = RESOLUTION,
              octomap: str | None = None, digits: int = 2) -> dict:
    """The scene file's content of a made site (every maker writes the same
    fields, the laser and the mapping settings of :data:`SENSOR`); start
    and goal rounded to ``digits`` decimals."""
    data = {
        "name": name,
        "description": description,
        "bounds": {"min": list(bounds_min), "max": list(bounds_max)},
        "vehicle": {"radius": radius},
        "start": rounded_vec(start, digits),
        "goal": rounded_vec(goal, digits),
        "goal_tolerance": 0.5,
        "grid": {"resolution": resolution},
        "obstacles": obstacles,
        "planners": presets,
        "sensor": SENSOR,
        "mapping": MAPPING,
    }
    if octomap is not None:
        data["map"] = {"octomap": octomap}
    return data


def with_reference(scene: Scene, ref=None) -> Scene:
    """The scene with its ``reference_length`` (0.01 m, as ``sarpath
    reference --write`` stores it), computed once here so that whoever flies
    the file need not (or taken from ``ref``, the scene's
    :class:`~sarpath.reference.ReferencePath`); :class:`SceneError` when
    the scene is unsolvable."""
    from sarpath.reference import reference_path

    ref = ref if ref is not None else reference_path(scene)
    return scene.replace(reference_length=round(ref.length, 2))


def voxel_connected(scene: Scene, resolution: float = 0.2) -> bool:
    """Whether the goal can be reached from the start on the obstacles
    inflated by the vehicle radius, rasterised at ``resolution`` (coarser
    than the scene's grid for speed; conservative, so a passage narrower than
    about a voxel beyond the vehicle's diameter counts as closed). The flood
    fill is the core's, as in :func:`sarpath.reference.check_solvable`."""
    from sarpath import _core
    from sarpath.sim import GroundTruth

    grid = _core.VoxelGrid.from_obstacles(GroundTruth.of(scene).obstacles, list(scene.bounds.min),
                                          list(scene.bounds.max), resolution, scene.vehicle.radius)
    ends = np.array([scene.start, scene.goal], dtype=np.float64)
    if not grid.points_free(ends).all():
        return False
    return _core.grid_connected(grid, list(scene.start), list(scene.goal))

