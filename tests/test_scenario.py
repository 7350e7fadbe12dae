"""Tests for sarpath.scenario: loading, validation messages, geometry, dump."""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sarpath import scenario
from sarpath.scenario import (
    MeshObstacle,
    ObstacleGeometry,
    Scene,
    SceneError,
    builtin_dir,
    builtin_scenes,
    load_scene,
    parse_scene,
    rpy_to_matrix,
)
from sarpath.scenegen import voxel_connected

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = REPO / "scenarios"

from helpers import TETRA_OBJ, error_of, minimal, write


# ----------------------------------------------------------------- built-ins


def test_builtin_dir_points_at_repo_scenarios():
    assert builtin_dir() == Path(scenario.__file__).parent.parent / "scenarios"
    assert (builtin_dir() / "demo.yaml").resolve() == (SCENARIOS / "demo.yaml").resolve()


def test_builtin_scenes_listed_sorted_with_descriptions():
    scenes = builtin_scenes()
    names = [n for n, _ in scenes]
    assert names == sorted(names)
    assert {"demo", "cluttered"} <= set(names)
    assert all(isinstance(d, str) and d for _, d in scenes)


@pytest.mark.parametrize("name", [n for n, _ in builtin_scenes()])
def test_builtin_loads(name):
    s = load_scene(name)
    assert isinstance(s, Scene)
    assert s.name == name
    assert s.bounds.contains(s.start) and s.bounds.contains(s.goal)
    assert s.source is not None and s.source.name == f"{name}.yaml"
    g = s.obstacle_geometry()
    assert isinstance(g, ObstacleGeometry)
    n = g.n_boxes
    assert g.box_centers.shape == (n, 3) and g.box_centers.dtype == np.float64
    assert g.box_half_extents.shape == (n, 3) and np.all(g.box_half_extents > 0)
    assert g.box_rotations.shape == (n, 3, 3) and g.box_rotations.dtype == np.float64
    assert np.allclose(np.einsum("nij,nkj->nik", g.box_rotations, g.box_rotations), np.eye(3), atol=1e-12)
    for v, t in zip(g.mesh_vertices, g.mesh_triangles):
        assert v.ndim == 2 and v.shape[1] == 3 and v.dtype == np.float64
        assert t.ndim == 2 and t.shape[1] == 3 and t.dtype == np.uint32
        assert t.max() < len(v)
    assert len(g.box_obstacle_index) + len(g.mesh_obstacle_index) == len(s.obstacles)


def test_load_by_path_equals_builtin():
    a = load_scene("demo")
    b = load_scene(SCENARIOS / "demo.yaml")
    c = load_scene(str(SCENARIOS / "demo.yaml"))
    assert a.model_dump() == b.model_dump() == c.model_dump()


def test_demo_contents():
    s = load_scene("demo")
    types = [o.type for o in s.obstacles]
    assert types.count("mesh") == 1 and types.count("oriented_box") >= 1 and types.count("box") >= 4
    assert s.vehicle.radius == 0.5
    assert 14.0 <= math.dist(s.start, s.goal) <= 18.0
    assert s.preset("prm") == {"n_samples": 200, "k_neighbours": 10}
    faces = len(s.obstacle_geometry().mesh_triangles[0])
    assert 10 <= faces <= 50


def test_cluttered_contents_and_clearance():
    s = load_scene("cluttered")
    assert s.bounds.extent[0] == pytest.approx(30) and s.bounds.extent[1] == pytest.approx(30)
    assert 90 <= len(s.obstacles) <= 110
    assert any(o.type == "oriented_box" for o in s.obstacles)
    assert s.preset("prm") == {"n_samples": 400, "k_neighbours": 15}
    # opposite corners
    lo, hi = np.array(s.bounds.min), np.array(s.bounds.max)
    assert np.all(np.abs(np.array(s.start)[:2] - lo[:2]) < 5) and np.all(np.abs(np.array(s.goal)[:2] - hi[:2]) < 5)
    g = s.obstacle_geometry()
    for p in (s.start, s.goal):
        d = box_distances(np.array([p]), g)
        assert d.min() >= 1.5 + s.vehicle.radius - 1e-9


def test_cluttered_generator_is_deterministic(tmp_path):
    out = tmp_path / "c.yaml"
    subprocess.run(
        [sys.executable, str(REPO / "benchmarks" / "make_cluttered_scene.py"), "--out", str(out)],
        check=True, capture_output=True,
    )
    assert out.read_bytes() == (SCENARIOS / "cluttered.yaml").read_bytes()


