"""Caves: a smooth tunnel carved from solid rock along the site, with blind
side tunnels. The rock is a lattice of voxels; the solid ones are merged
into axis-aligned boxes (``_core.merge_voxel_cells``, as the occupied
leaves of an OctoMap are in :mod:`sarpath.octomap_scene`).

The tunnel follows a smooth curve (a Catmull-Rom spline through random
stations along the travel axis); its radius swells and narrows along it
and its walls are rough, both from smooth value noise, so the rock is
neither a pipe nor a jumble of voxels."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from sarpath.scenegen.common import Kind, Option, Site, metres, min_passage, whole

#: the tunnel's radius swells and narrows by this fraction along it
SWELL = 0.25
#: the walls are rough by this fraction of the radius
ROUGH = 0.1
#: radius of the side tunnels, as a fraction of the main one's
SIDE = 0.7
#: wavelength of the swelling along the tunnel and of the roughness (m)
SWELL_STEP, ROUGH_STEP = 5.0, 1.5
#: stations of the tunnel's curve along the travel axis, about this far apart (m)
STATION = 6.0
#: the most rock voxels a site may have
MAX_VOXELS = 4_000_000
#: points of a tunnel's curve whose nearby voxels are measured at once
PIECE = 16


def _read_voxel(label: str, raw: Any) -> float:
    v = metres()(label, raw)
    if not 0.2 <= v <= 1.0:
        raise ValueError(f"{label} must be from 0.2 to 1 m, got {raw!r}")
    return v


OPTIONS = (
    Option("radius", 2.0, f"mean radius of the main tunnel (m); it swells and narrows by {SWELL:.0%} along the "
           f"tunnel, its walls rough by {ROUGH:.0%}", metres()),
    Option("branches", 2, f"blind side tunnels, {SIDE:g} times as wide", whole(0, 8)),
    Option("voxel", 0.5, "edge of the rock's voxels (m), from 0.2 to 1", _read_voxel),
)


def fit(size, o: dict[str, Any]) -> dict[str, Any]:
    X, Y, Z = size
    radius, voxel = o["radius"], o["voxel"]
    # a voxel is rock when its centre is outside the tunnel: the free space
    # can be up to half a voxel diagonal narrower on each side
    narrowest = 2.0 * ((1.0 - SWELL - ROUGH) * radius - voxel * math.sqrt(3.0) / 2.0)
    need = min_passage()
    if narrowest < need:
        raise ValueError(
            f"cave option radius {radius:g} m leaves the tunnel {narrowest:.2f} m wide where it is narrowest "
            f"(with {voxel:g} m rock voxels), less than the {need:.2f} m the vehicle needs; use a larger radius "
            "or smaller voxels")
    width = min(X, Y)
    if width < 2.0 * (1.0 + SWELL + ROUGH) * radius + 1.0:
        raise ValueError(f"cave option radius {radius:g} m does not fit a site {width:g} m wide: the tunnel swells "
                         f"to {2.0 * (1.0 + SWELL + ROUGH) * radius:.2f} m")
    n = math.prod(math.ceil(s / voxel) for s in size)
    if n > MAX_VOXELS:
        raise ValueError(f"cave option voxel {voxel:g} m makes {n:,} rock voxels in a {X:g} x {Y:g} x {Z:g} m site, "
                         f"over {MAX_VOXELS:,}; use larger voxels or a smaller site")
    return o


def value_noise(rng: np.random.Generator, points: np.ndarray, step: float) -> np.ndarray:
    """Smooth noise in [-1, 1] at ``points`` (N, d), d = 1 to 3, coordinates
    >= 0: random values on a lattice ``step`` apart, blended with smoothstep
    weights between the 2^d lattice points around each point."""
    q = np.asarray(points, dtype=np.float64) / step
    cell = np.floor(q).astype(np.int64)
    f = q - cell
    f = f * f * (3.0 - 2.0 * f)
    values = rng.uniform(-1.0, 1.0, tuple(cell.max(axis=0) + 2))
    out = np.zeros(len(q))
    for corner in itertools.product((0, 1), repeat=q.shape[1]):
        c = np.asarray(corner)
        weight = np.prod(np.where(c == 1, f, 1.0 - f), axis=1)
        out += weight * values[tuple((cell + c).T)]
    return out


def spline(stations: np.ndarray, spacing: float) -> np.ndarray:
    """Points about ``spacing`` apart on the Catmull-Rom curve through the
    stations (n >= 2, 3)."""
    p = np.asarray(stations, dtype=np.float64)
    padded = np.concatenate([2 * p[:1] - p[1:2], p, 2 * p[-1:] - p[-2:-1]])
    tangents = (padded[2:] - padded[:-2]) / 2.0
    n = max(2, int(np.ceil(np.linalg.norm(np.diff(p, axis=0), axis=1).max() / spacing)))
    t = np.linspace(0.0, 1.0, n, endpoint=False)[None, :, None]
    h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2
    curve = h00 * p[:-1, None] + h10 * tangents[:-1, None] + h01 * p[1:, None] + h11 * tangents[1:, None]
    return np.concatenate([curve.reshape(-1, 3), p[-1:]])


def _arc_length(points: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])


def _carve(beyond: np.ndarray, voxel: float, curve: np.ndarray, radii: np.ndarray, margin: float) -> None:
    """Lower ``beyond`` (per rock voxel, shape of the lattice) to how far its
    centre lies outside the tunnel: the least distance to a point of the
    curve less the radius there (the tunnel is the union of those balls).
    Piece by piece of the curve, only the voxels within ``margin`` of the
    piece's balls are measured."""
    shape = np.array(beyond.shape)
    for piece in np.array_split(np.arange(len(curve)), max(1, len(curve) // PIECE)):
        points, r = curve[piece], radii[piece]
        lo = np.maximum(np.floor((points.min(axis=0) - r.max() - margin) / voxel).astype(np.int64), 0)
        hi = np.minimum(np.ceil((points.max(axis=0) + r.max() + margin) / voxel).astype(np.int64), shape)
        if np.any(hi <= lo):
            continue
        axes = [(np.arange(a, b) + 0.5) * voxel for a, b in zip(lo, hi)]
        centres = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
        d = (np.linalg.norm(centres[..., None, :] - points, axis=-1) - r).min(axis=-1)
        block = beyond[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
        np.minimum(block, d, out=block)


def draw(rng: np.random.Generator, size, o: dict[str, Any]) -> Site:
    X, Y, Z = size
    radius, voxel = o["radius"], o["voxel"]
    along = 1 if Y >= X else 0
    across = 1 - along
    length, width = size[along], size[across]
    wide = (1.0 + SWELL) * radius
    n = max(3, int(round(length / STATION)) + 1)
    stations = np.empty((n, 3))
    stations[:, along] = np.linspace(2.0, length - 2.0, n)
    stations[:, across] = rng.uniform(wide + 0.5, width - wide - 0.5, n)
    stations[:, 2] = rng.uniform(max(1.0, 0.35 * Z), min(Z - 1.0, 0.65 * Z), n)
    main = spline(stations, voxel / 2.0)
    tunnels = [(main, radius * (1.0 + SWELL * value_noise(rng, _arc_length(main)[:, None], SWELL_STEP)))]
    for _ in range(o["branches"]):
        root = main[int(rng.integers(len(main) // 5, 4 * len(main) // 5))]
        heading = rng.uniform(np.pi / 4, 3 * np.pi / 4) * rng.choice([-1.0, 1.0])
        reach = rng.uniform(4.0, 10.0)
        way = np.zeros(3)
        way[along], way[across], way[2] = math.cos(heading), math.sin(heading), rng.uniform(-0.2, 0.2)
        bend = rng.normal(0.0, 0.15 * reach, 3)
        side = spline(np.array([root, root + way * reach / 2 + bend, root + way * reach]), voxel / 2.0)
        tunnels.append((side, SIDE * radius * (1.0 + SWELL * value_noise(rng, _arc_length(side)[:, None],
                                                                          SWELL_STEP))))
    shape = tuple(math.ceil(s / voxel) for s in size)
    cells = np.stack(np.meshgrid(*(np.arange(k) for k in shape), indexing="ij"), axis=-1).reshape(-1, 3)
    rough = ROUGH * radius * value_noise(rng, (cells + 0.5) * voxel, ROUGH_STEP)
    beyond = np.full(shape, np.inf)
    for curve, radii in tunnels:
        _carve(beyond, voxel, curve, radii, ROUGH * radius)
    rock = beyond.reshape(-1) >= rough
    from sarpath import _core

    lo, hi = _core.merge_voxel_cells(np.ascontiguousarray(cells[rock]))
    # 4 decimals: multiples of voxels such as 0.3 m come out of floating point as 0.30000000000000004
    centers = np.round((lo + hi) * voxel / 2.0, 4).tolist()
    sizes = np.round((hi - lo) * voxel, 4).tolist()
    obstacles = [{"type": "box", "center": c, "size": s} for c, s in zip(centers, sizes)]
    return Site(obstacles, tuple(main[0]), tuple(main[-1]))


KIND = Kind("cave", (24.0, 40.0, 8.0), "a smooth tunnel carved from solid rock (voxels merged into boxes), "
            "swelling and narrowing, with blind side tunnels", {"prm": {"n_samples": 600, "k_neighbours": 15}},
            draw, OPTIONS, fit)
