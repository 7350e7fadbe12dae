"""What every figure shares: path arrays, the flight volume, the layers of
paths, the size limit and saving."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from sarpath.scenario import Scene

DPI = 120
#: no figure is taller than this: a page scrolled past a tall figure is not read
MAX_HEIGHT_PX = 2000

OBSTACLE_FACE = "0.45"
OBSTACLE_EDGE = "0.25"
SLAB_FACE = "tab:brown"


def convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """Convex hull of 2D points (Andrew's monotone chain), counter-clockwise, (H, 2)."""
    pts = np.unique(np.asarray(points, dtype=np.float64).reshape(-1, 2), axis=0)  # sorted by x, then y
    if len(pts) <= 2:
        return pts

    def half(seq: np.ndarray) -> list[np.ndarray]:
        out: list[np.ndarray] = []
        for p in seq:
            while len(out) >= 2:
                a, b = out[-2], out[-1]
                cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
                if cross > 1e-12:
                    break
                out.pop()
            out.append(p)
        return out

    lower = half(pts)
    upper = half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def as_path_array(a: np.ndarray | None, what: str) -> np.ndarray | None:
    if a is None:
        return None
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] < 3:
        raise ValueError(f"{what} must be an (N, 3) array of waypoints, got shape {arr.shape}")
    return arr[:, :3]


def bounds(scene: "Scene") -> tuple[np.ndarray, np.ndarray]:
    """The flight volume's min and max corners as float arrays."""
    return np.asarray(scene.bounds.min, dtype=np.float64), np.asarray(scene.bounds.max, dtype=np.float64)


def panel_view(scene: "Scene", paths=()) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(lo, hi, view_lo, view_hi)``: the flight volume and the 2D panels'
    view of it, padded by the vehicle radius (at least 3 % of the longer
    horizontal side) and grown to take in the (N, 3) ``paths`` (``None`` or
    empty ones are skipped)."""
    lo, hi = bounds(scene)
    pad = max(scene.vehicle.radius, 0.03 * float((hi - lo)[:2].max()))
    view_lo, view_hi = lo - pad, hi + pad
    for arr in paths:
        if arr is not None and len(arr):
            view_lo = np.minimum(view_lo, arr.min(axis=0) - pad)
            view_hi = np.maximum(view_hi, arr.max(axis=0) + pad)
    return lo, hi, view_lo, view_hi


@dataclass(frozen=True)
class PathLayer:
    """One set of paths drawn in the same style (e.g. a planner's flights);
    ``end`` a marker drawn where each path ends (an ``X`` where a failed
    flight stopped)."""

    paths: tuple[np.ndarray, ...]
    label: str
    color: str
    style: str = "-"
    width: float = 1.5
    marker: str | None = None
    alpha: float = 1.0
    end: str | None = None


def save(fig: "Figure", path: str | Path, dpi: int = DPI) -> Path:
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi, format="png")
    return out
