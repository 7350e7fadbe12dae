"""sarpath: real-time 3D path planning for UAVs in search-and-rescue sites.

Quick start::

    import sarpath
    result = sarpath.fly("demo", planner="prm", seed=1)
    print(result.success, result.distance_m, result.mean_planning_time_s)
"""

from sarpath.loop import FlightResult, LoopLimits, fly
from sarpath.planning import GprmParams, ParameterError, PprmParams, PrmParams, planner_params
from sarpath.scenario import Scene, SceneError, builtin_scenes, load_scene

__all__ = [
    "FlightResult",
    "GprmParams",
    "LoopLimits",
    "ParameterError",
    "PprmParams",
    "PrmParams",
    "Scene",
    "SceneError",
    "builtin_scenes",
    "fly",
    "load_scene",
    "planner_params",
]
