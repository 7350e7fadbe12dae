"""OMPL's planners as peers in the loop: same world, same plan dict, paths
judged by the exact checker on the ground truth."""

import sys

import numpy as np
import pytest
from typer.testing import CliRunner

pytest.importorskip("ompl")

from sarpath import fly  # noqa: E402
from sarpath.cli import app  # noqa: E402
from sarpath.mapping import ground_truth_grid  # noqa: E402
from sarpath.planners import ParameterError, PlanStats, planner_params  # noqa: E402
from sarpath.planners.ompl import OMPL_PLANNERS, OmplParams  # noqa: E402
from sarpath.scenario import load_scene  # noqa: E402
from sarpath.sim import GroundTruth  # noqa: E402

from helpers import caged_goal_scene, wall_scene  # noqa: E402

@pytest.fixture(scope="module")
def wall():
    scene = wall_scene()
    truth = GroundTruth.of(scene)
    return scene, truth, ground_truth_grid(truth)


@pytest.mark.parametrize("planner", OMPL_PLANNERS)
@pytest.mark.parametrize("simplify", [True, False])
def test_each_planner_finds_an_exact_free_path(planner, simplify, wall):
    scene, truth, grid = wall
    params = planner_params(f"ompl:{planner}", overrides={"simplify": simplify})
    plan = params.build(seed=3).plan(list(scene.start), list(scene.goal), grid)
    assert plan.ok, plan.reason
    path = plan.path
    assert path.shape[1] == 3 and len(path) >= 3  # the wall forces a detour
    assert np.array_equal(path[0], scene.start) and np.array_equal(path[-1], scene.goal)
    # Judged on the true obstacles by the exact checker, not by OMPL.
    assert truth.segments_free(path[:-1], path[1:]).all()
    assert plan.length == pytest.approx(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    assert plan.length > 16.0
    stats = plan.stats
    assert isinstance(stats, PlanStats)
    assert stats.nodes >= 2 and 0 < stats.edges_kept <= stats.edges_tried
    assert stats.samples_kept <= stats.samples_drawn
    assert stats.total_s >= stats.roadmap_s > 0


def test_no_path_is_a_failure_with_a_reason():
    scene = caged_goal_scene()
    grid = ground_truth_grid(GroundTruth.of(scene))
    plan = planner_params("ompl:RRTConnect", overrides={"time_limit": 0.05}).build(0).plan(
        list(scene.start), list(scene.goal), grid)
    assert not plan.ok and plan.path is None
    assert "OMPL RRTConnect: no exact solution in 0.05 s" in plan.reason
    assert plan.stats.edges_tried > plan.stats.edges_kept


@pytest.mark.parametrize("seed", [0, 1])
def test_flies_the_demo_to_the_goal_without_collision(seed):
    scene = load_scene("demo")
    r = fly(scene, "ompl:RRTConnect", seed=seed, map_mode="ground_truth")
    assert r.success and r.reason == "goal reached", r.reason
    assert r.planner == "ompl:RRTConnect" and r.params["time_limit"] == 0.1
    assert GroundTruth.of(scene).segments_free(r.trajectory[:-1], r.trajectory[1:]).all()
    assert r.min_clearance_m > 0


def test_flies_on_the_map_built_in_flight():
    scene = wall_scene(vehicle={"radius": 0.5, "speed": 4.0}, mapping={"max_range": 8.0})
    r = fly(scene, "ompl:RRTConnect", seed=1, map_mode="sensor")
    assert r.success, r.reason
    assert GroundTruth.of(scene).segments_free(r.trajectory[:-1], r.trajectory[1:]).all()


@pytest.mark.parametrize("planner, params", [
    ("ompl:RRTConnect", {}),
    # A plan is reproducible when the planner stops on its own before the
    # clock does: the optimising planners at their first solution, with
    # time to spare for it (RRT* needs up to 0.1 s on the demo).
    ("ompl:RRT*", {"first_solution": True, "time_limit": 10}),
    ("ompl:BIT*", {"first_solution": True, "time_limit": 10}),
])
def test_same_seed_same_flight(planner, params):
    a, b, c = (fly("demo", planner, params=dict(params), seed=s, map_mode="ground_truth") for s in (1, 1, 2))
    assert a.success and c.success
    assert np.array_equal(a.trajectory, b.trajectory)
    assert not np.array_equal(a.trajectory, c.trajectory)


def test_names_and_spellings():
    p = planner_params("ompl:RRT*", overrides={"time_limit": "0.05", "simplify": "false", "range": "none"})
    assert isinstance(p, OmplParams) and p.ompl_planner == "RRTstar" and p.name == "ompl:RRTstar"
    assert p.time_limit == 0.05 and p.simplify is False and p.range is None
    assert p.title == "OMPL RRTstar"
    assert ("OMPL planner", "RRTstar") in p.table() and ("Range (m)", "-") in p.table()
    assert planner_params("ompl:PRM*").ompl_planner == "PRMstar"
    assert planner_params("ompl:BIT*").ompl_planner == "BITstar"
    assert planner_params("ompl:RRTConnect", {"range": 2.0}).range == 2.0  # a scene's preset


@pytest.mark.parametrize("name, overrides, message", [
    ("ompl:FMT", {}, r"unknown planner 'ompl:FMT'; known planners: prm, gprm, pprm, .*ompl:RRTConnect"),
    ("ompl:", {}, "unknown planner 'ompl:'"),
    ("astar*", {}, r"unknown planner 'astar\*'; known planners: prm, gprm, pprm"),
    ("ompl:RRTConnect", {"time_limit": "0"}, r"ompl:RRTConnect.time_limit: .*greater than 0, got '0'"),
    ("ompl:RRTConnect", {"time_limit": "nan"}, r"ompl:RRTConnect.time_limit"),
    ("ompl:RRTConnect", {"time_limit": "3600"}, r"ompl:RRTConnect.time_limit: .*less than or equal to 60"),
    ("ompl:RRTConnect", {"range": "-1"}, r"ompl:RRTConnect.range"),
    ("ompl:BITstar", {"range": "2"}, "(?i)range applies to RRTConnect and RRTstar only, not BITstar"),
    ("ompl:RRTConnect", {"n_samples": "100"}, r"ompl:RRTConnect: unknown parameter 'n_samples' \(known: .*time_limit"),
    ("ompl:RRTConnect", {"planner": "PRM"}, r"ompl:RRTConnect: unknown parameter 'planner'"),
])
def test_bad_names_and_parameters(name, overrides, message):
    with pytest.raises(ParameterError, match=message):
        planner_params(name, overrides=overrides)


def test_without_ompl_the_error_says_how_to_install_it(monkeypatch):
    params = planner_params("ompl:RRTConnect")  # parameters need no ompl
    monkeypatch.setitem(sys.modules, "ompl", None)
    with pytest.raises(ParameterError, match=r"pip install 'sarpath\[ompl\]'"):
        fly(wall_scene(), params=params)


def test_cli_runs_an_ompl_planner():
    runner = CliRunner()
    r = runner.invoke(app, ["run", "demo", "--planner", "ompl:RRTConnect", "--seed", "1",
                            "--set", "time_limit=0.05"])
    assert r.exit_code == 0, r.output
    assert "OMPL RRTConnect" in r.output and "goal reached" in r.output and "Time per plan (s)" in r.output
    r = runner.invoke(app, ["run", "demo", "--planner", "ompl:FMT"])
    assert r.exit_code == 2 and "unknown planner 'ompl:FMT'" in r.output


def test_a_budget_of_checks_stops_an_optimising_planner_at_the_same_place_every_time(wall):
    # BIT* improving its path (no first_solution) would run to its clock,
    # wherever the machine's load lets it get; a budget of checks stops it at
    # the same state every time, the time limit out of reach.
    scene, truth, grid = wall
    params = planner_params("ompl:BIT*", overrides={"max_checks": 3000, "time_limit": 60})
    plans = [params.build(seed=5).plan(list(scene.start), list(scene.goal), grid) for _ in range(2)]
    assert all(p.ok for p in plans), plans[0].reason
    assert np.array_equal(plans[0].path, plans[1].path)
    checks = plans[0].stats.samples_drawn + plans[0].stats.edges_tried
    assert 3000 <= checks < 3300  # the budget stopped it, not its 60 s clock
    assert truth.segments_free(plans[0].path[:-1], plans[0].path[1:]).all()


def test_a_budget_of_checks_is_named_when_no_path_is_found():
    scene = caged_goal_scene()
    grid = ground_truth_grid(GroundTruth.of(scene))
    plan = planner_params("ompl:RRTConnect", overrides={"max_checks": 500}).build(0).plan(
        list(scene.start), list(scene.goal), grid)
    assert not plan.ok and "no exact solution in 0.1 s or 500 checks" in plan.reason
    assert 500 <= plan.stats.samples_drawn + plan.stats.edges_tried < 1000


def test_a_blocked_goal_fails_at_once_instead_of_waiting_for_the_clock(wall):
    # OMPL would wait for a valid goal until its time limit, checking nothing.
    scene, truth, grid = wall
    params = planner_params("ompl:BIT*", overrides={"max_checks": 2000, "time_limit": 30})
    plan = params.build(seed=0).plan(list(scene.start), [10.0, 3.0, 2.0], grid)
    assert not plan.ok and plan.reason == "OMPL BITstar: the goal is blocked on the planner's map"
    # refused before OMPL ran: not one of the 2,000 checks its clock would have let it spend
    assert plan.stats.samples_drawn + plan.stats.edges_tried == 0
