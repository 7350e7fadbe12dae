"""Timed motion from Ruckig: the limits hold at every sample, a stop move
stays on its segment, and the sampled states are Ruckig's own."""

import numpy as np
import pytest
import ruckig
from hypothesis import given, settings
from hypothesis import strategies as st

from sarpath.motion import Limits, StopMove
from sarpath.planners import ParameterError
from sarpath.scenario import SceneError, load_scene, parse_scene

coords = st.floats(-50, 50, allow_nan=False)
points = st.tuples(coords, coords, coords)
limits = st.builds(Limits, st.floats(0.05, 20), st.floats(0.1, 20), st.floats(0.1, 100))


def _ruckig_at(length: float, lim: Limits, times: np.ndarray) -> np.ndarray:
    """Ruckig's own answer, one time at a time: the oracle for the sampling."""
    move = ruckig.InputParameter(1)
    move.current_position, move.target_position = [0.0], [length]
    move.max_velocity, move.max_acceleration, move.max_jerk = [lim.speed], [lim.accel], [lim.jerk]
    trajectory = ruckig.Trajectory(1)
    ruckig.Ruckig(1).calculate(move, trajectory)
    return np.array([[x[0] for x in trajectory.at_time(t)] for t in times])


@settings(max_examples=200, deadline=None)
@given(points, points, limits)
def test_a_stop_move_keeps_the_limits_and_its_segment(a, b, lim):
    move = StopMove(a, b, lim)
    s = move.sampled(200.0)
    a, b = np.asarray(a), np.asarray(b)
    rel = 1 + 1e-6
    assert (np.linalg.norm(s.velocity, axis=1) <= lim.speed * rel + 1e-12).all()
    assert (np.linalg.norm(s.acceleration, axis=1) <= lim.accel * rel + 1e-12).all()
    assert (np.linalg.norm(s.jerk, axis=1) <= lim.jerk * rel + 1e-12).all()
    # on the segment, from rest at the start to rest at the end
    off = s.position - a
    if move.length > 0:
        d = (b - a) / move.length
        along = off @ d
        assert np.linalg.norm(off - along[:, None] * d, axis=1).max() <= 1e-9
        assert along.min() >= -1e-9 and along.max() <= move.length + 1e-9 and (np.diff(along) >= -1e-9).all()
    np.testing.assert_allclose(s.position[0], a, atol=1e-12)
    np.testing.assert_allclose(s.position[-1], b, atol=1e-9 * max(1.0, move.length))
    assert np.abs(s.velocity[[0, -1]]).max() <= 1e-9 * max(1.0, lim.speed)
    assert s.t[0] == 0.0 and s.t[-1] == move.duration and (np.diff(s.t) > 0).all()


@settings(max_examples=50, deadline=None)
@given(st.floats(0.01, 100), limits, st.lists(st.floats(0, 1), min_size=1, max_size=20))
def test_the_sampled_states_are_ruckigs(length, lim, fractions):
    move = StopMove([0, 0, 0], [length, 0, 0], lim)
    times = np.asarray(fractions) * move.duration
    s = move.at(times)
    theirs = _ruckig_at(length, lim, times)
    scale = max(1.0, length)
    np.testing.assert_allclose(s.position[:, 0], theirs[:, 0], atol=1e-9 * scale)
    np.testing.assert_allclose(s.velocity[:, 0], theirs[:, 1], atol=1e-9 * scale)
    np.testing.assert_allclose(s.acceleration[:, 0], theirs[:, 2], atol=1e-9 * scale)


def test_a_long_move_cruises_and_its_time_is_the_textbook_ones():
    # 20 m at 1 m/s cruise, 3 m/s^2, 4 m/s^3: the cruise speed is below
    # accel^2 / jerk, so the acceleration limit is never reached and each of
    # speeding up and slowing down takes 2 sqrt(speed / jerk) over
    # speed * sqrt(speed / jerk) metres
    lim = Limits(1.0, 3.0, 4.0)
    move = StopMove([0, 0, 1], [12, 16, 1], lim)
    assert move.duration == pytest.approx(20 / 1.0 + 2 * np.sqrt(1.0 / 4.0), rel=1e-9)
    # faster, the acceleration limit is reached: v/a + a/j to speed up
    fast = StopMove([0, 0, 0], [100, 0, 0], Limits(10.0, 3.0, 4.0))
    assert fast.duration == pytest.approx(100 / 10 + 10 / 3 + 3 / 4, rel=1e-9)
    s = move.sampled(100.0)
    assert np.linalg.norm(s.velocity, axis=1).max() == pytest.approx(1.0, rel=1e-9)


def test_zero_length_and_bad_points():
    move = StopMove([1, 2, 3], [1, 2, 3], Limits(1, 3, 4))
    assert move.duration == 0.0 and move.sampled(10.0).position.tolist() == [[1, 2, 3]]
    with pytest.raises(ValueError, match="finite"):
        StopMove([0, 0, np.nan], [1, 1, 1], Limits(1, 3, 4))


