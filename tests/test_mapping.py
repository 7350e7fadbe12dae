"""Maps built in flight: the real OctoMap, the derived planning grid, the loop."""

import numpy as np
import octomap
import pytest

from sarpath import fly
from sarpath.mapping import FlightMap
from sarpath.perception import Scanner
from sarpath.sim import GroundTruth

from helpers import wall_scene, window_scene


def octomap_occupied_lattice(tree, resolution, lo, hi):
    """Occupied leaves of `tree` expanded to full-depth voxels (integer
    lattice indices), kept inside [lo, hi). Walks OctoMap's own iterator."""
    blocks = []
    for leaf in tree.begin_leafs():
        if not tree.isNodeOccupied(leaf):
            continue
        size = leaf.getSize()
        n = int(round(size / resolution))
        first = np.floor((np.asarray(leaf.getCoordinate()) - size / 2) / resolution + 0.5).astype(np.int64)
        axes = [np.arange(f, f + n) for f in first]
        blocks.append(np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3))
    keys = np.concatenate(blocks) if blocks else np.zeros((0, 3), np.int64)
    return keys[np.all((keys >= lo) & (keys < hi), axis=1)]


def grid_window(mapper):
    lo = np.round(np.asarray(mapper.grid.origin) / mapper.resolution).astype(np.int64)
    return lo, lo + np.asarray(mapper.grid.dims)


def as_set(keys):
    return set(map(tuple, np.asarray(keys).tolist()))


# Fast flights (a scan every 10 cm for the Hokuyo, 40 cm for the lidar) and
# a thinned lidar keep OctoMap's insertions to seconds.
FAST = {"radius": 0.5, "speed": 4.0}


@pytest.mark.parametrize("sensor", [{"type": "hokuyo"}, {"type": "lidar3d", "azimuth_steps": 360},
                                    {"type": "hokuyo", "beams": 271, "mount": {"spin": {"rate_hz": 1.0}}}])
@pytest.mark.slow
def test_derived_grid_equals_octomap_after_a_flight(sensor):
    scene = wall_scene(sensor={**sensor, "noise": 0.02, "pose_noise": {"position": 0.02}},
                       mapping={"max_range": 8.0, "backend": "octomap"}, vehicle=FAST)
    r = fly(scene, "prm", seed=4, map_mode="sensor")
    assert r.scans > 10
    m = r.mapper
    lo, hi = grid_window(m)
    ours = m.grid.occupied_lattice()
    theirs = octomap_occupied_lattice(m.tree, m.resolution, lo, hi)
    assert len(ours) > 100
    assert as_set(ours) == as_set(theirs)


@pytest.mark.parametrize("backend", ["native", "octomap"])
def test_map_file_reads_back_with_octomap(tmp_path, backend):
    scene = wall_scene(mapping={"backend": backend})
    truth = GroundTruth.of(scene)
    mapper = FlightMap(scene)
    scanner = Scanner(truth, scene.sensor, seed=1)
    for y in (3.0, 3.5, 4.0):
        mapper.insert(scanner.scan([2.0, y, 2.0], 0.0))
    lo, hi = grid_window(mapper)
    ours = as_set(mapper.grid.occupied_lattice())
    path = mapper.save(tmp_path / "map.bt")
    back = octomap.OcTree(str(path).encode())
    assert back.getResolution() == pytest.approx(0.1)
    if backend == "octomap":
        assert back.getNumLeafNodes() == mapper.tree.getNumLeafNodes()  # as written: OctoMap prunes what it saves
    assert as_set(octomap_occupied_lattice(back, 0.1, lo, hi)) == ours
    # The wall at x = 9.8..10.2 is what the laser saw.
    xs = np.array(sorted(ours))[:, 0]
    assert len(ours) > 50 and np.all((xs >= 97) & (xs <= 102))


@pytest.mark.parametrize("backend", ["native", "octomap"])
def test_a_map_file_that_cannot_be_written_is_an_error(backend):
    # OctoMap reports a failed write by its return value only; `sarpath run`
    # names the path of either error in one line
    with pytest.raises((OSError, ValueError), match="/dev/full"):
        FlightMap(wall_scene(mapping={"backend": backend})).save("/dev/full")


