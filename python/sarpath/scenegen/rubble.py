"""Rubble fields: heaps of slabs and blocks, a few standing wall fragments."""

from __future__ import annotations

import numpy as np

from sarpath.scenegen.common import Kind, Site, first_clear, keep_clear, layout, oriented_box, vertical_extent


def draw(rng: np.random.Generator, size, options) -> Site:
    X, Y, Z = size
    start, goal = layout(size, Y >= X)
    ends = np.array([start, goal])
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
            half = vertical_extent(s, rpy)
            xy = hc + rng.normal(0.0, spread, size=2)
            zc = min(level, Z - 1.5 - half) + half
            o = oriented_box((xy[0], xy[1], zc), s, rpy)
            if keep_clear(o, ends):
                out.append(o)
                level += 0.5 * rng.uniform(0.2, 1.0) * 2 * half  # pile up a little
    # a few standing wall fragments

    def fragment() -> dict:
        s = (rng.uniform(2.0, 6.0), 0.3, rng.uniform(1.5, Z + 0.5))
        rpy = (0.0, rng.uniform(-8, 8), rng.uniform(0, 180))
        return oriented_box((rng.uniform(0, X), rng.uniform(0, Y), vertical_extent(s, rpy)), s, rpy)

    for _ in range(int(rng.integers(1, 4))):
        out += first_clear(fragment, ends, 30)
    return Site(out, start, goal)


KIND = Kind("rubble", (20.0, 30.0, 5.0), "random heaps of slabs and blocks and a few wall fragments",
            {"prm": {"n_samples": 300, "k_neighbours": 15}}, draw)
