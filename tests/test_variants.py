"""The variants beyond the thesis pass a generated maze that the thesis'
PRM with 50 samples cannot (issue "Fly any site")."""

import json

import pytest

from sarpath import _core, fly
from sarpath.mapping import FlightMap, ground_truth_grid
from sarpath.planners import planners
from sarpath.scenegen import generate
from sarpath.sim import GroundTruth

from helpers import need_data

VARIANTS = sorted(name for name, cls in planners().items() if cls.kind == "variant")


@pytest.fixture(scope="module")
def maze():
    return generate("maze", 1, (16.0, 16.0, 3.0))


@pytest.mark.parametrize("seed", range(3))
def test_the_thesis_prm_with_50_samples_cannot_pass_it(maze, seed):
    r = fly(maze, "prm", {"n_samples": 50}, seed=seed)
    assert not r.success and "no path" in r.reason


def test_every_variant_is_tried():
    assert {"prm_grow", "prm_star", "gprm_route", "pprm_carry"} <= set(VARIANTS)


@pytest.mark.parametrize("planner", VARIANTS)
def test_each_variant_reaches_the_goal_on_free_segments(maze, planner):
    r = fly(maze, planner, seed=0)
    assert r.success, r.reason
    assert GroundTruth.of(maze).segments_free(r.trajectory[:-1], r.trajectory[1:]).all()


def _expanded(world, unseen_cost, start, goal):
    planner = _core.Planner("gprm_route", json.dumps({"unseen_cost": unseen_cost}), 0)
    plan = planner.plan(start, goal, world)
    assert plan.ok, plan.reason
    return plan.stats.expanded


def test_gprm_route_weighs_the_space_a_map_built_in_flight_has_not_seen(maze):
    # Nothing seen yet, unknown space free: every coarse move is a gamble, so
    # weighing them up leaves A*'s length-only heuristic short and it expands
    # more; on the true map nothing is unseen and the search is the same.
    assert maze.mapping.unknown == "free"
    blind = FlightMap(maze).grid
    start, goal = list(maze.start), list(maze.goal)
    assert _expanded(blind, 4.0, start, goal) > _expanded(blind, 1.0, start, goal)
    truth = ground_truth_grid(GroundTruth.of(maze))
    assert _expanded(truth, 4.0, start, goal) == _expanded(truth, 1.0, start, goal)


def test_unseen_cost_below_one_is_refused_naming_it():
    with pytest.raises(ValueError, match="unseen_cost"):
        planners()["gprm_route"](unseen_cost=0.5)


def test_a_negative_seal_is_refused_naming_it():
    with pytest.raises(ValueError, match="seal"):
        planners()["gprm_route"](seal=-0.5)


def test_sealing_the_laser_s_stripes_shortens_a_blind_flight_in_a_moving_ai_crop():
    # A vehicle of 0.05 m on 0.25 m voxels: inflation leaves the unseen
    # stripes between the spinning laser's scan planes open, and unsealed
    # the vehicle tries one after another (docs/planners.md, "Sealing").
    from sarpath.scenario import data_root
    from sarpath.scenegen.movingai import crop_scene

    path = data_root() / "movingai-3d" / "Simple.3dmap"
    need_data(path)
    crop = crop_scene(path, query=2, solid=True).scene
    crop = crop.replace(mapping={**crop.mapping.model_dump(), "unknown": "free"})
    truth = GroundTruth.of(crop)
    flown = {}
    for seal in (0.0, 1.5):
        r = fly(crop, "gprm_route", {"seal": seal}, seed=0, map_mode="sensor")
        assert r.success, r.reason
        assert truth.segments_free(r.trajectory[:-1], r.trajectory[1:]).all()
        flown[seal] = (r.distance_m, sum(bool(i.details and i.details["sealed"]) for i in r.log if i.planned))
    assert flown[0.0][1] == 0 and flown[1.5][1] > 0
    assert flown[1.5][0] < 0.85 * flown[0.0][0], flown