def test_unknown_space_setting():
    free = FlightMap(wall_scene())
    blocked = FlightMap(wall_scene(mapping={"unknown": "occupied"}))
    p = np.array([[5.0, 3.0, 2.0]])
    assert free.grid.points_free(p)[0] and not blocked.grid.points_free(p)[0]
    truth = GroundTruth.of(wall_scene())
    blocked.insert(Scanner(truth, "hokuyo", seed=0).scan([2.0, 3.0, 2.0], 0.0))
    # A level scan sees a slab one cell thick: the body would reach unseen space above and below it.
    assert not blocked.grid.points_free(np.array([[5.0, 3.0, 2.05]]))[0]
    # A laser spun once about the forward axis sees all round the way ahead; the wall's far side stays shut.
    spinning = Scanner(truth, {"type": "hokuyo", "mount": {"spin": {"rate_hz": 1}}}, seed=0)
    for _ in range(40):
        blocked.insert(spinning.scan([2.0, 3.0, 2.0], 0.0))
    assert blocked.grid.points_free(np.array([[4.0, 3.0, 2.05]]))[0]
    assert not blocked.grid.points_free(np.array([[11.0, 3.0, 2.05]]))[0]


def test_sensor_flight_is_checked_and_timed():
    r = fly(wall_scene(vehicle=FAST, mapping={"max_range": 8.0}), "gprm", {"grid_cells": "8x8", "k_neighbours": 10}, seed=2,
            map_mode="sensor")
    assert r.map_mode == "sensor"
    assert r.success, r.reason
    truth = GroundTruth.of(wall_scene())
    assert truth.segments_free(r.trajectory[:-1], r.trajectory[1:]).all()
    planned = [it for it in r.log if it.planned]
    assert all(it.scans >= 1 and it.sensing_s > 0 and it.mapping_s > 0 for it in planned)
    # Scans are taken along the segments at the sensor's rate: about one
    # every speed / rate = 10 cm flown.
    assert r.scans >= r.distance_m / 0.1 * 0.9
    assert r.to_dict()["scans"] == r.scans


def test_map_mode_override_and_errors():
    assert fly(wall_scene(), seed=0).map_mode == "ground_truth"
    with pytest.raises(ValueError, match="map mode must be one of"):
        fly(wall_scene(), seed=0, map_mode="lidar")


@pytest.mark.parametrize("planner", ["prm", "gprm", "pprm"])
def test_planning_on_clusters_of_the_built_map(planner):
    scene = wall_scene(vehicle=FAST, mapping={"max_range": 8.0})
    r = fly(scene, planner, {"obstacles": "clusters", "k_neighbours": 10}, seed=1, map_mode="sensor")
    assert r.success, r.reason
    assert r.params["obstacles"] == "clusters"
    assert r.clustering_time_s > 0 and all(it.clustering_s > 0 for it in r.log)
    # The exact checker judged the flight against the true obstacles.
    truth = GroundTruth.of(scene)
    assert truth.segments_free(r.trajectory[:-1], r.trajectory[1:]).all()


def test_cluster_grid_blocks_the_seen_wall():
    from sarpath.mapping import cluster_grid

    scene = wall_scene()
    mapper = FlightMap(scene)
    scanner = Scanner(GroundTruth.of(scene), scene.sensor, seed=0)
    for y in (2.0, 3.0, 4.0):
        mapper.insert(scanner.scan([2.0, y, 2.0], 0.0))
    grid = cluster_grid(scene, mapper.occupied_centres())
    # Through the seen part of the wall: blocked; far from it: free.
    assert not grid.segments_free(np.array([[5.0, 3.0, 2.0]]), np.array([[15.0, 3.0, 2.0]]))[0]
    assert grid.points_free(np.array([[3.0, 3.0, 2.0]]))[0]


def test_clusters_need_a_map_built_in_flight():
    from sarpath.planners import ParameterError

    with pytest.raises(ParameterError, match="obstacles=clusters"):
        fly(wall_scene(), "prm", {"obstacles": "clusters"}, seed=0, map_mode="ground_truth")


def window_map(scene):
    """The reduced window's wall as the Hokuyo sees it climbing in front of it."""
    mapper = FlightMap(scene)
    scanner = Scanner(GroundTruth.of(scene), scene.sensor, seed=0)
    for z in np.arange(1.55, 4.2, 0.1):  # one scan per voxel layer
        mapper.insert(scanner.scan([3.5, 3.0, z], 90.0))
    return mapper.occupied_centres()


WINDOW_CENTRE = np.array([[3.5, 6.0, 3.6]])