def test_vehicle_limits_default_to_px4s_and_are_not_written():
    scene = load_scene("window")
    v = scene.vehicle
    assert (v.max_accel, v.max_jerk, v.max_yaw_rate, v.max_speed, v.top_speed) == (3.0, 4.0, 60.0, None, v.speed)
    assert set(scene.to_yaml_dict()["vehicle"]) == {"radius", "speed"}
    faster = scene.to_yaml_dict() | {"vehicle": {"radius": 0.5, "speed": 1.0, "max_accel": 2.0, "max_speed": 2.5}}
    changed = parse_scene(faster)
    assert changed.to_yaml_dict()["vehicle"] == faster["vehicle"] and changed.vehicle.top_speed == 2.5
    assert Limits.cruise(changed.vehicle) == Limits(1.0, 2.0, 4.0)
    for bad, message in [({"max_speed": 0.5}, "max_speed .* at least the cruise speed"),
                         ({"max_jerk": 0}, "max_jerk must be between"),
                         ({"max_accel": "fast"}, "max_accel must be a number")]:
        with pytest.raises(SceneError, match=message):
            parse_scene(scene.to_yaml_dict() | {"vehicle": {"radius": 0.5, "speed": 1.0, **bad}})


def test_braking_from_cruise_takes_the_textbook_distance_and_time():
    # from 1 m/s at zero acceleration, jerk 4 m/s^3 (the acceleration limit
    # 3 m/s^2 not reached): 2 sqrt(v / j) = 1 s over v sqrt(v / j) = 0.5 m
    move = StopMove([0, 0, 0], [20, 0, 0], Limits(1.0, 3.0, 4.0), rate_hz=10.0)
    scans = move.scans()
    assert len(scans) == int(move.duration * 10) and scans[0][0] > 0
    k = 100  # at t = 10 s, in the cruise
    assert move.at([k / 10]).velocity[0, 0] == pytest.approx(1.0, rel=1e-12)
    braked = move.stopped(k)
    rest, t = braked.end, braked.duration
    assert rest[0] - scans[k - 1][0] == pytest.approx(0.5, rel=1e-9) and t == pytest.approx(k / 10 + 1.0, rel=1e-9)
    # the braking is continuous with the move, ends at rest, and keeps the limits
    s = braked.at(np.linspace(0, t, 4001))
    assert np.abs(np.diff(s.position[:, 0])).max() < 1.01 * t / 4000
    np.testing.assert_allclose(s.position[-1], rest, atol=1e-12)
    assert abs(s.velocity[-1, 0]) < 1e-9 and (s.velocity[:, 0] >= -1e-12).all()
    peaks = braked.peaks()
    assert peaks.speed == pytest.approx(1.0) and peaks.accel <= 3.0 and peaks.jerk == pytest.approx(4.0)
    # braking while slowing down for the end never carries the vehicle past it
    last = len(scans)
    assert move.stopped(last).end[0] <= 20.0
    assert move.stopped(0).duration == 0.0 and (move.stopped(0).end == move.start).all()


@settings(max_examples=100, deadline=None)
@given(st.floats(0.05, 30), limits, st.floats(0, 1))
def test_peaks_are_exact_and_braking_keeps_the_limits(length, lim, where):
    move = StopMove([0, 0, 0], [length, 0, 0], lim, rate_hz=20.0)
    fine = move.at(np.linspace(0, move.duration, 20001))
    dt = move.duration / 20000
    peaks = move.peaks()
    # a fine sampling misses the exact peak by at most one step of its slope
    assert -1e-12 <= peaks.speed - np.abs(fine.velocity).max() <= lim.accel * dt + 1e-12
    assert -1e-12 <= peaks.accel - np.abs(fine.acceleration).max() <= lim.jerk * dt + 1e-12
    assert peaks.speed <= lim.speed * (1 + 1e-6) and peaks.accel <= lim.accel * (1 + 1e-6)
    braked = move.stopped(int(where * len(move.scans())))
    b = braked.peaks()
    assert b.speed <= lim.speed * (1 + 1e-6) and b.accel <= lim.accel * (1 + 1e-6) and b.jerk <= lim.jerk * (1 + 1e-6)
    assert 0 <= braked.end[0] <= length + 1e-9