# ---------------------------------------------- conservative solvability


def box_distances(points: np.ndarray, g: ObstacleGeometry) -> np.ndarray:
    """(P, N) exact distances from points to every box of the geometry."""
    local = np.einsum("nji,pnj->pni", g.box_rotations, points[:, None, :] - g.box_centers[None])
    q = np.maximum(np.abs(local) - g.box_half_extents[None], 0.0)
    return np.sqrt((q * q).sum(-1))


@pytest.mark.parametrize("name", ["demo", "cluttered"])
def test_builtin_scene_is_solvable(name):
    assert voxel_connected(load_scene(name), resolution=0.25)


def test_demo_is_not_trivial():
    s = load_scene("demo")
    seg = np.linspace(s.start, s.goal, 400)
    d = box_distances(seg, s.obstacle_geometry()).min(axis=1)
    assert d.min() < s.vehicle.radius  # the straight line is blocked


# ------------------------------------------------------------- defaults etc.


def test_defaults_and_nulls():
    s = parse_scene(minimal(obstacles=None, planners=None))
    assert s.description == "" and s.vehicle.radius == 0.5 and s.goal_tolerance == 0.5
    assert s.grid.resolution == 0.1 and s.obstacles == [] and s.planners == {}
    g = s.obstacle_geometry()
    assert g.box_centers.shape == (0, 3) and g.box_rotations.shape == (0, 3, 3) and g.mesh_vertices == []


def test_preset_is_a_copy():
    s = parse_scene(minimal(planners={"prm": {"n_samples": 10, "radii": [1, 2]}}))
    p = s.preset("prm")
    assert p == {"n_samples": 10, "radii": [1, 2]}
    p["radii"].append(3)
    assert s.preset("prm")["radii"] == [1, 2]
    assert s.preset("gprm") == {}


def test_scene_is_frozen_and_replace_revalidates():
    s = load_scene("demo")
    with pytest.raises(Exception):
        s.start = (0.0, 0.0, 0.0)  # type: ignore[misc]
    t = s.replace(start=[3, 6, 2])
    assert t.start == (3.0, 6.0, 2.0) and t.source == s.source and t.obstacles == s.obstacles
    with pytest.raises(SceneError, match="start"):
        s.replace(start=[100, 0, 0])


# --------------------------------------------------------------- geometry


def test_rpy_yaw_90_maps_x_to_y():
    R = rpy_to_matrix([0, 0, 90])
    assert np.allclose(R @ [1, 0, 0], [0, 1, 0])
    s = parse_scene(minimal(obstacles=[
        {"type": "oriented_box", "center": [5, 5, 1], "size": [4, 1, 1], "rpy": [0, 0, 90]},
        {"type": "box", "center": [2, 2, 1], "size": [1, 1, 1]},
    ]))
    g = s.obstacle_geometry()
    assert np.allclose(g.box_rotations[0] @ [1, 0, 0], [0, 1, 0])
    assert np.allclose(g.box_rotations[1], np.eye(3))
    assert np.allclose(g.box_half_extents[0], [2, 0.5, 0.5])
    corners = g.box_corners()[0]
    # the long side (x in the body) now runs along world y
    assert np.allclose(corners.min(0), [4.5, 3, 0.5]) and np.allclose(corners.max(0), [5.5, 7, 1.5])


def test_rpy_convention_zyx():
    # R = Rz(yaw) Ry(pitch) Rx(roll): roll first (about x), then pitch, then yaw
    R = rpy_to_matrix([90, 0, 90])
    assert np.allclose(R @ [0, 1, 0], [0, 0, 1])  # Rx(90) sends y to z; Rz leaves z
    assert np.allclose(R @ [1, 0, 0], [0, 1, 0])
    assert np.allclose(rpy_to_matrix([0, 90, 0]) @ [1, 0, 0], [0, 0, -1])


@given(st.tuples(*[st.floats(-360, 360, allow_nan=False)] * 3))
@settings(max_examples=50, deadline=None)
def test_rpy_is_rotation(rpy):
    R = rpy_to_matrix(rpy)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12) and np.isclose(np.linalg.det(R), 1.0)


