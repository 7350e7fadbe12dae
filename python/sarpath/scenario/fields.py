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


def fmt(v: Any, depth: int = 0) -> str:
    """Format a raw (YAML-ish) value for an error message: short, whatever
    the value (a number of a thousand digits, a list of a million items, a
    list nested a thousand deep)."""
    if v is None:
        return "null"
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        text = str(int(v)) if abs(int(v)) < 10**30 else f"{'-' if v < 0 else ''}a {len(str(abs(int(v))))}-digit number"
        return text
    if isinstance(v, numbers.Real):
        f = float(v)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return repr(f)
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, (list, tuple, dict)) and depth >= 3:
        return "[...]" if not isinstance(v, dict) else "{...}"
    if isinstance(v, (list, tuple)):
        items = [fmt(x, depth + 1) for x in v[:6]]
        more = f", ... ({len(v)} items)" if len(v) > 6 else ""
        return "[" + ", ".join(items) + more + "]"
    if isinstance(v, dict):
        items = [f"{k}: {fmt(x, depth + 1)}" for k, x in list(v.items())[:6]]
        more = f", ... ({len(v)} keys)" if len(v) > 6 else ""
        return "{" + ", ".join(items) + more + "}"
    text = repr(v)
    return text if len(text) <= 80 else text[:77] + "..."


def as_float(v: Any) -> float:
    """`float(v)`, with an integer beyond any float read as infinite (which
    the validators then refuse) instead of an OverflowError."""
    try:
        return float(v)
    except OverflowError:
        return math.inf if v > 0 else -math.inf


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
    f = as_float(v)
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


def optional(check: Callable[[Any, ValidationInfo | None], float]) -> Callable[[Any, ValidationInfo | None], float | None]:
    """`check`, with None (the field left out) let through."""

    def maybe(v: Any, info: ValidationInfo | None) -> float | None:
        return None if v is None else check(v, info)

    return maybe


def vec3(v: Any, name: str, expected: str = "a list of 3 numbers") -> tuple[float, float, float]:
    """Three finite numbers; ``name`` is the field, ``expected`` what the
    message says it must be."""
    items = v.tolist() if isinstance(v, np.ndarray) else v
    if not isinstance(items, (list, tuple)) or len(items) != 3 or not all(is_number(x) for x in items):
        raise err(f"{name} must be {expected}, got {fmt(v)}")
    out = tuple(as_float(x) for x in items)
    if not all(math.isfinite(x) for x in out):
        raise err(f"{name} must contain finite numbers only (no NaN or infinity), got {fmt(v)}")
    return out  # type: ignore[return-value]


def none_to(default_factory: Callable[[], Any]) -> Callable[[Any], Any]:
    """A before-validator that turns ``None`` (an empty YAML entry) into ``default_factory()``."""

    def conv(v: Any) -> Any:
        return default_factory() if v is None else v

    return conv