def test_thesis_box_closes_the_window_and_rectangles_keep_it_open():
    from sarpath.mapping import cluster_grid

    scene = window_scene()
    occupied = window_map(scene)
    box = cluster_grid(scene, occupied)
    rect = cluster_grid(scene, occupied, fit="rectangles", small="voxels")
    # one box per face: the wall's box spans the window
    assert not box.points_free(WINDOW_CENTRE)[0]
    assert rect.points_free(WINDOW_CENTRE)[0]
    # the rectangles still cover every seen voxel, and the wall beside the window
    assert not rect.points_free(occupied).any()
    assert not rect.points_free(np.array([[1.5, 6.0, 3.6], [3.5, 6.0, 2.0]])).any()


def test_small_clusters_kept_as_voxels():
    from sarpath.clustering import cluster
    from sarpath.mapping import cluster_grid

    scene = window_scene()
    occupied = window_map(scene)
    # a few stray voxels far from the wall: too few for a cluster
    stray = np.array([[1.05, 9.05, 2.05], [1.15, 9.05, 2.05], [1.25, 9.05, 2.05]])
    occupied = np.concatenate([occupied, stray])
    assert (cluster(occupied).labels[-3:] == -1).all()
    assert cluster_grid(scene, occupied, fit="rectangles").points_free(stray).all()
    assert not cluster_grid(scene, occupied, fit="rectangles", small="voxels").points_free(stray).any()
    # the padding grows the boxes
    near = np.array([[1.15, 9.05 + 0.5 + 0.05 + 0.15, 2.05]])
    assert cluster_grid(scene, occupied, small="voxels").points_free(near)[0]
    assert not cluster_grid(scene, occupied, small="voxels", pad=0.2).points_free(near)[0]


# Seeds of flights that succeed; others can fail on what a horizontal laser
# cannot see (the underside of the lintel above the window), on voxels as
# on clusters. With the thesis' boxes (cluster_fit=box) all of them find no
# path: the wall's box closes the window.
@pytest.mark.parametrize("planner, seed", [("prm", 2), ("gprm", 3), ("pprm", 1)])
def test_planning_on_cluster_rectangles_flies_through_the_window(planner, seed):
    scene = window_scene()
    params = {"obstacles": "clusters", "cluster_fit": "rectangles", "cluster_small": "voxels"}
    r = fly(scene, planner, params, seed=seed, map_mode="sensor")
    assert r.success, r.reason
    truth = GroundTruth.of(scene)
    assert truth.segments_free(r.trajectory[:-1], r.trajectory[1:]).all()
    # it went through the window
    assert r.trajectory[:, 2].max() > 3.0


def test_cluster_options_are_validated():
    from sarpath.planners import ParameterError, planner_params

    with pytest.raises(ParameterError, match="cluster_fit"):
        planner_params("prm", overrides={"cluster_fit": "hull"})
    with pytest.raises(ParameterError, match="cluster_pad"):
        planner_params("prm", overrides={"cluster_pad": "-1"})


def overhang_scene(sensor):
    """The wall scene's gap blocked above 2.3 m by a slab the vehicle's hull
    (z 1.5-2.5 at the start height) would strike: a level laser at 2 m never
    sees the slab."""
    slab = {"type": "box", "center": [10, 7.5, 2.95], "size": [3.0, 3.0, 1.3]}
    return wall_scene(obstacles=[*WALL, slab], sensor=sensor,
                      mapping={"max_range": 6.0}, vehicle=FAST, goal=[18, 7.5, 2], start=[2, 7.5, 2])


WALL = [
    {"type": "box", "center": [10, 3, 2], "size": [0.4, 6, 4]},
    {"type": "box", "center": [10, 9.5, 2], "size": [0.4, 1, 4]},
]


def test_spinning_laser_flies_under_an_overhang_the_level_laser_hits():
    spinning = fly(overhang_scene({"type": "hokuyo", "mount": {"spin": {"rate_hz": 1.0}}}), "prm", seed=0,
                   map_mode="sensor")
    assert spinning.success, spinning.reason
    under = spinning.trajectory[(spinning.trajectory[:, 0] > 8.0) & (spinning.trajectory[:, 0] < 12.0)]
    assert len(under) and np.all(under[:, 2] < 1.85)  # it went under the slab
    level = fly(overhang_scene("hokuyo"), "prm", seed=0, map_mode="sensor")
    assert not level.success and "collision" in level.reason

