"""GPRM and PPRM through the Python front, and the one planner interface."""

import numpy as np
import pytest

from sarpath import fly
from sarpath.mapping import ground_truth_grid
from sarpath.planners import ParameterError, planner_params
from sarpath.planners.native import GprmParams, PprmParams
from sarpath.sim import GroundTruth

from helpers import wall_scene


@pytest.fixture(scope="module")
def wall():
    scene = wall_scene()
    truth = GroundTruth.of(scene)
    return scene, truth, ground_truth_grid(truth)


@pytest.mark.parametrize("planner", ["prm", "gprm", "pprm"])
def test_each_planner_flies_and_every_segment_is_exact_free(planner, wall):
    scene, truth, _ = wall
    r = fly(scene, planner, {"k_neighbours": 10}, seed=2)
    assert r.success, r.reason
    assert truth.segments_free(r.trajectory[:-1], r.trajectory[1:]).all()
    again = fly(scene, planner, {"k_neighbours": 10}, seed=2)
    assert np.array_equal(r.trajectory, again.trajectory)


def test_gprm_plans_inside_its_grid(wall):
    scene, _, grid = wall
    params = GprmParams(grid_cells=(6, 8), samples_per_cell=2, k_neighbours=10)
    plan = params.build(0).plan(list(scene.start), list(scene.goal), grid)
    assert plan.ok
    assert plan.stats.samples_drawn == 6 * 8 * 2
    # All waypoints but the goal lie in the 6 x 8 m grid around the start.
    inner = plan.path[:-1]
    assert np.all(np.abs(inner[:, 0] - scene.start[0]) <= 3.0 + 1e-9)
    assert np.all(np.abs(inner[:, 1] - scene.start[1]) <= 4.0 + 1e-9)
    assert np.allclose(plan.path[-1], scene.goal)


def test_pprm_reports_its_particles(wall):
    scene, _, _ = wall
    r = fly(scene, "pprm", {"initial_samples": 150, "k_neighbours": 10, "accept_probability": 0.25}, seed=1)
    assert r.success
    first = r.log[0].details
    assert first["resampled"] and first["paths_found"] == 2
    assert first["weights"][0] >= first["weights"][1]
    assert sum(first["weights"]) == pytest.approx(1.0)
    # Later iterations reuse what the previous one carried, unless resampled.
    reused = [(prev, cur) for prev, cur in zip(r.log, r.log[1:])
              if prev.details["particles_carried"] >= 1 and not cur.details["resampled"]]
    assert reused, "no iteration reused carried particles: nothing checked"
    assert all(cur.stats.samples_drawn <= prev.details["particles_carried"] for prev, cur in reused)


@pytest.mark.parametrize(
    "planner, overrides, message",
    [
        ("gprm", {"grid_cells": "0x3"}, "grid_cells"),
        ("gprm", {"grid_cells": "12by24"}, "12by24"),
        ("gprm", {"cell_size": "-1"}, "gprm.cell_size"),
        ("gprm", {"samples_per_cell": "0"}, "gprm.samples_per_cell"),
        ("pprm", {"accept_probability": "1.5"}, "pprm.accept_probability"),
        ("pprm", {"n_paths": "0"}, "pprm.n_paths"),
        ("pprm", {"initial_samples": "-3"}, "pprm.initial_samples"),
        ("pprm", {"jitter": "nan"}, "pprm.jitter"),
    ],
)
def test_bad_parameters(planner, overrides, message):
    with pytest.raises(ParameterError, match=message):
        planner_params(planner, {}, overrides)


def test_grid_that_does_not_fit_the_vehicle_or_the_scene(wall):
    scene, _, _ = wall
    with pytest.raises(ParameterError, match="narrower than the vehicle"):
        fly(scene, "gprm", {"grid_cells": "1x1", "cell_size": "0.5"})
    with pytest.raises(ParameterError, match="over ten times the flight volume"):
        fly(scene, "gprm", {"grid_cells": "500x10"})


def test_grid_cells_forms_and_table():
    assert planner_params("gprm", {}, {"grid_cells": "12x24"}).grid_cells == (12, 24)
    assert planner_params("gprm", {"grid_cells": [8, 24]}).grid_cells == (8, 24)
    rows = dict(planner_params("gprm", {"grid_cells": [6, 8]}).table())
    assert rows["Grid (X*Y cells)"] == "6x8" and rows["Cell size (m)"] == "1"
    rows = dict(PprmParams(n_paths=2, accept_probability=0.25).table())
    assert rows["Paths"] == "2" and rows["Accept probability"] == "0.25"
