"""The scene model: flight volume, vehicle, start and goal, obstacles (axis-
aligned boxes, oriented boxes and triangle meshes), what the planners plan
on (``map``, with an OctoMap file), the sensor and mapping settings, a
reference path length, a survey flight and ground-truth faces; validated
with messages that name the field and the offending value.

Checks that need exact collision tests (start or goal inside an inflated obstacle)
are done in :mod:`sarpath.sim`.
"""

from __future__ import annotations

import copy
import difflib
import functools
import json
import math
import numbers
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from sarpath import _core
from sarpath.scenario import declared
from sarpath.scenario.errors import SceneError
from sarpath.scenario.fields import (
    err as _err,
    field_name as _field_name,
    fmt as _fmt,
    is_number as _is_number,
    none_to as _none_to,
    number as _number,
    positive as _positive_float,
    vec3,
    within,
)
from sarpath.scenario.paths import DATA_PREFIX, data_path, data_root
from sarpath.scenario.sensors import SENSOR_TYPES, SensorSpec
from sarpath.scenario.yaml_io import dump_yaml

MESH_SUFFIXES = (".obj", ".stl", ".ply")
_NAME_RE = re.compile(r"^[a-z0-9_-]+$")

# --------------------------------------------------------------------------
# value formatting and field validators
# --------------------------------------------------------------------------


def _vec3(v: Any, info: ValidationInfo) -> tuple[float, float, float]:
    return vec3(v, _field_name(info, "vector"), "a list of 3 numbers [x, y, z]")


def _positive_vec3(v: Any, info: ValidationInfo) -> tuple[float, float, float]:
    out = _vec3(v, info)
    if not all(x > 0 for x in out):
        raise _err(f"{_field_name(info, 'size')} must be positive, got {_fmt(list(out))}")
    return out


Vec3 = Annotated[tuple[float, float, float], BeforeValidator(_vec3)]
PositiveVec3 = Annotated[tuple[float, float, float], BeforeValidator(_positive_vec3)]
PositiveFloat = Annotated[float, BeforeValidator(_positive_float)]


def rpy_to_matrix(rpy_deg: Any) -> np.ndarray:
    """Rotation matrix from roll, pitch, yaw in DEGREES.

    ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (intrinsic Z-Y'-X'' / extrinsic
    X-Y-Z), so a body-frame vector ``v`` maps to the world as ``R @ v``.
    """
    roll, pitch, yaw = np.radians(np.asarray(rpy_deg, dtype=np.float64).reshape(3))
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


# --------------------------------------------------------------------------
# models
# --------------------------------------------------------------------------

_CONFIG = ConfigDict(extra="forbid", frozen=True)


class Bounds(BaseModel):
    """Flight volume for the vehicle CENTRE (metres, world frame)."""

    model_config = _CONFIG
    min: Vec3
    max: Vec3

    @model_validator(mode="after")
    def _check_order(self) -> "Bounds":
        if not all(hi > lo for lo, hi in zip(self.min, self.max)):
            raise _err(
                f"max must be greater than min on every axis, got min {_fmt(list(self.min))} "
                f"max {_fmt(list(self.max))}"
            )
        if not all(math.isfinite(e) for e in self.extent):
            raise _err(f"the flight volume must have a finite size, got min {_fmt(list(self.min))} "
                       f"max {_fmt(list(self.max))}")
        return self

    def contains(self, p: Any, margin: float = 0.0) -> bool:
        """True if point ``p`` lies inside the volume (boundary included)."""
        q = np.asarray(p, dtype=np.float64).reshape(3)
        lo, hi = np.asarray(self.min), np.asarray(self.max)
        return bool(np.all(q >= lo + margin) and np.all(q <= hi - margin))

    @property
    def extent(self) -> tuple[float, float, float]:
        return tuple(hi - lo for lo, hi in zip(self.min, self.max))  # type: ignore[return-value]


#: what a flight holds per voxel of its flight volume at its peak: the true
#: grid's and the planning grid's bits, the sparse map and its counts, the
#: searches' coarse maps (measured with `/usr/bin/time -v`: fr_campus at
#: 0.1 m, 1.28e9 voxels, peaked at 1.75 GB on the true map and at 2.7 GB
#: blind after 97 m; 2.2 bytes a voxel is the blind figure, rounded up)
BYTES_PER_VOXEL = 2.2
#: the most a scene's flight may be estimated to hold (bytes): a sixth of
#: the 24 GB machine the project is measured on, and below the core's own
#: limit of 2e9 voxels a grid
MAX_FLIGHT_BYTES = 4 * 2**30
#: OctoMap's keys reach this many cells each way from the origin
OCTOMAP_KEY_HALF_RANGE = 32_768
#: the vehicle's radius in voxels at most: the inflation stencil grows with
#: its cube
MAX_RADIUS_VOXELS = 30
#: scans per metre flown at most (sensor rate over speed)
MAX_SCANS_PER_METRE = 400


