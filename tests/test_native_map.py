"""The native occupancy map (`_core.SensorMap`) against OctoMap itself
(octomap-python): the same scans give the same leaves, `.bt` files go both
ways, real maps read to OctoMap's leaf counts, bad files are ValueErrors."""

import re

import json

import numpy as np
import octomap
import pytest

from sarpath import _core
from sarpath.perception import Scanner
from sarpath.scenario import data_root, load_scene
from sarpath.sim import GroundTruth

from helpers import need_data

OFFSET = 32768
#: how far past the maximum range a no-return beam's end is put (as FlightMap does)
PAST_RANGE = 1.05


def octomap_cells(tree):
    """Every leaf of `tree` expanded to full depth: lattice keys (N, 3),
    log-odds (N,) and occupancy (N,) as OctoMap reports them."""
    keys, values, occupied, sides = [], [], [], []
    for leaf in tree.begin_leafs():
        k = leaf.getKey()
        keys.append((k[0], k[1], k[2]))
        sides.append(1 << (16 - leaf.getDepth()))
        values.append(leaf.getValue())
        occupied.append(tree.isNodeOccupied(leaf))
    if not keys:
        return np.zeros((0, 3), np.int64), np.zeros(0), np.zeros(0, bool)
    keys, sides = np.asarray(keys, np.int64), np.asarray(sides)
    # A coarse leaf's key is its centre key: half its side above its lowest cell.
    lows = keys - np.where(sides > 1, sides // 2, 0)[:, None] - OFFSET
    values, occupied = np.asarray(values), np.asarray(occupied)
    out_k, out_v, out_o = [lows[sides == 1]], [values[sides == 1]], [occupied[sides == 1]]
    for side in np.unique(sides[sides > 1]):
        g = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)
        sel = sides == side
        out_k.append((lows[sel][:, None, :] + g[None]).reshape(-1, 3))
        out_v.append(np.repeat(values[sel], len(g)))
        out_o.append(np.repeat(occupied[sel], len(g)))
    return np.concatenate(out_k), np.concatenate(out_v), np.concatenate(out_o)


def sorted_by_key(keys, *columns):
    order = np.lexsort(keys.T[::-1])
    return (keys[order], *(c[order] for c in columns))


def test_the_log_odds_are_octomap_s_for_any_sensor_model():
    # OctoMap's setters convert each probability to float32 log-odds; the
    # native map, given the same mapping options, holds the same values
    options = {"prob_hit": 0.8, "prob_miss": 0.3, "clamp_min": 0.05, "clamp_max": 0.99, "occupancy_threshold": 0.6}
    tree = octomap.OcTree(0.1)
    tree.setProbHit(0.8), tree.setProbMiss(0.3), tree.setClampingThresMin(0.05), tree.setClampingThresMax(0.99)
    tree.setOccupancyThres(0.6)
    native = _core.SensorMap([0, 0, 0], [4, 4, 2], 0.1, 0.3, json.dumps(options))
    assert native.log_odds == (tree.getProbHitLog(), tree.getProbMissLog(), tree.getClampingThresMinLog(),
                               tree.getClampingThresMaxLog(), tree.getOccupancyThresLog())
    with pytest.raises(ValueError, match="prob_hit"):
        _core.SensorMap([0, 0, 0], [4, 4, 2], 0.1, 0.3, '{"prob_hit": 0.4}')


def beams(scan):
    """The scan as FlightMap inserts it: no-return beams pushed past the range."""
    points = np.where(scan.hit[:, None], scan.points, scan.origin + (scan.points - scan.origin) * PAST_RANGE)
    return points[scan.valid], np.asarray(scan.origin, dtype=np.float64)


def flight_scans(scene, sensor, n):
    """`n` scans along the first part of the start-goal line, facing the goal."""
    scanner = Scanner(GroundTruth.of(scene), sensor, seed=3)
    start, goal = np.asarray(scene.start), np.asarray(scene.goal)
    heading = float(np.degrees(np.arctan2(*(goal - start)[1::-1])))
    return [scanner.scan(start + (goal - start) * (0.4 * k / n), heading + 7.0 * k) for k in range(n)]


