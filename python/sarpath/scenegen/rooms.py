"""Rooms: a grid of rooms joined by doorways, with some debris. The walls,
doorways and debris of one floor serve the storeys of a building too."""

from __future__ import annotations

import numpy as np

from sarpath.scenegen.common import Kind, Site, aligned_box, keep_clear, layout, oriented_box

#: wall thickness (m)
WALL = 0.2


def room_lines(rng: np.random.Generator, size, along_y: bool) -> tuple[np.ndarray, np.ndarray]:
    """The wall lines along x and along y: rooms of about 5-7 m, at least two."""
    X, Y, _ = size
    nx = max(1, int(round(X / float(rng.uniform(5.0, 7.0)))))
    ny = max(1, int(round(Y / float(rng.uniform(5.0, 7.0)))))
    if nx * ny == 1:
        nx, ny = (1, 2) if along_y else (2, 1)
    return np.linspace(0.0, X, nx + 1), np.linspace(0.0, Y, ny + 1)


def end_rooms(xs, ys, along_y: bool, h: float):
    """Start and goal in the middle of the first and the last room, 2 m from the end walls."""
    if along_y:
        return ((xs[0] + xs[1]) / 2, 2.0, h), ((xs[-2] + xs[-1]) / 2, ys[-1] - 2.0, h)
    return (2.0, (ys[0] + ys[1]) / 2, h), (xs[-1] - 2.0, (ys[-2] + ys[-1]) / 2, h)


def spanning_tree(rng: np.random.Generator, cells, edges, order, extra: float = 0.0) -> set[int]:
    """Indices into ``edges`` (pairs of cells) of a random spanning tree over
    ``cells`` (Kruskal, edges taken in ``order``), plus each other edge with
    probability ``extra``: every cell is reachable from every other."""
    parent = {c: c for c in cells}

    def find(c):
        while parent[c] != c:
            parent[c] = parent[parent[c]]
            c = parent[c]
        return c

    chosen = set()
    for k in order:
        a, b = edges[k]
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[ra] = rb
            chosen.add(k)
        elif extra and rng.uniform() < extra:
            chosen.add(k)
    return chosen



def partitions(rng: np.random.Generator, xs, ys, z0: float, z1: float) -> list[dict]:
    """The walls between the rooms from height z0 to z1, with doorways 1.6-2.4
    m wide: a random spanning tree of doors so every room is reachable, plus
    some extra ones."""
    nx, ny = len(xs) - 1, len(ys) - 1
    cells = [(i, j) for i in range(nx) for j in range(ny)]
    walls = [((i, j), (i + 1, j)) for i in range(nx - 1) for j in range(ny)]
    walls += [((i, j), (i, j + 1)) for i in range(nx) for j in range(ny - 1)]
    doors = spanning_tree(rng, cells, walls, rng.permutation(len(walls)), extra=0.25)
    out: list[dict] = []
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
            p0 -= WALL / 2 if p0 == s0 else 0.0
            p1 += WALL / 2 if p1 == s1 else 0.0
            if vertical:
                wall = aligned_box((x - WALL / 2, p0, z0), (x + WALL / 2, p1, z1))
            else:
                wall = aligned_box((p0, x - WALL / 2, z0), (p1, x + WALL / 2, z1))
            if wall is not None:
                out.append(wall)
    return out


def outer_walls(X: float, Y: float, H: float) -> list[dict]:
    """Walls just outside the site, H high."""
    T = WALL
    return [aligned_box((-T, -T, 0.0), (0.0, Y + T, H)), aligned_box((X, -T, 0.0), (X + T, Y + T, H)),
            aligned_box((0.0, -T, 0.0), (X, 0.0, H)), aligned_box((0.0, Y, 0.0), (X, Y + T, H))]


def debris(rng: np.random.Generator, rooms, xs, ys, floor: float, top: float, ends: np.ndarray) -> list[dict]:
    """A block lying on the floor of about half the rooms, at most ``top``
    high (whether it blocks a doorway is left to the solvability check)."""
    out = []
    for i, j in rooms:
        if rng.uniform() < 0.5:
            cx = rng.uniform(xs[i] + 1.0, xs[i + 1] - 1.0)
            cy = rng.uniform(ys[j] + 1.0, ys[j + 1] - 1.0)
            s = (rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5), rng.uniform(0.4, top))
            rpy = (0.0, 0.0, rng.uniform(0, 90))
            o = oriented_box((cx, cy, floor + s[2] / 2), s, rpy)
            if keep_clear(o, ends):
                out.append(o)
    return out


def draw(rng: np.random.Generator, size, options) -> Site:
    X, Y, Z = size
    along_y = Y >= X
    xs, ys = room_lines(rng, size, along_y)
    start, goal = end_rooms(xs, ys, along_y, layout(size, along_y)[0][2])
    H = Z + 1.0  # walls reach above the volume
    out = partitions(rng, xs, ys, 0.0, H) + outer_walls(X, Y, H)
    rooms = [(i, j) for i in range(len(xs) - 1) for j in range(len(ys) - 1)]
    out += debris(rng, rooms, xs, ys, 0.0, min(1.5, Z - 1.0), np.array([start, goal]))
    return Site(out, start, goal)


KIND = Kind("rooms", (18.0, 30.0, 4.0), "a grid of rooms joined by doorways, with some debris",
            {"prm": {"n_samples": 400, "k_neighbours": 15}}, draw)