class Vehicle(BaseModel):
    """The vehicle, modelled as a sphere."""

    model_config = _CONFIG
    radius: Annotated[float, BeforeValidator(within(0.001, 5.0, "m"))] = 0.5
    #: flight speed along each segment, m/s: with the sensor's rate it sets
    #: where scans are taken in flight
    speed: Annotated[float, BeforeValidator(within(0.01, 50.0, "m/s"))] = 1.0


class Grid(BaseModel):
    """Collision voxel grid. ``clearance`` says when an obstacle blocks a
    voxel: ``centre`` (the thesis-era rule) when the voxel's centre lies
    within the vehicle radius plus half a voxel diagonal of it; ``exact``
    when some point of the voxel lies within the radius, on the map built
    in flight of the box of the returns that fell in each occupied cell
    (each return grown by the sensor's noise at three standard deviations),
    so that narrow passages stay open by up to a voxel more each side."""

    model_config = _CONFIG
    resolution: Annotated[float, BeforeValidator(within(0.01, 10.0, "m"))] = 0.1
    clearance: Literal["centre", "exact"] = "centre"


#: fields added after runs were stored: left out of a scene's file and of
#: its hash while at their default, so that stored runs stay valid
UNWRITTEN_DEFAULTS: dict[tuple[str, str], Any] = {("grid", "clearance"): "centre"}


class LoopOptions(BaseModel):
    """How the receding-horizon loop behaves around the thesis' plan -> fly
    to `P(2)` -> sense -> replan (docs/loop.md). ``profile`` sets every
    option at once: ``default`` (sarpath's loop) or ``thesis`` (fly to
    `P(2)`, no turn after a failed plan, iterations counted as the thesis
    counts them, no recovery); options given beside it override it."""

    model_config = _CONFIG
    profile: Literal["default", "thesis"] = "default"
    #: while flying to P(2), stop where the map built in flight shows the
    #: rest of the segment blocked, and replan there
    stop_short: bool = True
    #: after a failed plan, turn 90 degrees (a fixed laser sees behind it)
    turn_on_failure: bool = True
    #: `iterations` counts failed planning iterations too (the thesis counts
    #: the iterations that flew)
    count_failed_iterations: bool = True
    #: before flying to P(2), check the segment on the planner's own map and
    #: fly only its free part (a planner that checks less, e.g. GPRM's edge
    #: outside its grid, never flies into what the map shows)
    guard_segment: bool = True
    #: when the map closes in on the vehicle (its own voxel blocked),
    #: retrace the flown path, or move to the nearest free voxel, and replan;
    #: when it closes the goal's voxel, aim at the nearest free voxel within
    #: the goal tolerance
    recover: bool = True
    #: on a map that blocks unknown space, when no plan reaches the goal,
    #: plan to the reachable frontier nearest the goal and look from there
    subgoal: bool = True
    #: on a map that blocks unknown space, after a failed plan, hover for a
    #: second scanning while turning at 45 deg/s, before planning again
    look_around: bool = True

    @model_validator(mode="before")
    @classmethod
    def _apply_profile(cls, v: Any) -> Any:
        if isinstance(v, str):
            v = {"profile": v}
        if not isinstance(v, dict):
            return v
        profile = v.get("profile", "default")
        if profile not in LOOP_PROFILES:
            raise _err(f"loop.profile must be one of {', '.join(LOOP_PROFILES)}, got {_fmt(profile)}")
        return {**LOOP_PROFILES[profile], **v}


#: the options each profile sets
LOOP_PROFILES: dict[str, dict[str, Any]] = {
    "default": {"stop_short": True, "turn_on_failure": True, "count_failed_iterations": True,
                "guard_segment": True, "recover": True, "subgoal": True, "look_around": True},
    "thesis": {"stop_short": False, "turn_on_failure": False, "count_failed_iterations": False,
               "guard_segment": True, "recover": False, "subgoal": False, "look_around": False},
}


class BoxObstacle(BaseModel):
    """Axis-aligned box."""

    model_config = _CONFIG
    type: Literal["box"]
    center: Vec3
    size: PositiveVec3


class OrientedBoxObstacle(BaseModel):
    """Box rotated by roll/pitch/yaw (degrees) about its centre."""

    model_config = _CONFIG
    type: Literal["oriented_box"]
    center: Vec3
    size: PositiveVec3
    rpy: Vec3

    def rotation(self) -> np.ndarray:
        return rpy_to_matrix(self.rpy)