def both_maps(scene, scans, discretize=False):
    tree = octomap.OcTree(scene.grid.resolution)
    native = _core.SensorMap(list(scene.bounds.min), list(scene.bounds.max), scene.grid.resolution,
                             scene.vehicle.radius)  # OctoMap's defaults, as the tree's
    for scan in scans:
        points, origin = beams(scan)
        max_range = min(scan.max_range, scene.mapping.max_range or scan.max_range)
        tree.insertPointCloud(points, origin, maxrange=max_range, lazy_eval=True, discretize=discretize)
        native.insert(points, origin, max_range, discretize=discretize)
    tree.updateInnerOccupancy()
    return tree, native


def assert_same_cells(tree, native, within=None):
    theirs_k, theirs_v, theirs_o = octomap_cells(tree)
    ours_k, ours_v = native.leaves()
    if within is not None:
        lo, hi = within
        keep = lambda k: np.all((k >= lo) & (k < hi), axis=1)  # noqa: E731
        theirs_k, theirs_v, theirs_o = theirs_k[keep(theirs_k)], theirs_v[keep(theirs_k)], theirs_o[keep(theirs_k)]
        ours_k, ours_v = ours_k[keep(ours_k)], ours_v[keep(ours_k)]
    theirs_k, theirs_v, theirs_o = sorted_by_key(theirs_k, theirs_v, theirs_o)
    ours_k, ours_v = sorted_by_key(ours_k, ours_v)
    assert len(theirs_k) > 1000
    np.testing.assert_array_equal(ours_k, theirs_k)
    np.testing.assert_allclose(ours_v, theirs_v, atol=1e-4, rtol=0)
    np.testing.assert_array_equal(ours_v >= native.log_odds[4], theirs_o)


def flight_volume(native):
    lo = np.round(np.asarray(native.origin) / native.resolution).astype(np.int64)
    return lo, lo + np.asarray(native.dims)


SENSORS = {
    "level-hokuyo": {"type": "hokuyo"},
    "spinning-hokuyo": {"type": "hokuyo", "mount": {"spin": {"rate_hz": 1.0}}},
    # 16 x 360 beams keep OctoMap's insertions to a fraction of a second.
    "lidar3d": {"type": "lidar3d", "azimuth_steps": 360},
}


@pytest.mark.parametrize("scene_name", ["window", "rescue"])
@pytest.mark.parametrize("sensor", SENSORS.values(), ids=SENSORS.keys())
def test_scans_give_octomaps_leaves(scene_name, sensor):
    scene = load_scene(scene_name)
    tree, native = both_maps(scene, flight_scans(scene, sensor, 25))
    # Inside the flight volume (what the planners see) and outside it: the
    # map keeps every cell a beam touches, as OctoMap does.
    assert_same_cells(tree, native, within=flight_volume(native))
    assert_same_cells(tree, native)


def test_discretized_scans_give_octomaps_leaves():
    scene = load_scene("rescue")
    tree, native = both_maps(scene, flight_scans(scene, SENSORS["lidar3d"], 6), discretize=True)
    assert_same_cells(tree, native)


def test_the_planning_grid_is_the_inflated_occupied_cells():
    scene = load_scene("rescue")
    _, native = both_maps(scene, flight_scans(scene, SENSORS["spinning-hokuyo"], 25))
    assert len(native.occupied_lattice()) > 100
    # Occupied cells outside the flight volume (the floor) block voxels within reach too.
    keys, values = native.leaves()
    occupied = keys[values >= 0.0]
    res = native.resolution
    boxes = _core.Obstacles((occupied + 0.5) * res, np.full(occupied.shape, res / 2),
                            np.broadcast_to(np.eye(3), (len(occupied), 3, 3)).copy(), [], [], [])
    # The rasteriser on the map's lattice (bounds from the grid's origin) marks the same voxels.
    lo = np.asarray(native.origin)
    reference = _core.VoxelGrid.from_obstacles(boxes, list(lo), list(lo + np.asarray(native.dims) * res), res,
                                               scene.vehicle.radius)
    np.testing.assert_array_equal(native.occupancy(), reference.occupancy())
    # Planners take the map as their world.
    planner = _core.Planner("prm", '{"n_samples": 200, "k_neighbours": 10, "area_margin": 1.0}', 0)
    plan = planner.plan(list(scene.start), [8.0, 4.0, 1.5], native)
    assert plan.ok, plan.reason
    assert native.segments_free(plan.path[:-1], plan.path[1:]).all()


