"""Clustering of voxel centres into faces (thesis algorithms 2-3, and the
components alternative)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sarpath import _core
from sarpath.clustering import (ClusterParamError, cluster, cluster_boxes, cluster_params, face_of_points,
                                score_faces)
from sarpath.scenario import Face

R = 0.1  # voxel edge
THESIS = dict(dist_thresh=0.15, angle_thresh=20.0, min_points=1, order="given")


def run_x(x0, n, y=0.0, z=0.0):
    return [[x0 + i * R, y, z] for i in range(n)]


def labels(points, **kw):
    return cluster(np.array(points, dtype=float), "thesis", **{**THESIS, **kw}).labels.tolist()


# ---- the branches of algorithms 2-3 ------------------------------------------------


def test_one_run_is_one_cluster():
    assert labels(run_x(0.0, 12)) == [0] * 12


def test_angle_break_opens_a_new_cluster():
    pts = run_x(0.0, 5) + [[0.4, R * i, 0.0] for i in range(1, 5)]
    assert labels(pts) == [0] * 5 + [1] * 4


def test_algorithm_2_opens_the_second_cluster_on_a_distance_break():
    # B (after a gap) continues A's line, but algorithm 2 does not look at
    # existing clusters: B is cluster 1
    pts = run_x(0.0, 4) + run_x(0.6, 4)
    assert labels(pts) == [0] * 4 + [1] * 4


def test_distance_break_joins_an_existing_cluster():
    # after the first two clusters, a point closer than dist_thresh to A and
    # on A's line joins A (algorithm 3, prev_pts_dist, vC = 1)
    pts = run_x(0.0, 4) + run_x(0.6, 4) + [[0.42, 0.0, 0.0]]
    assert labels(pts) == [0] * 4 + [1] * 4 + [0]


def test_distance_break_joins_and_absorbs_the_following_points():
    pts = run_x(0.0, 4) + run_x(5.0, 4) + run_x(0.4, 4)
    assert labels(pts) == [0] * 4 + [1] * 4 + [0] * 4


def test_distance_break_with_no_cluster_near_opens_a_new_one():
    pts = run_x(0.0, 4) + run_x(5.0, 4) + run_x(10.0, 4)
    assert labels(pts) == [0] * 4 + [1] * 4 + [2] * 4


def test_distance_break_next_to_a_cluster_but_off_its_line_opens_a_new_one():
    # a corner: the point is next to A's end but at 90 degrees to A's line
    pts = run_x(0.0, 4) + run_x(5.0, 4) + [[0.3, R, 0.0], [0.3, 2 * R, 0.0]]
    assert labels(pts) == [0] * 4 + [1] * 4 + [2, 2]


def test_angle_break_opens_a_new_cluster_even_next_to_an_old_one():
    # after two clusters, a run turns back along A's line: a break by angle
    # never tries the existing clusters
    pts = run_x(0.0, 4) + run_x(5.0, 4) + [[0.3, R, 0.0], [0.3, 2 * R, 0.0], [0.4, 2 * R, 0.0]]
    assert labels(pts) == [0] * 4 + [1] * 4 + [2, 2, 3]


def test_line_becomes_a_face_across_layers():
    # one face (x-z plane) in scan-line order: a row per layer; the second
    # layer's row joins the first (distance break, step to the next layer)
    face = [[x * R, 0.0, z * R] for z in range(5) for x in range(6)]
    far = run_x(5.0, 6)
    pts = face[:6] + far + face[6:]
    assert labels(pts) == [0] * 6 + [1] * 6 + [0] * 24


def test_angle_wraps_around():
    # directions at +179 and -179 degrees (a line going -x with tiny wobble) are one line
    pts = [[-i * R, (0.001 if i % 2 else -0.001), 0.0] for i in range(8)]
    assert labels(pts) == [0] * 8


def test_min_points_drops_and_renumbers():
    pts = run_x(0.0, 3) + run_x(5.0, 8) + run_x(10.0, 2) + run_x(20.0, 6)
    got = labels(pts, min_points=5)
    assert got == [-1] * 3 + [0] * 8 + [-1] * 2 + [1] * 6
    cl = cluster(np.array(pts), "thesis", **{**THESIS, "min_points": 5})
    assert cl.n_clusters == 2 and cl.sizes.tolist() == [8, 6]
    np.testing.assert_allclose(cl.centroids[0], [5.35, 0.0, 0.0])


# ---- a cube seen from one side -----------------------------------------------------


def cube_faces(n=10, top=False):
    """Voxel centres of the faces y=0 and x=0 of an n-voxel cube (and its top)."""
    g = (np.arange(n) + 0.5) * R
    front = np.array([[x, 0.05, z] for z in g for x in g])
    left = np.array([[0.05, y, z] for z in g for y in g if y > 0.1])
    faces = [front, left]
    if top:
        faces.append(np.array([[x, y, g[-1]] for y in g[1:] for x in g[1:]]))
        faces[0] = front[front[:, 2] < g[-1]]
        faces[1] = left[left[:, 2] < g[-1]]
    pts = np.concatenate(faces)
    truth = np.concatenate([np.full(len(f), k) for k, f in enumerate(faces)])
    return pts, truth


def assert_faces_separate(cl, truth, n_faces):
    kept = cl.labels >= 0
    assert cl.n_clusters == n_faces, cl.sizes
    for k in range(cl.n_clusters):
        t = truth[cl.labels == k]
        assert np.mean(t == np.bincount(t).argmax()) >= 0.9  # edge voxels belong to two faces
    # every face is the majority of one cluster
    majors = {int(np.bincount(truth[cl.labels == k]).argmax()) for k in range(cl.n_clusters)}
    assert majors == set(range(n_faces))
    assert kept.mean() >= 0.9


def test_cube_side_thesis_gives_one_cluster_per_visible_face():
    # seen from (-x, -y) at mid height: the faces y=0 and x=0; shuffled,
    # since the scan-line order is imposed by cluster()
    pts, truth = cube_faces()
    perm = np.random.default_rng(0).permutation(len(pts))
    cl = cluster(pts[perm], "thesis", dist_thresh=0.15, angle_thresh=20.0, min_points=5)
    assert_faces_separate(cl, truth[perm], 2)


def test_cube_side_components_gives_one_cluster_per_visible_face():
    pts, truth = cube_faces(top=True)
    cl = cluster(pts, "components", voxel_size=R, min_points=5)
    assert_faces_separate(cl, truth, 3)


# ---- extreme points ------------------------------------------------------------------


@pytest.mark.parametrize("method", ["thesis", "components"])
def test_boxes_enclose_their_clusters(method):
    pts, _ = cube_faces(top=True)
    rot = _rz(0.5)
    pts = pts @ rot.T + [3.0, -2.0, 1.0]
    params = dict(min_points=3) if method == "thesis" else dict(voxel_size=R, min_points=3)
    if method == "components":
        pts = cube_faces(top=True)[0] + [3.0, -2.0, 1.0]  # on the lattice
    cl = cluster(pts, method, **params)
    assert cl.n_clusters >= 2
    for k in range(cl.n_clusters):
        p = pts[cl.labels == k]
        lo, hi = cl.aabb_corners[k].min(axis=0), cl.aabb_corners[k].max(axis=0)
        assert np.all(p >= lo - 1e-9) and np.all(p <= hi + 1e-9)
        axes = cl.obb_axes[k]
        np.testing.assert_allclose(axes @ axes.T, np.eye(3), atol=1e-9)
        assert np.linalg.det(axes) == pytest.approx(1.0)
        local = (p - cl.obb_centers[k]) @ axes.T
        assert np.all(np.abs(local) <= cl.obb_half_extents[k] + 1e-9)
        # the oriented corners are the box's corners
        lc = (cl.obb_corners[k] - cl.obb_centers[k]) @ axes.T
        np.testing.assert_allclose(np.abs(lc), np.broadcast_to(cl.obb_half_extents[k], (8, 3)), atol=1e-9)


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def test_face_obb_is_flat_along_its_normal():
    pts, truth = cube_faces()
    cl = cluster(pts, "thesis", min_points=5)
    for k in range(cl.n_clusters):
        assert cl.obb_half_extents[k][2] < 0.02  # a face: no thickness
        assert cl.obb_half_extents[k][0] > 0.3


def test_cluster_boxes_build_obstacles():
    pts, _ = cube_faces()
    cl = cluster(pts, "thesis", min_points=5)
    c, h, r = cluster_boxes(cl, pad=0.05)
    assert c.shape == (cl.n_clusters, 3) and h.shape == (cl.n_clusters, 3) and r.shape == (cl.n_clusters, 3, 3)
    assert np.all(h >= 0.05)
    # rotation columns are the axes: local x maps to the first axis
    np.testing.assert_allclose(r[0] @ [1.0, 0, 0], cl.obb_axes[0][0])
    obs = _core.Obstacles(c, h, r, [], [], [])
    grid = _core.VoxelGrid.from_obstacles(obs, [-1.0, -1.0, -1.0], [2.0, 2.0, 2.0], 0.1, 0.0)
    assert grid.occupied_count() > 0


# ---- parameters -------------------------------------------------------------------------


@pytest.mark.parametrize("method,field,value", [
    ("thesis", "dist_thresh", -1.0), ("thesis", "angle_thresh", 120.0), ("thesis", "min_points", 0),
    ("components", "voxel_size", 0.0), ("components", "normal_radius", 9),
])
def test_bad_parameters_name_field_and_value(method, field, value):
    with pytest.raises(ClusterParamError, match=rf"{field}.*{value!r}"):
        cluster_params(method, **{field: value})


def test_unknown_method_and_field():
    with pytest.raises(ClusterParamError, match="method"):
        cluster(np.zeros((3, 3)), "kmeans")
    with pytest.raises(ClusterParamError, match="radius"):
        cluster(np.zeros((3, 3)), "thesis", radius=1.0)
    with pytest.raises(ValueError, match="shape"):
        cluster(np.zeros((3, 2)))


def test_empty_input():
    for m in ("thesis", "components"):
        cl = cluster(np.zeros((0, 3)), m)
        assert cl.n_clusters == 0 and cl.labels.shape == (0,) and cl.aabb_corners.shape == (0, 8, 3)


# ---- scoring ------------------------------------------------------------------------------


def test_score_faces_on_the_cube():
    pts, truth = cube_faces()
    faces = [Face(obstacle=0, vertices=[[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]]),
             Face(obstacle=0, vertices=[[0, 0, 0], [0, 0, 1], [0, 1, 1], [0, 1, 0]]),
             Face(obstacle=0, vertices=[[5, 5, 0], [6, 5, 0], [6, 5, 1]])]
    pf = face_of_points(pts, faces)
    assert np.all(pf >= 0) and np.all(pf < 2)
    s = score_faces(pts, cluster(pts, "thesis", min_points=5), faces)
    assert s.matched == 2 and s.faces_observed == 2 and s.recall_observed == 1.0 and s.purity > 0.95


# ---- property ----------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 12), st.integers(0, 12), st.integers(0, 4)), min_size=0, max_size=150),
    st.integers(1, 8),
    st.sampled_from(["thesis", "components"]),
    st.floats(5.0, 60.0),
)
def test_every_kept_point_in_exactly_one_cluster(cells, min_points, method, angle):
    pts = (np.array(sorted(set(cells)), dtype=float).reshape(-1, 3) + 0.5) * R
    params = dict(min_points=min_points, angle_thresh=angle)
    if method == "components":
        params["voxel_size"] = R
    cl = cluster(pts, method, **params)
    assert cl.labels.shape == (len(pts),)
    assert np.all(cl.labels >= -1) and np.all(cl.labels < cl.n_clusters)
    counts = np.bincount(cl.labels[cl.labels >= 0], minlength=cl.n_clusters)
    assert counts.tolist() == cl.sizes.tolist()
    assert np.all(cl.sizes >= min_points)
    for k in range(cl.n_clusters):
        np.testing.assert_allclose(cl.centroids[k], pts[cl.labels == k].mean(axis=0), atol=1e-9)


# ---- figure and command line ---------------------------------------------------------------------


def test_plot_clusters_writes_a_png(tmp_path):
    from sarpath.scenario import load_scene
    from sarpath.viz import plot_clusters

    pts, _ = cube_faces(top=True)
    cl = cluster(pts + [5.0, 5.0, 0.0], "components", voxel_size=R, min_points=5)
    out = plot_clusters(load_scene("polygons"), pts + [5.0, 5.0, 0.0], cl, tmp_path / "c.png")
    assert out.exists() and out.read_bytes()[:4] == b"\x89PNG"


def test_cli_clusters_rejects_a_bad_method():
    from typer.testing import CliRunner

    from sarpath.cli import app

    r = CliRunner().invoke(app, ["clusters", "polygons", "--method", "kmeans"])
    assert r.exit_code == 2 and "kmeans" in r.output


def test_leaf_order_is_octomaps_own():
    """`order="leaf"` walks the voxels as OctoMap's `begin_leafs` does."""
    import octomap

    from sarpath.clustering import leaf_order

    rng = np.random.default_rng(0)
    points = rng.uniform(-2, 2, size=(400, 3))
    tree = octomap.OcTree(0.1)
    tree.insertPointCloud(points, np.zeros(3), maxrange=-1.0, lazy_eval=False)
    visited = np.array([leaf.getCoordinate() for leaf in tree.begin_leafs()
                        if tree.isNodeOccupied(leaf) and leaf.getDepth() == 16])
    centres = (np.floor(points / 0.1) + 0.5) * 0.1
    unique = np.unique(centres.round(6), axis=0)
    ours = unique[leaf_order(unique, 0.1)]
    assert len(ours) == len(visited)
    assert np.allclose(ours, visited, atol=1e-6)
