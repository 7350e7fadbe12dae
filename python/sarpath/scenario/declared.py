"""Scene-file models built from the core's declarations (each parameter's
type, default, range, unit and description, declared once in Rust with
`parameters!`: `crates/sarpath-core/src/params.rs`).

Each field's own check is made here, in the scene file's wording (the
field, what it must be, the value as written); the checks that join fields
are the core's, asked by the model it is built on.
"""

from __future__ import annotations

import math
import numbers
from typing import Annotated, Any, Callable, Literal

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationInfo, model_validator

from sarpath.scenario.fields import err, field_name, fmt, none_to, number, vec3

__all__ = ["CoreChecked", "class_name", "model"]

CONFIG = ConfigDict(extra="forbid", frozen=True)


class CoreChecked(BaseModel):
    """A model whose fields the core checks together once each is checked
    on its own: `core_check` raises the core's ValueError, which becomes
    the scene error naming the field and the value."""

    def core_check(self) -> None:
        raise NotImplementedError

    @model_validator(mode="after")
    def _core_accepts(self) -> "CoreChecked":
        try:
            self.core_check()
        except ValueError as e:
            raise err(str(e)) from None
        return self


def _count(low: int, high: int) -> Callable[[Any, ValidationInfo], int]:
    def check(v: Any, info: ValidationInfo) -> int:
        # a whole number written as a float (3.0) is refused, as the core does
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Integral):
            raise err(f"{field_name(info)} must be a whole number, got {fmt(v)}")
        if not low <= int(v) <= high:
            raise err(f"{field_name(info)} must be a whole number from {low:,} to {high:,}, got {fmt(v)}")
        return int(v)

    return check


def _real(p: dict[str, Any]) -> Callable[[Any, ValidationInfo], float | None]:
    low, high = p["min"], math.inf if p["max"] is None else p["max"]
    unit = f" {p['unit']}" if p["unit"] else ""
    interval = f"{'(' if p['above_min'] else '['}{low:g}, {high:g}{')' if p['below_max'] else ']'}"
    none = " or null" if p["unlimited"] else ""

    def check(v: Any, info: ValidationInfo) -> float | None:
        if v is None and p["unlimited"]:
            return None
        f = number(v, info)
        if (f <= low if p["above_min"] else f < low) or (f >= high if p["below_max"] else f > high):
            raise err(f"{field_name(info)} must be in {interval}{unit}{none}, got {fmt(v)}")
        return f

    return check


def _vec3(v: Any, info: ValidationInfo) -> tuple[float, float, float]:
    return vec3(v, field_name(info))


def class_name(name: str) -> str:
    """`pose_noise` as a class name: `PoseNoise`."""
    return "".join(part.capitalize() for part in name.split("_"))


def _field(p: dict[str, Any], blocks: dict[str, type[BaseModel]]) -> tuple[Any, Any]:
    """The annotation and default of one declared parameter; a nested
    block's model is made once per block name and kept in `blocks`."""
    kind, default = p["type"], p["default"]
    if kind == "group":
        name = class_name(p["name"])
        if name not in blocks:
            blocks[name] = model(name, p["params"], f"{p['about'][0].upper()}{p['about'][1:]}.", blocks=blocks)
        block = blocks[name]
        if p["optional"]:
            return block | None, None if default is None else block(**default)
        return Annotated[block, BeforeValidator(none_to(dict))], block(**default)
    described = Field(description=p["about"])
    if kind == "choice":
        return Annotated[Literal[tuple(p["options"])], described], default
    if kind == "count":
        annotation: Any = Annotated[int, BeforeValidator(_count(p["min"], p["max"])), described]
    elif kind == "real":
        annotation = Annotated[float | None if p["unlimited"] else float, BeforeValidator(_real(p)), described]
    elif kind == "vector":
        annotation, default = Annotated[tuple[float, float, float], BeforeValidator(_vec3), described], tuple(default)
    else:
        raise TypeError(f"parameter {p['name']!r} of a type scene files do not have: {kind!r}")
    return annotation, ... if p["required"] else default


def model(name: str, params: list[dict[str, Any]], doc: str, base: type[BaseModel] = BaseModel,
          after: str | None = None, extra: dict[str, tuple[Any, Any]] | None = None,
          blocks: dict[str, type[BaseModel]] | None = None) -> type[BaseModel]:
    """The model `name` of the declared `params`, on `base`; the `extra`
    fields (annotation, default) go after the parameter `after`, their nested
    blocks' models into `blocks`."""
    blocks = {} if blocks is None else blocks
    annotations: dict[str, Any] = {}
    namespace: dict[str, Any] = {"__module__": base.__module__ if base is not BaseModel else __name__,
                                 "__doc__": doc, "__annotations__": annotations, "model_config": CONFIG}
    for p in params:
        annotations[p["name"]], namespace[p["name"]] = _field(p, blocks)
        if p["name"] == after:
            for k, (annotation, default) in (extra or {}).items():
                annotations[k], namespace[k] = annotation, default
    return type(base)(name, (base,), namespace)