def test_the_loop_flies_the_same_path_under_stop_motion_and_its_time_is_the_moves():
    from sarpath import fly
    from sarpath.motion import Motion

    from helpers import wall_scene

    scene = wall_scene()
    linear = fly(scene, "prm", seed=1)
    stop = fly(scene.replace(loop={**scene.loop.model_dump(), "motion": "stop"}), "prm", seed=1)
    np.testing.assert_array_equal(stop.trajectory, linear.trajectory)
    move = Motion("stop", scene.vehicle, scene.sensor.params.rate_hz).straight
    flown = sum(move(a, b).duration for a, b in zip(stop.trajectory[:-1], stop.trajectory[1:]))
    period = 1.0 / scene.sensor.params.rate_hz
    # and the turns: from the start's heading (towards the goal) to each segment's, at max_yaw_rate
    d = np.diff(stop.trajectory, axis=0)
    goal = np.subtract(scene.goal, scene.start)
    headings = np.degrees(np.arctan2(np.r_[goal[1], d[:, 1]], np.r_[goal[0], d[:, 0]]))
    turning = (np.abs((np.diff(headings) + 180.0) % 360.0 - 180.0) / scene.vehicle.max_yaw_rate).sum()
    assert stop.sim_time_s == pytest.approx(flown + period * len(stop.log) + turning, rel=1e-12)
    assert stop.sim_time_s > linear.sim_time_s and stop.loop["motion"] == "stop"
    # the samples: the flight time, continuous motion at rest where it stops, the peaks within the limits
    for r in (linear, stop):
        d = r.to_dict()["motion"]
        assert d["flight_time_s"] == pytest.approx(r.sim_time_s, rel=1e-12) and d["rate_hz"] == 10.0
        t, p = np.asarray(d["t"]), np.asarray(d["position"])
        assert t[-1] == d["flight_time_s"] and np.allclose(np.diff(t[:-1]), 0.1)
        np.testing.assert_allclose(p[0], scene.start) and np.testing.assert_allclose(p[-1], r.trajectory[-1])
        # every sample lies on the flown polyline: the motion follows the path
        a, b = r.trajectory[:-1], r.trajectory[1:]
        ab = b - a
        w = p[:, None, :] - a[None]
        u = np.clip((w * ab[None]).sum(axis=2) / np.maximum((ab * ab).sum(axis=1), 1e-300)[None], 0, 1)
        gap = np.linalg.norm(w - u[..., None] * ab[None], axis=2).min(axis=1)
        assert gap.max() < 1e-9
    lim = stop.to_dict()["motion"]
    assert lim["peak_speed"] <= scene.vehicle.speed * (1 + 1e-9) and lim["peak_accel"] <= scene.vehicle.max_accel
    assert lim["peak_jerk"] == pytest.approx(scene.vehicle.max_jerk)
    assert linear.to_dict()["motion"]["peak_accel"] is None  # the ideal starts and turns at once
    # the heading turns at max_yaw_rate under stop (at once under linear)
    for r, fastest in ((stop, scene.vehicle.max_yaw_rate), (linear, None)):
        d = r.to_dict()["motion"]
        turns = (np.diff(d["yaw_deg"]) + 180.0) % 360.0 - 180.0
        rates = np.abs(turns) / np.diff(d["t"])
        if fastest is None:
            assert rates.max() > 1000  # a turn inside one sample step
        else:
            assert rates.max() <= fastest * (1 + 1e-9) and rates.max() > fastest / 2


def test_a_benchmark_flies_each_motion_and_labels_it(tmp_path):
    from typer.testing import CliRunner

    from sarpath.bench import Store, expand
    from sarpath.cli import app

    from helpers import wall_scene

    path = str(wall_scene().dump(tmp_path / "wall.yaml"))
    plain, = expand([path], ["prm"], [], [1], "ground_truth")
    linear, stop = expand([path], ["prm"], [], [1], "ground_truth", motion=["linear", "stop"])
    # the default motion adds nothing to a run's identity: runs stored before it existed stay valid
    assert linear.key == plain.key != stop.key and stop.loop["motion"] == "stop"
    with pytest.raises(ParameterError, match="--motion must be one of linear, stop, smooth, got 'fast'"):
        expand([path], ["prm"], [], [1], "ground_truth", motion=["fast"])
    r = CliRunner().invoke(app, ["bench", "--scenes", path, "--planners", "prm", "--seeds", "1", "--map",
                                 "ground_truth", "--motion", "linear,stop,smooth", "--out", str(tmp_path / "b")])
    assert r.exit_code == 0, r.output
    with Store(tmp_path / "b" / "bench.db") as store:
        runs = {run.loop_dict()["motion"]: run for run in store.runs()}
    assert runs["stop"].success and runs["linear"].success and runs["smooth"].success
    assert runs["stop"].distance_m == runs["linear"].distance_m and runs["stop"].sim_time_s > runs["linear"].sim_time_s
    # the timed motions are measured against the least time along the path they flew
    assert runs["linear"].time_bound_s is None
    for m in ("stop", "smooth"):
        assert 0 < runs[m].time_bound_s < runs[m].sim_time_s
    report = (tmp_path / "b" / "report.md").read_text()
    assert "ground_truth, stop motion" in report and "ground_truth, smooth motion" in report
    ratio = runs["smooth"].sim_time_s / runs["stop"].sim_time_s
    assert "## Motions compared" in report and f"| {ratio:.3f} |" in report
    assert f"smooth / stop **{ratio:.3f}**" in report
    # the generalization and held-out suites take a motion (tests/test_bench_suites.py); the thesis' does not
    r = CliRunner().invoke(app, ["bench", "--suite", "thesis", "--motion", "stop", "--out", str(tmp_path / "h")])
    assert r.exit_code == 2 and "a --suite flies its own maps and loop: leave out --motion" in r.output