def test_mesh_vertices_transformed(tmp_path):
    (tmp_path / "tetra.obj").write_text(TETRA_OBJ)
    data = minimal(obstacles=[{"type": "mesh", "file": "tetra.obj", "scale": 2.0,
                               "translation": [5, 5, 1], "rpy": [0, 0, 90]}])
    s = load_scene(write(tmp_path, data))
    g = s.obstacle_geometry()
    assert g.n_boxes == 0 and g.n_meshes == 1 and list(g.mesh_obstacle_index) == [0]
    v, t = g.mesh_vertices[0], g.mesh_triangles[0]
    assert t.dtype == np.uint32 and t.shape == (4, 3)
    # body (1,0,0) -> scaled (2,0,0) -> yaw 90 (0,2,0) -> + (5,5,1)
    expected = {(5.0, 5.0, 1.0), (5.0, 7.0, 1.0), (3.0, 5.0, 1.0), (5.0, 5.0, 3.0)}
    got = {tuple(np.round(p, 9) + 0.0) for p in v}
    assert got == expected
    assert isinstance(s.obstacles[0], MeshObstacle) and s.obstacles[0].path == tmp_path / "tetra.obj"


def test_geometry_cached_and_meshes_loaded_once(tmp_path, monkeypatch):
    import trimesh

    (tmp_path / "tetra.obj").write_text(TETRA_OBJ)
    calls = []
    real = trimesh.load
    monkeypatch.setattr(trimesh, "load", lambda *a, **k: calls.append(a) or real(*a, **k))
    scenario.obstacles._load_mesh_cached.cache_clear()
    p = write(tmp_path, minimal(obstacles=[{"type": "mesh", "file": "tetra.obj"}] * 2))
    s = load_scene(p)
    g = s.obstacle_geometry()
    assert s.obstacle_geometry() is g
    load_scene(p).obstacle_geometry()
    assert len(calls) == 1
    with pytest.raises(ValueError):
        g.box_centers[...] = 0  # read-only


# ----------------------------------------------------------------- dump


def _same_scene(a: Scene, b: Scene):
    da, db = a.model_dump(), b.model_dump()
    for d in (da, db):
        for o in d["obstacles"]:
            o.pop("file", None)
    assert da == db
    ga, gb = a.obstacle_geometry(), b.obstacle_geometry()
    for f in ("box_centers", "box_half_extents", "box_rotations"):
        assert np.array_equal(getattr(ga, f), getattr(gb, f))
    for x, y in zip(ga.mesh_vertices + ga.mesh_triangles, gb.mesh_vertices + gb.mesh_triangles):
        assert np.array_equal(x, y)
    assert [o.path for o in a.obstacles if o.type == "mesh"] == [o.path for o in b.obstacles if o.type == "mesh"]


@pytest.mark.parametrize("name", ["demo", "cluttered"])
def test_dump_roundtrip_elsewhere(tmp_path, name):
    s = load_scene(name)
    out = s.dump(tmp_path / "sub" / f"{name}.yaml")
    t = load_scene(out)
    _same_scene(s, t)
    assert t.source == out.resolve()


def test_dump_roundtrip_same_folder_keeps_relative_mesh_path(tmp_path):
    shutil.copytree(SCENARIOS / "meshes", tmp_path / "meshes")
    shutil.copy(SCENARIOS / "demo.yaml", tmp_path / "demo.yaml")
    s = load_scene(tmp_path / "demo.yaml")
    out = s.dump(tmp_path / "again.yaml")
    assert "file: meshes/rock.obj" in out.read_text()
    _same_scene(s, load_scene(out))


box_st = st.fixed_dictionaries({
    "type": st.just("oriented_box"),
    "center": st.lists(st.floats(-50, 50, allow_nan=False), min_size=3, max_size=3),
    "size": st.lists(st.floats(0.01, 10), min_size=3, max_size=3),
    "rpy": st.lists(st.floats(-180, 180), min_size=3, max_size=3),
})


@given(st.lists(box_st, max_size=5), st.text("abcdef xyz\n:#'\"", max_size=20))
@settings(max_examples=30, deadline=None)
def test_dump_roundtrip_property(tmp_path_factory, boxes, description):
    s = parse_scene(minimal(obstacles=boxes, description=description, planners={"x": {"a": 1.5, "b": [1, 2]}}))
    out = s.dump(tmp_path_factory.mktemp("rt") / "s.yaml")
    assert load_scene(out).model_dump() == s.model_dump()


# ------------------------------------------------- map, reference length, survey, faces


