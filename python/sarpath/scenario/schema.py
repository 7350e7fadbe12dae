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
import json
import math
import os
import re
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    PrivateAttr,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from sarpath import _core
from sarpath.scenario import declared
from sarpath.scenario.declared import CONFIG as _CONFIG
from sarpath.scenario.errors import SceneError
from sarpath.scenario.loop_options import LOOP_PROFILES, LoopOptions
from sarpath.scenario.messages import translate
from sarpath.scenario.fields import (
    err as _err,
    fmt as _fmt,
    number as _finite,
    none_to as _none_to,
    optional,
    positive as _positive_float,
    within,
)
from sarpath.scenario.obstacles import (
    Face,
    MeshObstacle,
    Obstacle,
    ObstacleGeometry,
    PositiveFloat,
    Vec3,
    build_geometry,
)
from sarpath.scenario.paths import DATA_PREFIX, data_path, data_root
from sarpath.scenario.presets import read_preset
from sarpath.scenario.sensors import SensorSpec
from sarpath.scenario.yaml_io import dump_yaml

_NAME_RE = re.compile(r"^[a-z0-9_-]+$")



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
    #: where scans are taken in flight; the cruise speed of a timed motion
    speed: Annotated[float, BeforeValidator(within(0.01, 50.0, "m/s"))] = 1.0
    #: the limits of a timed motion (sarpath.motion), at PX4's multicopter
    #: defaults (docs/loop.md, "Vehicle limits"): acceleration (MPC_ACC_HOR),
    #: jerk (MPC_JERK_AUTO), yaw rate (MPC_YAWRAUTO_MAX), and the top speed
    #: where it differs from the cruise speed (None: the cruise speed)
    max_accel: Annotated[float, BeforeValidator(within(0.1, 50.0, "m/s^2"))] = 3.0
    max_jerk: Annotated[float, BeforeValidator(within(0.1, 500.0, "m/s^3"))] = 4.0
    max_yaw_rate: Annotated[float, BeforeValidator(within(1.0, 1000.0, "deg/s"))] = 60.0
    max_speed: Annotated[float | None, BeforeValidator(optional(within(0.01, 50.0, "m/s")))] = None

    @model_validator(mode="after")
    def _top_speed_at_least_cruise(self) -> "Vehicle":
        if self.max_speed is not None and self.max_speed < self.speed:
            raise _err(f"max_speed ({_fmt(self.max_speed)} m/s) must be at least the cruise speed "
                       f"vehicle.speed ({_fmt(self.speed)} m/s)")
        return self

    @property
    def top_speed(self) -> float:
        return self.speed if self.max_speed is None else self.max_speed


class GeoOrigin(BaseModel):
    """Where the scene's origin lies on the Earth (WGS84): latitude and
    longitude in degrees, `alt` the ellipsoid height in metres. The
    geodetic exports (a mission) need it; the flight does not. ``indoor``
    says whether GPS reaches the site; left out, a roof over the start
    decides it (sarpath.export.mission)."""

    model_config = _CONFIG
    lat: Annotated[float, BeforeValidator(within(-90.0, 90.0, "deg"))]
    lon: Annotated[float, BeforeValidator(within(-180.0, 180.0, "deg"))]
    alt: Annotated[float, BeforeValidator(_finite)]
    indoor: bool | None = None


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
UNWRITTEN_DEFAULTS: dict[tuple[str, str], Any] = {
    ("grid", "clearance"): "centre",
    ("vehicle", "max_accel"): 3.0, ("vehicle", "max_jerk"): 4.0, ("vehicle", "max_yaw_rate"): 60.0,
    ("vehicle", "max_speed"): None, ("loop", "motion"): "linear", ("loop", "replan_every_s"): None,
    ("loop", "frontier"): "straight",
    ("origin",): None, ("origin", "indoor"): None,
}


# ---- planning map, ground-truth faces, survey path --------------------------


class _Mapping(declared.CoreChecked):
    def core_check(self) -> None:
        # prob_miss < 0.5 < prob_hit, the clamping around the threshold
        _core.SensorMap.check_options(self.model_dump_json())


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
    reference_length: Annotated[float | None, BeforeValidator(optional(_positive_float))] = None
    survey: Annotated[list[Vec3] | None, BeforeValidator(_survey)] = None
    faces: list[Face] | None = None
    #: the laser the vehicle maps with when `map` is `sensor`
    sensor: Annotated[SensorSpec, BeforeValidator(_none_to(lambda: "hokuyo"))] = SensorSpec("hokuyo")
    mapping: Annotated[OctoMapSettings, BeforeValidator(_none_to(dict))] = OctoMapSettings()
    loop: Annotated[LoopOptions, BeforeValidator(_none_to(dict))] = LoopOptions()
    #: where the scene lies on the Earth, for the geodetic exports
    origin: GeoOrigin | None = None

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

    @field_validator("planners", mode="after")
    @classmethod
    def _inline_presets(cls, v: dict[str, dict[str, Any]], info: ValidationInfo) -> dict[str, dict[str, Any]]:
        """A planner's `preset: FILE` (`sarpath tune --write-preset`'s, relative to the scene file) is
        read now and its parameters written in, the entry's own keys over them: what is flown is then
        the scene's content, which its hash covers, not a file beside it."""
        base = Path((getattr(info, "context", None) or {}).get("base_dir") or os.getcwd())
        out = {}
        for name, entry in v.items():
            if "preset" not in entry:
                out[name] = entry
                continue
            file = entry["preset"]
            if not isinstance(file, str):
                raise _err(f"{name}.preset must be a preset file's name, got {_fmt(file)}")
            path = Path(file) if Path(file).is_absolute() else base / file
            try:
                planner, params = read_preset(path)
            except SceneError as e:
                raise _err(f"{name}.preset: {e}") from None
            if planner != name:
                raise _err(f"{name}.preset: {file} is a preset of {planner}, not of {name}")
            out[name] = {**params, **{k: x for k, x in entry.items() if k != "preset"}}
        return out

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
            self._geometry = build_geometry(self.obstacles)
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

    def unwritten_defaults(self) -> dict[str, Any]:
        """The fields of :data:`UNWRITTEN_DEFAULTS` at their default, as
        pydantic's ``exclude`` takes them: a section's set of fields, or
        True for a whole top-level field."""
        out: dict[str, Any] = {}
        for (*section, f), default in UNWRITTEN_DEFAULTS.items():
            owner = getattr(self, section[0]) if section else self
            if owner is None:
                continue
            if getattr(owner, f) == default:
                if section:
                    out.setdefault(section[0], set()).add(f)
                else:
                    out[f] = True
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
            if fields is True:
                data.pop(section)
                continue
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
        raise translate(e, label, Scene) from None
