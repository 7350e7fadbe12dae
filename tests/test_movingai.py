"""Validation of the 26-connected A* against the Moving AI Lab 3D voxel
benchmark (Brewer & Sturtevant, "Benchmarks for Pathfinding in 3D Voxel
Space", SoCS 2018; data ODC-By, see ../shared/data/SOURCES.md).

Each `.3dscen` line gives a start, a goal and the optimal cost under the
benchmark's movement model (26-connected, costs 1/sqrt2/sqrt3, no corner
cutting); our A* on a grid whose occupied voxels are exactly the blocked
ones must find the same cost. The data is read in place, never copied.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from sarpath import _core
from sarpath.scenario import data_root

DATA = data_root() / "movingai-3d"


def read_3dmap(path: Path) -> tuple[tuple[int, int, int], np.ndarray]:
    """(dims, blocked voxels (N,3) int64) of a `.3dmap` file."""
    with open(path, encoding="ascii") as f:
        head = f.readline().split()
        if len(head) != 4 or head[0] != "voxel":
            raise ValueError(f"{path}: expected 'voxel X Y Z' on line 1, got {' '.join(head)!r}")
        dims = tuple(int(v) for v in head[1:])
        blocked = np.loadtxt(f, dtype=np.int64, ndmin=2).reshape(-1, 3)
    return dims, blocked  # type: ignore[return-value]


def read_3dscen(path: Path) -> tuple[str, np.ndarray]:
    """(map name, scenarios (N,8) float64: sx sy sz gx gy gz cost ratio)."""
    with open(path, encoding="ascii") as f:
        version = f.readline().split()
        if version != ["version", "1"]:
            raise ValueError(f"{path}: expected 'version 1' on line 1, got {' '.join(version)!r}")
        map_name = f.readline().strip()
        rows = np.loadtxt(f, dtype=np.float64, ndmin=2)
    return map_name, rows


@lru_cache(maxsize=4)
def grid_of(map_name: str) -> tuple[_core.VoxelGrid, np.ndarray]:
    dims, blocked = read_3dmap(DATA / map_name)
    grid = _core.grid_from_voxels(list(dims), [0.0, 0.0, 0.0], 1.0, np.ascontiguousarray(blocked))
    return grid, blocked


def subset(rows: np.ndarray, n: int) -> np.ndarray:
    """`n` scenarios spread evenly over the file (deterministic)."""
    idx = np.linspace(0, len(rows) - 1, n).round().astype(int)
    return rows[idx]


CASES = [("Simple.3dmap", 20), ("Complex.3dmap", 10)]

pytestmark = pytest.mark.skipif(
    not all((DATA / m).is_file() and (DATA / f"{m}.3dscen").is_file() for m, _ in CASES),
    reason=f"Moving AI 3D benchmark files not found in {DATA} (set SARPATH_DATA to the shared data folder)",
)


def test_reader_and_grid_agree_with_the_file():
    dims, blocked = read_3dmap(DATA / "Simple.3dmap")
    assert dims == (105, 132, 105) and len(blocked) == 512  # figures from SOURCES.md
    grid, _ = grid_of("Simple.3dmap")
    assert list(grid.dims) == list(dims)
    assert grid.occupied_count() == len(blocked)
    occ = grid.occupancy()  # [z, y, x]
    assert occ[blocked[:, 2], blocked[:, 1], blocked[:, 0]].all()


@pytest.mark.parametrize("map_name,n", CASES)
def test_astar_cost_is_the_benchmark_optimum(map_name, n):
    name, rows = read_3dscen(DATA / f"{map_name}.3dscen")
    assert name == map_name
    grid, _ = grid_of(map_name)
    for row in subset(rows, n):
        s, g, cost = row[:3].astype(int).tolist(), row[3:6].astype(int).tolist(), float(row[6])
        out = _core.grid_astar(grid, s, g)
        assert out["ok"], f"{map_name} {s} -> {g}: {out.get('reason')}"
        assert out["cost"] == pytest.approx(cost, abs=1e-6), f"{map_name} {s} -> {g}"
        v = out["voxels"]
        assert v[0].tolist() == s and v[-1].tolist() == g
        step = np.abs(np.diff(v, axis=0))
        assert step.max() == 1
        assert np.sqrt(step.sum(axis=1)).sum() == pytest.approx(cost, abs=1e-6)
        # The endpoints are connected by the flood fill too.
        assert _core.grid_connected(grid, [c + 0.5 for c in s], [c + 0.5 for c in g])
