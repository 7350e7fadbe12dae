"""A real map as a scene: the FR-079 corridor from OctoMap's geb079.bt."""

import numpy as np
import pytest

from sarpath.mapping import ground_truth_grid
from sarpath.reference import check_solvable, reference_path
from sarpath.scenario import data_root, load_scene
from sarpath.sim import GroundTruth

from helpers import data_marker

BT = data_root() / "octomap" / "geb079.bt"
pytestmark = data_marker(BT)


@pytest.fixture(scope="module")
def scene():
    return load_scene("fr079")


@pytest.fixture(scope="module")
def truth(scene):
    return GroundTruth.of(scene)


def test_octomap_leaves_become_exact_boxes(scene):
    pytest.importorskip("octomap")
    from sarpath.octomap_scene import load_octomap_boxes

    b = load_octomap_boxes(scene.octomap_path())
    # Figures from SOURCES.md (octomap-python): 143,729 occupied leaves.
    assert b.occupied_leaves == 143_729 and b.resolution == pytest.approx(0.08)
    # Merged boxes cover exactly the leaves' volume: 137,745 leaves of one
    # cell, 5,983 of 8 cells and one of 64 (pruned leaves of 0.16, 0.32 m).
    cells = np.prod(np.rint((b.maxs - b.mins) / b.resolution), axis=1).sum()
    assert cells == 137_745 + 8 * 5_983 + 64
    assert len(b.mins) < b.occupied_leaves / 3
    assert np.all(b.mins >= np.asarray(b.metric_min) - 1e-9) and np.all(b.maxs <= np.asarray(b.metric_max) + 1e-9)


def test_scene_is_solvable_and_reference_path_is_exact_free(scene, truth):
    assert np.linalg.norm(np.subtract(scene.goal, scene.start)) >= 25
    check_solvable(scene, truth)
    ref = reference_path(scene, truth)
    assert truth.segments_free(ref.path[:-1], ref.path[1:]).all()
    assert ref.length <= ref.astar_length + 1e-9
    assert scene.reference_length == pytest.approx(ref.length, abs=0.006)


def test_grid_is_never_optimistic_on_the_real_map(scene, truth):
    grid = ground_truth_grid(truth)
    rng = np.random.default_rng(0)
    lo, hi = np.asarray(scene.bounds.min), np.asarray(scene.bounds.max)
    a = rng.uniform(lo, hi, (4000, 3))
    b = np.clip(a + rng.normal(0, 1.5, a.shape), lo, hi)
    free = grid.segments_free(a, b)
    assert free.any() and not free.all()
    assert truth.segments_free(a[free], b[free]).all()


def test_prm_flies_the_corridor(scene):
    from sarpath.loop import fly

    result = fly(scene, "prm", seed=0)
    assert result.success, result.reason
    assert result.min_clearance_m > 0
    assert result.distance_m >= scene.reference_length - 0.5  # within the goal tolerance