def test_written_maps_read_in_octomap_as_their_max_likelihood_state(tmp_path):
    scene = load_scene("rescue")
    tree, native = both_maps(scene, flight_scans(scene, SENSORS["spinning-hokuyo"], 25))
    ours = tmp_path / "native.bt"
    native.write_bt(ours)
    back = octomap.OcTree(0.1)
    assert back.readBinary(str(ours).encode())
    back_k, back_v, back_o = sorted_by_key(*octomap_cells(back))
    keys, values = sorted_by_key(*native.leaves())
    np.testing.assert_array_equal(back_k, keys)
    np.testing.assert_array_equal(back_o, values >= 0.0)
    # OctoMap writing its own tree (the same cells) writes the same file.
    theirs = tmp_path / "octomap.bt"
    tree.writeBinary(str(theirs).encode())
    assert ours.read_bytes() == theirs.read_bytes()


def test_octomaps_files_read_natively_as_octomap_reads_them(tmp_path):
    scene = load_scene("window")
    tree, _ = both_maps(scene, flight_scans(scene, SENSORS["lidar3d"], 10))
    path = tmp_path / "octomap.bt"
    tree.writeBinary(str(path).encode())
    back = octomap.OcTree(0.1)
    back.readBinary(str(path).encode())
    native = _core.SensorMap.from_bt(path, list(scene.bounds.min), list(scene.bounds.max), scene.vehicle.radius,
                                     resolution=0.1)
    assert_same_cells(back, native)
    # The full format too (`.ot`: every leaf's own log-odds).
    full = tmp_path / "octomap.ot"
    tree.write(str(full).encode())
    native = _core.SensorMap.from_bt(full, list(scene.bounds.min), list(scene.bounds.max), scene.vehicle.radius)
    assert_same_cells(tree, native)


DATA = data_root()
#: leaves and occupied leaves of the shared real maps, as octomap-python 1.10 reads them (SOURCES.md)
REAL_MAPS = {
    "octomap/geb079.bt": (428_144, 143_729),
    "freiburg-octomap/fr_079.bt": (1_476_170, 372_904),
    "freiburg-octomap/fr_campus.bt": (4_464_904, 1_087_015),
    "freiburg-octomap/new_college.bt": (2_114_049, 518_090),
    "freiburg-octomap/fr_078_tidyup.bt": (1_163_901, 234_303),
    "grid_map/freiburg1_360.bt": (1_276_881, 563_449),  # id ColorOcTree
}


@pytest.mark.parametrize("name", REAL_MAPS)
def test_real_maps_read_to_octomaps_leaf_counts(name):
    path = DATA / name
    need_data(path)
    cells = _core.bt_occupied_cells(path)
    assert (cells.leaves, cells.occupied_leaves) == REAL_MAPS[name]
    tree = octomap.OcTree(0.1)
    assert tree.readBinary(str(path).encode())
    assert cells.resolution == tree.getResolution()
    np.testing.assert_allclose(cells.metric_min, tree.getMetricMin(), atol=1e-9)
    np.testing.assert_allclose(cells.metric_max, tree.getMetricMax(), atol=1e-9)


def test_a_real_map_reads_to_octomaps_cells():
    path = DATA / "octomap" / "geb079.bt"
    need_data(path)
    tree = octomap.OcTree(0.1)
    tree.readBinary(str(path).encode())
    native = _core.SensorMap.from_bt(path, [0.0, -2.0, 0.0], [10.0, 2.0, 2.0], 0.3, resolution=0.08)
    assert_same_cells(tree, native)
    occupied = _core.bt_occupied_cells(path).cells
    _, _, theirs_o = octomap_cells(tree)
    assert len(occupied) == theirs_o.sum() == 137_745 + 8 * 5_983 + 64


