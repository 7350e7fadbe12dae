"""Buildings: storeys of rooms with doors, joined by stairwells and shafts
(openings in the slabs), some slabs partly collapsed (a piece hanging from
the edge of its hole into the storey below) and debris on the floors."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sarpath.scenegen.common import Kind, Option, Site, keep_clear, level_height, oriented_box, slab, whole
from sarpath.scenegen.rooms import WALL, debris, end_rooms, outer_walls, partitions, room_lines

#: slab thickness (m)
SLAB = 0.25
#: least height of a storey (m): a door, a stair flight and the vehicle
STOREY = 2.5
#: holes keep this far from the walls of their room (m)
MARGIN = 0.3
#: rpy yaw that turns a body x axis into +x, +y, -x, -y
_YAW = (0.0, 90.0, 180.0, -90.0)

OPTIONS = (
    Option("storeys", 2, "storeys stacked in the height of the site", whole(1, 6)),
    Option("collapsed", 1, "collapsed parts of each slab between two storeys", whole(0, 6)),
)


def fit(size, o: dict[str, Any]) -> dict[str, Any]:
    h = size[2] / o["storeys"]
    if h < STOREY:
        raise ValueError(f"building option storeys {o['storeys']} makes storeys {h:.2f} m high in a "
                         f"{size[2]:g} m high site; each needs at least {STOREY:g} m: use fewer storeys or a "
                         "taller site")
    return o


def _interior(xs, ys, room) -> tuple[np.ndarray, np.ndarray]:
    """Corners of a room's floor inside its walls, less the holes' margin."""
    i, j = room
    lo = np.array([xs[i], ys[j]]) + WALL / 2 + MARGIN
    hi = np.array([xs[i + 1], ys[j + 1]]) - WALL / 2 - MARGIN
    return lo, hi


def _place(rng: np.random.Generator, lo, hi, extent) -> tuple[np.ndarray, np.ndarray]:
    """A rectangle of ``extent`` (x, y), shrunk to fit, somewhere in lo..hi."""
    extent = np.minimum(extent, hi - lo)
    corner = lo + rng.uniform(0.0, 1.0, 2) * (hi - lo - extent)
    return corner, corner + extent


def _direction(rng: np.random.Generator) -> tuple[int, int, float]:
    """A horizontal direction along an axis: (axis 0 or 1, sign, rpy yaw)."""
    d = int(rng.integers(4))
    return d % 2, 1 - 2 * (d // 2), _YAW[d]


def _stairwell(rng, lo, hi, floor: float, landing: float):
    """A hole for a stair flight rising from ``floor`` to the upper floor
    ``landing`` at one end of the room, and the flight (an oriented box): the
    vehicle climbs through the hole over the flight's low end."""
    axis, sign, yaw = _direction(rng)
    span = hi[axis] - lo[axis]
    length = min(float(rng.uniform(3.0, 4.0)), span - 0.5)
    run = min(length + float(rng.uniform(0.5, 1.5)), span)
    across = 1 - axis
    width = min(float(rng.uniform(1.8, 2.4)), hi[across] - lo[across])
    c = float(rng.uniform(lo[across] + width / 2, hi[across] - width / 2))
    top = hi[axis] if sign > 0 else lo[axis]  # where the flight reaches the upper floor
    hole_lo, hole_hi = np.empty(2), np.empty(2)
    hole_lo[axis], hole_hi[axis] = sorted((top, top - sign * length))
    hole_lo[across], hole_hi[across] = c - width / 2, c + width / 2
    rise = landing - floor
    mid = np.empty(2)
    mid[axis], mid[across] = top - sign * run / 2, c
    flight = oriented_box((mid[0], mid[1], floor + rise / 2), (math.hypot(run, rise), width - 0.2, 0.2),
                          (0.0, -math.degrees(math.atan2(rise, run)), yaw))
    return (*hole_lo, *hole_hi), flight


def _collapsed(rng, lo, hi, slab_z: float, drop: float):
    """A hole where a piece of the slab broke off, and the piece hanging from
    one edge of the hole down towards the floor ``drop`` below the slab."""
    axis, sign, yaw = _direction(rng)
    extent = np.empty(2)
    extent[axis], extent[1 - axis] = rng.uniform(2.0, 3.5), rng.uniform(1.8, 3.0)
    hole_lo, hole_hi = _place(rng, lo, hi, extent)
    a, b = float(hole_hi[axis] - hole_lo[axis]), float(hole_hi[1 - axis] - hole_lo[1 - axis])
    tilt = math.asin(min(0.9, drop / a))
    hinge = (hole_lo + hole_hi) / 2
    hinge[axis] = hole_lo[axis] if sign > 0 else hole_hi[axis]
    centre = hinge.copy()
    centre[axis] += sign * a / 2 * math.cos(tilt)
    piece = oriented_box((centre[0], centre[1], slab_z - a / 2 * math.sin(tilt)), (a, b - 0.1, SLAB),
                         (0.0, math.degrees(tilt), yaw))
    return (*hole_lo, *hole_hi), piece


def draw(rng: np.random.Generator, size, o: dict[str, Any]) -> Site:
    X, Y, Z = size
    storeys = o["storeys"]
    h = Z / storeys
    along_y = Y >= X
    xs, ys = room_lines(rng, size, along_y)
    rooms = [(i, j) for i in range(len(xs) - 1) for j in range(len(ys) - 1)]
    start, goal = end_rooms(xs, ys, along_y, level_height(0.0, h - SLAB / 2))
    goal = (goal[0], goal[1], level_height((storeys - 1) * h + SLAB / 2, Z))
    ends = np.array([start, goal])
    out: list[dict] = []
    for k in range(storeys):
        out += partitions(rng, xs, ys, k * h, Z + 1.0 if k == storeys - 1 else (k + 1) * h)
    out += outer_walls(X, Y, Z + 1.0)
    holed: set[tuple[int, tuple[int, int]]] = set()  # (storey, room) whose floor has a hole
    for k in range(1, storeys):
        z, floor = k * h, (k - 1) * h + (SLAB / 2 if k > 1 else 0.0)
        picks = [rooms[p] for p in rng.permutation(len(rooms))[: 2 + o["collapsed"]]]
        holes = []
        for n, room in enumerate(picks):
            lo, hi = _interior(xs, ys, room)
            if n == 0:
                hole, flight = _stairwell(rng, lo, hi, floor, z + SLAB / 2)
                parts = [flight]
            elif n == 1:  # a shaft: just the opening
                hole_lo, hole_hi = _place(rng, lo, hi, np.full(2, rng.uniform(1.6, 2.2)))
                hole, parts = (*hole_lo, *hole_hi), []
            else:
                hole, piece = _collapsed(rng, lo, hi, z, z - SLAB / 2 - floor)
                parts = [piece]
            if all(keep_clear(p, ends) for p in parts):
                holes.append(hole)
                holed.add((k, room))
                out += parts
        out += slab((0.0, 0.0, z - SLAB / 2), (X, Y, z + SLAB / 2), holes)
    for k in range(storeys):
        floor = k * h + (SLAB / 2 if k else 0.0)
        whole_floor = [room for room in rooms if (k, room) not in holed]
        out += debris(rng, whole_floor, xs, ys, floor, min(1.5, h - SLAB - 1.0), ends)
    return Site(out, start, goal)


KIND = Kind("building", (20.0, 30.0, 7.0), "storeys of rooms with doors joined by stairwells and shafts, some "
            "slabs partly collapsed, debris", {"prm": {"n_samples": 600, "k_neighbours": 15}}, draw, OPTIONS, fit)
