"""The ``sensor`` entry of a scene file: the laser models' parameters.

* :class:`HokuyoParams` (Hokuyo UTM-30LX: 270 deg, 1081 beams, 0.1-30 m,
  40 Hz) and :class:`Lidar3dParams` (VLP-16 like: 16 channels from -15 to
  +15 deg, 1800 azimuth steps, 0.5-100 m, 10 Hz), each with Gaussian range
  noise (``noise``, m), a :class:`Mount` on the body (rigid, or spinning)
  and optional :class:`PoseNoise` (GPS/IMU errors of the pose estimate).
* :class:`SensorSpec`: what a scene file carries, tagged by ``type``::

      sensor: {type: hokuyo, noise: 0.01, mount: {rpy: [90, 0, 0]}}

The parameters are not written here: the core declares each one once
(default, range, unit, description; `crates/sarpath-core/src/sensors/params.rs`)
and the models are built from that declaration, so the scene file and the
sensor that casts its beams (:class:`sarpath.perception.Scanner`) cannot
disagree on a default or a limit. Each field's own check is made here, with
the scene file's wording; the checks that join fields are the core's, asked.
"""

from __future__ import annotations

import json
from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, RootModel, model_validator

from sarpath import _core
from sarpath.scenario import declared
from sarpath.scenario.fields import err as _err, fmt as _fmt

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

#: each sensor type's declared parameters, as the core gives them
SCHEMAS: dict[str, list[dict[str, Any]]] = json.loads(_core.Sensor.schemas())
_BLOCKS: dict[str, type[BaseModel]] = {}


class _RangeSensor(declared.CoreChecked):
    def core_check(self) -> None:
        # max_range > min_range, the elevations' order, the beam budget, a
        # spin axis of some length
        _core.Sensor.check(self.type, self.model_dump_json(exclude={"type"}))

    @property
    def beam_count(self) -> int:
        c, b = self.shape
        return c * b


def _sensor(kind: str, cls_name: str, doc: str, shape) -> type[_RangeSensor]:
    # the type tag after the common block, where scene files (and the scene
    # hashes of stored runs) have always had it
    cls = declared.model(cls_name, SCHEMAS[kind], doc, _RangeSensor, after="pose_noise",
                         extra={"type": (Literal[kind], kind)}, blocks=_BLOCKS)
    cls.shape = property(shape, doc="(channels, beams per channel).")
    return cls


HokuyoParams = _sensor(
    "hokuyo", "HokuyoParams",
    "Hokuyo UTM-30LX: ``beams`` over ``fov_deg`` (both ends included) in the laser x-y plane, centred on "
    "the laser x axis.",
    lambda self: (1, self.beams))
Lidar3dParams = _sensor(
    "lidar3d", "Lidar3dParams",
    "A VLP-16-like 3D lidar: ``channels`` elevations evenly from ``elevation_min_deg`` to "
    "``elevation_max_deg`` (one channel: their midpoint), ``azimuth_steps`` over ``fov_deg`` (a full turn "
    "does not repeat its first beam).",
    lambda self: (self.channels, self.azimuth_steps))
Mount, Spin, PoseNoise = _BLOCKS["Mount"], _BLOCKS["Spin"], _BLOCKS["PoseNoise"]

SensorParams = Union[HokuyoParams, Lidar3dParams]
SENSOR_TYPES: dict[str, type[_RangeSensor]] = {"hokuyo": HokuyoParams, "lidar3d": Lidar3dParams}
#: the lasers `--sensor` names (`sarpath run`, `sarpath bench`): the thesis' rigid level Hokuyo, the Hokuyo
#: on a spinning mount, one that sees little (a quarter of the field, a tenth of the beams, 2.5 m), a 3D lidar
PRESETS: dict[str, dict[str, Any]] = {
    "hokuyo": {"type": "hokuyo"},
    "spinning-hokuyo": {"type": "hokuyo", "mount": {"spin": {"rate_hz": 1.0}}},
    "narrow-hokuyo": {"type": "hokuyo", "fov_deg": 90.0, "beams": 109, "max_range": 2.5,
                      "mount": {"spin": {"rate_hz": 1.0}}},
    "lidar3d": {"type": "lidar3d"},
}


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
