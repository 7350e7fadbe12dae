"""Scene files that are wrong: every problem is one line naming the file,
the field as the file writes it, what it must be, and the value."""

from __future__ import annotations

import pytest
import yaml

from sarpath.scenario import SceneError, load_scene, parse_scene

from helpers import error_of, minimal, write


def test_unknown_key_top_level(tmp_path):
    msg = error_of(tmp_path, minimal(colour="red"))
    assert "scene.yaml" in msg and "unknown key 'colour'" in msg and "top level" in msg


def test_unknown_key_in_obstacle(tmp_path):
    data = minimal()
    data["obstacles"][0]["colour"] = "red"
    msg = error_of(tmp_path, data)
    assert "unknown key 'colour' at obstacles[0]" in msg
    assert "box" not in msg.split("at obstacles[0]")[0]  # no pydantic tag leaking into the path


def test_unknown_key_nested_suggests(tmp_path):
    msg = error_of(tmp_path, minimal(vehicle={"raduis": 0.4}))
    assert "unknown key 'raduis' at vehicle" in msg and "'radius'" in msg


def test_negative_size(tmp_path):
    data = minimal()
    data["obstacles"].append({"type": "box", "center": [1, 2, 3], "size": [1, -2, 1]})
    msg = error_of(tmp_path, data)
    assert msg == f"{tmp_path / 'scene.yaml'}: obstacles[1].size: size must be positive, got [1.0, -2.0, 1.0]"


def test_nan_in_vector(tmp_path):
    p = write(tmp_path, yaml.safe_dump(minimal()).replace("- 9\n- 9\n- 1\n", "- 9\n- .nan\n- 1\n"))
    assert ".nan" in p.read_text()
    with pytest.raises(SceneError) as ei:
        load_scene(p)
    msg = str(ei.value)
    assert "goal" in msg and "nan" in msg and "finite" in msg


def test_inf_in_oriented_box(tmp_path):
    data = minimal()
    data["obstacles"].append({"type": "oriented_box", "center": [1, 2, 3], "size": [1, 1, 1], "rpy": [0, 0, float("inf")]})
    msg = error_of(tmp_path, data)
    assert "obstacles[1].rpy" in msg and "inf" in msg


def test_wrong_vector_length(tmp_path):
    msg = error_of(tmp_path, minimal(start=[1, 2]))
    assert "start" in msg and "3 numbers" in msg and "[1, 2]" in msg


def test_start_outside(tmp_path):
    msg = error_of(tmp_path, minimal(start=[25, 5, 1.5]))
    assert "start [25.0, 5.0, 1.5] is outside the flight volume" in msg
    assert "[0.0, 0.0, 0.0]" in msg and "[10.0, 10.0, 5.0]" in msg


def test_goal_outside(tmp_path):
    msg = error_of(tmp_path, minimal(goal=[5, 5, -1]))
    assert "goal [5.0, 5.0, -1.0] is outside the flight volume" in msg


def test_both_outside_reported(tmp_path):
    msg = error_of(tmp_path, minimal(start=[-1, 0, 0], goal=[11, 0, 0]))
    lines = msg.splitlines()
    assert len(lines) == 2 and all(line.startswith(f"{tmp_path / 'scene.yaml'}: ") for line in lines)
    assert "start [-1.0, 0.0, 0.0]" in lines[0] and "goal [11.0, 0.0, 0.0]" in lines[1]


def test_missing_mesh_file(tmp_path):
    data = minimal()
    data["obstacles"].append({"type": "mesh", "file": "meshes/rock.obj"})
    msg = error_of(tmp_path, data)
    assert "obstacles[1].file: mesh file not found:" in msg
    assert str(tmp_path / "meshes" / "rock.obj") in msg


def test_mesh_without_faces(tmp_path):
    (tmp_path / "empty.obj").write_text("v 0 0 0\nv 1 0 0\n")
    data = minimal()
    data["obstacles"].append({"type": "mesh", "file": "empty.obj"})
    msg = error_of(tmp_path, data)
    assert "obstacles[1].file" in msg and "empty.obj" in msg


def test_unsupported_mesh_format(tmp_path):
    (tmp_path / "rock.dae").write_text("x")
    data = minimal()
    data["obstacles"].append({"type": "mesh", "file": "rock.dae"})
    assert ".dae" in error_of(tmp_path, data)


