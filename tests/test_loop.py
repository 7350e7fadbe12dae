import copy
import json
import math
import pickle
from typing import ClassVar

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sarpath import LoopLimits, fly
from sarpath.onboard import way_out
from sarpath.mapping import ground_truth_grid
from sarpath.planners import ParameterError, PlannerParams, PlanOutcome, PlanStats, planner_params
from sarpath.scenario import SceneError, load_scene
from sarpath.sim import GroundTruth

from helpers import caged_goal_scene, wall_scene


class _StraightThrough:
    """A planner that ignores the map: its path is the straight line."""

    def plan(self, start, goal, world):
        return PlanOutcome.found([start, goal])


class StraightLineParams(PlannerParams):
    name: ClassVar[str] = "test-straight-line"
    title: ClassVar[str] = "straight line"

    def build(self, seed):
        return _StraightThrough()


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
    a, b, c = (fly(wall_scene(), "prm", seed=s) for s in (7, 7, 8))
    assert np.array_equal(a.trajectory, b.trajectory)
    assert a.iterations == b.iterations
    assert not np.array_equal(a.trajectory, c.trajectory)


def test_unreachable_goal_fails_with_a_reason_and_no_hang():
    r = fly(caged_goal_scene(), "prm", seed=0, limits=LoopLimits(max_consecutive_failures=5))
    assert not r.success
    assert "no path found in 5 consecutive iterations" in r.reason
    assert r.distance_m == 0.0


def test_iteration_scan_and_flight_time_caps_are_deterministic():
    r = fly(wall_scene(), "prm", seed=0, limits=LoopLimits(max_iterations=1))
    assert not r.success and "cap of 1 iterations" in r.reason
    r = fly(wall_scene(), "prm", seed=0, map_mode="sensor", limits=LoopLimits(max_scans=10))
    assert not r.success and "cap of 10 scans" in r.reason and r.scans == 10
    r = fly(wall_scene(), "prm", seed=0, limits=LoopLimits(max_flight_time_s=17.0))
    assert not r.success and "17 s of simulated flight" in r.reason
    assert 17.0 <= r.sim_time_s < 17.0 + 20.0 and r.sim_time_s == r.log[-1].sim_time_s
    # the simulated time is the distance over the speed plus a sensor period per iteration
    full = fly(wall_scene(), "prm", seed=0)
    assert full.sim_time_s == pytest.approx(full.distance_m / 1.0 + len(full.log) / 40.0)
    for bad in ({"max_wall_time_s": 1.0}, {"wall_guard_s": math.nan}, {"max_scans": 0}, {"wall_guard_s": True}):
        with pytest.raises((ValueError, TypeError)):
            LoopLimits(**bad)


def test_a_flight_too_slow_for_the_time_cap_is_refused_before_it_starts():
    with pytest.raises(ParameterError, match=r"vehicle.speed 0.1 m/s needs at least 155 s"):
        fly(wall_scene(vehicle={"speed": 0.1}), "prm", limits=LoopLimits(max_flight_time_s=100))
    with pytest.raises(SceneError, match=r"sensor.rate_hz 40.0 at vehicle.speed 0.01 m/s is 4,000 scans per metre"):
        wall_scene(vehicle={"speed": 0.01})


def test_the_wall_guard_marks_the_run_as_no_result(monkeypatch):
    import sarpath.loop as loop

    clock = iter(range(0, 10**6, 1000))
    monkeypatch.setattr(loop.time, "perf_counter", lambda: float(next(clock)))
    r = fly(wall_scene(), "prm", seed=0, limits=LoopLimits(wall_guard_s=1500.0))
    assert not r.success and r.guard_tripped and r.reason.startswith(loop.WALL_GUARD)


def test_start_or_goal_in_an_inflated_obstacle_is_refused():
    with pytest.raises(SceneError, match=r"start \[10.0, 3.0, 2.0\] is inside obstacles\[0\] inflated"):
        fly(wall_scene(start=[10.0, 3.0, 2.0]), "prm")
    # 0.3 m from the wall: clear of the box but inside its 0.5 m inflation.
    with pytest.raises(SceneError, match=r"goal .* inside obstacles\[0\] inflated by the vehicle radius 0.5"):
        fly(wall_scene(goal=[10.5, 3.0, 2.0]), "prm")


def test_bad_seed_and_parameters():
    with pytest.raises(ParameterError, match="seed"):
        fly(wall_scene(), "prm", seed=-1)
    with pytest.raises(ParameterError, match="prm.n_samples"):
        fly(wall_scene(), "prm", params={"n_samples": 0})


