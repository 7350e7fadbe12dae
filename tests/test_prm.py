import numpy as np
import pytest

from sarpath.mapping import ground_truth_grid
from sarpath.planners import ParameterError, parse_assignments, planner_params
from sarpath.planners.native import PrmParams
from sarpath.sim import GroundTruth

from helpers import wall_scene


@pytest.fixture(scope="module")
def world():
    truth = GroundTruth.of(wall_scene())
    return truth, ground_truth_grid(truth)


def test_prm_solves_the_wall_scene_for_20_seeds(world):
    truth, grid = world
    scene = truth.scene
    params = PrmParams(n_samples=400, k_neighbours=10)
    for seed in range(20):
        plan = params.build(seed).plan(list(scene.start), list(scene.goal), grid)
        assert plan.ok, (seed, plan.reason)
        path = plan.path
        assert np.allclose(path[0], scene.start) and np.allclose(path[-1], scene.goal)
        # Through the gap, and judged free by the independent checker.
        assert np.any(path[:, 1] > 6.0)
        assert truth.segments_free(path[:-1], path[1:]).all()
        assert plan.length == pytest.approx(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def test_prm_statistics_and_determinism(world):
    truth, grid = world
    s, g = list(truth.scene.start), list(truth.scene.goal)
    a = PrmParams(n_samples=300, k_neighbours=8).build(5).plan(s, g, grid)
    b = PrmParams(n_samples=300, k_neighbours=8).build(5).plan(s, g, grid)
    c = PrmParams(n_samples=300, k_neighbours=8).build(6).plan(s, g, grid)
    assert np.array_equal(a.path, b.path)
    assert not np.array_equal(a.path, c.path)
    st = a.stats
    # Samples inside the inflated wall are deleted, not redrawn.
    assert st.samples_drawn == 300 and 0 < st.samples_kept < 300
    assert st.nodes == st.samples_kept + 2
    assert 0 < st.edges_kept <= st.edges_tried <= st.nodes * 8
    assert st.total_s >= st.roadmap_s + st.search_s - 1e-9


def test_radius_limits_edges(world):
    _, grid = world
    s, g = [2.0, 3.0, 2.0], [18.0, 3.0, 2.0]
    plan = PrmParams(n_samples=100, k_neighbours=10, radius=0.5).build(0).plan(s, g, grid)
    assert not plan.ok and plan.reason == "no path in the roadmap"


def test_area_margin_bounds_the_samples(world):
    _, grid = world
    # A flat area between start and goal at the same height: the margin 0
    # box is a line, so no sample can go round the wall.
    plan = PrmParams(n_samples=200, area_margin=0.0).build(0).plan([2.0, 3.0, 2.0], [18.0, 3.0, 2.0], grid)
    assert not plan.ok


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"k_neighbours": "0"}, "prm.k_neighbours"),
        ({"n_samples": "-5"}, "prm.n_samples"),
        ({"n_samples": "many"}, "prm.n_samples"),
        ({"radius": "nan"}, "prm.radius"),
        ({"area_margin": "-1"}, "prm.area_margin"),
        ({"colour": "red"}, "unknown parameter 'colour'"),
    ],
)
def test_bad_parameters_name_field_and_value(overrides, message):
    with pytest.raises(ParameterError, match=message) as e:
        planner_params("prm", {}, overrides)
    key, value = next(iter(overrides.items()))
    assert key in str(e.value) and (value in str(e.value) or key == "colour")


def test_presets_then_overrides():
    p = planner_params("prm", {"n_samples": 400, "k_neighbours": 15}, parse_assignments(["k_neighbours=5"]))
    assert (p.n_samples, p.k_neighbours, p.radius) == (400, 5, None)
    with pytest.raises(ParameterError, match="unknown planner 'no_such_planner'"):
        planner_params("no_such_planner")
    with pytest.raises(ParameterError, match="key=value"):
        parse_assignments(["k_neighbours"])