def test_malformed_yaml_gives_line(tmp_path):
    msg = error_of(tmp_path, "name: t\nbounds: {min: [0, 0, 0], max: [1, 1, 1]\nstart: [0, 0, 0]\n")
    assert msg.startswith(f"{tmp_path / 'scene.yaml'}: line 3") and "invalid YAML" in msg


def test_top_level_not_mapping(tmp_path):
    msg = error_of(tmp_path, "- 1\n- 2\n")
    assert "top level must be a mapping" in msg and "list" in msg
    assert "empty" in error_of(tmp_path, "", name="empty.yaml")


def test_duplicate_key(tmp_path):
    msg = error_of(tmp_path, "name: t\nname: u\n")
    assert "duplicate key 'name'" in msg and "line 2" in msg


def test_unknown_builtin_name_lists_builtins():
    with pytest.raises(SceneError) as ei:
        load_scene("no_such_scene")
    msg = str(ei.value)
    assert "'no_such_scene'" in msg and "demo" in msg and "cluttered" in msg


def test_missing_scene_file(tmp_path):
    with pytest.raises(SceneError, match="scene file not found"):
        load_scene(tmp_path / "nope.yaml")


@pytest.mark.parametrize("name, command", [
    ("site.bt", "sarpath scene from-octomap site.bt"), ("city.3dmap", "sarpath scene from-movingai city.3dmap --query N"),
    ("city.3dmap.3dscen", "--scen city.3dmap.3dscen --query N"), ("rock.STL", "type: mesh, file: rock.STL"),
])
def test_a_map_or_mesh_given_as_a_scene_says_how_to_make_one(tmp_path, name, command):
    (tmp_path / name).write_bytes(b"\xff\x00 not text")
    with pytest.raises(SceneError, match="not a scene") as ei:
        load_scene(tmp_path / name)
    assert command.replace(name, str(tmp_path / name)) in str(ei.value)


def test_a_scene_path_may_start_at_the_data_root(tmp_path, monkeypatch):
    monkeypatch.setenv("SARPATH_DATA", str(tmp_path))
    (tmp_path / "sites").mkdir()
    path = write(tmp_path / "sites", minimal(), "s.yaml")
    assert load_scene("data:sites/s.yaml").model_dump() == load_scene(path).model_dump()
    with pytest.raises(SceneError, match=f"scene file not found: {tmp_path / 'sites' / 'none.yaml'}"):
        load_scene("data:sites/none.yaml")


def test_unknown_obstacle_type(tmp_path):
    data = minimal()
    data["obstacles"].append({"type": "sphere", "center": [1, 1, 1]})
    msg = error_of(tmp_path, data)
    assert "obstacles[1].type" in msg and "'sphere'" in msg and "oriented_box" in msg


def test_missing_required_field(tmp_path):
    data = minimal()
    del data["bounds"]
    assert error_of(tmp_path, data) == f"{tmp_path / 'scene.yaml'}: bounds: required key is missing"
    data = minimal()
    data["obstacles"].append({"type": "oriented_box", "center": [1, 1, 1], "size": [1, 1, 1]})
    assert "obstacles[1].rpy: required key is missing" in error_of(tmp_path, data)


def test_bad_name_and_scalars(tmp_path):
    assert "'Demo Scene'" in error_of(tmp_path, minimal(name="Demo Scene"))
    msg = error_of(tmp_path, minimal(vehicle={"radius": -0.5}))
    assert "vehicle.radius" in msg and "-0.5" in msg
    msg = error_of(tmp_path, minimal(goal_tolerance=0))
    assert "goal_tolerance" in msg and "positive" in msg
    msg = error_of(tmp_path, minimal(grid={"resolution": "fine"}))
    assert "grid.resolution" in msg and "'fine'" in msg


def test_inverted_bounds(tmp_path):
    msg = error_of(tmp_path, minimal(bounds={"min": [0, 0, 0], "max": [10, 0, 5]}))
    assert msg.startswith(f"{tmp_path / 'scene.yaml'}: bounds: max must be greater than min")


def test_scene_error_is_value_error():
    assert issubclass(SceneError, ValueError)
    with pytest.raises(ValueError):
        parse_scene(minimal(colour=1))
