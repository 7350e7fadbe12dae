"""Scene files: the model, loading and validation, and the world-frame
obstacle geometry the core needs.

A scene is a YAML file describing the flight volume, the vehicle, start and
goal, and the obstacles (axis-aligned boxes, oriented boxes and triangle
meshes), optionally what the planners plan on (``map``, with an OctoMap
file), the laser and the mapping settings, a reference path length, a
survey flight and ground-truth faces. See ``docs/scenes.md`` for the format.

Typical use::

    from sarpath.scenario import load_scene
    scene = load_scene("demo")                  # built-in scene by name
    scene = load_scene("my_site/rubble.yaml")   # or a file
    geo = scene.obstacle_geometry()              # numpy arrays for the core

Every problem with a scene file is reported as a :class:`SceneError` whose
message names the file, the field and the offending value. Of the compiled
core (``sarpath._core``) it uses only the sensors' declared parameters.
"""

from sarpath.scenario.errors import SceneError
from sarpath.scenario.load import SCENE_SUFFIXES, builtin_scenes, load_scene
from sarpath.scenario.paths import DATA_PREFIX, builtin_dir, data_path, data_root
from sarpath.scenario.obstacles import (
    OBSTACLE_TYPES,
    BoxObstacle,
    Face,
    MeshObstacle,
    Obstacle,
    ObstacleGeometry,
    OrientedBoxObstacle,
    rpy_to_matrix,
)
from sarpath.scenario.loop_options import LOOP_PROFILES, LoopOptions
from sarpath.scenario.schema import (
    MAP_MODES,
    Bounds,
    Grid,
    MapSpec,
    OctoMapSettings,
    Scene,
    Vehicle,
    parse_scene,
)
from sarpath.scenario.sensors import SENSOR_TYPES, HokuyoParams, Lidar3dParams, SensorSpec
from sarpath.scenario.yaml_io import dump_yaml

__all__ = [
    "DATA_PREFIX",
    "MAP_MODES",
    "OBSTACLE_TYPES",
    "SCENE_SUFFIXES",
    "SENSOR_TYPES",
    "BoxObstacle",
    "Bounds",
    "Face",
    "Grid",
    "HokuyoParams",
    "LOOP_PROFILES",
    "LoopOptions",
    "Lidar3dParams",
    "MapSpec",
    "MeshObstacle",
    "Obstacle",
    "ObstacleGeometry",
    "OctoMapSettings",
    "OrientedBoxObstacle",
    "Scene",
    "SceneError",
    "SensorSpec",
    "Vehicle",
    "builtin_dir",
    "builtin_scenes",
    "data_path",
    "data_root",
    "dump_yaml",
    "load_scene",
    "parse_scene",
    "rpy_to_matrix",
]