def test_map_default_string_and_mapping():
    assert parse_scene(minimal()).map == scenario.MapSpec(mode="ground_truth", octomap=None)
    assert parse_scene(minimal(map=None)).map.mode == "ground_truth"
    assert parse_scene(minimal(map="sensor")).map == scenario.MapSpec(mode="sensor")
    assert parse_scene(minimal(map="ground_truth")).map.mode == "ground_truth"
    m = parse_scene(minimal(map={"octomap": "data:maps/maze.bt", "mode": "sensor"})).map
    assert m.mode == "sensor" and m.octomap == "data:maps/maze.bt"
    assert parse_scene(minimal(map={"octomap": "m.bt"})).map.mode == "ground_truth"


def test_map_errors(tmp_path):
    msg = error_of(tmp_path, minimal(map="lidar"))
    assert "map.mode" in msg and "'lidar'" in msg and "ground_truth, sensor" in msg
    msg = error_of(tmp_path, minimal(map={"mode": "sensor", "octomp": "x.bt"}))
    assert "unknown key 'octomp' at map" in msg and "'octomap'" in msg
    assert "map.octomap" in error_of(tmp_path, minimal(map={"octomap": ""}))
    assert "map: must be a mapping" in error_of(tmp_path, minimal(map=5))


def test_octomap_path_resolution(tmp_path, monkeypatch):
    # relative to the scene file
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "site.bt").write_bytes(b"x")
    s = load_scene(write(tmp_path, minimal(map={"octomap": "maps/site.bt", "mode": "sensor"})))
    assert s.octomap_path() == tmp_path / "maps" / "site.bt"
    # data: relative to SARPATH_DATA
    data = tmp_path / "data"
    (data / "octomaps").mkdir(parents=True)
    (data / "octomaps" / "maze.bt").write_bytes(b"x")
    monkeypatch.setenv("SARPATH_DATA", str(data))
    s = parse_scene(minimal(map={"octomap": "data:octomaps/maze.bt"}))
    assert scenario.data_root() == data and s.octomap_path() == data / "octomaps" / "maze.bt"
    # absolute
    s = parse_scene(minimal(map={"octomap": str(tmp_path / "maps" / "site.bt")}))
    assert s.octomap_path() == tmp_path / "maps" / "site.bt"
    assert parse_scene(minimal()).octomap_path() is None


def test_data_root_default(monkeypatch):
    monkeypatch.delenv("SARPATH_DATA", raising=False)
    assert scenario.data_root() == REPO.parent / "shared" / "data"


def test_missing_octomap_is_an_error_only_when_asked(tmp_path, monkeypatch):
    monkeypatch.setenv("SARPATH_DATA", str(tmp_path / "nowhere"))
    p = write(tmp_path, minimal(map={"octomap": "data:maps/gone.bt", "mode": "sensor"}))
    s = load_scene(p)  # loading is fine (`sarpath scenes` must list such a scene)
    with pytest.raises(SceneError) as ei:
        s.octomap_path()
    msg = str(ei.value)
    assert str(tmp_path / "nowhere" / "maps" / "gone.bt") in msg and "SARPATH_DATA" in msg
    assert msg.startswith("scene.yaml: map.octomap: OctoMap file not found")
    s = load_scene(write(tmp_path, minimal(map={"octomap": "gone.bt"})))
    with pytest.raises(SceneError, match=str(tmp_path / "gone.bt")):
        s.octomap_path()


def test_dump_keeps_octomap_resolvable(tmp_path):
    (tmp_path / "site").mkdir()
    (tmp_path / "site" / "m.bt").write_bytes(b"x")
    s = load_scene(write(tmp_path / "site", minimal(map={"octomap": "m.bt", "mode": "sensor"})))
    same = load_scene(s.dump(tmp_path / "site" / "again.yaml"))
    assert same.map.octomap == "m.bt" and same.octomap_path() == s.octomap_path()
    other = load_scene(s.dump(tmp_path / "elsewhere" / "x.yaml"))
    assert other.map.mode == "sensor" and other.octomap_path() == tmp_path / "site" / "m.bt"
    d = parse_scene(minimal(map={"octomap": "data:a.bt"})).to_yaml_dict(relative_to=tmp_path)
    assert d["map"] == {"mode": "ground_truth", "octomap": "data:a.bt"}
    assert parse_scene(minimal(map="sensor")).to_yaml_dict()["map"] == "sensor"  # the short form


