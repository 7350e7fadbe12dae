"""`grid.clearance`: the exact rule (a voxel blocked only where some point
of it comes within the vehicle radius of an obstacle, or on the map built
in flight of the box of the returns in a cell) beside the centre rule
(centre within radius + half a voxel diagonal), on the true map and blind,
judged by the independent checker."""

import numpy as np
import pytest

from helpers import need_data
from sarpath import _core, fly
from sarpath.bench.campaign import scene_hash
from sarpath.mapping import FlightMap, ground_truth_grid, return_bound
from sarpath.scenario import SceneError, data_root, load_scene, parse_scene
from sarpath.sim import GroundTruth

RES, RADIUS = 0.08, 0.3


def door_scene(clearance: str, cells: int = 9, **changes):
    """A wall across a 8 x 5.6 x 2.4 m volume with a door `cells` voxels
    wide, every face on the 0.08 m lattice. At 9 (0.72 m) a 0.6 m vehicle
    fits with 6 cm each side: on the true map the centre rule leaves no
    voxel in the door, the exact rule a row 2 cm clear of each jamb. At 11
    (0.88 m) both rules leave the door open on the true map."""
    lattice = lambda k: round(k * RES, 2)  # noqa: E731
    wall_x = (lattice(50), lattice(53))
    door_y = (lattice(30), lattice(30 + cells))
    size_x = wall_x[1] - wall_x[0]
    cx = (wall_x[0] + wall_x[1]) / 2
    data = {
        "name": "door",
        "bounds": {"min": [0, 0, lattice(6)], "max": [lattice(100), lattice(70), lattice(36)]},
        "start": [2.0, 1.6, 1.5],
        "goal": [6.0, 4.4, 1.5],
        "grid": {"resolution": RES, "clearance": clearance},
        "vehicle": {"radius": RADIUS},
        "obstacles": [
            {"type": "box", "center": [cx, door_y[0] / 2, 1.5], "size": [size_x, door_y[0], 3.0]},
            {"type": "box", "center": [cx, (door_y[1] + lattice(70)) / 2, 1.5],
             "size": [size_x, lattice(70) - door_y[1], 3.0]},
        ],
    }
    data.update(changes)
    return parse_scene(data, label="door")


def test_the_rule_is_a_grid_field_left_out_of_file_and_hash_at_its_default():
    scene = load_scene("window")
    assert scene.grid.clearance == "centre"
    assert "clearance" not in scene.to_yaml_dict()["grid"]
    # the hash of a scene at the default is the one runs were stored under before the field existed
    assert scene_hash(scene) == "48688f6f65c957c6"
    exact = scene.replace(grid={"resolution": scene.grid.resolution, "clearance": "exact"})
    assert exact.to_yaml_dict()["grid"]["clearance"] == "exact"
    assert scene_hash(exact) != scene_hash(scene)
    with pytest.raises(SceneError, match="clearance"):
        scene.replace(grid={"clearance": "tight"})


def test_exact_opens_a_door_the_centre_rule_closes_and_blocks_no_more():
    centre, exact = (ground_truth_grid(GroundTruth.of(door_scene(c))) for c in ("centre", "exact"))
    s = door_scene("exact")
    assert not _core.grid_connected(centre, list(s.start), list(s.goal))
    assert _core.grid_connected(exact, list(s.start), list(s.goal))
    c, e = centre.occupancy().astype(bool), exact.occupancy().astype(bool)
    assert np.all(c[e]), "exact blocks a voxel the centre rule leaves free"
    assert e.sum() < c.sum()


def test_on_the_true_map_the_exact_rule_flies_a_door_the_centre_rule_closes():
    exact, centre = (fly(door_scene(c), map_mode="ground_truth", seed=1) for c in ("exact", "centre"))
    assert exact.success, exact.reason
    # the independent judge: the hull never touched the walls, and it went
    # through the door, which leaves 6 cm each side
    assert exact.collision_point is None and 0.0 <= exact.min_clearance_m < 0.1
    assert not centre.success


