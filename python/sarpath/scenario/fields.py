"""Field validators and value formatting shared by the scene model
(:mod:`sarpath.scenario.schema`) and the sensor spec
(:mod:`sarpath.scenario.sensors`).

Every message names the field and the offending value, formatted the way
the scene file would write it. Errors are raised as ``scene_value``
:class:`PydanticCustomError`, which :mod:`sarpath.scenario` reports verbatim.

This module imports neither of the two, nor the compiled core.
"""

from __future__ import annotations

import math
import numbers
from typing import Any, Callable

import numpy as np
from pydantic import ValidationInfo
from pydantic_core import PydanticCustomError


def fmt(v: Any) -> str:
    """Format a raw (YAML-ish) value for an error message."""
    if v is None:
        return "null"
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, numbers.Real):
        f = float(v)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return repr(f) if isinstance(v, (float, np.floating)) else str(v)
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(fmt(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {fmt(x)}" for k, x in v.items()) + "}"
    return repr(v)


def err(message: str) -> PydanticCustomError:
    # the message is passed through the context so braces in it are harmless
    return PydanticCustomError("scene_value", "{message}", {"message": message})


def is_number(x: Any) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_))


def field_name(info: ValidationInfo | None, default: str = "value") -> str:
    return getattr(info, "field_name", None) or default


def number(v: Any, info: ValidationInfo | None) -> float:
    """A finite number."""
    if not is_number(v):
        raise err(f"{field_name(info)} must be a number, got {fmt(v)}")
    f = float(v)
    if not math.isfinite(f):
        raise err(f"{field_name(info)} must be a finite number, got {fmt(v)}")
    return f


def positive(v: Any, info: ValidationInfo | None) -> float:
    f = number(v, info)
    if f <= 0:
        raise err(f"{field_name(info)} must be positive, got {fmt(v)}")
    return f


def non_negative(v: Any, info: ValidationInfo | None) -> float:
    f = number(v, info)
    if f < 0:
        raise err(f"{field_name(info)} must not be negative, got {fmt(v)}")
    return f


def within(low: float, high: float, unit: str = "", why: str = "") -> Callable[[Any, ValidationInfo | None], float]:
    """A validator for a finite number in [low, high]: the limits keep a run
    bounded in time and memory, and the message says so (`why`)."""

    def check(v: Any, info: ValidationInfo | None) -> float:
        f = number(v, info)
        if not low <= f <= high:
            u = f" {unit}" if unit else ""
            because = f" ({why})" if why else ""
            raise err(f"{field_name(info)} must be between {low:g} and {high:g}{u}{because}, got {fmt(v)}")
        return f

    return check


def vec3(v: Any, name: str, expected: str = "a list of 3 numbers") -> tuple[float, float, float]:
    """Three finite numbers; ``name`` is the field, ``expected`` what the
    message says it must be."""
    items = v.tolist() if isinstance(v, np.ndarray) else v
    if not isinstance(items, (list, tuple)) or len(items) != 3 or not all(is_number(x) for x in items):
        raise err(f"{name} must be {expected}, got {fmt(v)}")
    out = tuple(float(x) for x in items)
    if not all(math.isfinite(x) for x in out):
        raise err(f"{name} must contain finite numbers only (no NaN or infinity), got {fmt(v)}")
    return out  # type: ignore[return-value]


def none_to(default_factory: Callable[[], Any]) -> Callable[[Any], Any]:
    """A before-validator that turns ``None`` (an empty YAML entry) into ``default_factory()``."""

    def conv(v: Any) -> Any:
        return default_factory() if v is None else v

    return conv
