"""Mazes: perfect mazes (a random spanning tree over the cells: exactly one
way between any two cells), on one level or on several joined by vertical
shafts, start and goal in opposite corner cells.

The tree is a randomized depth-first search (the recursive backtracker):
its corridors are long and winding and the way from corner to corner
crosses much of the maze, where Kruskal's random tree (the doors of
:mod:`~sarpath.scenegen.rooms`) leaves many short dead ends and a fairly
direct way."""

from __future__ import annotations

from typing import Any

import numpy as np

from sarpath.scenegen.common import (
    RADIUS,
    RESOLUTION,
    Kind,
    Option,
    Site,
    aligned_box,
    level_height,
    metres,
    min_passage,
    slab,
    whole,
)
from sarpath.scenegen.rooms import outer_walls


def _read_cells(label: str, raw: Any) -> tuple[int, int] | None:
    if raw is None or str(raw).strip().lower() == "auto":
        return None
    parts = raw.lower().split("x") if isinstance(raw, str) else list(raw) if isinstance(raw, (list, tuple)) else []
    try:
        cells = tuple(int(str(p).strip()) for p in parts)
    except ValueError:
        cells = ()
    if len(cells) != 2 or not all(1 <= c <= 200 for c in cells):
        raise ValueError(f"{label} must be auto or two cell counts from 1 to 200 along x and y, e.g. 8x8, "
                         f"got {raw!r}")
    return cells  # type: ignore[return-value]


def _show_cells(cells) -> str:
    return "auto" if cells is None else f"{cells[0]}x{cells[1]}"


OPTIONS = (
    Option("cells", None, "cells along x and y, e.g. 8x8 (auto: as many as the corridor width lets fit)",
           _read_cells, _show_cells),
    Option("corridor", 2.0, "least free width of a corridor between two walls (m); the cells share the "
           "site evenly, so corridors are this wide or a little wider", metres()),
    Option("levels", 1, "levels stacked in the height of the site, joined by one shaft between each two",
           whole(1, 8)),
    Option("wall", 0.2, "thickness of the walls and of the slabs between levels (m)", metres()),
)


def fit(size, o: dict[str, Any]) -> dict[str, Any]:
    X, Y, Z = size
    corridor, wall, levels = o["corridor"], o["wall"], o["levels"]
    need = min_passage()
    if corridor < need:
        raise ValueError(
            f"maze option corridor {corridor:g} m is narrower than the vehicle can fly: at least {need:.2f} m "
            f"(its {2 * RADIUS:g} m diameter, the planners' inflation by half a {RESOLUTION:g} m voxel's diagonal "
            f"on each side, and a voxel)")
    cells = o["cells"]
    if cells is None:
        cells = (int(X // (corridor + wall)), int(Y // (corridor + wall)))
        if min(cells) < 1:
            raise ValueError(f"maze option corridor {corridor:g} m with {wall:g} m walls does not fit a "
                             f"{X:g} x {Y:g} m site")
    width = min(X / cells[0], Y / cells[1]) - wall
    if width < corridor:
        raise ValueError(
            f"maze option cells {_show_cells(cells)} leaves corridors {width:.2f} m wide in a {X:g} x {Y:g} m site "
            f"with {wall:g} m walls, narrower than corridor {corridor:g} m; use fewer cells, a narrower "
            "corridor or a larger site")
    if cells[0] * cells[1] * levels < 2:
        raise ValueError("maze option cells 1x1 on one level leaves no way to go: use at least two cells")
    headroom = Z / levels - wall
    if levels > 1 and headroom < need:
        raise ValueError(
            f"maze option levels {levels} leaves {headroom:.2f} m between the slabs in a {Z:g} m high site, "
            f"less than the {need:.2f} m the vehicle needs; use fewer levels or a taller site")
    return {**o, "cells": cells}


def _backtracker(rng: np.random.Generator, nx: int, ny: int) -> set[frozenset]:
    """The passages (pairs of cells) of a perfect maze over nx x ny cells."""
    visited = np.zeros((nx, ny), dtype=bool)
    visited[0, 0] = True
    stack = [(0, 0)]
    passages = set()
    while stack:
        i, j = stack[-1]
        ahead = [(a, b) for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1))
                 if 0 <= a < nx and 0 <= b < ny and not visited[a, b]]
        if not ahead:
            stack.pop()
            continue
        nxt = ahead[int(rng.integers(len(ahead)))]
        visited[nxt] = True
        passages.add(frozenset(((i, j), nxt)))
        stack.append(nxt)
    return passages


def draw(rng: np.random.Generator, size, o: dict[str, Any]) -> Site:
    X, Y, Z = size
    (nx, ny), levels, T = o["cells"], o["levels"], o["wall"]
    px, py, h = X / nx, Y / ny, Z / levels
    mazes = [_backtracker(rng, nx, ny) for _ in range(levels)]
    # one shaft between each two levels keeps the whole a perfect maze
    shafts = [(int(rng.integers(nx)), int(rng.integers(ny))) for _ in range(levels - 1)]
    edges = [((i, j), (i + 1, j)) for i in range(nx - 1) for j in range(ny)]
    edges += [((i, j), (i, j + 1)) for i in range(nx) for j in range(ny - 1)]

    def top(k: int) -> float:
        return Z + 1.0 if k == levels - 1 else (k + 1) * h  # the top level's walls reach above the volume

    out: list[dict] = []
    for k, passages in enumerate(mazes):
        for a, b in edges:
            if frozenset((a, b)) in passages:
                continue
            i, j = a
            if b[0] != i:  # between a and b along x: a wall along y at x = (i + 1) px
                lo, hi = ((i + 1) * px - T / 2, j * py - T / 2), ((i + 1) * px + T / 2, (j + 1) * py + T / 2)
            else:
                lo, hi = (i * px - T / 2, (j + 1) * py - T / 2), ((i + 1) * px + T / 2, (j + 1) * py + T / 2)
            out.append(aligned_box((*lo, k * h), (*hi, top(k))))
    for k, (i, j) in enumerate(shafts, start=1):
        hole = (i * px + T / 2, j * py + T / 2, (i + 1) * px - T / 2, (j + 1) * py - T / 2)
        out += slab((0.0, 0.0, k * h - T / 2), (X, Y, k * h + T / 2), [hole])
    out += outer_walls(X, Y, Z + 1.0)

    def floor(k: int) -> float:
        return k * h + (T / 2 if k else 0.0)

    def ceiling(k: int) -> float:
        return Z if k == levels - 1 else (k + 1) * h - T / 2

    start = (px / 2, py / 2, level_height(floor(0), ceiling(0)))
    goal = (X - px / 2, Y - py / 2, level_height(floor(levels - 1), ceiling(levels - 1)))
    return Site(out, start, goal)


KIND = Kind("maze", (20.0, 20.0, 3.0), "a perfect maze (one way between any two cells; levels joined by "
            "vertical shafts), start and goal in opposite corner cells",
            {"prm": {"n_samples": 600, "k_neighbours": 15}}, draw, OPTIONS, fit)