@pytest.mark.parametrize("seed", [1, 2])
def test_blind_the_returns_boxes_keep_open_a_door_noise_closes_to_whole_cells(seed):
    # Range noise puts some returns of each jamb in the door's first cell:
    # whole, that cell takes 8 cm of a door with 14 cm to spare; the box of
    # its returns a few millimetres.
    exact, centre = (fly(door_scene(c, cells=11), map_mode="sensor", seed=seed) for c in ("exact", "centre"))
    assert exact.success, exact.reason
    assert exact.collision_point is None and exact.min_clearance_m >= 0.0
    assert not centre.success
    assert "no route" in centre.reason


def test_the_return_bound_is_three_sigmas_of_range_and_pose_noise():
    s = door_scene("exact", sensor={"type": "hokuyo", "noise": 0.01,
                                    "pose_noise": {"position": 0.02, "attitude_deg": 0.5}})
    along, any_way, per_metre = return_bound(s)
    assert along == pytest.approx(0.03)
    assert any_way == pytest.approx(3 * np.sqrt(3) * 0.02)
    assert per_metre == pytest.approx(3 * np.radians(0.5))
    # the bound reaches the map: the same returns, repeated until their cells
    # are occupied, block more voxels when the pose is noisier
    origin = np.array([1.0, 2.0, 1.5])
    wall = np.array([[4.03, y, z] for y in np.arange(1.0, 3.0, 0.02) for z in np.arange(1.0, 2.0, 0.02)])
    blocked = []
    for position in (0.0, 0.05):
        sensor = {"type": "hokuyo", "noise": 0.0, "pose_noise": {"position": position}}
        m = FlightMap(door_scene("exact", obstacles=[], sensor=sensor))
        for _ in range(3):
            m.grid.insert(wall, origin, 30.0)
        blocked.append(int(m.grid.occupancy().sum()))
    assert 0 < blocked[0] < blocked[1]


def test_a_bad_rule_is_refused_by_the_core():
    obstacles = GroundTruth.of(door_scene("exact")).obstacles
    with pytest.raises(ValueError, match="clearance must be 'centre' or 'exact'"):
        _core.VoxelGrid.from_obstacles(obstacles, [0, 0, 0], [1, 1, 1], 0.1, 0.3, clearance="tight")


def test_geb079_s_corridor_is_one_way_at_its_native_resolution_only_under_the_exact_rule():
    path = data_root() / "octomap/geb079.bt"
    need_data(path)
    from sarpath.scenegen.octomap_site import octomap_site

    site = octomap_site(path, ((-6.4, -6.8, 0.4), (27.6, 6.8, 2.0)), seed=10, radius=RADIUS, resolution=0.05)
    # two ends of the corridor, 20 m apart, that a 0.05 m grid joins; at the
    # file's 0.08 m the centre rule cuts the corridor at three doors
    a, b = [-5.575, 0.175, 1.825], [14.0, 0.33, 1.34]
    joined = {}
    for rule in ("centre", "exact"):
        grid = ground_truth_grid(GroundTruth.of(site.replace(grid={"resolution": RES, "clearance": rule})))
        assert grid.points_free(np.array([a, b])).all()
        joined[rule] = _core.grid_connected(grid, a, b)
    assert joined == {"centre": False, "exact": True}


def test_a_campaign_flies_each_rule_once_and_labels_it_and_the_default_run_keeps_its_key():
    from sarpath.bench.campaign import expand
    from sarpath.bench.execute import _base_row
    from sarpath.bench.report import map_label
    from sarpath.planners import ParameterError

    plain = expand(["demo"], ["gprm_route"], [], [0], "sensor")
    both = expand(["demo"], ["gprm_route"], [], [0], ["sensor", "ground_truth"], clearance=["centre", "exact"])
    assert len(both) == 4 and len({s.key for s in both}) == 4
    assert plain[0].key not in {s.key for s in both}, "a run told its rule is another run"
    labels = {map_label(_base_row(s, 0, "")) for s in both}
    assert labels == {"sensor, centre clearance", "sensor, exact clearance", "ground_truth, centre clearance",
                      "ground_truth, exact clearance"}
    with pytest.raises(ParameterError, match="--clearance must be one of centre, exact, got 'tight'"):
        expand(["demo"], ["gprm_route"], [], [0], clearance=["tight"])
