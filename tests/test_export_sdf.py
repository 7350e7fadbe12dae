"""`sarpath scene export --format sdf`: a scene as a Gazebo world, read back
by Gazebo's own SDF parser (`gz sdf`, or `ign sdf` of Fortress, whichever
is here): `-k` checks the file, `-p` prints the world as the parser holds
it, which the tests walk."""

import shutil
import subprocess
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation
from typer.testing import CliRunner

from sarpath.cli import app
from sarpath.export.sdf import write_sdf
from sarpath.scenario import data_root, load_scene, parse_scene
from sarpath.sim import scene_geometry

from helpers import REQUIRE_DATA, need_data

GZ = shutil.which("gz") or shutil.which("ign")


@pytest.fixture(autouse=True)
def _gazebo_parser() -> None:
    """Gazebo's parser reads every world here: without it the tests skip,
    or fail where SARPATH_REQUIRE_DATA says they must run (.ci/run installs it)."""
    if GZ is None:
        reason = "no Gazebo SDF parser here (gz sdf, or ign sdf: Debian's ignition-tools and libsdformat-dev)"
        if REQUIRE_DATA:
            pytest.fail(f"{reason}, and SARPATH_REQUIRE_DATA says the SDF tests must run")
        pytest.skip(reason)
runner = CliRunner()


def gazebo_world(path: Path) -> ET.Element:
    """The world as Gazebo's parser read it, after it found the file valid."""
    check = subprocess.run([GZ, "sdf", "-k", str(path)], capture_output=True, text=True, timeout=120)
    assert check.returncode == 0 and "Valid" in check.stdout, check.stdout + check.stderr
    printed = subprocess.run([GZ, "sdf", "-p", str(path)], capture_output=True, text=True, timeout=120, check=True)
    root = ET.fromstring(printed.stdout)
    assert root.get("version") == "1.9"
    return root.find("world")


def models(world: ET.Element) -> dict[str, ET.Element]:
    return {m.get("name"): m for m in world.findall("model")}


def numbers(element: ET.Element, tag: str) -> np.ndarray:
    return np.array(element.find(tag).text.split(), dtype=float)


def rotation_of(model: ET.Element) -> np.ndarray:
    # SDF's rpy turn about the fixed x, y and z axes in turn: scipy's
    # extrinsic "xyz", an implementation of the convention not ours.
    return Rotation.from_euler("xyz", numbers(model, "pose")[3:]).as_matrix()


@pytest.fixture(scope="module")
def rescue(tmp_path_factory):
    scene = load_scene("rescue")
    path = write_sdf(scene, tmp_path_factory.mktemp("sdf") / "rescue.sdf")
    return scene, path, gazebo_world(path)


def test_every_obstacle_is_a_static_model_with_collision_and_visual(rescue):
    scene, _, world = rescue
    found = models(world)
    assert len(found) == len(scene.obstacles) + 1 and "ground_plane" in found
    assert world.get("name") == "rescue" and world.find("light[@type='directional']") is not None
    for name, model in found.items():
        assert model.findtext("static") == "true", name
        link = model.find("link")
        assert link.find("collision/geometry") is not None and link.find("visual/geometry") is not None, name


def test_a_box_has_the_scenes_size_and_place(rescue):
    scene, _, world = rescue
    lintel = models(world)["box_9"]
    assert scene.obstacles[9].type == "box"
    assert numbers(lintel, "link/collision/geometry/box/size") == pytest.approx(scene.obstacles[9].size)
    assert numbers(lintel, "link/visual/geometry/box/size") == pytest.approx(scene.obstacles[9].size)
    assert numbers(lintel, "pose") == pytest.approx([*scene.obstacles[9].center, 0, 0, 0], abs=1e-12)


def test_rotated_boxes_turn_as_in_the_scene(rescue):
    scene, _, world = rescue
    geometry = scene_geometry(scene)
    found = models(world)
    turned = [k for k, i in enumerate(geometry.box_obstacle_index) if scene.obstacles[i].type == "oriented_box"]
    assert len(turned) >= 3
    for k in turned:
        model = found[f"oriented_box_{geometry.box_obstacle_index[k]}"]
        assert rotation_of(model) == pytest.approx(geometry.box_rotations[k], abs=1e-9)
        assert numbers(model, "pose")[:3] == pytest.approx(geometry.box_centers[k])


