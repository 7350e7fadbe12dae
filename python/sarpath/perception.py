"""Simulated sensors of the thesis' first layer (sec. 2 of the spec): a laser
scanner rigidly fixed to the airframe and the vehicle's pose estimate.

* :class:`HokuyoParams` (Hokuyo UTM-30LX: 270 deg, 1081 beams, 0.1-30 m,
  40 Hz) and :class:`Lidar3dParams` (VLP-16 like: 16 channels from -15 to
  +15 deg, 1800 azimuth steps, 0.5-100 m, 10 Hz), each with Gaussian range
  noise (``noise``, m), a rigid :class:`Mount` on the body and optional
  :class:`PoseNoise` (GPS/IMU errors of the pose estimate).
* :class:`SensorSpec`: what a scene file carries, tagged by ``type``::

      sensor: {type: hokuyo, noise: 0.01, mount: {rpy: [90, 0, 0]}}

* :class:`Scanner`: casts scans against a scene's TRUE obstacles (the core's
  BVH ray caster, multi-threaded, GIL released) and returns them as a mapper
  sees them: points in the world frame computed from the (possibly noisy)
  ESTIMATED pose.

Frames and angles: roll/pitch/yaw in degrees, ``R = Rz(yaw) Ry(pitch)
Rx(roll)`` (as :func:`sarpath.scenario.rpy_to_matrix`). In the laser frame
a beam at azimuth ``a`` and elevation ``e`` points along ``(cos e cos a,
cos e sin a, sin e)``; azimuths are centred on the laser x axis. The default
mount looks along the body x axis with the beams in the body x-y plane;
``mount: {rpy: [90, 0, 0]}`` makes a Hokuyo scan the vertical x-z plane.

Beams are ordered channel-major: ``points.reshape(channels, beams, 3)``.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, RootModel, ValidationInfo, model_validator

from sarpath import _core
from sarpath._validation import (  # shared with sarpath.scenario
    err as _err,
    field_name as _name,
    fmt as _fmt,
    is_number as _is_number,
    non_negative as _non_negative,
    none_to,
    number as _number,
    positive as _positive,
    vec3,
)

__all__ = [
    "Spin",
    "Mount",
    "PoseNoise",
    "HokuyoParams",
    "Lidar3dParams",
    "SensorParams",
    "SensorSpec",
    "SENSOR_TYPES",
    "Pose",
    "Scan",
    "Scanner",
    "make_sensor",
    "ray_scene",
]

#: Largest number of beams in one scan (the core's limit).
MAX_BEAMS = 10_000_000

# --------------------------------------------------------------------------
# field validators: every message names the field and the offending value
# (the general ones are in sarpath._validation)
# --------------------------------------------------------------------------


def _count(v: Any, info: ValidationInfo) -> int:
    if isinstance(v, (bool, np.bool_)) or not (
        isinstance(v, numbers.Integral) or (isinstance(v, float) and v.is_integer())
    ):
        raise _err(f"{_name(info)} must be a whole number, got {_fmt(v)}")
    n = int(v)
    if n < 1:
        raise _err(f"{_name(info)} must be at least 1, got {_fmt(v)}")
    return n


def _fov(v: Any, info: ValidationInfo) -> float:
    f = _number(v, info)
    if not 0 < f <= 360:
        raise _err(f"{_name(info)} must be in (0, 360] degrees, got {_fmt(v)}")
    return f


def _elevation(v: Any, info: ValidationInfo) -> float:
    f = _number(v, info)
    if abs(f) > 90:
        raise _err(f"{_name(info)} must be in [-90, 90] degrees, got {_fmt(v)}")
    return f


def _vec3(v: Any, info: ValidationInfo) -> tuple[float, float, float]:
    return vec3(v, _name(info))


Vec3 = Annotated[tuple[float, float, float], BeforeValidator(_vec3)]
PositiveFloat = Annotated[float, BeforeValidator(_positive)]
NonNegativeFloat = Annotated[float, BeforeValidator(_non_negative)]
Count = Annotated[int, BeforeValidator(_count)]
Fov = Annotated[float, BeforeValidator(_fov)]
Elevation = Annotated[float, BeforeValidator(_elevation)]

_CONFIG = ConfigDict(extra="forbid", frozen=True)

# --------------------------------------------------------------------------
# parameter models
# --------------------------------------------------------------------------


class Spin(BaseModel):
    """A rotating mount: the laser turns ``rate_hz`` times a second about
    ``axis`` (body frame, right hand; default the forward axis x) through
    its origin, starting from the static mount at the first scan. A 2D laser
    spun about an axis in its scan plane sweeps 3D space over time (a Hokuyo
    on a rotating mount, as on search-and-rescue multirotors)."""

    model_config = _CONFIG
    axis: Vec3 = (1.0, 0.0, 0.0)
    rate_hz: PositiveFloat

    @model_validator(mode="after")
    def _check_axis(self) -> "Spin":
        if math.hypot(*self.axis) < 1e-12:
            raise _err(f"axis must be a non-zero vector, got {_fmt(list(self.axis))}")
        return self


class Mount(BaseModel):
    """Mount of the laser on the body: ``translation`` (m) and ``rpy``
    (roll, pitch, yaw in degrees) of the laser frame in the body frame,
    rigid unless ``spin`` turns it. The default is level and forward, at
    the body origin."""

    model_config = _CONFIG
    translation: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)
    spin: Spin | None = None


class PoseNoise(BaseModel):
    """Errors of the pose estimate the mapper uses (GPS/IMU): standard
    deviations of the position (m, per axis) and of each attitude angle
    (degrees). Zero means the true pose."""

    model_config = _CONFIG
    position: NonNegativeFloat = 0.0
    attitude_deg: NonNegativeFloat = 0.0


class _RangeSensor(BaseModel):
    model_config = _CONFIG

    min_range: NonNegativeFloat
    max_range: PositiveFloat
    rate_hz: PositiveFloat
    #: standard deviation of the range noise (m)
    noise: NonNegativeFloat = 0.01
    mount: Annotated[Mount, BeforeValidator(none_to(dict))] = Mount()
    pose_noise: Annotated[PoseNoise, BeforeValidator(none_to(dict))] = PoseNoise()

    @model_validator(mode="after")
    def _check_ranges(self) -> "_RangeSensor":
        if not self.max_range > self.min_range:
            raise _err(
                f"max_range must be greater than min_range, got max_range {_fmt(self.max_range)} "
                f"and min_range {_fmt(self.min_range)}"
            )
        if self.beam_count > MAX_BEAMS:
            raise _err(f"a scan may have at most {MAX_BEAMS:,} beams, got {self.beam_count:,}")
        return self

    @property
    def shape(self) -> tuple[int, int]:
        """(channels, beams per channel)."""
        raise NotImplementedError

    @property
    def beam_count(self) -> int:
        c, b = self.shape
        return c * b


class HokuyoParams(_RangeSensor):
    """Hokuyo UTM-30LX: ``beams`` over ``fov_deg`` (both ends included) in
    the laser x-y plane, centred on the laser x axis."""

    type: Literal["hokuyo"] = "hokuyo"
    fov_deg: Fov = 270.0
    beams: Count = 1081
    min_range: NonNegativeFloat = 0.1
    max_range: PositiveFloat = 30.0
    rate_hz: PositiveFloat = 40.0

    @property
    def shape(self) -> tuple[int, int]:
        return (1, self.beams)


class Lidar3dParams(_RangeSensor):
    """A VLP-16-like 3D lidar: ``channels`` elevations evenly from
    ``elevation_min_deg`` to ``elevation_max_deg`` (one channel: their
    midpoint), ``azimuth_steps`` over ``fov_deg`` (a full turn does not
    repeat its first beam)."""

    type: Literal["lidar3d"] = "lidar3d"
    channels: Count = 16
    elevation_min_deg: Elevation = -15.0
    elevation_max_deg: Elevation = 15.0
    azimuth_steps: Count = 1800
    fov_deg: Fov = 360.0
    min_range: NonNegativeFloat = 0.5
    max_range: PositiveFloat = 100.0
    rate_hz: PositiveFloat = 10.0

    @model_validator(mode="after")
    def _check_elevations(self) -> "Lidar3dParams":
        if self.elevation_min_deg > self.elevation_max_deg:
            raise _err(
                f"elevation_max_deg must not be below elevation_min_deg, got elevation_min_deg "
                f"{_fmt(self.elevation_min_deg)} and elevation_max_deg {_fmt(self.elevation_max_deg)}"
            )
        return self

    @property
    def shape(self) -> tuple[int, int]:
        return (self.channels, self.azimuth_steps)


SensorParams = Union[HokuyoParams, Lidar3dParams]
SENSOR_TYPES: dict[str, type[_RangeSensor]] = {"hokuyo": HokuyoParams, "lidar3d": Lidar3dParams}


class SensorSpec(RootModel[Annotated[SensorParams, Field(discriminator="type")]]):
    """The ``sensor`` entry of a scene file: a mapping tagged by ``type``
    (``hokuyo`` or ``lidar3d``) whose other keys are the fields of
    :class:`HokuyoParams` or :class:`Lidar3dParams` (unknown keys are
    errors). ``sensor: hokuyo`` is short for ``sensor: {type: hokuyo}``.
    ``spec.params`` is the validated parameter model.

    Field errors are located under the tag, e.g. ``('hokuyo', 'noise')``.
    """

    model_config = ConfigDict(frozen=True)

    @model_validator(mode="before")
    @classmethod
    def _check_type(cls, v: Any) -> Any:
        if isinstance(v, BaseModel) and isinstance(v, tuple(SENSOR_TYPES.values())):
            return v
        if isinstance(v, str):
            v = {"type": v}
        if v is None:
            v = {"type": "hokuyo"}
        if not isinstance(v, dict):
            raise _err(f"sensor must be a mapping with a 'type' key (hokuyo or lidar3d), got {_fmt(v)}")
        if "type" not in v:
            raise _err(f"sensor has no 'type' key (expected one of: {', '.join(SENSOR_TYPES)})")
        if v["type"] not in SENSOR_TYPES:
            raise _err(f"unknown sensor type {_fmt(v['type'])} (expected one of: {', '.join(SENSOR_TYPES)})")
        return v

    @property
    def params(self) -> SensorParams:
        return self.root

    @property
    def type(self) -> str:
        return self.root.type


def _params_of(spec: Any) -> SensorParams:
    if isinstance(spec, SensorSpec):
        return spec.params
    if isinstance(spec, (HokuyoParams, Lidar3dParams)):
        return spec
    return SensorSpec.model_validate(spec).params


def make_sensor(spec: SensorSpec | SensorParams | dict | str) -> _core.Sensor:
    """The core sensor for a spec (a :class:`SensorSpec`, a parameter model,
    or the raw mapping of a scene file)."""
    p = _params_of(spec)
    common = dict(
        fov_deg=p.fov_deg,
        min_range=p.min_range,
        max_range=p.max_range,
        rate_hz=p.rate_hz,
        noise=p.noise,
        mount_translation=list(p.mount.translation),
        mount_rpy_deg=list(p.mount.rpy),
        spin_axis=list(p.mount.spin.axis) if p.mount.spin else [1.0, 0.0, 0.0],
        spin_rate_hz=p.mount.spin.rate_hz if p.mount.spin else 0.0,
        position_sigma=p.pose_noise.position,
        attitude_sigma_deg=p.pose_noise.attitude_deg,
    )
    if isinstance(p, HokuyoParams):
        return _core.Sensor.hokuyo(beams=p.beams, **common)
    return _core.Sensor.lidar3d(
        channels=p.channels,
        elevation_min_deg=p.elevation_min_deg,
        elevation_max_deg=p.elevation_max_deg,
        azimuth_steps=p.azimuth_steps,
        **common,
    )


def ray_scene(world: Any) -> _core.RayScene:
    """A ray-casting scene from a :class:`sarpath._core.RayScene` (returned
    as is), the core ``Obstacles``, a :class:`sarpath.sim.GroundTruth` or a
    :class:`sarpath.scenario.Scene` (its true obstacles, OctoMap boxes
    included)."""
    if isinstance(world, _core.RayScene):
        return world
    if isinstance(world, _core.Obstacles):
        return _core.RayScene(world)
    obstacles = getattr(world, "obstacles", None)
    if isinstance(obstacles, _core.Obstacles):  # GroundTruth
        return _core.RayScene(obstacles)
    from sarpath.scenario import Scene

    if isinstance(world, Scene):
        from sarpath.sim import core_obstacles, scene_geometry

        return _core.RayScene(core_obstacles(scene_geometry(world)))
    raise TypeError(
        f"expected the true obstacles (sarpath._core.Obstacles, RayScene, GroundTruth or Scene), "
        f"got {type(world).__name__}"
    )


# --------------------------------------------------------------------------
# scans
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Pose:
    """A vehicle pose: position (m) and roll, pitch, yaw (degrees)."""

    position: np.ndarray
    rpy_deg: np.ndarray

    @property
    def yaw_deg(self) -> float:
        return float(self.rpy_deg[2])


@dataclass(frozen=True)
class Scan:
    """One sweep, in the world frame as a mapper computes it from
    ``est_pose``.

    ``points[i]`` is the hit point of beam ``i`` when ``hit[i]``; for a
    no-return beam (nothing within ``max_range``) it is the end point at
    ``max_range``, which still clears free space; for an invalid beam
    (``valid[i]`` false: blocked closer than the sensor's minimum range) it
    is ``origin`` and says nothing. ``ranges`` are the measured ranges
    (noisy for hits, ``max_range`` for no-return, 0 for invalid beams).
    """

    origin: np.ndarray
    points: np.ndarray
    hit: np.ndarray
    valid: np.ndarray
    ranges: np.ndarray
    max_range: float
    est_pose: Pose
    true_pose: Pose
    true_origin: np.ndarray
    #: (channels, beams per channel): points.reshape(*shape, 3)
    shape: tuple[int, int]

    @property
    def hit_points(self) -> np.ndarray:
        """(H, 3) world points of the beams that hit."""
        return self.points[self.hit]

    @property
    def free_endpoints(self) -> np.ndarray:
        """(F, 3) end points of the no-return beams (free up to max range)."""
        return self.points[self.valid & ~self.hit]


def _vec(v: Any, what: str) -> list[float]:
    a = np.asarray(v, dtype=np.float64).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be 3 finite numbers, got {_fmt(v)}")
    return a.tolist()


class Scanner:
    """Scans a scene's true obstacles with one sensor.

    ``Scanner(world, spec, seed)``: ``world`` the true obstacles (see
    :func:`ray_scene`), ``spec`` a :class:`SensorSpec`, parameter model, or
    raw mapping (``{"type": "hokuyo", ...}``), ``seed`` the seed of the
    noise. Scan ``k`` of a scanner draws its noise from ChaCha8 stream ``k``
    of the seed, so a run is reproducible and two scanners with the same
    seed produce the same sequence of scans. Scan ``k`` is taken at time
    ``k / rate_hz`` (the angle of a spinning mount). ``threads``: None = all cores,
    1 = the calling thread only.
    """

    def __init__(self, world: Any, spec: Any = None, seed: int = 0, *, threads: int | None = None):
        self.params: SensorParams = _params_of(spec if spec is not None else "hokuyo")
        self.sensor = make_sensor(self.params)
        self.scene = ray_scene(world)
        if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, numbers.Integral) or not 0 <= seed < 2**64:
            raise ValueError(f"seed must be a whole number in [0, 2**64), got {_fmt(seed)}")
        if threads is not None and (not isinstance(threads, numbers.Integral) or threads < 1):
            raise ValueError(f"threads must be None or at least 1, got {_fmt(threads)}")
        self.seed = int(seed)
        self.threads = threads
        self.scans_taken = 0

    @property
    def rate_hz(self) -> float:
        return self.params.rate_hz

    @property
    def period_s(self) -> float:
        return 1.0 / self.params.rate_hz

    @property
    def max_range(self) -> float:
        return self.params.max_range

    @property
    def min_range(self) -> float:
        return self.params.min_range

    @property
    def beam_count(self) -> int:
        return self.params.beam_count

    @property
    def shape(self) -> tuple[int, int]:
        return self.params.shape

    def directions(self) -> np.ndarray:
        """(N, 3) unit beam directions in the laser frame."""
        return self.sensor.directions()

    def scan(self, position: Any, yaw_deg: float = 0.0, *, rpy_deg: Any = None) -> Scan:
        """One sweep from the true pose: ``position`` and heading
        ``yaw_deg`` (a hovering multirotor), or a full ``rpy_deg``."""
        pos = _vec(position, "position")
        if rpy_deg is None:
            if not _is_number(yaw_deg) or not math.isfinite(float(yaw_deg)):
                raise ValueError(f"yaw_deg must be a finite number, got {_fmt(yaw_deg)}")
            rpy = [0.0, 0.0, float(yaw_deg)]
        else:
            rpy = _vec(rpy_deg, "rpy_deg")
        d = self.sensor.scan(self.scene, pos, rpy, seed=self.seed, stream=self.scans_taken, threads=self.threads,
                             time_s=self.scans_taken * self.period_s)
        self.scans_taken += 1
        return Scan(
            origin=d["origin"],
            points=d["points"],
            hit=d["hit"],
            valid=d["valid"],
            ranges=d["ranges"],
            max_range=float(d["max_range"]),
            est_pose=Pose(d["est_position"], d["est_rpy"]),
            true_pose=Pose(np.asarray(pos), np.asarray(rpy)),
            true_origin=d["true_origin"],
            shape=self.shape,
        )
