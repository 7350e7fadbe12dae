"""The planners' voxel grid against the independent exact checker."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sarpath import _core
from sarpath.scenario import rpy_to_matrix
from sarpath.sim import is_closed_oriented

BOUNDS_MIN, BOUNDS_MAX = [0.0, 0.0, 0.0], [8.0, 8.0, 4.0]

coord = st.floats(0.0, 1.0)
point = st.tuples(coord, coord, coord).map(lambda u: np.array(u) * np.array(BOUNDS_MAX))


@st.composite
def box(draw):
    center = draw(point)
    half = np.array(draw(st.tuples(*[st.floats(0.05, 1.5)] * 3)))
    rpy = draw(st.tuples(*[st.floats(-180, 180)] * 3))
    return center, half, rpy_to_matrix(rpy)


@st.composite
def tetrahedron(draw):
    # A closed, outward-oriented tetrahedron with random corners.
    c = draw(point)
    corners = c + np.array(draw(st.lists(st.tuples(*[st.floats(-1.2, 1.2)] * 3), min_size=4, max_size=4)))
    tris = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.uint32)
    v = corners[1:] - corners[0]
    volume = np.dot(v[0], np.cross(v[1], v[2]))
    if abs(volume) < 1e-3:
        tris = tris[:0]
    elif volume < 0:
        tris = tris[:, ::-1].copy()
    return corners, tris


@st.composite
def world(draw):
    boxes = draw(st.lists(box(), min_size=1, max_size=4))
    meshes = [m for m in draw(st.lists(tetrahedron(), max_size=2)) if len(m[1])]
    radius = draw(st.floats(0.0, 0.8))
    resolution = draw(st.sampled_from([0.1, 0.2, 0.25]))
    obstacles = _core.Obstacles(
        np.array([b[0] for b in boxes]), np.array([b[1] for b in boxes]),
        np.array([b[2] for b in boxes]),
        [m[0] for m in meshes], [np.ascontiguousarray(m[1]) for m in meshes],
        [is_closed_oriented(m[1]) for m in meshes],
    )
    grid = _core.VoxelGrid.from_obstacles(obstacles, BOUNDS_MIN, BOUNDS_MAX, resolution, radius)
    exact = _core.ExactChecker(obstacles, BOUNDS_MIN, BOUNDS_MAX, radius)
    return grid, exact


@given(world(), st.lists(st.tuples(point, point), min_size=1, max_size=40))
def test_grid_never_says_free_where_the_exact_check_collides(w, segments):
    grid, exact = w
    a = np.array([s[0] for s in segments])
    b = np.array([s[1] for s in segments])
    grid_free = grid.segments_free(a, b)
    exact_free = exact.segments_free(a, b)
    assert not np.any(grid_free & ~exact_free)
    # Points are degenerate segments and obey the same rule.
    assert not np.any(grid.points_free(a) & ~exact.segments_free(a, a))


@given(world(), st.lists(point, min_size=1, max_size=60))
def test_grid_is_conservative_by_at_most_one_voxel(w, points):
    grid, exact = w
    p = np.array(points)
    clearance = exact.segments_distance(p, p)
    # A point further than radius + one voxel diagonal from every obstacle
    # lies in a voxel whose centre is beyond the marking distance.
    far = clearance > exact.radius + grid.resolution * np.sqrt(3) + 1e-9
    inside = np.all((p >= BOUNDS_MIN) & (p < np.array(grid.dims) * grid.resolution), axis=1)
    assert np.all(grid.points_free(p)[far & inside])


@given(world(), st.integers(0, 2**32 - 1))
def test_a_large_batch_answered_in_parallel_agrees_with_its_rows_asked_one_by_one(w, seed):
    # batches of a few hundred go to rayon's pool, smaller ones stay on the calling thread
    grid, exact = w
    rng = np.random.default_rng(seed)
    a, b = (rng.random((300, 3)) * np.array(BOUNDS_MAX) for _ in range(2))
    for world_ in (grid, exact):
        one_by_one = [world_.segments_free(a[i:i + 1], b[i:i + 1])[0] for i in range(len(a))]
        assert (world_.segments_free(a, b) == np.array(one_by_one)).all()
    assert (grid.points_free(a) == np.array([grid.points_free(a[i:i + 1])[0] for i in range(len(a))])).all()


def test_grid_counts_and_segment_within_area():
    eye = np.eye(3)[None]
    obstacles = _core.Obstacles(np.array([[4.0, 4.0, 2.0]]), np.array([[0.2, 4.0, 2.0]]), eye, [], [], [])
    grid = _core.VoxelGrid.from_obstacles(obstacles, BOUNDS_MIN, BOUNDS_MAX, 0.1, 0.5)
    assert grid.dims == [80, 80, 40]
    occ = grid.occupancy()
    assert occ.shape == (40, 80, 80) and occ.sum() == grid.occupied_count()
    # The wall inflated by 0.5 m spans x in [3.3, 4.7] (+ at most one voxel).
    xs = np.nonzero(occ.any(axis=(0, 1)))[0]
    lo, hi = xs.min() * 0.1, (xs.max() + 1) * 0.1
    assert 3.2 - 1e-9 <= lo <= 3.3 + 1e-9 and 4.7 - 1e-9 <= hi <= 4.8 + 1e-9
    a, b = np.array([[1.0, 4.0, 2.0]]), np.array([[7.0, 4.0, 2.0]])
    assert not grid.segments_free(a, b)[0]
    assert grid.segments_free_within(a, b, [0.0, 0.0, 0.0], [3.0, 8.0, 4.0])[0]
    assert not grid.segments_free_within(a, b, [0.0, 0.0, 0.0], [4.0, 8.0, 4.0])[0]


def test_bad_geometry_is_a_clear_error():
    with pytest.raises(ValueError, match="half extents must be positive"):
        _core.Obstacles(np.array([[1.0, 1, 1]]), np.array([[0.5, -1, 1]]), np.eye(3)[None], [], [], [])
    with pytest.raises(ValueError, match="missing vertex"):
        _core.Obstacles(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3, 3)),
                        [np.zeros((3, 3))], [np.array([[0, 1, 7]], dtype=np.uint32)], [False])
    empty = _core.Obstacles(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3, 3)), [], [], [])
    with pytest.raises(ValueError, match="resolution must be positive"):
        _core.VoxelGrid.from_obstacles(empty, BOUNDS_MIN, BOUNDS_MAX, 0.0, 0.5)
    with pytest.raises(ValueError, match="over 2e9"):
        _core.VoxelGrid.from_obstacles(empty, BOUNDS_MIN, [1e4, 1e4, 1e4], 0.1, 0.5)
