"""Planner parameter objects and the planner factory.

Parameters are plain validated objects, one class per planner (like
scikit-learn's estimators' parameters): defaults, validation with clear
messages, and the rows the run summary shows. The planners themselves run
in the Rust core.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from sarpath import _core


class ParameterError(ValueError):
    """A planner name or parameter value that cannot be used."""


class PlannerParams(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    #: name used on the command line and in scene presets
    name: ClassVar[str]
    #: thesis-style title
    title: ClassVar[str]
    #: (summary row label, field name), in the order of the thesis' tables
    table_rows: ClassVar[tuple[tuple[str, str], ...]]

    def build(self, seed: int) -> _core.Planner:
        raise NotImplementedError

    def table(self) -> list[tuple[str, str]]:
        return [(label, _show(getattr(self, f))) for label, f in self.table_rows]


def _show(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, (tuple, list)):
        return "x".join(str(x) for x in v)
    return str(v)


def _inf(v: float | None) -> float:
    return math.inf if v is None else float(v)


class PrmParams(PlannerParams):
    """PRM (thesis algorithm 4)."""

    name: ClassVar[str] = "prm"
    title: ClassVar[str] = "PRM"
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Samples", "n_samples"),
        ("Neighbours", "k_neighbours"),
        ("Radius (m)", "radius"),
        ("Area margin (m)", "area_margin"),
    )

    n_samples: int = Field(50, ge=1, le=10_000_000, description="uniform samples per iteration")
    k_neighbours: int = Field(10, ge=1, le=10_000, description="nearest neighbours tried per node")
    radius: float | None = Field(None, gt=0, allow_inf_nan=False,
                                 description="longest edge in m; none = no limit")
    area_margin: float | None = Field(None, ge=0, allow_inf_nan=False,
                                      description="growth of the start-goal box in m; none = whole volume")

    def build(self, seed: int) -> _core.Planner:
        return _core.Planner.prm(self.n_samples, self.k_neighbours, _inf(self.radius),
                                 _inf(self.area_margin), seed)


PLANNERS: dict[str, type[PlannerParams]] = {p.name: p for p in (PrmParams,)}


def _coerce(text: Any) -> Any:
    if isinstance(text, str) and text.strip().lower() in ("none", "null", "inf", ""):
        return None
    return text


def planner_params(name: str, preset: dict[str, Any] | None = None,
                   overrides: dict[str, Any] | None = None) -> PlannerParams:
    """Parameters of planner `name`: defaults, then the scene's preset, then
    the overrides (strings from `--set` are converted by the field types)."""
    cls = PLANNERS.get(name)
    if cls is None:
        raise ParameterError(f"unknown planner {name!r}; known planners: {', '.join(sorted(PLANNERS))}")
    values = {**(preset or {}), **{k: _coerce(v) for k, v in (overrides or {}).items()}}
    try:
        return cls(**values)
    except ValidationError as e:
        lines = []
        for err in e.errors():
            field = ".".join(str(x) for x in err["loc"]) or "?"
            if err["type"] == "extra_forbidden":
                known = ", ".join(cls.model_fields)
                lines.append(f"{name}: unknown parameter {field!r} (known: {known})")
            else:
                lines.append(f"{name}.{field}: {err['msg'].lower()}, got {err.get('input')!r}")
        raise ParameterError("\n".join(lines)) from None


def parse_assignments(items: list[str]) -> dict[str, str]:
    """`["k_neighbours=15", "n_samples=400"]` -> a dict; a clear error otherwise."""
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ParameterError(f"--set expects key=value, got {item!r}")
        out[key.strip()] = value.strip()
    return out


def check_seed(seed: int) -> int:
    if not (0 <= seed < 2**64):
        raise ParameterError(f"seed must be an integer in [0, 2^64), got {seed}")
    return seed
