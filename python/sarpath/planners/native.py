"""Planners of the Rust core: built there by name from their parameters in
JSON, planning with the GIL released, answering with a :class:`PlanResult`."""

from __future__ import annotations

import json
from typing import Any, ClassVar

import numpy as np

from sarpath import _core
from sarpath.planners.base import PlannerParams, PlanResult, PlanStats


class NativeParams(PlannerParams):
    """Parameters of a planner in the Rust core: the core registers it as
    `core_name` (default: `name`) and reads `planner_fields()` with serde."""

    core_name: ClassVar[str | None] = None

    def build(self, seed: int) -> "NativePlanner":
        return NativePlanner(self.core_name or self.name, self.planner_fields(), seed)


class NativePlanner:
    """One core planner for one flight."""

    def __init__(self, name: str, params: dict[str, Any], seed: int):
        self.core = _core.Planner(name, json.dumps(params), seed)

    def plan(self, start, goal, world) -> PlanResult:
        d = self.core.plan(list(start), list(goal), world)
        stats = PlanStats(**d["stats"])
        if d["ok"]:
            return PlanResult(True, np.asarray(d["path"]), float(d["length"]), None, stats, d["details"])
        return PlanResult.failed(d["reason"], stats, d["details"])
