"""A scene as a Gazebo world: SDF 1.9, the version PX4's own Gazebo worlds
declare and the newest that Gazebo Fortress (sdformat 12) reads; Harmonic
(sdformat 14) reads it as well.

SDF has no inline triangles, so every mesh goes into a binary STL file in a
folder beside the world, named by a path relative to the world file: Gazebo
resolves such a path against the file's own folder, so the world and its
folder can be moved together. STL rather than OBJ because Gazebo's STL
loader needs no material file and its facet normals give flat shading
without further work; float32 vertices are exact to micrometres over a site.

An OctoMap's occupied leaves (tens of thousands of boxes) become one model
with one mesh of all their faces: a link with that many collision and
visual elements would load for minutes and render as as many draw calls.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Callable

import numpy as np

from sarpath.scenario import Scene
from sarpath.scenario.obstacles import ObstacleGeometry
from sarpath.sim import scene_geometry

SDF_VERSION = "1.9"

# PX4's default world's home (its GPS origin) and physics step: PX4 SITL
# expects them, and a flight here then starts where PX4's own worlds do. A
# scene with a geodetic `origin` puts the world's origin there instead, so
# that a mission made from it (`sarpath run --export FILE.plan`) flies
# among the same obstacles.
_HOME_LATITUDE_DEG = 47.397971057728974
_HOME_LONGITUDE_DEG = 8.546163739800146
_PHYSICS_STEP_S = 0.004

_OBSTACLE_COLOUR = "0.55 0.5 0.45 1"
_OCTOMAP_COLOUR = "0.45 0.5 0.6 1"


def write_sdf(scene: Scene, path: str | Path) -> Path:
    """Write `scene` as a Gazebo world at `path`, its meshes as STL files in
    ``<stem>_meshes/`` beside it; the world is named after the file's stem,
    as PX4's ``PX4_GZ_WORLD`` names it. Returns the world file's path."""
    path = Path(path)
    geometry = scene_geometry(scene)
    path.parent.mkdir(parents=True, exist_ok=True)
    mesh_folder = Path(f"{path.stem}_meshes")

    world = _world(world_name(path), scene)
    for model in _box_models(scene, geometry):
        world.append(model)
    for k, (vertices, triangles) in enumerate(zip(geometry.mesh_vertices, geometry.mesh_triangles)):
        index = int(geometry.mesh_obstacle_index[k])
        name = f"mesh_{index}_{_slug(Path(scene.obstacles[index].file).stem)}"  # type: ignore[union-attr]
        uri = mesh_folder / f"{name}.stl"
        _write_stl(path.parent / uri, vertices, triangles)
        world.append(_mesh_model(name, uri, _OBSTACLE_COLOUR))
    leaves = geometry.box_obstacle_index < 0
    octomap = scene.octomap_path()
    if octomap is not None and leaves.any():
        name = f"octomap_{_slug(octomap.stem)}"
        uri = mesh_folder / f"{name}.stl"
        _write_stl(path.parent / uri, *box_mesh(geometry, leaves))
        world.append(_mesh_model(name, uri, _OCTOMAP_COLOUR))

    root = ET.Element("sdf", version=SDF_VERSION)
    root.append(world)
    ET.indent(root)
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)
    return path


def world_name(path: Path) -> str:
    """The world's name: the file's stem, since PX4 finds a world by the
    name it gives both its file and its Gazebo topics."""
    return _slug(path.stem) or "sarpath"


def pose_rpy(rotation: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw (radians) of a body-to-world rotation in SDF's
    convention: about the fixed x, then y, then z axes, R = Rz Ry Rx."""
    pitch = math.asin(max(-1.0, min(1.0, -float(rotation[2, 0]))))
    if abs(rotation[2, 0]) < 1.0 - 1e-9:
        roll = math.atan2(rotation[2, 1], rotation[2, 2])
        yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    else:  # pitch at +-90 degrees: only roll -+ yaw is fixed; take roll 0
        roll = 0.0
        yaw = math.atan2(-rotation[0, 1], rotation[1, 1])
    return roll, pitch, yaw


