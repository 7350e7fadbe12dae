"""Validation of the 26-connected A* against the Moving AI Lab 3D voxel
benchmark (Brewer & Sturtevant, "Benchmarks for Pathfinding in 3D Voxel
Space", SoCS 2018; data ODC-By, see ../shared/data/SOURCES.md).

Each `.3dscen` line gives a start, a goal and the optimal cost under the
benchmark's movement model (26-connected, costs 1/sqrt2/sqrt3, no corner
cutting); our A* on a grid whose occupied voxels are exactly the blocked
ones must find the same cost; so must the reference A* on a scene cropped
from a map around a query (`sarpath scene from-movingai`). The data is read
in place, never copied.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from sarpath import _core
from sarpath.scenario import data_root
from sarpath.scenegen.movingai import read_3dmap, read_3dscen

from helpers import data_marker

DATA = data_root() / "movingai-3d"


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

pytestmark = data_marker(*(DATA / f for m, _ in CASES for f in (m, f"{m}.3dscen")))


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


@pytest.mark.parametrize("map_name,n", [("Simple.3dmap", 4), ("Complex.3dmap", 4)])
def test_a_crop_reproduces_the_optimal_cost(map_name, n):
    """The crop's inflated grid has exactly the blocked voxels, and its A*
    the benchmark's optimal cost: the default margin holds every optimal
    path. Queries spread over the file, the Complex ones deflected by
    obstacles (ratio >= 1.05)."""
    from sarpath.mapping import ground_truth_grid
    from sarpath.scenegen.movingai import crop_scene
    from sarpath.sim import GroundTruth

    _, rows = read_3dscen(DATA / f"{map_name}.3dscen")
    dims, blocked = read_3dmap(DATA / map_name)
    chosen = np.flatnonzero((rows[:, 7] >= (1.05 if map_name == "Complex.3dmap" else 1.0)) & (rows[:, 6] < 60))
    for q in chosen[np.linspace(0, len(chosen) - 1, n).round().astype(int)]:
        crop = crop_scene(DATA / map_name, query=int(q))
        assert crop.astar_cost == pytest.approx(rows[q, 6], abs=1e-6), f"{map_name} query {q}"
        s = crop.scene
        assert s.start == tuple(rows[q, :3] + 0.5) and s.goal == tuple(rows[q, 3:6] + 0.5)
        assert s.bounds.min == tuple(float(v) for v in crop.lo) and s.bounds.max == tuple(float(v) for v in crop.hi)
        occ = ground_truth_grid(GroundTruth.of(s)).occupancy()  # [z, y, x]
        lo, hi = np.asarray(crop.lo), np.asarray(crop.hi)
        inside = blocked[np.all((blocked >= lo) & (blocked < hi), axis=1)] - lo
        want = np.zeros(occ.shape, dtype=bool)
        want[inside[:, 2], inside[:, 1], inside[:, 0]] = True
        assert np.array_equal(occ.astype(bool), want)
        assert 0 < s.reference_length <= crop.optimal_cost + 1e-9


def test_crop_scales_and_narrow_margins_cut_paths_off(tmp_path):
    from sarpath.scenario import SceneError
    from sarpath.scenegen.movingai import crop_scene

    _, rows = read_3dscen(DATA / "Complex.3dmap.3dscen")
    half = crop_scene(DATA / "Complex.3dmap", query=544, voxel=0.5)
    assert half.astar_cost == pytest.approx(rows[544, 6], abs=1e-6) and half.scene.vehicle.radius == 0.025
    tight = crop_scene(DATA / "Complex.3dmap", query=544, margin=2)
    assert tight.astar_cost > rows[544, 6] + 1 and "margin 2" in tight.scene.description
    with pytest.raises(SceneError, match="margin 1 cuts every path off"):
        crop_scene(DATA / "Complex.3dmap", query=544, margin=1)


def test_a_solid_crop_is_the_blocked_voxels_a_laser_sees():
    """Solid crop: blocked voxels are solid and shut against each other,
    free voxels keep their middle free on the grid, and a laser's hits in
    flight mark only cells of blocked voxels."""
    from sarpath.mapping import FlightMap, ground_truth_grid
    from sarpath.perception import Scanner
    from sarpath.scenegen.movingai import SET_BACK, SOLID_CELLS, crop_scene
    from sarpath.sim import GroundTruth

    crop = crop_scene(DATA / "Complex.3dmap", query=544, solid=True)
    s = crop.scene
    assert s.name == "complex-q544-solid" and s.grid.resolution == 1.0 / SOLID_CELLS and "solid" in s.description
    truth = GroundTruth.of(s)
    dims, blocked = read_3dmap(DATA / "Complex.3dmap")
    lo, hi = np.asarray(crop.lo), np.asarray(crop.hi)
    shape = tuple(hi - lo)
    is_blocked = np.zeros(shape, dtype=bool)
    inside = blocked[np.all((blocked >= lo) & (blocked < hi), axis=1)] - lo
    is_blocked[tuple(inside.T)] = True
    voxels = np.argwhere(np.ones(shape, dtype=bool))
    centres = lo + voxels + 0.5

    def distance(points):
        return truth.segments_distance(points, points)

    d = distance(centres)
    b = is_blocked[tuple(voxels.T)]
    assert np.all(d[b] == 0.0) and np.all(d[~b] >= 0.5 + SET_BACK - 1e-9)
    # shut: the face between two blocked neighbours is inside the solid
    for a in range(3):
        step = np.eye(3, dtype=np.int64)[a]
        pairs = inside[np.all(inside + step < shape, axis=1)]
        pairs = pairs[is_blocked[tuple((pairs + step).T)]]
        assert len(pairs) and np.all(distance(lo + pairs + 0.5 + step / 2.0) == 0.0)
    # the true grid: every cell of a blocked voxel occupied, the middle 2 x 2 x 2 of a free one free
    occ = ground_truth_grid(truth).occupancy().astype(bool).transpose(2, 1, 0)  # [x, y, z]
    cells = occ.reshape(shape[0], SOLID_CELLS, shape[1], SOLID_CELLS, shape[2], SOLID_CELLS)
    assert np.all(cells.all(axis=(1, 3, 5))[is_blocked])
    assert not np.any(cells[:, 1:3, :, 1:3, :, 1:3].any(axis=(1, 3, 5))[~is_blocked])
    # a laser sees the walls: every hit cell lies in a blocked voxel
    mapper = FlightMap(s)
    scanner = Scanner(truth, s.sensor, seed=3)
    for _ in range(40):
        mapper.insert(scanner.scan(list(s.start), 0.0))
    hit = mapper.grid.occupied_lattice() - np.round(np.asarray(lo) * SOLID_CELLS).astype(np.int64)
    assert len(hit) > 200
    assert np.all(is_blocked[tuple((hit // SOLID_CELLS).T)])


def test_bad_files_and_queries_are_named(tmp_path):
    from sarpath.scenegen.movingai import crop_scene

    simple, scen = DATA / "Simple.3dmap", DATA / "Simple.3dmap.3dscen"
    with pytest.raises(ValueError, match=r"Simple.3dmap.3dscen: query 10000 is out of range: the file has 10,000 "
                                         r"queries, 0 to 9999"):
        crop_scene(simple, query=10_000)
    with pytest.raises(ValueError, match="Moving AI map not found: .*nowhere.3dmap"):
        crop_scene(tmp_path / "nowhere.3dmap", scen)
    bad = tmp_path / "bad.3dmap"
    bad.write_text("voxel 4 4 4\n1 2 3\n\n1 2\n")
    with pytest.raises(ValueError, match=r"bad.3dmap line 4: expected a blocked voxel 'x y z', got '1 2'"):
        read_3dmap(bad)
    bad.write_text("voxel 4 4 4\n1 2 3\n\n1 2 4\n")
    with pytest.raises(ValueError, match=r"bad.3dmap line 4: voxel \[1, 2, 4\] is outside the map's 4 x 4 x 4"):
        read_3dmap(bad)
    bad.write_text("voxels 4 4\n")
    with pytest.raises(ValueError, match="bad.3dmap line 1: expected 'voxel X Y Z', got 'voxels 4 4'"):
        read_3dmap(bad)
    lines = scen.read_text().split("\n")
    broken = tmp_path / "Simple.3dmap.3dscen"
    broken.write_text("\n".join(lines[:5] + ["56 76 52 48 85 x 15.3 1.0"] + lines[6:8]))
    with pytest.raises(ValueError, match=r"Simple.3dmap.3dscen line 6: expected a query 'sx sy sz gx gy gz cost "
                                         r"ratio', got '56 76 52 48 85 x 15.3 1.0'"):
        crop_scene(simple, broken, 0)
    broken.write_text("\n".join(["version 1", "Complex.3dmap"] + lines[2:5]))
    with pytest.raises(ValueError, match="line 2: its queries are for the map 'Complex.3dmap', not 'Simple.3dmap'"):
        crop_scene(simple, broken, 0)


def test_cli_from_movingai(tmp_path):
    from typer.testing import CliRunner

    from sarpath.cli import app
    from sarpath.scenario import load_scene

    out = tmp_path / "c.yaml"
    r = CliRunner().invoke(app, ["scene", "from-movingai", str(DATA / "Complex.3dmap"), "--query", "544",
                                 "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "A* cost 22.388905 = optimal 22.388905 voxels" in " ".join(r.output.split())
    s = load_scene(out)
    assert s.name == "complex-q544" and s.sensor.params.mount.spin is not None and s.reference_length > 0
    r = CliRunner().invoke(app, ["scene", "from-movingai", str(DATA / "Complex.3dmap"), "--query", "544", "--solid",
                                 "-o", str(tmp_path / "solid.yaml")])
    assert r.exit_code == 0 and "optimal 22.388905 voxels on the benchmark's grid" in " ".join(r.output.split())
    assert load_scene(tmp_path / "solid.yaml").name == "complex-q544-solid"
    r = CliRunner().invoke(app, ["scene", "from-movingai", str(DATA / "Complex.3dmap"), "--query", "-1",
                                 "-o", str(tmp_path / "x.yaml")])
    assert r.exit_code == 2 and "query -1 is out of range" in r.output and not (tmp_path / "x.yaml").exists()