def test_reference_length():
    assert parse_scene(minimal()).reference_length is None
    assert parse_scene(minimal(reference_length=41.5)).reference_length == 41.5
    for bad, words in ((0, "positive"), (-3, "positive"), ("far", "number"), (float("nan"), "finite")):
        with pytest.raises(SceneError, match=words):
            parse_scene(minimal(reference_length=bad))


def test_survey():
    s = parse_scene(minimal(survey=[[1, 1, 1], [5, 1, 1], [5, 5, 2]]))
    assert s.survey == [(1.0, 1.0, 1.0), (5.0, 1.0, 1.0), (5.0, 5.0, 2.0)]
    with pytest.raises(SceneError, match="at least 2 waypoints"):
        parse_scene(minimal(survey=[[1, 1, 1]]))
    with pytest.raises(SceneError, match=r"survey\[1\] \[50.0, 1.0, 1.0\] is outside the flight volume"):
        parse_scene(minimal(survey=[[1, 1, 1], [50, 1, 1]]))
    with pytest.raises(SceneError, match=r"survey\[0\]"):
        parse_scene(minimal(survey=[[1, 1], [2, 2, 2]]))


SQUARE = [[4.5, 4.5, 2.0], [5.5, 4.5, 2.0], [5.5, 5.5, 2.0], [4.5, 5.5, 2.0]]


def test_faces_valid():
    s = parse_scene(minimal(faces=[{"obstacle": 0, "vertices": SQUARE}]))
    f = s.faces[0]
    assert f.obstacle == 0 and len(f.vertices) == 4 and np.allclose(f.normal(), [0, 0, 1])


@pytest.mark.parametrize("face, words", [
    ({"obstacle": 1, "vertices": SQUARE}, r"faces\[0\]\.obstacle: obstacle index 1 is out of range"),
    ({"obstacle": -1, "vertices": SQUARE}, r"faces\[0\]\.obstacle: obstacle must be an index"),
    ({"obstacle": 0, "vertices": SQUARE[:2]}, r"faces\[0\]\.vertices: a face needs at least 3 vertices"),
    ({"obstacle": 0, "vertices": [[0, 0, 0], [1, 1, 1], [2, 2, 2]]}, "collinear"),
    ({"obstacle": 0, "vertices": [*SQUARE[:3], [4.5, 5.5, 2.5]]}, "not planar"),
    ({"obstacle": 0, "vertices": [*SQUARE[:3], [4.5, 5.5, float("inf")]]}, r"faces\[0\]\.vertices\[3\]"),
    ({"obstacle": 0, "vertices": SQUARE, "colour": 1}, r"unknown key 'colour' at faces\[0\]"),
    ({"vertices": SQUARE}, r"faces\[0\]\.obstacle: required key is missing"),
])
def test_faces_invalid(face, words):
    with pytest.raises(SceneError, match=words):
        parse_scene(minimal(faces=[face]))


def test_new_fields_roundtrip(tmp_path):
    s = parse_scene(minimal(map={"mode": "sensor", "octomap": "data:x.bt"}, reference_length=12.25,
                            survey=[[1, 1, 1], [2, 2, 2]], faces=[{"obstacle": 0, "vertices": SQUARE}]))
    t = load_scene(s.dump(tmp_path / "s.yaml"))
    assert t.model_dump() == s.model_dump()
    text = (tmp_path / "s.yaml").read_text()
    assert "reference_length: 12.25" in text and "faces:" in text
    # unset optional fields are not written
    bare = parse_scene(minimal()).dump(tmp_path / "b.yaml").read_text()
    assert "reference_length" not in bare and "faces" not in bare and "survey" not in bare
    assert "map: ground_truth" in bare
    r = s.replace(reference_length=13.0)
    assert r.reference_length == 13.0 and r.faces == s.faces


def test_sensor_and_mapping_fields_name_field_and_value():
    demo = load_scene("demo")
    assert demo.sensor.type == "hokuyo" and demo.mapping.unknown == "free"
    assert demo.replace(sensor="lidar3d", mapping={"max_range": 8}).mapping.max_range == 8.0
    with pytest.raises(SceneError, match=r"sensor\.noise: noise must be in \[0, 10\] m, got -1"):
        demo.replace(sensor={"type": "hokuyo", "noise": -1})
    with pytest.raises(SceneError, match=r"mapping\.prob_hit: .* got 1\.5"):
        demo.replace(mapping={"prob_hit": 1.5})
    with pytest.raises(SceneError, match=r"vehicle\.speed: speed must be between 0.01 and 50 m/s, got 0"):
        demo.replace(vehicle={"radius": 0.5, "speed": 0})
    with pytest.raises(SceneError, match="unknown"):
        demo.replace(mapping={"unknown": "maybe"})


