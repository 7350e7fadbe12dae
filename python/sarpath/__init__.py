"""sarpath: real-time 3D path planning for UAVs in search-and-rescue sites.

Quick start::

    import sarpath
    result = sarpath.fly("demo", planner="prm", seed=1)
    print(result.success, result.distance_m, result.mean_planning_time_s)

The names below are loaded on first use, so that importing one layer (say
``sarpath.scenario``) does not load the others.
"""

from importlib import import_module
from typing import Any

_EXPORTS = {
    "FlightResult": "sarpath.loop",
    "LoopLimits": "sarpath.loop",
    "fly": "sarpath.loop",
    "GprmParams": "sarpath.planners.native",
    "PprmParams": "sarpath.planners.native",
    "PrmParams": "sarpath.planners.native",
    "ParameterError": "sarpath.planners.base",
    "PlanOutcome": "sarpath.planners.base",
    "planner_params": "sarpath.planners.registry",
    "planners": "sarpath.planners.registry",
    "register": "sarpath.planners.registry",
    "Scene": "sarpath.scenario",
    "SceneError": "sarpath.scenario",
    "builtin_scenes": "sarpath.scenario",
    "load_scene": "sarpath.scenario",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'sarpath' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
