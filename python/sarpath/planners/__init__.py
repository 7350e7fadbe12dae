"""Planners: the thesis' PRM, GPRM and PPRM, native baselines and variants,
OMPL's planners as peers, and any planner a package registers.

* :mod:`~sarpath.planners.base`: the parameter object, :class:`PlanOutcome`,
  the :class:`Planner` protocol;
* :mod:`~sarpath.planners.registry`: planners by name (entry points);
* :mod:`~sarpath.planners.native`: planners of the Rust core;
* :mod:`~sarpath.planners.ompl`: OMPL's planners as peers.
"""

from sarpath.planners.base import KINDS, ParameterError, Planner, PlannerParams, PlanOutcome, PlanStats
from sarpath.planners.registry import RECOMMENDED, parse_assignments, planner_class, planner_params, planners, register

__all__ = [
    "KINDS",
    "ParameterError",
    "PlanOutcome",
    "PlanStats",
    "Planner",
    "PlannerParams",
    "RECOMMENDED",
    "parse_assignments",
    "planner_class",
    "planner_params",
    "planners",
    "register",
]
