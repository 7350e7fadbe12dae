"""Simulated sensors: the core's BVH ray caster and the Hokuyo / 3D lidar
models behind sarpath.perception."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from sarpath import _core
from sarpath.perception import Scanner, make_sensor, ray_scene
from sarpath.scenario.sensors import HokuyoParams, Lidar3dParams, Mount, PoseNoise, SensorSpec
from sarpath.scenario import parse_scene, rpy_to_matrix
from sarpath.sim import GroundTruth

EYE = np.eye(3)


def obstacles(boxes=(), oriented=(), meshes=()):
    """Core obstacles from (min, max) boxes, (center, half, rpy) oriented
    boxes and closed (vertices, triangles) meshes."""
    centers, halves, rots = [], [], []
    for lo, hi in boxes:
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        centers.append((lo + hi) / 2)
        halves.append((hi - lo) / 2)
        rots.append(EYE)
    for c, h, rpy in oriented:
        centers.append(c)
        halves.append(h)
        rots.append(rpy_to_matrix(rpy))
    return _core.Obstacles(
        np.asarray(centers, float).reshape(-1, 3),
        np.asarray(halves, float).reshape(-1, 3),
        np.asarray(rots, float).reshape(-1, 3, 3),
        [np.asarray(v, float) for v, _ in meshes],
        [np.asarray(t, np.uint32) for _, t in meshes],
        [True] * len(meshes),
    )


def wall(x=5.0):
    """A wall whose near face is the plane x = ``x``, 200 m wide and high."""
    return obstacles(boxes=[((x, -100, -100), (x + 0.5, 100, 100))])


def one_box_scene(name, volume, start, goal, center, size):
    """A scene whose flight volume runs from the origin to `volume`, with one box."""
    return parse_scene({"name": name, "bounds": {"min": [0, 0, 0], "max": volume}, "start": start, "goal": goal,
                        "obstacles": [{"type": "box", "center": center, "size": size}]})


def room():
    """Floor z <= 0, ceiling z >= 4, walls x in {0, 10}, y in {0, 8}."""
    return obstacles(
        boxes=[
            ((-1, -1, -1), (11, 9, 0)),
            ((-1, -1, 4), (11, 9, 5)),
            ((-1, -1, 0), (0, 9, 4)),
            ((10, -1, 0), (11, 9, 4)),
            ((0, -1, 0), (10, 0, 4)),
            ((0, 8, 0), (10, 9, 4)),
        ]
    )


def azimuths(scan_dirs: np.ndarray) -> np.ndarray:
    return np.degrees(np.arctan2(scan_dirs[:, 1], scan_dirs[:, 0]))


# --------------------------------------------------------------------------
# hokuyo
# --------------------------------------------------------------------------


def test_hokuyo_pattern_1081_beams_over_270_degrees():
    s = Scanner(wall(), {"type": "hokuyo", "noise": 0.0})
    assert s.beam_count == 1081 and s.shape == (1, 1081)
    assert s.rate_hz == 40.0 and s.period_s == pytest.approx(0.025)
    az = azimuths(s.directions())
    assert az[0] == pytest.approx(-135.0) and az[-1] == pytest.approx(135.0)
    assert np.allclose(np.diff(az), 0.25)
    assert np.allclose(s.directions()[:, 2], 0.0)  # beams in the x-y plane


def test_hokuyo_wall_ranges_equal_geometric_distance():
    s = Scanner(wall(5.0), {"type": "hokuyo", "noise": 0.0})
    scan = s.scan([0.0, 0.0, 2.0], yaw_deg=0.0)
    a = np.radians(azimuths(s.directions()))
    expect = np.where(np.cos(a) > 1e-9, 5.0 / np.maximum(np.cos(a), 1e-9), np.inf)
    seen = expect <= 30.0
    assert seen.sum() > 600
    assert np.array_equal(scan.hit, seen)
    np.testing.assert_allclose(scan.ranges[seen], expect[seen], atol=1e-9)
    np.testing.assert_allclose(scan.points[seen, 0], 5.0, atol=1e-9)  # on the wall's face
    np.testing.assert_allclose(scan.points[:, 2], 2.0, atol=1e-9)
    # the rest (grazing or facing away) are no-return at max range
    assert np.all(scan.valid)
    np.testing.assert_allclose(scan.ranges[~seen], 30.0)
    np.testing.assert_allclose(np.linalg.norm(scan.points[~seen] - scan.origin, axis=1), 30.0)
    assert scan.max_range == 30.0


def test_heading_rotates_the_scan():
    s = Scanner(wall(5.0), {"type": "hokuyo", "noise": 0.0})
    # heading +y: the wall at x = 5 is now on the right (azimuth -90 deg)
    scan = s.scan([0.0, 0.0, 2.0], yaw_deg=90.0)
    assert scan.hit[180] and scan.ranges[180] == pytest.approx(5.0)
    assert not scan.hit[540] and not scan.hit[900]
    np.testing.assert_allclose(scan.points[540], [0.0, 30.0, 2.0], atol=1e-9)


def test_open_space_is_no_return_at_max_range():
    s = Scanner(obstacles(), HokuyoParams(max_range=12.0))
    scan = s.scan([1.0, 2.0, 3.0], 17.0)
    assert not scan.hit.any() and scan.valid.all()
    np.testing.assert_allclose(scan.ranges, 12.0)
    np.testing.assert_allclose(np.linalg.norm(scan.points - [1.0, 2.0, 3.0], axis=1), 12.0)
    assert len(scan.free_endpoints) == 1081 and len(scan.hit_points) == 0


def test_obstacle_closer_than_min_range_is_invalid():
    s = Scanner(wall(0.05), {"type": "hokuyo", "noise": 0.0})
    scan = s.scan([0.0, 0.0, 0.0])
    assert not scan.valid[540] and not scan.hit[540] and scan.ranges[540] == 0.0
    np.testing.assert_allclose(scan.points[540], scan.origin)
    assert scan.valid[0] and not scan.hit[0]  # backwards: open


def test_rays_leave_the_flight_volume():
    # the flight volume is no obstacle: a wall outside it is still seen
    scene = one_box_scene("outside", [4, 4, 4], [1, 2, 2], [3, 2, 2], [10, 2, 2], [1, 10, 10])
    scan = Scanner(scene, {"type": "hokuyo", "noise": 0.0}).scan(scene.start)
    assert scan.hit[540] and scan.ranges[540] == pytest.approx(8.5)


def test_vertical_mount_sees_floor_and_ceiling():
    spec = SensorSpec.model_validate({"type": "hokuyo", "noise": 0.0, "mount": {"rpy": [90, 0, 0]}})
    s = Scanner(room(), spec)
    scan = s.scan([5.0, 4.0, 1.5], yaw_deg=0.0)
    # the scan plane is the body x-z plane
    np.testing.assert_allclose(scan.points[:, 1], 4.0, atol=1e-9)
    assert scan.ranges[900] == pytest.approx(2.5)  # +90 deg: straight up to the ceiling
    assert scan.ranges[180] == pytest.approx(1.5)  # -90 deg: straight down to the floor
    z = scan.points[scan.hit, 2]
    assert np.isclose(z, 0.0).sum() > 50 and np.isclose(z, 4.0).sum() > 50


def test_spinning_mount_sweeps_what_a_level_laser_never_sees():
    spin = {"type": "hokuyo", "noise": 0.0, "mount": {"spin": {"rate_hz": 1.0}}}
    spinning, level = Scanner(room(), spin), Scanner(room(), {"type": "hokuyo", "noise": 0.0})
    pos = [5.0, 4.0, 1.5]
    # Half a turn at 40 Hz: 20 scans, the scan plane rolled 9 degrees each.
    spun = np.concatenate([spinning.scan(pos).hit_points for _ in range(20)])
    flat = np.concatenate([level.scan(pos).hit_points for _ in range(20)])
    np.testing.assert_allclose(flat[:, 2], 1.5, atol=1e-9)  # one plane, for ever
    # The spinning laser reaches floor and ceiling, and the walls at every height.
    assert np.isclose(spun[:, 2], 0.0).sum() > 1000 and np.isclose(spun[:, 2], 4.0).sum() > 1000
    on_wall = np.isclose(spun[:, 0], 10.0)
    heights = np.histogram(spun[on_wall, 2], bins=8, range=(0, 4))[0]
    assert np.all(heights > 20), heights
    # A quarter turn (scan 10 at 40 Hz) is the vertical mount.
    vertical = Scanner(room(), {"type": "hokuyo", "noise": 0.0, "mount": {"rpy": [90, 0, 0]}}).scan(pos)
    quarter = Scanner(room(), spin)
    for _ in range(10):
        quarter.scan(pos)
    np.testing.assert_allclose(quarter.scan(pos).ranges, vertical.ranges, atol=1e-9)


def test_mount_translation_follows_the_body():
    spec = {"type": "hokuyo", "noise": 0.0, "mount": {"translation": [0.2, 0.0, 0.1]}}
    scan = Scanner(room(), spec).scan([5.0, 4.0, 2.0], yaw_deg=90.0)
    np.testing.assert_allclose(scan.origin, [5.0, 4.2, 2.1], atol=1e-12)
    assert scan.ranges[540] == pytest.approx(8.0 - 4.2)  # forward = +y


# --------------------------------------------------------------------------
# lidar3d
# --------------------------------------------------------------------------


def test_lidar3d_pattern_16_by_1800():
    s = Scanner(room(), {"type": "lidar3d"})
    assert s.beam_count == 28800 and s.shape == (16, 1800) and s.rate_hz == 10.0
    d = s.directions().reshape(16, 1800, 3)
    el = np.degrees(np.arcsin(d[:, :, 2]))
    np.testing.assert_allclose(el, np.linspace(-15, 15, 16)[:, None] * np.ones((1, 1800)), atol=1e-9)
    az = azimuths(d[0])
    np.testing.assert_allclose(np.diff(np.unwrap(np.radians(az))), np.radians(0.2), atol=1e-12)
    assert s.sensor.elevations_deg() == pytest.approx(list(np.linspace(-15, 15, 16)))


def test_lidar3d_in_a_room_hits_walls_at_geometric_ranges():
    s = Scanner(room(), {"type": "lidar3d", "noise": 0.0})
    scan = s.scan([5.0, 4.0, 2.0])
    assert scan.hit.all()  # closed room
    p = scan.points
    on_surface = (
        np.isclose(p[:, 0], 0) | np.isclose(p[:, 0], 10) | np.isclose(p[:, 1], 0) | np.isclose(p[:, 1], 8)
        | np.isclose(p[:, 2], 0) | np.isclose(p[:, 2], 4)
    )
    assert on_surface.all()
    # the horizontal-most channels (+-1 deg) forward hit x = 10 at 5 / cos(1 deg)
    d = s.directions().reshape(16, 1800, 3)
    fwd = np.argmin(np.abs(azimuths(d[7])))
    assert scan.ranges.reshape(16, 1800)[7, fwd] == pytest.approx(5.0 / np.cos(np.radians(1.0)))


# --------------------------------------------------------------------------
# geometry: oriented boxes and meshes
# --------------------------------------------------------------------------


TETRA = (
    [[2.0, 6.0, 0.0], [3.0, 6.0, 0.0], [2.5, 7.0, 0.0], [2.5, 6.5, 2.0]],
    [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
)


def test_oriented_box_and_mesh_are_hit_where_expected():
    obs = obstacles(oriented=[((7.0, 2.0, 1.0), (0.5, 0.3, 1.0), (0, 0, 45))], meshes=[TETRA])
    rs = _core.RayScene(obs)
    assert len(rs) == 2
    origins = np.array([[7.0, 4.0, 1.0], [2.5, 6.5, 3.5], [2.5, 4.0, 0.5], [0.0, 0.0, 5.0]])
    dirs = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [0.0, 2.0, 0.0], [1.0, 0.0, 0.0]])
    t = rs.cast(origins, dirs, 20.0)
    assert t[0] == pytest.approx(2.0 - 0.3 * np.sqrt(2))  # short side of the 45 deg box
    assert t[1] == pytest.approx(1.5)  # apex of the tetrahedron
    # at z = 0.5 the tetrahedron's front face (y = 6 + z / 4) is at y = 6.125
    assert t[2] == pytest.approx(6.125 - 4.0)
    assert t[3] == np.inf
    np.testing.assert_array_equal(rs.cast(origins, dirs, 20.0, threads=1), t)


def test_scanner_sees_oriented_box_through_the_scan():
    obs = obstacles(oriented=[((7.0, 2.0, 1.0), (0.5, 0.3, 1.0), (0, 0, 45))])
    scan = Scanner(obs, {"type": "hokuyo", "noise": 0.0}).scan([7.0, 4.0, 1.0], yaw_deg=-90.0)
    assert scan.hit[540] and scan.ranges[540] == pytest.approx(2.0 - 0.3 * np.sqrt(2))
    # every hit lies on the box's surface: max |local coordinate / half extent| == 1
    local = (scan.hit_points - [7.0, 2.0, 1.0]) @ rpy_to_matrix([0, 0, 45])
    np.testing.assert_allclose(np.max(np.abs(local) / [0.5, 0.3, 1.0], axis=1), 1.0, atol=1e-9)


def test_ray_scene_accepts_truth_and_scene():
    scene = one_box_scene("one-box", [10, 10, 4], [1, 5, 2], [9, 5, 2], [5, 5, 2], [1, 1, 4])
    truth = GroundTruth.of(scene)
    for world in (scene, truth, truth.obstacles, ray_scene(truth)):
        scan = Scanner(world, {"type": "hokuyo", "noise": 0.0}).scan(scene.start)
        assert scan.ranges[540] == pytest.approx(3.5)
    with pytest.raises(TypeError, match="true obstacles"):
        Scanner("nope", "hokuyo")


# --------------------------------------------------------------------------
# noise and the pose estimate
# --------------------------------------------------------------------------


def test_range_noise_has_the_configured_sigma():
    s = Scanner(wall(5.0), {"type": "hokuyo", "noise": 0.05}, seed=3)
    a = np.radians(azimuths(s.directions()))
    residuals = []
    for _ in range(4):
        scan = s.scan([0.0, 0.0, 0.0])
        residuals.append(scan.ranges[scan.hit] - 5.0 / np.cos(a[scan.hit]))
    r = np.concatenate(residuals)
    assert len(r) > 2500
    assert abs(r.mean()) < 0.005
    assert r.std() == pytest.approx(0.05, rel=0.06)


def test_same_seed_same_scan_and_streams_differ():
    spec = {"type": "hokuyo", "noise": 0.03, "pose_noise": {"position": 0.1, "attitude_deg": 0.5}}
    a, b = Scanner(room(), spec, seed=9), Scanner(room(), spec, seed=9, threads=1)
    for _ in range(3):
        sa, sb = a.scan([5, 4, 2], 10.0), b.scan([5, 4, 2], 10.0)
        np.testing.assert_array_equal(sa.points, sb.points)
        np.testing.assert_array_equal(sa.est_pose.position, sb.est_pose.position)
    first, second = Scanner(room(), spec, seed=9).scan([5, 4, 2], 10.0), a.scan([5, 4, 2], 10.0)
    assert not np.array_equal(first.ranges, second.ranges)  # scan k uses stream k
    other = Scanner(room(), spec, seed=10).scan([5, 4, 2], 10.0)
    assert not np.array_equal(first.ranges, other.ranges)


def test_position_noise_shifts_points_by_the_estimate_error():
    truth = Scanner(room(), {"type": "hokuyo", "noise": 0.0}).scan([5, 4, 2], 30.0)
    noisy_scanner = Scanner(room(), {"type": "hokuyo", "noise": 0.0, "pose_noise": {"position": 0.2}}, seed=1)
    noisy = noisy_scanner.scan([5, 4, 2], 30.0)
    shift = noisy.est_pose.position - np.array([5.0, 4.0, 2.0])
    assert np.linalg.norm(shift) > 0.01
    np.testing.assert_allclose(noisy.est_pose.rpy_deg, [0, 0, 30])
    np.testing.assert_allclose(noisy.points - truth.points, np.broadcast_to(shift, truth.points.shape), atol=1e-9)
    np.testing.assert_allclose(noisy.origin, truth.origin + shift, atol=1e-12)
    np.testing.assert_allclose(noisy.true_origin, truth.origin)
    np.testing.assert_array_equal(noisy.ranges, truth.ranges)  # cast from the true pose


def test_attitude_noise_rotates_points_about_the_estimated_pose():
    spec = {
        "type": "lidar3d",
        "noise": 0.0,
        "mount": {"translation": [0.1, 0.0, 0.2], "rpy": [0, 10, 0]},
        "pose_noise": {"position": 0.1, "attitude_deg": 2.0},
    }
    pos, rpy = np.array([5.0, 4.0, 2.0]), np.array([1.0, -2.0, 40.0])
    truth = Scanner(room(), {**spec, "pose_noise": {}}).scan(pos, rpy_deg=rpy)
    noisy = Scanner(room(), spec, seed=4).scan(pos, rpy_deg=rpy)
    est_p, est_rpy = noisy.est_pose.position, noisy.est_pose.rpy_deg
    assert np.abs(est_rpy - rpy).max() > 0.1
    # mapper's view = T_est * T_true^-1 applied to the true points
    r_true, r_est = rpy_to_matrix(rpy), rpy_to_matrix(est_rpy)
    expect = (truth.points - pos) @ r_true @ r_est.T + est_p
    np.testing.assert_allclose(noisy.points, expect, atol=1e-9)
    np.testing.assert_allclose(noisy.origin, est_p + r_est @ [0.1, 0.0, 0.2], atol=1e-12)
    # and every point is origin + range * (estimated beam direction)
    dirs = Scanner(room(), spec).directions() @ (r_est @ rpy_to_matrix([0, 10, 0])).T
    np.testing.assert_allclose(noisy.points, noisy.origin + noisy.ranges[:, None] * dirs, atol=1e-9)
    assert dirs.shape == (28800, 3)


# --------------------------------------------------------------------------
# parameters
# --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "data, field, value",
    [
        ({"type": "hokuyo", "max_range": -3}, "max_range", "-3"),
        ({"type": "hokuyo", "min_range": -0.1}, "min_range", "-0.1"),
        ({"type": "hokuyo", "noise": float("nan")}, "noise", "nan"),
        ({"type": "hokuyo", "beams": 0}, "beams", "0"),
        ({"type": "hokuyo", "beams": 2.5}, "beams", "2.5"),
        ({"type": "hokuyo", "fov_deg": 400}, "fov_deg", "400"),
        ({"type": "lidar3d", "channels": 0}, "channels", "0"),
        ({"type": "lidar3d", "elevation_min_deg": -95}, "elevation_min_deg", "-95"),
        ({"type": "lidar3d", "elevation_min_deg": 20}, "elevation_max_deg", "15.0"),
        ({"type": "hokuyo", "rate_hz": 0}, "rate_hz", "0"),
        ({"type": "hokuyo", "min_range": 5, "max_range": 2}, "max_range", "2.0"),
        ({"type": "hokuyo", "mount": {"rpy": [90, 0]}}, "rpy", "[90, 0]"),
        ({"type": "hokuyo", "mount": {"translation": [0, 0, float("inf")]}}, "translation", "inf"),
        ({"type": "hokuyo", "pose_noise": {"attitude_deg": -1}}, "attitude_deg", "-1"),
        ({"type": "hokuyo", "pose_noise": {"position": "big"}}, "position", "'big'"),
        ({"type": "hokuyo", "mount": {"spin": {"rate_hz": -1}}}, "rate_hz", "-1"),
        ({"type": "hokuyo", "mount": {"spin": {"rate_hz": 1, "axis": [0, 0, 0]}}}, "axis", "[0.0, 0.0, 0.0]"),
        ({"type": "hokuyo", "mount": {"spin": {"axis": [1, 0, 0]}}}, "rate_hz", "required"),
    ],
)
def test_bad_parameters_name_field_and_value(data, field, value):
    with pytest.raises(ValidationError) as e:
        SensorSpec.model_validate(data)
    msg = str(e.value)
    assert field in msg and value in msg, msg


def test_spec_type_and_unknown_keys():
    with pytest.raises(ValidationError, match="unknown sensor type 'sonar'"):
        SensorSpec.model_validate({"type": "sonar"})
    with pytest.raises(ValidationError, match="no 'type' key"):
        SensorSpec.model_validate({"noise": 0.1})
    with pytest.raises(ValidationError, match="nois"):
        SensorSpec.model_validate({"type": "hokuyo", "nois": 0.1})
    with pytest.raises(ValidationError, match="channels"):  # a lidar3d field on a hokuyo
        SensorSpec.model_validate({"type": "hokuyo", "channels": 4})
    assert SensorSpec.model_validate("lidar3d").params == Lidar3dParams()
    spec = SensorSpec.model_validate(
        {"type": "hokuyo", "noise": 0.01, "mount": {"rpy": [0, 0, 0], "translation": [0, 0, 0.1]},
         "pose_noise": {"position": 0.0, "attitude_deg": 0.0}}
    )
    assert spec.type == "hokuyo"
    assert spec.params == HokuyoParams(mount=Mount(translation=(0, 0, 0.1)), pose_noise=PoseNoise())
    assert spec.params.beam_count == 1081


def test_core_sensor_validates_too():
    with pytest.raises(ValueError, match="beams"):
        _core.Sensor("hokuyo", '{"beams": 0}')
    with pytest.raises(ValueError, match="max_range"):
        _core.Sensor("lidar3d", '{"min_range": 5.0, "max_range": 1.0}')
    with pytest.raises(ValueError, match="fov_deg"):
        _core.Sensor("hokuyo", '{"fov_deg": 361.0}')
    with pytest.raises(ValueError, match="mount.spin.rate_hz: is required"):
        _core.Sensor("hokuyo", '{"mount": {"spin": {"axis": [0, 1, 0]}}}')
    assert make_sensor({"type": "lidar3d", "channels": 4}).shape == (4, 1800)
    with pytest.raises(ValueError, match="position"):
        Scanner(room(), "hokuyo").scan([0.0, float("nan"), 1.0])


def test_spec_round_trips_through_a_dump():
    for data in ({"type": "hokuyo", "noise": 0.02, "mount": {"rpy": [90, 0, 0]}},
                 {"type": "hokuyo", "mount": {"spin": {"axis": [0, 1, 0], "rate_hz": 0.5}}},
                 {"type": "lidar3d", "channels": 8, "pose_noise": {"position": 0.1}}):
        spec = SensorSpec.model_validate(data)
        again = SensorSpec.model_validate(spec.model_dump())
        assert again == spec and again.model_dump()["type"] == data["type"]
