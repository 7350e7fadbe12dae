"""Forests: upright tree trunks and a few fallen ones."""

from __future__ import annotations

import numpy as np

from sarpath.scenegen.common import (
    Kind,
    Site,
    box_distance,
    first_clear,
    keep_clear,
    layout,
    oriented_box,
    vertical_extent,
)


def draw(rng: np.random.Generator, size, options) -> Site:
    X, Y, Z = size
    start, goal = layout(size, Y >= X)
    ends = np.array([start, goal])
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
        o = oriented_box((c[0], c[1], h / 2.0), (d, d, h), (tilt[0], tilt[1], rng.uniform(0.0, 90.0)))
        # trunk axes at least 2 m from the other trunks' surfaces: gaps of about 1.5 m or more
        if keep_clear(o, ends) and all(box_distance(np.array(t["center"][:2] + [o["center"][2]]), o) > 2.0
                                       for t in out):
            out.append(o)

    def fallen() -> dict:
        length = float(rng.uniform(3.0, 8.0))
        d = float(rng.uniform(0.4, 0.7))
        rpy = (0.0, float(rng.uniform(-12.0, 12.0)), float(rng.uniform(0.0, 180.0)))
        zc = vertical_extent((length, d, d), rpy) + float(rng.uniform(0.0, 0.3))
        return oriented_box((rng.uniform(0, X), rng.uniform(0, Y), zc), (length, d, d), rpy)

    for _ in range(n_fallen):
        out += first_clear(fallen, ends, 50)
    return Site(out, start, goal)


KIND = Kind("forest", (20.0, 40.0, 6.0), "random tree trunks and fallen trunks",
            {"prm": {"n_samples": 300, "k_neighbours": 15}}, draw)