def box_mesh(geometry: ObstacleGeometry, chosen: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(vertices, triangles) of the chosen boxes' surfaces, 8 corners and
    12 outward-wound triangles a box."""
    import trimesh

    unit = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    corners = np.asarray(unit.vertices) * 2.0  # each coordinate -1 or 1
    centres = geometry.box_centers[chosen]
    local = corners[None, :, :] * geometry.box_half_extents[chosen][:, None, :]
    vertices = np.einsum("nij,nkj->nki", geometry.box_rotations[chosen], local) + centres[:, None, :]
    faces = np.asarray(unit.faces)[None, :, :] + 8 * np.arange(len(centres))[:, None, None]
    return vertices.reshape(-1, 3), faces.reshape(-1, 3)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "_", text).strip("_")


def _sub(parent: ET.Element, tag: str, text: str | None = None, **attributes: str) -> ET.Element:
    element = ET.SubElement(parent, tag, attributes)
    if text is not None:
        element.text = text
    return element


def _numbers(*values: float) -> str:
    return " ".join(f"{v + 0.0:.12g}" for v in values)  # + 0.0: no "-0"


def _world(name: str, scene: Scene) -> ET.Element:
    world = ET.Element("world", name=name)
    physics = _sub(world, "physics", type="ode")
    _sub(physics, "max_step_size", _numbers(_PHYSICS_STEP_S))
    _sub(physics, "real_time_factor", "1")
    _sub(physics, "real_time_update_rate", _numbers(1.0 / _PHYSICS_STEP_S))
    _sub(world, "gravity", "0 0 -9.8")
    sky = _sub(world, "scene")
    _sub(sky, "ambient", "0.4 0.4 0.4 1")
    _sub(sky, "background", "0.7 0.7 0.7 1")
    _sub(sky, "shadows", "true")

    sun = _sub(world, "light", name="sun", type="directional")
    _sub(sun, "pose", "0 0 100 0 0 0")
    _sub(sun, "cast_shadows", "true")
    _sub(sun, "diffuse", "0.9 0.9 0.9 1")
    _sub(sun, "specular", "0.3 0.3 0.3 1")
    _sub(sun, "direction", "0.3 0.5 -0.8")

    # The ground at z = 0, where the scenes stand, wide enough to hold the
    # flight volume with room around it.
    extent = 2.0 * float(np.max(np.abs([scene.bounds.min[:2], scene.bounds.max[:2]]))) + 100.0
    model, ground = _static_model("ground_plane", "0 0 0 0 0 0")
    world.append(model)
    for kind in ("collision", "visual"):
        plane = _sub(_sub(_sub(ground, kind, name=kind), "geometry"), "plane")
        _sub(plane, "normal", "0 0 1")
        _sub(plane, "size", _numbers(extent, extent))

    home = _sub(world, "spherical_coordinates")
    _sub(home, "surface_model", "EARTH_WGS84")
    _sub(home, "world_frame_orientation", "ENU")
    origin = scene.origin
    _sub(home, "latitude_deg", _numbers(_HOME_LATITUDE_DEG if origin is None else origin.lat))
    _sub(home, "longitude_deg", _numbers(_HOME_LONGITUDE_DEG if origin is None else origin.lon))
    _sub(home, "elevation", _numbers(0.0 if origin is None else origin.alt))
    return world


def _static_model(name: str, pose: str) -> tuple[ET.Element, ET.Element]:
    """A static model named `name` at `pose`, and its one link."""
    model = ET.Element("model", name=name)
    _sub(model, "static", "true")
    _sub(model, "pose", pose)
    return model, _sub(model, "link", name="link")


def _shape(link: ET.Element, fill: Callable[[ET.Element], object], colour: str) -> None:
    """A collision and a visual of the same geometry, `fill` adding it."""
    for kind in ("collision", "visual"):
        element = _sub(link, kind, name=kind)
        fill(_sub(element, "geometry"))
        if kind == "visual":
            material = _sub(element, "material")
            _sub(material, "ambient", colour)
            _sub(material, "diffuse", colour)


def _box_models(scene: Scene, geometry: ObstacleGeometry) -> list[ET.Element]:
    models = []
    for k in np.flatnonzero(geometry.box_obstacle_index >= 0):
        index = int(geometry.box_obstacle_index[k])
        pose = _numbers(*geometry.box_centers[k], *pose_rpy(geometry.box_rotations[k]))
        model, link = _static_model(f"{scene.obstacles[index].type}_{index}", pose)
        size = _numbers(*(2.0 * geometry.box_half_extents[k]))
        _shape(link, lambda g: _sub(_sub(g, "box"), "size", size), _OBSTACLE_COLOUR)
        models.append(model)
    return models


def _mesh_model(name: str, uri: Path, colour: str) -> ET.Element:
    model, link = _static_model(name, "0 0 0 0 0 0")
    _shape(link, lambda g: _sub(_sub(g, "mesh"), "uri", uri.as_posix()), colour)
    return model


def _write_stl(path: Path, vertices: np.ndarray, triangles: np.ndarray) -> None:
    import trimesh

    path.parent.mkdir(parents=True, exist_ok=True)
    trimesh.Trimesh(vertices=vertices, faces=triangles, process=False).export(path, file_type="stl")