def _resolve_mesh_path(file: str, info: ValidationInfo | None) -> Path:
    ctx = getattr(info, "context", None) or {}
    base = Path(ctx.get("base_dir") or os.getcwd())
    return Path(os.path.abspath(base / Path(file).expanduser()))


class MeshObstacle(BaseModel):
    """Triangle mesh (OBJ/STL/PLY) placed by scale, rotation and translation.

    ``file`` is relative to the folder of the scene file.  World vertices are
    ``R(rpy) @ (scale * v) + translation``.
    """

    model_config = _CONFIG
    type: Literal["mesh"]
    file: str
    scale: PositiveFloat = 1.0
    translation: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)
    _resolved: Path | None = PrivateAttr(default=None)

    @field_validator("file", mode="before")
    @classmethod
    def _check_file(cls, v: Any, info: ValidationInfo) -> str:
        if not isinstance(v, (str, os.PathLike)) or not str(v).strip():
            raise _err(f"file must be a path to an .obj, .stl or .ply file, got {_fmt(v)}")
        v = os.fspath(v)
        path = _resolve_mesh_path(v, info)
        if path.suffix.lower() not in MESH_SUFFIXES:
            raise _err(f"unsupported mesh format {path.suffix or '(no extension)'!r} for {path} (use .obj, .stl or .ply)")
        if not path.is_file():
            raise _err(f"mesh file not found: {path}")
        try:
            _load_mesh_file(path)
        except ValueError as e:
            raise _err(str(e)) from None
        return v

    @model_validator(mode="after")
    def _remember_path(self, info: ValidationInfo) -> "MeshObstacle":
        self._resolved = _resolve_mesh_path(self.file, info)
        return self

    @property
    def path(self) -> Path:
        """Absolute path of the mesh file."""
        return self._resolved if self._resolved is not None else _resolve_mesh_path(self.file, None)

    def rotation(self) -> np.ndarray:
        return rpy_to_matrix(self.rpy)

    def world_mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """(vertices (V,3) float64, triangles (F,3) uint32) in the world frame."""
        verts, tris = _load_mesh_file(self.path)
        world = (self.scale * verts) @ self.rotation().T + np.asarray(self.translation)
        return np.ascontiguousarray(world, dtype=np.float64), tris


Obstacle = Annotated[Union[BoxObstacle, OrientedBoxObstacle, MeshObstacle], Field(discriminator="type")]
OBSTACLE_TYPES: dict[str, type[BaseModel]] = {
    "box": BoxObstacle,
    "oriented_box": OrientedBoxObstacle,
    "mesh": MeshObstacle,
}


@functools.lru_cache(maxsize=64)
def _load_mesh_cached(path: str, mtime_ns: int, size: int) -> tuple[np.ndarray, np.ndarray]:
    import trimesh  # imported lazily: it is slow to import

    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as e:  # trimesh raises many kinds of errors
        raise ValueError(f"could not read mesh file {path}: {e}") from None
    faces = getattr(mesh, "faces", None)
    verts = getattr(mesh, "vertices", None)
    if faces is None or verts is None or len(faces) == 0:
        raise ValueError(f"mesh file {path} contains no triangles")
    verts = np.ascontiguousarray(verts, dtype=np.float64)
    faces = np.ascontiguousarray(faces, dtype=np.uint32)
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise ValueError(f"mesh file {path} is not a triangle mesh")
    if not np.all(np.isfinite(verts)):
        raise ValueError(f"mesh file {path} has non-finite vertex coordinates")
    verts.setflags(write=False)
    faces.setflags(write=False)
    return verts, faces


