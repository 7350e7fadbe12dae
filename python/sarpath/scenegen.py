"""Random scene generator: forests, rubble fields and rooms.

Typical use::

    from sarpath.scenegen import generate
    scene = generate("forest", seed=3)                 # default size per kind
    scene = generate("rooms", seed=1, size=(24, 36, 4))
    scene.dump("rooms-1.yaml")

or on the command line ``sarpath scene new --kind rubble --seed 7 -o rubble.yaml``.

Every scene is drawn from ``numpy.random.default_rng(seed)``: the same kind,
seed and size give the same scene (and, through :meth:`Scene.dump`, the same
file byte for byte).  The direction of travel is along the longer horizontal
side (``+y`` when the two are equal), like the thesis' scenes: the start lies
near one end, the goal near the other, both in free space.

A drawn scene is kept only if the goal can be reached from the start by the
vehicle (:func:`sarpath.reference.check_solvable`).
When a draw is not solvable the generator keeps drawing from the same random
stream, at most ``max_tries`` times, then raises :class:`SceneError`.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Literal

import numpy as np

from sarpath.reference import check_solvable
from sarpath.scenario import Scene, SceneError, parse_scene, rpy_to_matrix

__all__ = ["KINDS", "DEFAULT_SIZES", "generate", "parse_size", "voxel_connected"]

Kind = Literal["forest", "rubble", "rooms"]

#: default (x, y, z) extent of the site in metres, per kind
DEFAULT_SIZES: dict[str, tuple[float, float, float]] = {
    "forest": (20.0, 40.0, 6.0),
    "rubble": (20.0, 30.0, 5.0),
    "rooms": (18.0, 30.0, 4.0),
}
KINDS = tuple(DEFAULT_SIZES)

RADIUS = 0.5
#: free space kept around start and goal beyond the vehicle radius (m)
CLEAR = 1.0
#: planner presets written into generated scenes
PRESETS = {
    "forest": {"prm": {"n_samples": 300, "k_neighbours": 15}},
    "rubble": {"prm": {"n_samples": 300, "k_neighbours": 15}},
    "rooms": {"prm": {"n_samples": 400, "k_neighbours": 15}},
}
MIN_SIZE = (8.0, 8.0, 2.5)


def _r(v: float, nd: int = 2) -> float:
    return float(round(float(v), nd)) + 0.0  # + 0.0 turns -0.0 into 0.0


def _rv(v, nd: int = 2) -> list[float]:
    return [_r(x, nd) for x in v]


def parse_size(text: str) -> tuple[float, float, float]:
    """``"40x20x6"`` -> ``(40.0, 20.0, 6.0)``; :class:`ValueError` with a clear message otherwise."""
    parts = str(text).lower().replace("*", "x").split("x")
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        vals = ()
    if len(vals) != 3 or not all(math.isfinite(v) and v > 0 for v in vals):
        raise ValueError(f"size must be three positive numbers X x Y x Z in metres, e.g. 40x20x6, got {text!r}")
    return vals  # type: ignore[return-value]


def _check_size(size: Any, kind: str) -> tuple[float, float, float]:
    try:
        vals = tuple(float(v) for v in size)
    except (TypeError, ValueError):
        vals = ()
    if len(vals) != 3 or not all(math.isfinite(v) and v > 0 for v in vals):
        raise ValueError(f"size must be three positive numbers (x, y, z) in metres, got {size!r}")
    if any(v < m for v, m in zip(vals, MIN_SIZE)):
        raise ValueError(f"a {kind} site must be at least {MIN_SIZE[0]:g} x {MIN_SIZE[1]:g} x {MIN_SIZE[2]:g} m, "
                         f"got {vals[0]:g} x {vals[1]:g} x {vals[2]:g}")
    return vals  # type: ignore[return-value]


# --------------------------------------------------------------------------
# geometry helpers (no compiled core needed)
# --------------------------------------------------------------------------


def _box_distance(points: np.ndarray, o: dict) -> np.ndarray:
    """Exact distance from points (..., 3) to a (possibly rotated) solid box obstacle dict."""
    rot = rpy_to_matrix(o.get("rpy", (0.0, 0.0, 0.0)))
    local = (np.asarray(points, dtype=np.float64) - np.asarray(o["center"])) @ rot
    q = np.maximum(np.abs(local) - np.asarray(o["size"]) / 2.0, 0.0)
    return np.sqrt((q * q).sum(axis=-1))


def _vertical_extent(size, rpy) -> float:
    """Half height of a rotated box (for resting it on the ground)."""
    rot = rpy_to_matrix(rpy)
    return float(np.abs(rot[2]) @ (np.asarray(size) / 2.0))


def _layout(size, along_y: bool):
    """(start, goal) at the two ends of the travel axis, 1.5 m high (lower in low sites)."""
    x, y, z = size
    h = min(1.5, 0.5 + (z - 1.0) / 2.0)
    if along_y:
        return (x / 2.0, 2.0, h), (x / 2.0, y - 2.0, h)
    return (2.0, y / 2.0, h), (x - 2.0, y / 2.0, h)


def _keep_clear(o: dict, points: np.ndarray, clear: float = CLEAR + RADIUS) -> bool:
    return bool(_box_distance(points, o).min() >= clear)


# --------------------------------------------------------------------------
# the three kinds
# --------------------------------------------------------------------------


def _forest(rng: np.random.Generator, size, ends: np.ndarray) -> list[dict]:
    X, Y, Z = size
    area = X * Y
    n_trunks = int(rng.integers(int(area / 16), int(area / 10) + 1))
    n_fallen = int(rng.integers(2, max(3, int(area / 80)) + 1))
    out: list[dict] = []
    tries = 0
    while len(out) < n_trunks and tries < 50 * n_trunks:
        tries += 1
        d = float(rng.uniform(0.3, 0.7))
        c = (rng.uniform(0.0, X), rng.uniform(0.0, Y))
        tilt = rng.uniform(-4.0, 4.0, size=2)
        h = Z + 1.0  # trunks reach above the flight volume
        o = {"type": "oriented_box", "center": _rv((c[0], c[1], h / 2.0)), "size": _rv((d, d, h)),
             "rpy": _rv((tilt[0], tilt[1], rng.uniform(0.0, 90.0)), 1)}
        # trunk axes at least 2 m from the other trunks' surfaces: gaps of about 1.5 m or more
        if _keep_clear(o, ends) and all(_box_distance(np.array(t["center"][:2] + [o["center"][2]]), o) > 2.0
                                        for t in out):
            out.append(o)
    for _ in range(n_fallen):
        for _try in range(50):
            length = float(rng.uniform(3.0, 8.0))
            d = float(rng.uniform(0.4, 0.7))
            rpy = (0.0, float(rng.uniform(-12.0, 12.0)), float(rng.uniform(0.0, 180.0)))
            zc = _vertical_extent((length, d, d), rpy) + float(rng.uniform(0.0, 0.3))
            o = {"type": "oriented_box", "center": _rv((rng.uniform(0, X), rng.uniform(0, Y), zc)),
                 "size": _rv((length, d, d)), "rpy": _rv(rpy, 1)}
            if _keep_clear(o, ends):
                out.append(o)
                break
    return out


def _rubble(rng: np.random.Generator, size, ends: np.ndarray) -> list[dict]:
    X, Y, Z = size
    area = X * Y
    n_heaps = int(rng.integers(max(3, int(area / 90)), max(4, int(area / 50)) + 1))
    out: list[dict] = []
    for _ in range(n_heaps):
        hc = np.array([rng.uniform(0, X), rng.uniform(0, Y)])
        spread = float(rng.uniform(1.0, 2.5))
        level = 0.0
        for _piece in range(int(rng.integers(3, 8))):
            slab = rng.uniform() < 0.5
            if slab:
                s = (rng.uniform(1.0, 4.0), rng.uniform(1.0, 3.0), rng.uniform(0.15, 0.4))
                rpy = (rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(0, 180))
            else:
                s = (rng.uniform(0.4, 1.8), rng.uniform(0.4, 1.8), rng.uniform(0.4, 1.5))
                rpy = (rng.uniform(-15, 15), rng.uniform(-15, 15), rng.uniform(0, 180))
            half = _vertical_extent(s, rpy)
            xy = hc + rng.normal(0.0, spread, size=2)
            zc = min(level, Z - 1.5 - half) + half
            o = {"type": "oriented_box", "center": _rv((xy[0], xy[1], zc)), "size": _rv(s), "rpy": _rv(rpy, 1)}
            if _keep_clear(o, ends):
                out.append(o)
                level += 0.5 * rng.uniform(0.2, 1.0) * 2 * half  # pile up a little
    # a few standing wall fragments
    for _ in range(int(rng.integers(1, 4))):
        for _try in range(30):
            s = (rng.uniform(2.0, 6.0), 0.3, rng.uniform(1.5, Z + 0.5))
            rpy = (0.0, rng.uniform(-8, 8), rng.uniform(0, 180))
            o = {"type": "oriented_box",
                 "center": _rv((rng.uniform(0, X), rng.uniform(0, Y), _vertical_extent(s, rpy))),
                 "size": _rv(s), "rpy": _rv(rpy, 1)}
            if _keep_clear(o, ends):
                out.append(o)
                break
    return out


def _rooms(rng: np.random.Generator, size, along_y: bool):
    X, Y, Z = size
    H, T = Z + 1.0, 0.2      # walls reach above the volume
    nx = max(1, int(round(X / float(rng.uniform(5.0, 7.0)))))
    ny = max(1, int(round(Y / float(rng.uniform(5.0, 7.0)))))
    if nx * ny == 1:
        nx, ny = (1, 2) if along_y else (2, 1)
    xs, ys = np.linspace(0.0, X, nx + 1), np.linspace(0.0, Y, ny + 1)
    # start and goal in the middle of the first and the last room, 2 m from the end walls
    h = _layout(size, along_y)[0][2]
    if along_y:
        start, goal = ((xs[0] + xs[1]) / 2, 2.0, h), ((xs[-2] + xs[-1]) / 2, Y - 2.0, h)
    else:
        start, goal = (2.0, (ys[0] + ys[1]) / 2, h), (X - 2.0, (ys[-2] + ys[-1]) / 2, h)
    ends = np.array([start, goal])
    # a random spanning tree over the rooms (every room reachable) plus some extra doors
    cells = [(i, j) for i in range(nx) for j in range(ny)]
    walls = [((i, j), (i + 1, j)) for i in range(nx - 1) for j in range(ny)]
    walls += [((i, j), (i, j + 1)) for i in range(nx) for j in range(ny - 1)]
    order = rng.permutation(len(walls))
    parent = {c: c for c in cells}

    def find(c):
        while parent[c] != c:
            parent[c] = parent[parent[c]]
            c = parent[c]
        return c

    doors = set()
    for k in order:
        a, b = walls[k]
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[ra] = rb
            doors.add(k)
        elif rng.uniform() < 0.25:
            doors.add(k)
    out: list[dict] = []

    def add_wall(lo, hi):
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        if np.all(hi - lo > 1e-6):
            out.append({"type": "box", "center": _rv((lo + hi) / 2.0), "size": _rv(hi - lo)})

    for k, (a, b) in enumerate(walls):
        vertical = a[0] != b[0]  # the wall between a and b runs along y (at x = xs[i+1])
        if vertical:
            x = xs[a[0] + 1]
            s0, s1 = ys[a[1]], ys[a[1] + 1]
        else:
            x = ys[a[1] + 1]
            s0, s1 = xs[a[0]], xs[a[0] + 1]
        if k in doors:
            w = float(rng.uniform(1.6, 2.4))
            c = float(rng.uniform(s0 + 0.3 + w / 2, s1 - 0.3 - w / 2))
            pieces = [(s0, c - w / 2), (c + w / 2, s1)]
        else:
            pieces = [(s0, s1)]
        for p0, p1 in pieces:
            # overlap the neighbouring walls at the room corners, never into a doorway
            p0 -= T / 2 if p0 == s0 else 0.0
            p1 += T / 2 if p1 == s1 else 0.0
            if vertical:
                add_wall((x - T / 2, p0, 0.0), (x + T / 2, p1, H))
            else:
                add_wall((p0, x - T / 2, 0.0), (p1, x + T / 2, H))
    # outer walls just outside the site
    add_wall((-T, -T, 0.0), (0.0, Y + T, H))
    add_wall((X, -T, 0.0), (X + T, Y + T, H))
    add_wall((0.0, -T, 0.0), (X, 0.0, H))
    add_wall((0.0, Y, 0.0), (X, Y + T, H))
    # debris in some rooms (whether it blocks a doorway is left to the solvability check)
    for i, j in cells:
        if rng.uniform() < 0.5:
            cx = rng.uniform(xs[i] + 1.0, xs[i + 1] - 1.0)
            cy = rng.uniform(ys[j] + 1.0, ys[j + 1] - 1.0)
            s = (rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5), rng.uniform(0.4, min(1.5, Z - 1.0)))
            rpy = (0.0, 0.0, rng.uniform(0, 90))
            o = {"type": "oriented_box", "center": _rv((cx, cy, s[2] / 2)), "size": _rv(s), "rpy": _rv(rpy, 1)}
            if _keep_clear(o, ends):
                out.append(o)
    return out, start, goal


# --------------------------------------------------------------------------
# solvability
# --------------------------------------------------------------------------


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


# --------------------------------------------------------------------------


def _draw(kind: str, rng: np.random.Generator, size, seed: int) -> Scene:
    X, Y, Z = size
    along_y = Y >= X
    start, goal = _layout(size, along_y)
    ends = np.array([start, goal])
    if kind == "forest":
        obstacles = _forest(rng, size, ends)
        what = "random tree trunks and fallen trunks"
    elif kind == "rubble":
        obstacles = _rubble(rng, size, ends)
        what = "random heaps of slabs and blocks and a few wall fragments"
    else:
        obstacles, start, goal = _rooms(rng, size, along_y)
        what = "a grid of rooms joined by doorways, with some debris"
    data = {
        "name": f"{kind}-{seed}",
        "description": f"Generated {kind} site ({X:g} x {Y:g} x {Z:g} m, seed {seed}): {what}",
        "bounds": {"min": [0.0, 0.0, 0.5], "max": [_r(X), _r(Y), _r(Z - 0.5)]},
        "vehicle": {"radius": RADIUS},
        "start": _rv(start),
        "goal": _rv(goal),
        "goal_tolerance": 0.5,
        "grid": {"resolution": 0.1},
        "obstacles": obstacles,
        "planners": PRESETS[kind],
    }
    return parse_scene(data, label=f"{kind}-{seed}")


def generate(
    kind: Kind,
    seed: int,
    size: tuple[float, float, float] | None = None,
    *,
    max_tries: int = 20,
    checker: Callable[[Scene], None] | None = None,
) -> Scene:
    """A random, solvable scene of ``kind`` (``forest``, ``rubble`` or ``rooms``).

    ``size`` is the site's (x, y, z) extent in metres (default
    :data:`DEFAULT_SIZES`); the flight volume for the vehicle centre is
    x 0..X, y 0..Y, z 0.5..Z-0.5.  ``checker(scene)`` must raise
    :class:`SceneError` for an unsolvable scene (default:
    :func:`sarpath.reference.check_solvable`).  Raises :class:`SceneError` after ``max_tries``
    unsolvable draws, :class:`ValueError` for a bad kind, seed or size.
    """
    if kind not in DEFAULT_SIZES:
        raise ValueError(f"unknown scene kind {kind!r}; expected one of: {', '.join(KINDS)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    size = _check_size(DEFAULT_SIZES[kind] if size is None else size, kind)
    check = checker or check_solvable
    rng = np.random.default_rng(int(seed))
    last = ""
    for _ in range(max_tries):
        scene = _draw(kind, rng, size, int(seed))
        try:
            check(scene)
        except SceneError as e:
            last = str(e)
            continue
        return scene
    raise SceneError(f"could not generate a solvable {kind} scene from seed {seed} in {max_tries} tries "
                     f"(last problem: {last}); try another seed or a larger size")
