"""The ``sensor`` entry of a scene file: the laser models' parameters.

* :class:`HokuyoParams` (Hokuyo UTM-30LX: 270 deg, 1081 beams, 0.1-30 m,
  40 Hz) and :class:`Lidar3dParams` (VLP-16 like: 16 channels from -15 to
  +15 deg, 1800 azimuth steps, 0.5-100 m, 10 Hz), each with Gaussian range
  noise (``noise``, m), a :class:`Mount` on the body (rigid, or spinning)
  and optional :class:`PoseNoise` (GPS/IMU errors of the pose estimate).
* :class:`SensorSpec`: what a scene file carries, tagged by ``type``::

      sensor: {type: hokuyo, noise: 0.01, mount: {rpy: [90, 0, 0]}}

The scanner that casts these beams is :class:`sarpath.perception.Scanner`;
this module is schema only and does not load the compiled core.
"""

from __future__ import annotations

import math
import numbers
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, RootModel, ValidationInfo, model_validator

from sarpath.scenario.fields import (
    within,
    err as _err,
    field_name as _name,
    fmt as _fmt,
    non_negative as _non_negative,
    none_to,
    number as _number,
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
    "sensor_params",
]

#: the most beams one scan may cast, and per second of flight: beyond them
#: sensing alone takes longer than the flight it simulates
MAX_BEAMS = 200_000
MAX_BEAMS_PER_SECOND = 5_000_000

# --------------------------------------------------------------------------
# field validators: every message names the field and the offending value
# (the general ones are in sarpath.scenario.fields)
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
Rate = Annotated[float, BeforeValidator(within(0.01, 200.0, "Hz"))]
Range = Annotated[float, BeforeValidator(within(0.001, 1000.0, "m"))]
Noise = Annotated[float, BeforeValidator(within(0.0, 10.0))]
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
    rate_hz: Rate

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
    position: Noise = 0.0
    attitude_deg: Noise = 0.0


class _RangeSensor(BaseModel):
    model_config = _CONFIG

    min_range: NonNegativeFloat
    max_range: Range
    rate_hz: Rate
    #: standard deviation of the range noise (m)
    noise: Noise = 0.01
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
        if self.beam_count * self.rate_hz > MAX_BEAMS_PER_SECOND:
            raise _err(f"{self.beam_count:,} beams at rate_hz {_fmt(self.rate_hz)} are "
                       f"{self.beam_count * self.rate_hz:,.0f} beams per second, over the limit of "
                       f"{MAX_BEAMS_PER_SECOND:,}")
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
    max_range: Range = 30.0
    rate_hz: Rate = 40.0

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
    max_range: Range = 100.0
    rate_hz: Rate = 10.0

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
        if not isinstance(v["type"], str) or v["type"] not in SENSOR_TYPES:
            raise _err(f"unknown sensor type {_fmt(v['type'])} (expected one of: {', '.join(SENSOR_TYPES)})")
        return v

    @property
    def params(self) -> SensorParams:
        return self.root

    @property
    def type(self) -> str:
        return self.root.type


def sensor_params(spec: Any) -> SensorParams:
    """The parameter model of a :class:`SensorSpec`, a parameter model, or
    the raw mapping of a scene file."""
    if isinstance(spec, SensorSpec):
        return spec.params
    if isinstance(spec, (HokuyoParams, Lidar3dParams)):
        return spec
    return SensorSpec.model_validate(spec).params
