import math

import numpy as np
import pytest

from sarpath import LoopLimits, fly
from sarpath.planners import ParameterError
from sarpath.scenario import SceneError
from sarpath.sim import GroundTruth

from helpers import caged_goal_scene, wall_scene


def test_loop_reaches_the_goal_and_every_segment_is_checked():
    scene = wall_scene()
    r = fly(scene, "prm", seed=3)
    assert r.success and r.reason == "goal reached"
    assert np.linalg.norm(r.trajectory[-1] - np.array(scene.goal)) <= scene.goal_tolerance
    assert r.iterations == len(r.planning_times_s) >= 2
    assert r.distance_m == pytest.approx(np.linalg.norm(np.diff(r.trajectory, axis=0), axis=1).sum())
    # Independently of the loop: the flown path is collision free.
    truth = GroundTruth.of(scene)
    assert truth.segments_free(r.trajectory[:-1], r.trajectory[1:]).all()
    gaps = truth.segments_distance(r.trajectory[:-1], r.trajectory[1:]) - scene.vehicle.radius
    assert r.min_clearance_m == pytest.approx(gaps.min()) and r.min_clearance_m > 0
    # The straight line is 16 m; the gap forces a detour.
    assert r.distance_m > 16.0


def test_same_seed_same_flight():
    a, b, c = (fly(wall_scene(), seed=s) for s in (7, 7, 8))
    assert np.array_equal(a.trajectory, b.trajectory)
    assert a.iterations == b.iterations
    assert not np.array_equal(a.trajectory, c.trajectory)


def test_unreachable_goal_fails_with_a_reason_and_no_hang():
    r = fly(caged_goal_scene(), seed=0, limits=LoopLimits(max_consecutive_failures=5))
    assert not r.success
    assert "no path found in 5 consecutive iterations" in r.reason
    assert r.distance_m == 0.0


def test_iteration_and_time_caps():
    r = fly(wall_scene(), seed=0, limits=LoopLimits(max_iterations=1))
    assert not r.success and "cap of 1 iterations" in r.reason
    with pytest.raises(ValueError, match="max_wall_time_s"):
        LoopLimits(max_wall_time_s=math.nan)


def test_start_or_goal_in_an_inflated_obstacle_is_refused():
    with pytest.raises(SceneError, match=r"start \[10.0, 3.0, 2.0\] is inside an obstacle"):
        fly(wall_scene(start=[10.0, 3.0, 2.0]))
    # 0.3 m from the wall: clear of the box but inside its 0.5 m inflation.
    with pytest.raises(SceneError, match="goal .* inside an obstacle inflated by the vehicle radius 0.5"):
        fly(wall_scene(goal=[10.5, 3.0, 2.0]))


def test_bad_seed_and_parameters():
    with pytest.raises(ParameterError, match="seed"):
        fly(wall_scene(), seed=-1)
    with pytest.raises(ParameterError, match="prm.n_samples"):
        fly(wall_scene(), params={"n_samples": 0})


def test_result_serialises():
    d = fly(wall_scene(), seed=1).to_dict()
    assert d["success"] and d["params"]["n_samples"] == 150
    assert len(d["trajectory"]) == d["iterations"] + 1
    assert d["log"][0]["waypoint"] == d["trajectory"][1]
