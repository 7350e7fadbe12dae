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
import math
import numbers
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, RootModel, ValidationInfo, model_validator

from sarpath import _core
from sarpath.scenario.fields import (
    as_float,
    err as _err,
    field_name as _name,
    fmt as _fmt,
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

_CONFIG = ConfigDict(extra="forbid", frozen=True)

#: each sensor type's declared parameters, as the core gives them
SCHEMAS: dict[str, list[dict[str, Any]]] = json.loads(_core.Sensor.schemas())

# --------------------------------------------------------------------------
# one field check per declared range: every message names the field and the
# offending value (the general checks are in sarpath.scenario.fields)
# --------------------------------------------------------------------------


def _count(most: int):
    def check(v: Any, info: ValidationInfo) -> int:
        # a whole number written as a float (3.0) is refused, as the core does
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Integral):
            raise _err(f"{_name(info)} must be a whole number, got {_fmt(v)}")
        if not 1 <= int(v) <= most:
            raise _err(f"{_name(info)} must be a whole number from 1 to {most:,}, got {_fmt(v)}")
        return int(v)

    return check


def _real(p: dict[str, Any]):
    low, high = p["min"], math.inf if p["max"] is None else p["max"]
    unit = f" {p['unit']}" if p["unit"] else ""
    interval = f"{'(' if p['above_min'] else '['}{low:g}, {high:g}{')' if p['below_max'] else ']'}"

    def check(v: Any, info: ValidationInfo) -> float:
        f = _number(v, info)
        if (f <= low if p["above_min"] else f < low) or (f >= high if p["below_max"] else f > high):
            raise _err(f"{_name(info)} must be in {interval}{unit}, got {_fmt(v)}")
        return f

    return check


def _vec3(v: Any, info: ValidationInfo) -> tuple[float, float, float]:
    return vec3(v, _name(info))


_BLOCKS: dict[str, type[BaseModel]] = {}


def _block(p: dict[str, Any]) -> type[BaseModel]:
    """The model of a nested block (``mount``, ``spin``, ``pose_noise``):
    one class per block name, shared by every sensor that has it."""
    name = "".join(part.capitalize() for part in p["name"].split("_"))
    if name not in _BLOCKS:
        _BLOCKS[name] = _model(name, p["params"], f"{p['about'][0].upper()}{p['about'][1:]}.")
    return _BLOCKS[name]


def _field(p: dict[str, Any]) -> tuple[Any, Any]:
    """The annotation and default of one declared parameter."""
    kind, default = p["type"], p["default"]
    if kind == "group":
        block = _block(p)
        if p["optional"]:
            return block | None, None if default is None else block(**default)
        return Annotated[block, BeforeValidator(none_to(dict))], block(**default)
    check = {"count": lambda: _count(p["max"]), "real": lambda: _real(p), "vector": lambda: _vec3}[kind]()
    annotation = Annotated[int if kind == "count" else tuple[float, float, float] if kind == "vector" else float,
                           BeforeValidator(check), Field(description=p["about"])]
    if p["required"]:
        return annotation, ...
    return annotation, tuple(default) if kind == "vector" else default


def _model(name: str, params: list[dict[str, Any]], doc: str, base: type[BaseModel] = BaseModel,
           extra: dict[str, Any] | None = None) -> type[BaseModel]:
    annotations: dict[str, Any] = {}
    namespace: dict[str, Any] = {"__module__": __name__, "__doc__": doc, "__annotations__": annotations,
                                 "model_config": _CONFIG}
    for p in params:
        annotations[p["name"]], namespace[p["name"]] = _field(p)
        if p["name"] == "pose_noise" and extra:
            # the type tag after the common block, where scene files (and the
            # scene hashes of stored runs) have always had it
            for k, (annotation, default) in extra.items():
                annotations[k], namespace[k] = annotation, default
    return type(base)(name, (base,), namespace)


class _RangeSensor(BaseModel):
    model_config = _CONFIG

    @model_validator(mode="after")
    def _core_accepts(self) -> "_RangeSensor":
        # the checks that join fields (max_range > min_range, the elevations'
        # order, the beam budget, a spin axis of some length) are the core's
        try:
            _core.Sensor.check(self.type, self.model_dump_json(exclude={"type"}))
        except ValueError as e:
            raise _err(str(e)) from None
        return self

    @property
    def beam_count(self) -> int:
        c, b = self.shape
        return c * b


def _sensor(kind: str, cls_name: str, doc: str, shape) -> type[_RangeSensor]:
    tag = {"type": (Literal[kind], kind)}
    cls = _model(cls_name, SCHEMAS[kind], doc, _RangeSensor, tag)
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