def test_result_serialises():
    d = fly(wall_scene(), "prm", seed=1).to_dict()
    assert d["success"] and d["params"]["n_samples"] == 150
    assert len(d["trajectory"]) == d["iterations"] + 1
    assert d["log"][0]["waypoint"] == d["trajectory"][1]
    # the core's statistics come out as JSON numbers, by name, in their declared order
    stats = json.loads(json.dumps(d))["log"][0]["stats"]
    assert list(stats) == ["samples_drawn", "samples_kept", "nodes", "edges_tried", "edges_kept", "expanded",
                           "sampling_s", "roadmap_s", "search_s", "total_s"]
    assert stats["samples_drawn"] == 150 >= stats["samples_kept"] > 0 and stats["total_s"] > 0


def test_a_plan_is_one_class_whoever_made_it():
    stats = PlanStats(samples_drawn=4, nodes=3, total_s=0.25)
    assert copy.deepcopy(stats) == pickle.loads(pickle.dumps(stats)) == stats != PlanStats()
    plan = PlanOutcome.found([[0, 0, 0], [3, 4, 0]], stats, {"reused": True})
    assert plan.ok and plan.length == 5.0 and plan.stats.nodes == 3 and plan.details == {"reused": True}
    assert plan.path.dtype == np.float64 and plan.path.shape == (2, 3)
    prm = planner_params("prm")
    native = prm.build(0).plan([2.0, 3.0, 2.0], [18.0, 3.0, 2.0], ground_truth_grid(
        GroundTruth.of(wall_scene())))
    assert type(native) is type(plan) and native.ok and native.stats.samples_drawn == prm.n_samples
    failed = PlanOutcome.failed("walled in")
    assert not failed.ok and failed.path is None and failed.reason == "walled in" and failed.stats == PlanStats()
    # a path the loop could not fly a step of is refused where it is made, not deep in the loop
    for bad, why in [([[1, 2, 3]], "1 point"), ([[0, 0, 0], [np.nan, 0, 0]], "NaN"), ([[0, 0], [1, 1]], "shape")]:
        with pytest.raises(ValueError, match=why):
            PlanOutcome.found(bad)


def test_the_loop_never_flies_what_its_own_map_blocks():
    """Whatever the planner returns: a straight line through the wall is cut
    where the map blocks it, and the vehicle stops there instead of crashing."""
    scene = wall_scene()
    r = fly(scene, params=StraightLineParams(), seed=0, limits=LoopLimits(max_consecutive_failures=3))
    assert not r.success and "blocked on the planner's own map" in r.reason
    assert r.collision_point is None
    assert GroundTruth.of(scene).segments_free(r.trajectory[:-1], r.trajectory[1:]).all()
    assert r.guarded_segments >= 1 and 9.0 < r.trajectory[-1][0] < 9.5  # the inflated wall starts at 9.3


def test_readme_example_reaches_the_goal():
    """GPRM checks its edge to a goal outside its grid only inside the grid;
    the loop checks the whole segment and flies its free part."""
    r = fly(load_scene("demo"), planner="gprm", params={"grid_cells": "6x8"}, seed=3)
    assert r.success, r.reason
    assert GroundTruth.of(load_scene("demo")).segments_free(r.trajectory[:-1], r.trajectory[1:]).all()
    assert r.guarded_segments >= 1


def test_a_collision_is_located_and_drawn_as_a_failure(tmp_path):
    from sarpath.viz import plot_trajectory

    scene = wall_scene()
    r = fly(scene, params=StraightLineParams(), seed=0, loop={"guard_segment": False})
    assert not r.success and r.reason.startswith("collision")
    x = r.collision_point[0]
    assert 9.3 <= x <= 9.5 and r.collision_point[1:] == [3.0, 2.0]
    out = plot_trajectory(scene, r, tmp_path / "t.png")
    assert out.stat().st_size > 10_000


def _stranding_scene():
    """The start's voxel centre 0.65 m from a wall: free on the true grid
    (marked within 0.59 m), but the map built in flight marks the voxel in
    front of the wall's surface, whose face is 0.55 m away, so the
    vehicle's own voxel turns occupied with the first scan."""
    return wall_scene(start=[9.15, 3.0, 2.0], map="sensor", mapping={"max_range": 6.0},
                      sensor={"type": "hokuyo", "mount": {"spin": {"rate_hz": 1}}})


