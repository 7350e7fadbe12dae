"""The variants beyond the thesis pass a generated maze that the thesis'
PRM with 50 samples cannot (issue "Fly any site")."""

import pytest

from sarpath import fly
from sarpath.planners import planners
from sarpath.scenegen import generate
from sarpath.sim import GroundTruth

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