def _load_mesh_file(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Load (vertices, faces) once per file version (cached on path, mtime, size)."""
    st = Path(path).stat()
    return _load_mesh_cached(str(path), st.st_mtime_ns, st.st_size)


@dataclass(frozen=True)
class ObstacleGeometry:
    """All obstacles in the world frame, as arrays ready for the Rust core.

    Boxes (axis-aligned and oriented) are in ``box_*``: centre, half extents
    and rotation (body to world; identity for axis-aligned boxes).  Meshes are
    one entry per mesh obstacle in ``mesh_vertices`` / ``mesh_triangles``.
    ``box_obstacle_index`` / ``mesh_obstacle_index`` give, for each entry, its
    index in ``Scene.obstacles`` (for error messages).  Arrays are read-only.
    """

    box_centers: np.ndarray
    box_half_extents: np.ndarray
    box_rotations: np.ndarray
    mesh_vertices: list[np.ndarray] = field(default_factory=list)
    mesh_triangles: list[np.ndarray] = field(default_factory=list)
    box_obstacle_index: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    mesh_obstacle_index: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def n_boxes(self) -> int:
        return int(self.box_centers.shape[0])

    @property
    def n_meshes(self) -> int:
        return len(self.mesh_vertices)

    def box_corners(self) -> np.ndarray:
        """(N, 8, 3) world-frame corners of every box."""
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
        local = signs[None, :, :] * self.box_half_extents[:, None, :]  # (N,8,3)
        return np.einsum("nij,nkj->nki", self.box_rotations, local) + self.box_centers[:, None, :]


# ---- planning map, ground-truth faces, survey path --------------------------


def _optional_positive(v: Any, info: ValidationInfo) -> float | None:
    return None if v is None else _positive_float(v, info)


class _Mapping(BaseModel):
    @model_validator(mode="after")
    def _core_accepts(self) -> "_Mapping":
        # the checks that join options (prob_miss < 0.5 < prob_hit, the
        # clamping around the threshold) are the core's
        try:
            _core.SensorMap.check_options(self.model_dump_json())
        except ValueError as e:
            raise _err(str(e)) from None
        return self


OctoMapSettings = declared.model(
    "OctoMapSettings", json.loads(_core.SensorMap.options()),
    """OctoMap's sensor model for maps built in flight. Defaults are
    OctoMap's own (its clamping is 0.1192 / 0.971); the map's resolution is
    ``grid.resolution``, so map voxels and planning voxels coincide.
    ``unknown`` is how the planners see unobserved space: ``free`` (the
    thesis' optimism) or ``occupied`` (the vehicle's whole body stays in
    observed free space). ``backend`` is what keeps the map: sarpath's own
    sparse map with OctoMap's update rule (``native``, several times faster)
    or, beside it, the real OctoMap tree (``octomap``: the reference the
    native map is tested against). The options are declared once, in the
    core (`crates/sarpath-core/src/map/options.rs`).""", _Mapping)

MAP_MODES = ("ground_truth", "sensor")


def _map_from_text(v: Any) -> Any:
    if v is None:
        return {}
    if isinstance(v, str):
        return {"mode": v}
    return v


class MapSpec(BaseModel):
    """What the planners plan on.

    ``mode`` is ``ground_truth`` (the scene's obstacles rasterised) or
    ``sensor`` (the map built online from the simulated laser).  ``octomap``
    optionally names a prebuilt OctoMap (.bt) file: ``data:...`` is relative
    to the data root (``$SARPATH_DATA``, default ``<repository>/../shared/data``),
    any other relative path to the scene file.  In a file, ``map: sensor`` is
    short for ``map: {mode: sensor}``.
    """

    model_config = _CONFIG
    mode: Literal["ground_truth", "sensor"] = "ground_truth"
    octomap: str | None = None

    @field_validator("mode", mode="before")
    @classmethod
    def _check_mode(cls, v: Any) -> Any:
        if v not in MAP_MODES:
            raise _err(f"map mode must be one of {', '.join(MAP_MODES)}, got {_fmt(v)}")
        return v

    @field_validator("octomap", mode="before")
    @classmethod
    def _check_octomap(cls, v: Any) -> Any:
        if v is None:
            return v
        if isinstance(v, os.PathLike):
            v = os.fspath(v)
        if not isinstance(v, str) or not v.strip() or v.strip() == DATA_PREFIX:
            raise _err(f"octomap must be a path to an OctoMap file (e.g. data:maps/maze.bt), got {_fmt(v)}")
        return v


_PLANAR_TOL = 1e-3  # metres: largest distance of a face vertex from the face's plane


class Face(BaseModel):
    """A ground-truth face of an obstacle: a planar polygon in the world frame.

    ``obstacle`` is the index of the obstacle in ``Scene.obstacles``;
    ``vertices`` are at least three points, in order around the face.
    """

    model_config = _CONFIG
    obstacle: int
    vertices: list[Vec3]

    @field_validator("obstacle", mode="before")
    @classmethod
    def _check_index(cls, v: Any) -> int:
        if not isinstance(v, numbers.Integral) or isinstance(v, (bool, np.bool_)) or v < 0:
            raise _err(f"obstacle must be an index (0, 1, ...) into obstacles, got {_fmt(v)}")
        return int(v)

    @field_validator("vertices", mode="before")
    @classmethod
    def _check_count(cls, v: Any) -> Any:
        if isinstance(v, np.ndarray):
            v = v.tolist()
        if not isinstance(v, (list, tuple)) or len(v) < 3:
            raise _err(f"a face needs at least 3 vertices [[x, y, z], ...], got {_fmt(v)}")
        return list(v)

    @model_validator(mode="after")
    def _check_planar(self) -> "Face":
        p = np.asarray(self.vertices, dtype=np.float64)
        centred = p - p.mean(axis=0)
        s, vt = np.linalg.svd(centred, full_matrices=False)[1:]
        scale = float(np.abs(centred).max())
        if scale == 0.0 or s[1] <= 1e-9 * max(scale, 1.0):
            raise _err(f"face vertices are collinear or coincide, got {_fmt(self.vertices)}")
        off = float(np.abs(centred @ vt[2]).max())
        if off > _PLANAR_TOL:
            raise _err(f"face vertices are not planar (a vertex is {off:.4f} m off the face's plane), "
                       f"got {_fmt(self.vertices)}")
        return self

    def normal(self) -> np.ndarray:
        """Unit normal of the face's plane (sign from the vertex order, right-hand rule)."""
        p = np.asarray(self.vertices, dtype=np.float64)
        n = np.zeros(3)
        for a, b in zip(p, np.roll(p, -1, axis=0)):  # Newell's method
            n += np.cross(a, b)
        return n / np.linalg.norm(n)


def _survey(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if v is not None and (not isinstance(v, (list, tuple)) or len(v) < 2):
        raise _err(f"survey must be a list of at least 2 waypoints [[x, y, z], ...], got {_fmt(v)}")
    return v


class Scene(BaseModel):
    """A validated scene.  Build it with :func:`load_scene` or :func:`parse_scene`."""

    model_config = _CONFIG

    name: str
    description: Annotated[str, BeforeValidator(_none_to(str))] = ""
    bounds: Bounds
    vehicle: Annotated[Vehicle, BeforeValidator(_none_to(dict))] = Vehicle()
    start: Vec3
    goal: Vec3
    goal_tolerance: PositiveFloat = 0.5
    grid: Annotated[Grid, BeforeValidator(_none_to(dict))] = Grid()
    obstacles: Annotated[list[Obstacle], BeforeValidator(_none_to(list))] = []
    planners: Annotated[dict[str, Annotated[dict[str, Any], BeforeValidator(_none_to(dict))]],
                        BeforeValidator(_none_to(dict))] = {}
    map: Annotated[MapSpec, BeforeValidator(_map_from_text)] = MapSpec()
    reference_length: Annotated[float | None, BeforeValidator(_optional_positive)] = None
    survey: Annotated[list[Vec3] | None, BeforeValidator(_survey)] = None
    faces: list[Face] | None = None
    #: the laser the vehicle maps with when `map` is `sensor`
    sensor: Annotated[SensorSpec, BeforeValidator(_none_to(lambda: "hokuyo"))] = SensorSpec("hokuyo")
    mapping: Annotated[OctoMapSettings, BeforeValidator(_none_to(dict))] = OctoMapSettings()
    loop: Annotated[LoopOptions, BeforeValidator(_none_to(dict))] = LoopOptions()

    _source: Path | None = PrivateAttr(default=None)
    _base_dir: Path | None = PrivateAttr(default=None)
    _geometry: ObstacleGeometry | None = PrivateAttr(default=None)

    @field_validator("name", mode="before")
    @classmethod
    def _check_name(cls, v: Any) -> str:
        if not isinstance(v, str) or not _NAME_RE.match(v):
            raise _err(
                f"name must use only lower-case letters, digits, '_' and '-' (pattern [a-z0-9_-]+), got {_fmt(v)}"
            )
        return v

    @model_validator(mode="after")
    def _remember_base_dir(self, info: ValidationInfo) -> "Scene":
        ctx = getattr(info, "context", None) or {}
        base = ctx.get("base_dir")
        self._base_dir = Path(base) if base else None
        return self

    @model_validator(mode="after")
    def _check_resources(self) -> "Scene":
        """What a flight will allocate and compute, against the limits above,
        before anything is allocated."""
        res = self.grid.resolution
        voxels = math.prod(math.ceil(e / res) for e in self.bounds.extent)
        if voxels * BYTES_PER_VOXEL > MAX_FLIGHT_BYTES:
            raise _err(f"grid.resolution {_fmt(res)} m over the flight volume {_fmt(list(self.bounds.extent))} m "
                       f"makes {voxels:,} voxels, whose flight would hold about "
                       f"{voxels * BYTES_PER_VOXEL / 2**30:,.1f} GB ({BYTES_PER_VOXEL:g} bytes a voxel), over the "
                       f"limit of {MAX_FLIGHT_BYTES / 2**30:g} GB: use a coarser grid.resolution or smaller bounds")
        reach = OCTOMAP_KEY_HALF_RANGE * res
        if max(max(abs(v) for v in self.bounds.min), max(abs(v) for v in self.bounds.max)) >= reach:
            raise _err(f"bounds {_fmt(list(self.bounds.min))} - {_fmt(list(self.bounds.max))} at grid.resolution "
                       f"{_fmt(res)} m reach beyond OctoMap's key range, {OCTOMAP_KEY_HALF_RANGE:,} cells about the "
                       f"origin ({_fmt(reach)} m): the map built in flight cannot hold them")
        if self.vehicle.radius > MAX_RADIUS_VOXELS * res:
            raise _err(f"vehicle.radius {_fmt(self.vehicle.radius)} m is over {MAX_RADIUS_VOXELS} voxels of "
                       f"grid.resolution {_fmt(res)} m: use a coarser grid.resolution")
        per_metre = self.sensor.params.rate_hz / self.vehicle.speed
        if per_metre > MAX_SCANS_PER_METRE:
            raise _err(f"sensor.rate_hz {_fmt(self.sensor.params.rate_hz)} at vehicle.speed "
                       f"{_fmt(self.vehicle.speed)} m/s is {per_metre:,.0f} scans per metre flown, over the "
                       f"limit of {MAX_SCANS_PER_METRE}")
        return self

    @model_validator(mode="after")
    def _check_start_goal(self) -> "Scene":
        problems = []
        for label, p in (("start", self.start), ("goal", self.goal)):
            if not self.bounds.contains(p):
                problems.append(
                    f"{label} {_fmt(list(p))} is outside the flight volume "
                    f"min {_fmt(list(self.bounds.min))} max {_fmt(list(self.bounds.max))}"
                )
        for i, p in enumerate(self.survey or ()):
            if not self.bounds.contains(p):
                problems.append(
                    f"survey[{i}] {_fmt(list(p))} is outside the flight volume "
                    f"min {_fmt(list(self.bounds.min))} max {_fmt(list(self.bounds.max))}"
                )
        for i, f in enumerate(self.faces or ()):
            if f.obstacle >= len(self.obstacles):
                n = len(self.obstacles)
                have = "no obstacles" if n == 0 else f"{n} obstacle{'s' if n != 1 else ''}, indices 0 to {n - 1}"
                problems.append(f"faces[{i}].obstacle: obstacle index {f.obstacle} is out of range (the scene has {have})")
        if problems:
            raise _err("\n".join(problems))
        return self

    # ---- accessors --------------------------------------------------------

    @property
    def source(self) -> Path | None:
        """The file this scene was loaded from (``None`` if built in memory)."""
        return self._source

    def preset(self, planner: str) -> dict[str, Any]:
        """Preset parameters of ``planner`` from the ``planners`` section ({} if none)."""
        return copy.deepcopy(self.planners.get(planner, {}))

    @property
    def base_dir(self) -> Path:
        """Folder relative paths of the scene are resolved against (its file's folder)."""
        if self._source is not None:
            return self._source.parent
        return self._base_dir if self._base_dir is not None else Path(os.getcwd())

    def octomap_path(self) -> Path | None:
        """Absolute path of the prebuilt OctoMap file named by ``map.octomap`` (None if none).

        ``data:maps/x.bt`` is relative to :func:`data_root` (``$SARPATH_DATA``, or
        ``<repository>/../shared/data``); any other relative path is relative to
        the scene file.  Raises :class:`SceneError` when the file does not exist.
        """
        spec = self.map.octomap
        if spec is None:
            return None
        path = data_path(spec)
        if not path.is_absolute():
            path = self.base_dir / path
        path = Path(os.path.abspath(path))
        if not path.is_file():
            label = self._source.name if self._source is not None else self.name
            raise SceneError(
                f"map.octomap: OctoMap file not found: {path} (from {spec!r}; 'data:' paths are relative "
                f"to the data root {data_root()}; set the environment variable SARPATH_DATA to point elsewhere)",
                file=label,
            )
        return path

    def obstacle_geometry(self) -> ObstacleGeometry:
        """World-frame obstacle arrays (computed once, then cached)."""
        if self._geometry is None:
            self._geometry = _build_geometry(self.obstacles)
        return self._geometry

    def replace(self, **changes: Any) -> "Scene":
        """A re-validated copy with some top-level fields replaced.

        Example: ``scene.replace(start=[1, 2, 1.5], vehicle={"radius": 0.3})``.
        Raises :class:`SceneError`.
        """
        data = self.model_dump(mode="python")
        # keep the mesh models (with their resolved paths) unless replaced
        data["obstacles"] = list(self.obstacles)
        data.update(changes)
        base = self._source.parent if self._source is not None else self._base_dir
        label = self._source.name if self._source is not None else self.name
        scene = parse_scene(data, base_dir=base, label=label)
        scene._source = self._source
        return scene

    def unwritten_defaults(self) -> dict[str, set[str]]:
        """The fields of :data:`UNWRITTEN_DEFAULTS` at their default, as
        pydantic's ``exclude`` takes them."""
        out: dict[str, set[str]] = {}
        for (section, f), default in UNWRITTEN_DEFAULTS.items():
            if getattr(getattr(self, section), f) == default:
                out.setdefault(section, set()).add(f)
        return out

    def to_yaml_dict(self, relative_to: str | Path | None = None) -> dict[str, Any]:
        """Plain-data form of the scene (what :meth:`dump` writes).

        With ``relative_to`` (a folder), mesh file paths are rewritten relative
        to it when the mesh lies inside it, else made absolute; without it they
        are kept as written.
        """
        data = self.model_dump(mode="json")
        if relative_to is not None:
            target = Path(os.path.abspath(relative_to))
            for o, d in zip(self.obstacles, data["obstacles"]):
                if isinstance(o, MeshObstacle):
                    # relative if the mesh is inside the target folder, else absolute
                    try:
                        d["file"] = o.path.resolve().relative_to(target.resolve()).as_posix()
                    except ValueError:
                        d["file"] = o.path.as_posix()
        octo = self.map.octomap
        if relative_to is not None and octo is not None and not octo.startswith(DATA_PREFIX):
            p = Path(octo).expanduser()
            p = Path(os.path.abspath(p if p.is_absolute() else self.base_dir / p))
            try:
                data["map"]["octomap"] = p.resolve().relative_to(target.resolve()).as_posix()
            except ValueError:
                data["map"]["octomap"] = p.as_posix()
        if octo is None:
            data["map"] = self.map.mode  # the short form
        for key in ("reference_length", "survey", "faces"):
            if data.get(key) is None:
                data.pop(key, None)
        for section, fields in self.unwritten_defaults().items():
            for f in fields:
                data[section].pop(f)
        # the loop options as the file would say them: the profile and what differs from it
        loop = self.loop.model_dump()
        profile = LOOP_PROFILES[loop["profile"]]
        changed = {k: v for k, v in loop.items() if k != "profile" and profile[k] != v}
        if loop["profile"] == "default" and not changed:
            data.pop("loop", None)
        else:
            data["loop"] = {"profile": loop["profile"], **changed}
        return data

    def dump(self, path: str | Path) -> Path:
        """Write the scene as YAML; ``load_scene(path)`` gives an equal scene."""
        path = Path(path)
        data = self.to_yaml_dict(relative_to=path.parent if str(path.parent) else ".")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(dump_yaml(data), encoding="utf-8")
        return path


def _build_geometry(obstacles: list[Any]) -> ObstacleGeometry:
    centers, halves, rots, box_idx = [], [], [], []
    mverts, mtris, mesh_idx = [], [], []
    for i, o in enumerate(obstacles):
        if isinstance(o, (BoxObstacle, OrientedBoxObstacle)):
            centers.append(o.center)
            halves.append([s / 2.0 for s in o.size])
            rots.append(o.rotation() if isinstance(o, OrientedBoxObstacle) else np.eye(3))
            box_idx.append(i)
        elif isinstance(o, MeshObstacle):
            v, t = o.world_mesh()
            v.setflags(write=False)
            mverts.append(v)
            mtris.append(t)
            mesh_idx.append(i)

    def ro(a: np.ndarray) -> np.ndarray:
        a = np.ascontiguousarray(a)
        a.setflags(write=False)
        return a

    return ObstacleGeometry(
        box_centers=ro(np.asarray(centers, dtype=np.float64).reshape(-1, 3)),
        box_half_extents=ro(np.asarray(halves, dtype=np.float64).reshape(-1, 3)),
        box_rotations=ro(np.asarray(rots, dtype=np.float64).reshape(-1, 3, 3)),
        mesh_vertices=mverts,
        mesh_triangles=mtris,
        box_obstacle_index=ro(np.asarray(box_idx, dtype=np.int64)),
        mesh_obstacle_index=ro(np.asarray(mesh_idx, dtype=np.int64)),
    )


# --------------------------------------------------------------------------
# translating pydantic errors into plain words
# --------------------------------------------------------------------------


def _model_at(loc: tuple[Any, ...]) -> type[BaseModel] | None:
    """The model class addressed by a (tag-stripped-or-not) pydantic loc."""
    cur: Any = Scene
    for part in loc:
        if isinstance(cur, type) and issubclass(cur, BaseModel) and isinstance(part, str):
            if cur is Scene and part == "obstacles":
                cur = "obstacle_list"
                continue
            if cur is Scene and part == "faces":
                cur = "face_list"
                continue
            finfo = cur.model_fields.get(part)
            ann = getattr(finfo, "annotation", None)
            cur = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else None
        elif cur == "obstacle_list" and isinstance(part, int):
            cur = "obstacle"
        elif cur == "face_list" and isinstance(part, int):
            cur = Face
        elif cur == "obstacle" and isinstance(part, str):
            cur = OBSTACLE_TYPES.get(part)
        else:
            return None
        if cur is None:
            return None
    return cur if isinstance(cur, type) else None


def _strip_tags(loc: tuple[Any, ...]) -> tuple[Any, ...]:
    """Remove the discriminator tags pydantic inserts after ``obstacles[i]``
    and ``sensor``."""
    out: list[Any] = []
    for i, part in enumerate(loc):
        obstacle_tag = (i >= 2 and loc[i - 2] == "obstacles" and isinstance(loc[i - 1], int)
                        and part in OBSTACLE_TYPES)
        sensor_tag = i == 1 and loc[0] == "sensor" and part in SENSOR_TYPES
        if (obstacle_tag or sensor_tag) and len(out) == i:  # nothing stripped before
            continue
        out.append(part)
    return tuple(out)


def _loc_str(loc: tuple[Any, ...]) -> str:
    s = ""
    for part in loc:
        if isinstance(part, int):
            s += f"[{part}]"
        else:
            s += ("." if s else "") + str(part)
    return s


def _describe(err: dict[str, Any]) -> list[str]:
    raw_loc = tuple(err.get("loc", ()))
    loc = _strip_tags(raw_loc)
    where = _loc_str(loc)
    typ = err.get("type", "")
    ctx = err.get("ctx") or {}
    value = err.get("input")

    if typ == "scene_value":
        lines = str(ctx.get("message", err.get("msg", ""))).split("\n")
        return [f"{where}: {line}" if where else line for line in lines]
    if typ == "extra_forbidden":
        key = loc[-1] if loc else "?"
        parent = _loc_str(loc[:-1]) or "the top level"
        model = _model_at(raw_loc[:-1])
        hint = ""
        if model is not None:
            allowed = [k for k in model.model_fields]
            close = difflib.get_close_matches(str(key), allowed, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else f" (allowed keys: {', '.join(allowed)})"
        return [f"unknown key {str(key)!r} at {parent}{hint}"]
    if typ == "missing":
        return [f"{where}: required key is missing"]
    if typ == "union_tag_invalid":
        return [
            f"{where}.type: unknown obstacle type {ctx.get('tag')!r} "
            f"(expected one of: {', '.join(OBSTACLE_TYPES)})"
        ]
    if typ == "union_tag_not_found":
        return [f"{where}: obstacle has no 'type' key (expected one of: {', '.join(OBSTACLE_TYPES)})"]
    if typ in ("model_attributes_type", "model_type", "dict_type"):
        return [f"{where or 'scene'}: must be a mapping of key: value pairs, got {_fmt(value)}"]
    if typ == "list_type":
        return [f"{where}: must be a list, got {_fmt(value)}"]
    if typ in ("string_type", "str_type"):
        return [f"{where}: must be text, got {_fmt(value)}"]
    msg = err.get("msg", "invalid value")
    msg = msg[:1].lower() + msg[1:]
    return [f"{where}: {msg}, got {_fmt(value)}" if where else f"{msg}, got {_fmt(value)}"]


def _translate(e: ValidationError, label: str) -> SceneError:
    problems: list[str] = []
    for err in e.errors(include_url=False):
        for line in _describe(err):
            if line not in problems:
                problems.append(line)
    return SceneError("; ".join(problems), file=label, problems=problems)


def parse_scene(data: Any, *, base_dir: str | Path | None = None, label: str = "<scene>") -> Scene:
    """Validate already-parsed data (a mapping) into a :class:`Scene`.

    ``base_dir`` is the folder mesh paths are relative to (default: the
    current directory); ``label`` names the source in error messages.
    """
    if not isinstance(data, dict):
        kind = "empty" if data is None else f"a {type(data).__name__}"
        raise SceneError(
            f"the top level must be a mapping of keys (name, bounds, start, goal, ...), but it is {kind}",
            file=label,
        )
    ctx = {"base_dir": str(base_dir) if base_dir is not None else None}
    try:
        return Scene.model_validate(data, context=ctx)
    except ValidationError as e:
        raise _translate(e, label) from None
