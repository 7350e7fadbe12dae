"""Real maps as scene obstacles: the occupied leaves of an OctoMap file.

A scene with ``map: {octomap: data:octomap/geb079.bt}`` takes obstacles
from the map (a ``.bt`` or ``.ot`` file, read natively:
``_core.bt_occupied_cells``). Every occupied leaf is a cube of its own size
(leaves of a pruned tree can be 2, 4, ... voxels wide); the cubes are split
into unit cells of the map's resolution and merged again into disjoint
axis-aligned boxes covering exactly the same cells (``_core.merge_voxel_cells``),
so the exact checker sees the map's occupied volume exactly, with about a
third as many boxes as leaves.

Unknown space (never observed by the sensor) and free leaves are both free
in the ground truth: only occupied leaves are obstacles. Scene bounds should
therefore stay inside the mapped part of the building.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sarpath import _core


@dataclass(frozen=True)
class OctomapBoxes:
    """The occupied volume of an OctoMap as disjoint axis-aligned boxes."""

    path: Path
    resolution: float
    #: box corners (M,3), metres, min < max
    mins: np.ndarray
    maxs: np.ndarray
    occupied_leaves: int
    #: metric extent of the whole tree (free leaves included)
    metric_min: tuple[float, float, float]
    metric_max: tuple[float, float, float]
    load_s: float

    @property
    def centers(self) -> np.ndarray:
        return (self.mins + self.maxs) / 2

    @property
    def half_extents(self) -> np.ndarray:
        return (self.maxs - self.mins) / 2


@functools.lru_cache(maxsize=8)
def _load_cached(path: str, mtime_ns: int, size: int) -> OctomapBoxes:
    t0 = time.perf_counter()
    tree = _core.bt_occupied_cells(path)  # ValueError naming the file when it is not a readable tree
    res = float(tree.resolution)
    cells = tree.cells
    lo, hi = _core.merge_voxel_cells(cells)
    mins = np.ascontiguousarray(lo * res, dtype=np.float64)
    maxs = np.ascontiguousarray(hi * res, dtype=np.float64)
    for a in (mins, maxs):
        a.setflags(write=False)
    return OctomapBoxes(
        path=Path(path),
        resolution=res,
        mins=mins,
        maxs=maxs,
        occupied_leaves=int(tree.occupied_leaves),
        metric_min=tuple(float(v) for v in tree.metric_min),
        metric_max=tuple(float(v) for v in tree.metric_max),
        load_s=time.perf_counter() - t0,
    )


def load_octomap_boxes(path: str | Path) -> OctomapBoxes:
    """The occupied leaves of the OctoMap file at ``path`` as merged boxes
    (cached per file version)."""
    p = Path(path)
    st = p.stat()
    return _load_cached(str(p), st.st_mtime_ns, st.st_size)