def test_a_box_pitched_upright_keeps_its_orientation(tmp_path):
    # At 90 degrees of pitch roll and yaw turn about one axis: the export
    # must still give the same rotation.
    scene = parse_scene({"name": "upright", "bounds": {"min": [0, 0, 0.5], "max": [10, 10, 4]},
                         "start": [1, 1, 1], "goal": [9, 9, 1],
                         "obstacles": [{"type": "oriented_box", "center": [5, 5, 2], "size": [3, 0.5, 1],
                                        "rpy": [30, 90, 40]}]})
    model = models(gazebo_world(write_sdf(scene, tmp_path / "upright.sdf")))["oriented_box_0"]
    assert rotation_of(model) == pytest.approx(scene.obstacles[0].rotation(), abs=1e-9)


def test_the_world_lies_on_the_earth_where_the_scene_does(rescue, tmp_path):
    _, _, world = rescue
    home = world.find("spherical_coordinates")
    assert float(home.find("latitude_deg").text) == pytest.approx(47.397971057728974)  # PX4's default world's
    scene = load_scene("rescue").replace(origin={"lat": 41.178, "lon": -8.608, "alt": 100})
    home = gazebo_world(write_sdf(scene, tmp_path / "placed.sdf")).find("spherical_coordinates")
    assert [float(home.find(k).text) for k in ("latitude_deg", "longitude_deg", "elevation")] == [41.178, -8.608, 100]


def test_a_mesh_is_a_file_beside_the_world_with_the_scenes_triangles(rescue):
    scene, path, world = rescue
    geometry = scene_geometry(scene)
    model = models(world)["mesh_3_rock"]
    uris = {model.findtext(f"link/{kind}/geometry/mesh/uri") for kind in ("collision", "visual")}
    assert len(uris) == 1
    file = path.parent / uris.pop()
    assert file.is_file() and file.parent.name == "rescue_meshes"
    mesh = trimesh.load(file, force="mesh")
    assert len(mesh.vertices) == len(geometry.mesh_vertices[0])
    assert len(mesh.faces) == len(geometry.mesh_triangles[0])
    assert mesh.bounds == pytest.approx(np.array([geometry.mesh_vertices[0].min(0), geometry.mesh_vertices[0].max(0)]),
                                        abs=1e-5)
    assert numbers(model, "pose") == pytest.approx(np.zeros(6))


def test_the_cli_writes_a_world_gazebo_accepts(tmp_path):
    out = tmp_path / "worlds" / "demo_world.sdf"
    r = runner.invoke(app, ["scene", "export", "demo", "--format", "sdf", "-o", str(out)])
    assert r.exit_code == 0, r.output
    world = gazebo_world(out)
    assert world.get("name") == "demo_world"
    assert len(models(world)) == len(load_scene("demo").obstacles) + 1


@pytest.mark.parametrize("args, says", [
    (["--format", "urdf", "-o", "w.sdf"], "--format must be one of sdf, got 'urdf'"),
    (["--format", "sdf", "-o", "/proc/no/w.sdf"], "-o /proc/no/w.sdf"),
])
def test_the_cli_refuses_a_bad_format_or_output(args, says):
    r = runner.invoke(app, ["scene", "export", "demo", *args])
    assert r.exit_code == 2 and says in r.output and "Traceback" not in r.output


def test_an_octomap_scene_becomes_one_mesh_of_its_leaves(tmp_path):
    need_data(data_root() / "octomap" / "geb079.bt")
    scene = load_scene("fr079")
    geometry = scene_geometry(scene)
    leaves = geometry.box_obstacle_index < 0
    t0 = time.perf_counter()
    path = write_sdf(scene, tmp_path / "fr079.sdf")
    world = gazebo_world(path)
    seconds = time.perf_counter() - t0
    found = models(world)
    assert set(found) == {"ground_plane", "octomap_geb079"}
    file = path.parent / found["octomap_geb079"].findtext("link/collision/geometry/mesh/uri")
    mesh = trimesh.load(file, force="mesh", process=False)
    assert len(mesh.faces) == 12 * leaves.sum()
    lo = (geometry.box_centers - geometry.box_half_extents)[leaves].min(0)
    hi = (geometry.box_centers + geometry.box_half_extents)[leaves].max(0)
    assert mesh.bounds == pytest.approx(np.array([lo, hi]), abs=1e-5)
    # Measured: 29,712 merged boxes, an 18 MB STL, written and checked in
    # under 3 s; a file many times that would not be one Gazebo loads.
    assert path.stat().st_size < 100_000 and file.stat().st_size < 40e6 and seconds < 30
