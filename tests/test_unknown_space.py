"""With `mapping: {unknown: occupied}` the vehicle's whole body stays in space
the map has seen: no flown segment's swept sphere touches a cell that was
unknown when the segment was planned, whatever the sensor.

The judge here is the map's own record of observed cells (`SensorMap.known`),
read before each move for every cell the swept sphere touches, found by
brute force in numpy; it shares nothing with the planning grid's counts."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sarpath import LoopLimits, fly
from sarpath.onboard import SensedMap
from sarpath.sim import GroundTruth

from helpers import wall_scene

#: sensors the scene schema allows, from one that sees little to one that
#: sees all round
SENSORS = {
    "rigid level hokuyo": {"type": "hokuyo"},
    "spinning hokuyo": {"type": "hokuyo", "mount": {"spin": {"rate_hz": 1}}},
    "short narrow spinning": {"type": "hokuyo", "fov_deg": 90, "beams": 181, "max_range": 2.5,
                              "mount": {"spin": {"rate_hz": 1}}},
    # a VLP-16's +-15 deg, and even an Ouster OS0's +-45 deg, leave cones
    # of space over and under the vehicle's own body unseen; +-85 deg see
    # all but a sliver
    "narrow lidar3d": {"type": "lidar3d", "azimuth_steps": 900, "min_range": 0.1, "max_range": 8.0},
    "dome lidar3d": {"type": "lidar3d", "channels": 32, "elevation_min_deg": -45, "elevation_max_deg": 45,
                     "azimuth_steps": 900, "min_range": 0.1, "max_range": 8.0},
    "sphere lidar3d": {"type": "lidar3d", "channels": 48, "elevation_min_deg": -85, "elevation_max_deg": 85,
                       "azimuth_steps": 900, "min_range": 0.1, "max_range": 8.0},
}


def _touched_cells(a: np.ndarray, b: np.ndarray, radius: float, resolution: float) -> np.ndarray:
    """Lattice indices of every cell whose box the sphere of `radius` swept
    along a-b touches (the segment read every tenth of a cell)."""
    lo = np.floor((np.minimum(a, b) - radius) / resolution).astype(np.int64) - 1
    hi = np.floor((np.maximum(a, b) + radius) / resolution).astype(np.int64) + 1
    axes = [np.arange(lo[i], hi[i] + 1) for i in range(3)]
    cells = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    n = max(2, int(np.ceil(np.linalg.norm(b - a) / (0.1 * resolution))) + 1)
    points = a + (b - a) * np.linspace(0.0, 1.0, n)[:, None]
    box_lo, box_hi = cells * resolution, (cells + 1) * resolution
    touched = np.zeros(len(cells), dtype=bool)
    for p in points:
        gap = np.maximum(np.maximum(box_lo - p, p - box_hi), 0.0)
        touched |= np.einsum("ij,ij->i", gap, gap) <= radius * radius
    return cells[touched]


class _Witness:
    """Wraps the loop's sensed map: before each move, every cell the move's
    swept sphere touches must be known on the map it was planned on."""

    def __init__(self, world: SensedMap, radius: float):
        self.world, self.radius = world, radius
        self.moves, self.unknown_touched = 0, []

    def check(self, position, waypoint):
        a, b = np.asarray(position, dtype=np.float64), np.asarray(waypoint, dtype=np.float64)
        cells = _touched_cells(a, b, self.radius, self.world.mapper.resolution)
        missing = int((~self.world.mapper.grid.known(cells)).sum())
        self.moves += 1
        if missing:
            self.unknown_touched.append((a.round(3).tolist(), b.round(3).tolist(), missing))


def _fly_witnessed(scene, planner, seed, monkeypatch, limits):
    witnesses = []
    original = SensedMap.fly

    def fly_checked(self, move, yaw, stop_short, max_scans, **options):
        if not witnesses:
            witnesses.append(_Witness(self, scene.vehicle.radius))
        witnesses[0].check(move.start, move.end)
        return original(self, move, yaw, stop_short, max_scans, **options)

    monkeypatch.setattr(SensedMap, "fly", fly_checked)
    r = fly(scene, planner, seed=seed, map_mode="sensor", limits=limits)
    monkeypatch.undo()
    return r, (witnesses[0] if witnesses else None)


def _scene(sensor, gap_y):
    return wall_scene(
        map="sensor", mapping={"max_range": 6.0, "unknown": "occupied"}, sensor=sensor,
        obstacles=[{"type": "box", "center": [10, gap_y - 3.25, 2], "size": [0.4, 6.5, 4]},
                   {"type": "box", "center": [10, gap_y + 3.25, 2], "size": [0.4, 3.5, 4]}],
        vehicle={"speed": 2.0})


@pytest.mark.slow
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(sensor=st.sampled_from(sorted(SENSORS)), planner=st.sampled_from(["gprm_route", "prm", "rrt"]),
       gap_y=st.floats(4.5, 7.5), seed=st.integers(0, 3))
def test_no_move_reaches_into_space_unknown_when_it_was_planned(sensor, planner, gap_y, seed, monkeypatch):
    scene = _scene(SENSORS[sensor], gap_y)
    r, witness = _fly_witnessed(scene, planner, seed, monkeypatch,
                                LoopLimits(max_iterations=60, max_consecutive_failures=10))
    assert r.collision_point is None, r.reason
    assert GroundTruth.of(scene).segments_free(r.trajectory[:-1], r.trajectory[1:]).all()
    if witness is not None:
        assert witness.unknown_touched == [], witness.unknown_touched[:3]


@pytest.mark.slow
@pytest.mark.parametrize("sensor", ["spinning hokuyo", "sphere lidar3d"])
def test_a_sensor_that_sees_all_round_flies_and_is_witnessed(sensor, monkeypatch):
    """The property is not vacuous: with a laser that sees all round, the
    vehicle flies many moves, each checked."""
    scene = _scene(SENSORS[sensor], 7.0)
    r, witness = _fly_witnessed(scene, "gprm_route", 0, monkeypatch, LoopLimits())
    assert r.success, r.reason
    assert witness is not None and witness.moves >= 5
    assert witness.unknown_touched == []


@pytest.mark.parametrize("sensor", ["rigid level hokuyo", "narrow lidar3d", "dome lidar3d"])
def test_a_laser_that_cannot_see_round_the_body_keeps_the_vehicle_put(sensor):
    """A level 2D laser sees a slab one cell thick, a VLP-16 nothing steeper
    than 15 deg, a dome lidar nothing steeper than 45: no voxel but the
    start's has every cell within the vehicle's reach known, so the vehicle
    never leaves its start voxel (before, it flew its body into unseen space
    and collided)."""
    scene = _scene(SENSORS[sensor], 7.0)
    r = fly(scene, "gprm_route", seed=0, limits=LoopLimits(max_consecutive_failures=8))
    assert not r.success and r.collision_point is None
    # at most to the centre of its own voxel, where the frontier search puts it
    assert r.distance_m <= scene.grid.resolution * 3 ** 0.5 / 2 + 1e-9