def test_a_file_of_too_many_nodes_is_refused_for_its_size_and_an_alias_bomb_for_its_aliases(tmp_path, monkeypatch):
    from sarpath.scenario import yaml_io

    monkeypatch.setattr(yaml_io, "MAX_NODES", 1_000)
    data = minimal()
    data["obstacles"] = [{"type": "box", "center": [0.5, 0.5, 0.5], "size": [0.1, 0.1, 0.1]} for _ in range(100)]
    msg = error_of(tmp_path, data)
    assert "refused: it holds more than 1,000 YAML nodes" in msg and "aliases" not in msg
    bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n" for p, c in zip("abcdefg", "bcdefgh"))
    msg = error_of(tmp_path, bomb)
    assert "its aliases expand to more than 5,000,000 nodes" in msg


def test_the_grid_limit_counts_the_memory_a_flight_would_hold(tmp_path):
    # fr_campus's volume at 0.1 m (1.3e9 voxels, 1.75 GB on the true map) is within the limit...
    campus = minimal(bounds={"min": [-67.6, -131.8, -7.9], "max": [219.76, 32.42, 18.02]}, start=[1, 1, 1],
                     goal=[9, 9, 1], grid={"resolution": 0.1})
    assert load_scene(write(tmp_path, campus)).grid.resolution == 0.1
    # ...four times its volume is not, and the refusal says what it counts
    msg = error_of(tmp_path, minimal(bounds={"min": [0, 0, 0], "max": [1000, 500, 10]}, grid={"resolution": 0.1}))
    assert "makes 5,000,000,000 voxels, whose flight would hold about 10.2 GB (2.2 bytes a voxel), over the " \
           "limit of 4 GB" in msg


def test_bounds_beyond_octomaps_key_range_are_refused_naming_them(tmp_path):
    msg = error_of(tmp_path, minimal(bounds={"min": [0, 0, 0.5], "max": [20, 12000, 4.5]}))
    assert "bounds [0.0, 0.0, 0.5] - [20.0, 12000.0, 4.5] at grid.resolution 0.1 m reach beyond OctoMap's key " \
           "range, 32,768 cells about the origin (3276.8 m)" in " ".join(msg.split())


def test_an_end_inside_one_of_several_meshes_names_that_mesh(tmp_path):
    import trimesh

    from sarpath.sim import GroundTruth, check_endpoints

    trimesh.creation.box(extents=(1, 1, 1)).export(tmp_path / "cube.obj")
    cubes = [{"type": "mesh", "file": "cube.obj", "translation": t} for t in ([3, 3, 1], [7, 7, 1], [3, 7, 1])]
    scene = load_scene(write(tmp_path, minimal(obstacles=cubes, goal=[7, 7.2, 1])))
    with pytest.raises(SceneError, match=r"goal \[7.0, 7.2, 1.0\] is inside obstacles\[1\] \(a mesh\) inflated"):
        check_endpoints(GroundTruth.of(scene))


def test_an_end_the_grid_blocks_at_the_volume_s_edge_names_the_bound(tmp_path):
    from sarpath.mapping import ground_truth_grid
    from sarpath.sim import GroundTruth, check_endpoints

    # the planners' grid blocks the goal (a box there) where the true world
    # is clear of it: the refusal names the face of the volume beside it
    goal = [9, 9, 4.8]
    clear = load_scene(write(tmp_path, minimal(goal=goal), "clear.yaml"))
    boxed = minimal(goal=[5, 9, 1], obstacles=[{"type": "box", "center": goal, "size": [0.2, 0.2, 0.2]}])
    grid = ground_truth_grid(GroundTruth.of(load_scene(write(tmp_path, boxed, "boxed.yaml"))))
    with pytest.raises(SceneError, match=r"goal \[9.0, 9.0, 4.8\] is 0.200 m from the flight volume's edge "
                                         r"\(bounds.max\[2\]\).*widen bounds"):
        check_endpoints(GroundTruth.of(clear), grid)
