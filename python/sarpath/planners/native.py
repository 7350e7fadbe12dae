"""Planners of the Rust core: built there by name from their parameters in
JSON, planning with the GIL released, answering with a :class:`PlanOutcome`.

Their parameter classes are not written here: the core declares each
parameter once (default, range, unit, description; see
`crates/sarpath-core/src/params.rs`) and :func:`parameter_class`
builds the pydantic class from that declaration, so a native planner is its
Rust file and one line of the core's registry, and the two languages cannot
disagree on a default or a limit.
"""

from __future__ import annotations

import json
from functools import cache
from typing import TYPE_CHECKING, Annotated, Any, Literal, cast

import numpy as np
import numpy.typing as npt
from pydantic import AfterValidator, BeforeValidator, Field, model_validator

from sarpath import _core
from sarpath.planners.base import ParameterError, PlannerParams, PlanOutcome
from sarpath.scenario.declared import class_name

if TYPE_CHECKING:
    from sarpath.scenario import Scene


class NativeParams(PlannerParams):
    """Parameters of a planner in the Rust core: the core registers it as
    `name` and reads `planner_fields()` with serde."""

    @model_validator(mode="after")
    def _core_accepts(self) -> "NativeParams":
        # the checks that join parameters (max_samples >= n_samples, the
        # roadmap's edge budget) are the core's, asked rather than repeated
        _core.Planner.check(self.name, self._json())
        return self

    def _json(self) -> str:
        return json.dumps(self.planner_fields())

    def build(self, seed: int) -> "NativePlanner":
        return NativePlanner(self.name, self.planner_fields(), seed)

    def check_fits(self, scene: Scene) -> None:
        try:
            _core.Planner.check_fit(self.name, self._json(), [float(v) for v in scene.bounds.extent],
                                    float(scene.vehicle.radius))
        except ValueError as e:
            raise ParameterError(f"{self.name}.{e}") from None


class NativePlanner:
    """One core planner for one flight."""

    def __init__(self, name: str, params: dict[str, Any], seed: int):
        self.core = _core.Planner(name, json.dumps(params), seed)

    def plan(self, start: list[float], goal: list[float],
             world: _core.VoxelGrid | _core.SensorMap) -> PlanOutcome:
        return self.core.plan(list(start), list(goal), world)

    def keep_roadmap(self, on: bool) -> None:
        self.core.keep_roadmap(on)

    def take_roadmap(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]] | None:
        return self.core.take_roadmap()


def _cells(v: Any) -> Any:
    """`12x24` (or `12*24`) as (12, 24), for `--set gprm.grid_cells=12x24`."""
    if isinstance(v, str):
        parts = v.lower().replace("*", "x").split("x")
        if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
            raise ValueError(f"must look like 12x24, got {v!r}")
        return tuple(int(p) for p in parts)
    return v


def _whole(v: Any) -> Any:
    """A count as the core reads it: neither true/false nor a float (3.0);
    text (`--set k_neighbours=7`) is read as a number by pydantic."""
    if isinstance(v, (bool, np.bool_, float, np.floating)):
        raise ValueError(f"must be a whole number, got {v!r}")
    return v


def _field(p: dict[str, Any]) -> tuple[Any, Any]:
    """The annotation and pydantic Field of one declared parameter."""
    kind, about, default = p["type"], p["about"], p["default"]
    if kind == "count":
        return Annotated[int, BeforeValidator(_whole)], Field(default, ge=p["min"], le=p["max"], description=about)
    if kind == "real":
        bounds = {"gt" if p["above_min"] else "ge": p["min"]}
        if p["max"] is not None:
            bounds["lt" if p["below_max"] else "le"] = p["max"]
        annotation: Any = float | None if p["unlimited"] else float
        return annotation, Field(default, allow_inf_nan=False, description=about, **bounds)
    if kind == "flag":
        return bool, Field(default, description=about)
    if kind == "choice":
        return Literal[tuple(p["options"])], Field(default, description=about)
    if kind == "cells":
        def within(v: tuple[int, int], most: int = p["max_cells"]) -> tuple[int, int]:
            if min(v) < 1 or v[0] * v[1] > most:
                raise ValueError(f"needs 1 to {most:,} cells with at least one along X and Y, got {v[0]}x{v[1]}")
            return v
        return (Annotated[tuple[int, int], BeforeValidator(_cells), AfterValidator(within)],
                Field(tuple(default), description=about))
    raise TypeError(f"parameter {p['name']!r} of unknown type {kind!r} in the core's schema")


def parameter_class(entry: dict[str, Any]) -> type[NativeParams]:
    """The pydantic parameter class of one entry of the core's registry."""
    annotations: dict[str, Any] = {}
    namespace: dict[str, Any] = {
        "__module__": __name__,
        "__doc__": f"{entry['title']}: {entry['summary']}.",
        "__annotations__": annotations,
        "name": entry["name"],
        "title": entry["title"],
        "kind": entry["kind"],
        "summary": entry["summary"],
        "table_rows": tuple(tuple(row) for row in entry["table"]),
    }
    for p in entry["params"]:
        annotations[p["name"]], namespace[p["name"]] = _field(p)
    # pydantic's metaclass, which mypy does not see in `type(NativeParams)`; the class it makes
    # on the base NativeParams is a subclass of it
    metaclass: type[type] = type(NativeParams)
    return cast("type[NativeParams]", metaclass(class_name(entry["name"]) + "Params", (NativeParams,), namespace))


@cache
def native_planners() -> tuple[type[NativeParams], ...]:
    """Every planner of the core, in its registry's order."""
    return tuple(parameter_class(e) for e in json.loads(_core.Planner.schemas()))


def __getattr__(attr: str) -> Any:
    # `from sarpath.planners.native import GprmParams`: the classes by name
    for cls in native_planners():
        if cls.__name__ == attr:
            return cls
    raise AttributeError(f"module {__name__!r} has no attribute {attr!r}")


#: registered through the `sarpath.planners` entry point `native`
PLANNERS = native_planners