def test_recovery_unstrands_a_vehicle_the_map_closed_in():
    scene = _stranding_scene()
    stuck = fly(scene, "prm", seed=0, loop={"recover": False}, limits=LoopLimits(max_consecutive_failures=5))
    assert not stuck.success and "5 consecutive" in stuck.reason and stuck.distance_m == 0.0
    r = fly(scene, "prm", seed=0, limits=LoopLimits(max_consecutive_failures=5))
    assert r.recoveries >= 1 and r.log[0].recovered
    assert r.success, r.reason
    assert GroundTruth.of(scene).segments_free(r.trajectory[:-1], r.trajectory[1:]).all()


def test_a_goal_the_map_closes_is_reached_at_the_nearest_free_voxel_within_the_tolerance():
    """The goal 0.65 m behind the wall: the map built in flight marks the
    voxel in front of the wall's far face, 0.55 m away, and so closes the
    goal's own voxel; no plan ends there."""
    scene = wall_scene(goal=[10.85, 3.0, 2.0], map="sensor", mapping={"max_range": 6.0},
                       sensor={"type": "hokuyo", "mount": {"spin": {"rate_hz": 1}}})
    limits = LoopLimits(max_consecutive_failures=5)
    for planner in ("prm", "gprm_route"):
        stuck = fly(scene, planner, seed=0, loop={"recover": False}, limits=limits)
        assert not stuck.success and "5 consecutive" in stuck.reason, stuck.reason
        assert not stuck.mapper.grid.points_free(np.array([scene.goal]))[0]
        r = fly(scene, planner, seed=0, limits=limits)
        assert r.success, r.reason
        end = r.trajectory[-1]
        assert 0 < np.linalg.norm(end - scene.goal) <= scene.goal_tolerance
        assert r.mapper.grid.points_free(end.reshape(1, 3))[0]
        assert GroundTruth.of(scene).segments_free(r.trajectory[:-1], r.trajectory[1:]).all()


class _ClosedAround:
    """A map that blocks everything within `reach` of `centre`."""

    def __init__(self, centre, reach):
        self.centre, self.reach = np.asarray(centre, dtype=np.float64), reach

    def points_free(self, points):
        return np.linalg.norm(points - self.centre, axis=1) > self.reach

    def nearest_free(self, p, max_distance):
        return None


def _on_polyline(q, polyline) -> float:
    """Distance from point q to the polyline."""
    a, b = polyline[:-1], polyline[1:]
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", q - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + d * t[:, None] - q, axis=1)))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(*[st.floats(-5.0, 5.0)] * 3), min_size=2, max_size=6),
       st.floats(0.02, 3.0))
def test_recovery_backs_off_along_the_flown_path_no_further_than_the_map_asks(corners, reach):
    scene = wall_scene(map="sensor")
    trajectory = [np.asarray(c, dtype=np.float64) for c in corners]
    flown, here = np.asarray(trajectory), trajectory[-1]
    world = _ClosedAround(here, reach)
    moves = way_out(world, trajectory, scene)
    if moves is None:
        # The last read is the flown path's far end: only blocked there can nothing be free.
        assert not world.points_free(flown[:1])[0]
        return
    path = np.vstack([here, *moves])
    # Every move lies on the flown path (free in truth), retracing it, to a free point.
    assert max(_on_polyline(q, flown) for q in path) < 1e-9
    backed = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    assert backed <= np.linalg.norm(np.diff(flown, axis=0), axis=1).sum() + 1e-9
    assert world.points_free(path[-1:])[0]
    # Where the way back leaves the closed space once and for all, it stops
    # within half a voxel of leaving it.
    behind, free = _read_behind(flown, world)
    if free.any() and free[np.argmax(free):].all():
        assert backed <= behind[np.argmax(free)] + 0.5 * scene.grid.resolution + 1e-3


def _read_behind(flown, world) -> tuple[np.ndarray, np.ndarray]:
    """The flown path read back from its end every millimetre: how far back, and free or not."""
    back = flown[::-1]
    done, far, free = 0.0, [], []
    for a, b in zip(back[:-1], back[1:]):
        n = max(2, int(np.linalg.norm(b - a) / 1e-3))
        t = np.linspace(0.0, 1.0, n)[:, None]
        far.append(done + t[:, 0] * np.linalg.norm(b - a))
        free.append(world.points_free(a + (b - a) * t))
        done += np.linalg.norm(b - a)
    return np.concatenate(far), np.concatenate(free)


def test_recovery_backs_off_a_few_centimetres_not_to_the_last_corner():
    """Closed in 5 m after the last corner, by 0.2 m: the vehicle backs off
    0.2-0.25 m along its last leg, not the 5 m to the corner."""
    scene = wall_scene(map="sensor")
    trajectory = [np.array([1.0, 3.0, 2.0]), np.array([2.0, 3.0, 2.0]), np.array([7.0, 3.0, 2.0])]
    moves = way_out(_ClosedAround(trajectory[-1], 0.2), trajectory, scene)
    assert len(moves) == 1
    assert 0.2 < 7.0 - moves[0][0] <= 0.25 and moves[0][1:].tolist() == [3.0, 2.0]