def write(tmp_path, name, data):
    p = tmp_path / name
    p.write_bytes(data)
    return p


def valid_bt(tmp_path):
    m = _core.SensorMap([0, 0, 0], [4, 4, 2], 0.1, 0.3)
    m.insert(np.array([[3.05, 2.05, 1.05], [3.05, 1.05, 0.55]]), np.array([0.5, 0.5, 0.5]), -1.0)
    p = tmp_path / "ok.bt"
    m.write_bt(p)
    return p


def bad_files(tmp_path):
    good = valid_bt(tmp_path).read_bytes()
    header_end = good.index(b"data\n") + 5
    return {
        "empty": (write(tmp_path, "empty.bt", b""), "empty"),
        "garbage": (write(tmp_path, "garbage.bt", bytes(range(256)) * 4), "not an OctoMap tree"),
        "truncated": (write(tmp_path, "truncated.bt", good[: header_end + (len(good) - header_end) // 2]), "truncated"),
        "header only": (write(tmp_path, "header.bt", good[:header_end]), "truncated"),
        "stamped": (write(tmp_path, "stamped.bt", good.replace(b"id OcTree", b"id OcTreeStamped")), "OcTreeStamped"),
        "missing": (tmp_path / "missing.bt", "cannot read"),
    }


@pytest.mark.parametrize("case", ["empty", "garbage", "truncated", "header only", "stamped", "missing"])
def test_bad_files_are_value_errors_naming_the_file(tmp_path, case):
    path, problem = bad_files(tmp_path)[case]
    with pytest.raises(ValueError, match=re.escape(str(path)) + ".*" + problem):
        _core.bt_occupied_cells(path)
    with pytest.raises(ValueError, match=re.escape(str(path)) + ".*" + problem):
        _core.SensorMap.from_bt(path, [0, 0, 0], [4, 4, 2], 0.3)


def test_a_file_at_another_resolution_is_a_value_error(tmp_path):
    path = valid_bt(tmp_path)
    assert len(_core.SensorMap.from_bt(path, [0, 0, 0], [4, 4, 2], 0.3, resolution=0.1).occupied_lattice()) == 2
    with pytest.raises(ValueError, match=re.escape(str(path)) + ".*resolution 0.1 m, expected 0.2 m"):
        _core.SensorMap.from_bt(path, [0, 0, 0], [4, 4, 2], 0.3, resolution=0.2)


def test_unknown_space_blocks_in_maps_read_from_files(tmp_path):
    m = _core.SensorMap([0, 0, 0], [4, 4, 2], 0.1, 0.3)
    # A wall at x = 3.05 seen from (0.5, 2, 1), a beam every 2.5 cm: a pyramid of observed space.
    y, z = np.meshgrid(np.arange(0.2, 3.8, 0.025), np.arange(0.2, 1.8, 0.025))
    wall = np.column_stack([np.full(y.size, 3.05), y.ravel(), z.ravel()])
    m.insert(wall, np.array([0.5, 2.0, 1.0]), -1.0)
    path = tmp_path / "seen.bt"
    m.write_bt(path)
    read = _core.SensorMap.from_bt(path, [0, 0, 0], [4, 4, 2], 0.0, mapping='{"unknown": "occupied"}')
    # Inside the pyramid every cell round the voxel was observed; at its rim they were not.
    assert read.points_free(np.array([[2.05, 2.05, 1.05]]))[0]
    assert not read.points_free(np.array([[2.05, 3.45, 1.05]]))[0]
    assert not read.points_free(np.array([[1.55, 3.5, 0.75]]))[0]
    # A single beam makes its own cells known, not those round them: its voxels stay shut.
    beam = _core.SensorMap.from_bt(valid_bt(tmp_path), [0, 0, 0], [4, 4, 2], 0.0, mapping='{"unknown": "occupied"}')
    assert not beam.points_free(np.array([[1.5455, 1.1355, 0.7255]]))[0]
