"""The native baselines (declared in their Rust files,
`crates/sarpath-core/src/planner/`) in the receding-horizon loop: registered
like any planner, flying the built-in demo scene and a small maze to the
goal with every flown segment judged by the exact checker on the ground
truth, and the thesis' three scenes on the known map, where a method that
cannot get through fails cleanly with its reason."""

import re
from pathlib import Path

import numpy as np
import pytest

import sarpath
from sarpath import _core
from sarpath.mapping import ground_truth_grid
from sarpath.planners import ParameterError, PlannerParams, planner_class, planner_params, planners
from sarpath.planners.native import native_planners
from sarpath.sim import GroundTruth

from helpers import small_maze_scene

BASELINES = [cls.name for cls in native_planners() if cls.kind == "baseline"]

#: (scene, planner) -> what the failure's reason says: the methods' own
#: limits, not errors. Potential fields stop in the local minimum before a
#: wall (the doorway is off the straight line); the trapezoidal slice at
#: the vehicle's altitude does not hold the way over a sill or through a
#: window above it.
FAILS = {
    ("demo", "potential_field"): "local minimum",
    ("demo", "trapezoidal"): "no way through the cells at the vehicle's altitude",
    ("small-maze", "potential_field"): "local minimum",
    ("window", "potential_field"): "local minimum",
    ("window", "trapezoidal"): "no way through the cells at the vehicle's altitude",
    ("maze", "potential_field"): "local minimum",
    ("rescue", "potential_field"): "local minimum",
}


def judged(scene, result):
    truth = GroundTruth.of(scene)
    free = truth.segments_free(result.trajectory[:-1], result.trajectory[1:])
    assert free.all(), f"{result.planner}: blocked segments {np.flatnonzero(~free).tolist()}"


def check_flight(scene, name, result, record_property):
    record_property(f"{scene.name}-{name}", f"success={result.success} iterations={result.iterations} "
                                            f"distance={result.distance_m:.2f} reason={result.reason}")
    judged(scene, result)
    expected = FAILS.get((scene.name, name))
    if expected is None:
        assert result.success, f"{scene.name} {name}: {result.reason}"
        assert np.linalg.norm(result.trajectory[-1] - np.asarray(scene.goal)) <= scene.goal_tolerance
    else:
        assert not result.success
        assert expected in result.reason, result.reason
        assert all(it.reason for it in result.log if not it.planned)


def test_every_baseline_is_registered_with_a_summary_and_described_fields():
    known = planners()
    for cls in native_planners():
        if cls.kind != "baseline":
            continue
        assert known[cls.name] is cls and planner_class(cls.name) is cls
        assert cls.kind == "baseline" and cls.summary and "\n" not in cls.summary
        own = set(cls.model_fields) - set(PlannerParams.model_fields)
        assert own, cls.name
        for field in own:
            assert cls.model_fields[field].description, f"{cls.name}.{field}"
    registered = {name for name, cls in known.items() if cls.kind == "baseline"}
    assert set(BASELINES) == registered
    assert {"dijkstra", "astar", "theta_star", "rrt", "potential_field", "voronoi", "trapezoidal"} <= registered
    assert registered <= set(_core.Planner.names())


@pytest.mark.parametrize("name", BASELINES)
@pytest.mark.parametrize("scene", ["demo", "small-maze"])
def test_flies_the_demo_and_a_small_maze(scene, name, record_property):
    s = small_maze_scene() if scene == "small-maze" else sarpath.load_scene(scene)
    r = sarpath.fly(s, planner=name, seed=3)
    check_flight(s, name, r, record_property)
    again = sarpath.fly(s, planner=name, seed=3)
    assert np.array_equal(r.trajectory, again.trajectory)


@pytest.mark.slow
@pytest.mark.parametrize("name", BASELINES)
@pytest.mark.parametrize("scene", ["window", "maze", "rescue"])
def test_thesis_scenes_on_the_known_map(scene, name, record_property):
    s = sarpath.load_scene(scene)
    r = sarpath.fly(s, planner=name, seed=1, map_mode="ground_truth")
    check_flight(s, name, r, record_property)


def test_dstar_lite_reuses_its_search_on_the_map_built_in_flight():
    # A level laser, short beams, a fast vehicle: few cheap scans.
    s = small_maze_scene(vehicle={"radius": 0.4, "speed": 4.0}, mapping={"max_range": 4.0})
    r = sarpath.fly(s, planner="dstar_lite", seed=0, map_mode="sensor")
    judged(s, r)
    assert r.success, r.reason
    details = [it.details for it in r.log if it.details]
    assert details[0]["initialised"] and not any(d["initialised"] for d in details[1:])
    assert any(d["changed_voxels"] > 0 for d in details[1:])
    # Repairs cost less than the first search.
    assert np.median([d["expanded"] for d in details[1:]]) < details[0]["expanded"]


def test_blocked_start_and_unreachable_goal_are_clean_failures():
    s = small_maze_scene()
    grid = ground_truth_grid(GroundTruth.of(s))
    inside_wall, beyond = [4.0, 4.0, 1.5], [11.0, 11.0, 9.0]
    for name in BASELINES:
        planner = planner_params(name).build(0)
        for start, goal in [(inside_wall, list(s.goal)), (list(s.start), beyond), (list(s.start), inside_wall)]:
            out = planner.plan(start, goal, grid)
            assert not out.ok and out.reason, (name, start, goal)


@pytest.mark.parametrize("name, overrides, message", [
    ("rrt", {"step_size": "0"}, "rrt.step_size"),
    ("rrt", {"max_samples": "2000000"}, "rrt.max_samples"),
    ("rrt_star", {"gamma_factor": "0.5"}, "rrt_star.gamma_factor"),
    ("rrt_star", {"budget_ms": "inf"}, "rrt_star.budget_ms"),
    ("potential_field", {"attraction": "0"}, "potential_field.attraction"),
    ("potential_field", {"max_steps": "0"}, "potential_field.max_steps"),
    ("voronoi", {"min_separation": "0.5"}, "voronoi.min_separation"),
    ("astar", {"radius": "1"}, "unknown parameter 'radius'"),
])
def test_bad_parameters_name_the_field(name, overrides, message):
    with pytest.raises(ParameterError, match=message):
        planner_params(name, {}, overrides)


def test_the_python_planner_of_docs_planners_md_flies_as_written(capsys):
    """The worked example of "Adding a planner" (docs/planners.md), run as
    it stands there: registered with `register`, flown by name."""
    text = (Path(__file__).parents[1] / "docs" / "planners.md").read_text()
    section = text[text.index("### In Python"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    exec(compile(code, "docs/planners.md", "exec"), {"__name__": "docs_planners_example"})
    assert capsys.readouterr().out.startswith("True ")
    assert planners()["via"].kind == "user"
    r = sarpath.fly(sarpath.load_scene("window"), planner="via", params={"n_points": 500}, seed=2, map_mode="ground_truth")
    judged(sarpath.load_scene("window"), r)