def test_thesis_profile_flies_to_p2_without_turning_and_counts_flown_iterations():
    a = fly(caged_goal_scene(), "prm", seed=0, loop="thesis", limits=LoopLimits(max_consecutive_failures=4))
    assert a.loop["profile"] == "thesis" and not a.loop["stop_short"] and not a.loop["turn_on_failure"]
    assert a.iterations == 0 and len(a.log) == 4  # four failed plans, none flew
    b = fly(wall_scene(), "prm", seed=3, loop="thesis")
    assert b.success and b.iterations == sum(i.planned for i in b.log)


@pytest.mark.slow
@pytest.mark.parametrize("frontier", ["straight", "round"])
def test_where_unknown_space_blocks_the_vehicle_explores_towards_the_goal(frontier):
    """With `unknown: occupied` no plan reaches a goal nobody has seen; the
    loop flies to the frontier nearest it (by either rule), and the goal
    comes into view."""
    scene = wall_scene(map="sensor", mapping={"max_range": 6.0, "unknown": "occupied"},
                       sensor={"type": "hokuyo", "mount": {"spin": {"rate_hz": 1}}}, vehicle={"speed": 2.0})
    stuck = fly(scene, "gprm_route", seed=0, loop={"subgoal": False}, limits=LoopLimits(max_consecutive_failures=5))
    assert not stuck.success and stuck.distance_m < 1e-9
    r = fly(scene, "gprm_route", seed=0, loop={"frontier": frontier})
    assert r.loop["frontier"] == frontier
    assert r.success, r.reason
    assert sum(i.subgoal for i in r.log) >= 1
    assert GroundTruth.of(scene).segments_free(r.trajectory[:-1], r.trajectory[1:]).all()


def test_fly_defaults_to_the_recommended_planner_as_the_cli_does():
    from sarpath.planners import RECOMMENDED

    assert fly(wall_scene(), seed=0).planner == RECOMMENDED



def test_a_failed_plan_blind_with_unknown_space_occupied_is_followed_by_a_look_round():
    from sarpath.onboard import LOOK_S

    # A rigid level laser never sees round the vehicle's body: past the
    # start's own sphere (seen free) every plan fails.
    scene = wall_scene(sensor={"type": "hokuyo"}, mapping={"unknown": "occupied"})
    limits = LoopLimits(max_consecutive_failures=3)

    def failures(look_around: bool):
        r = fly(scene, seed=0, map_mode="sensor", limits=limits, loop={"look_around": look_around})
        assert not r.success and r.reason.startswith("no path found in 3 consecutive iterations")
        return [it.scans for it in r.log if not it.planned]

    looked, still = failures(True), failures(False)
    # the first two failures each hover LOOK_S of scans; the last gives up
    rate = scene.sensor.params.rate_hz
    assert len(looked) == len(still) == 3
    assert [a - b for a, b in zip(looked, still)] == [round(LOOK_S * rate)] * 2 + [0]


def test_a_point_within_a_millimetre_over_the_vehicle_keeps_its_heading():
    from sarpath.loop import _heading

    a = np.array([1.0, 2.0, 1.5])
    assert _heading(a, a + [1e-9, 0.0, 0.5], 30.0) == 30.0  # a rounding in where a move ended
    assert _heading(a, a + [0.0, 5e-4, 0.0], -45.0) == -45.0
    assert _heading(a, a + [0.0, 2e-3, 0.0], -45.0) == 90.0


def test_the_frontier_rule_is_a_loop_option_named_in_its_error_and_left_out_of_files_at_its_default():
    from sarpath.bench.campaign import scene_hash
    from sarpath.scenario import parse_scene

    scene = load_scene("demo")
    data = scene.to_yaml_dict()
    assert "frontier" not in data.get("loop", {})  # the default is not written: stored runs keep their keys
    here = scene.base_dir
    with pytest.raises(SceneError, match="loop.frontier"):
        parse_scene({**data, "loop": {"frontier": "nearest"}}, base_dir=here)
    rounded = parse_scene({**data, "loop": {"frontier": "round"}}, base_dir=here)
    assert rounded.loop.frontier == "round" and rounded.to_yaml_dict()["loop"]["frontier"] == "round"
    assert scene_hash(rounded) != scene_hash(scene) == scene_hash(parse_scene(data, base_dir=here))
