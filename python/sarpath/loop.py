"""The receding-horizon loop of the thesis: plan from the current position,
fly the straight segment to `P(2)`, replan, until the goal is reached.

Every executed segment is judged by the exact checker against the ground
truth, not by the planner's own grid: a collision ends the run as failed.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sarpath.mapping import ground_truth_grid
from sarpath.planning import PlannerParams, check_seed, planner_params
from sarpath.scenario import Scene, load_scene
from sarpath.sim import GroundTruth, check_endpoints


@dataclass(frozen=True)
class LoopLimits:
    max_iterations: int = 1000
    max_wall_time_s: float = 600.0
    #: planning failures in a row before the run is given up
    max_consecutive_failures: int = 50

    def __post_init__(self) -> None:
        for name in ("max_iterations", "max_consecutive_failures"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1, got {getattr(self, name)}")
        if not self.max_wall_time_s > 0:
            raise ValueError(f"max_wall_time_s must be positive, got {self.max_wall_time_s}")


@dataclass
class Iteration:
    position: list[float]
    planned: bool
    waypoint: list[float] | None
    planning_time_s: float
    path_length: float | None
    stats: dict[str, Any]
    reason: str | None = None
    #: PPRM only: particles used, paths found, weights, resampled, carried
    pprm: dict[str, Any] | None = None


@dataclass
class FlightResult:
    scene: str
    planner: str
    params: dict[str, Any]
    seed: int
    success: bool
    reason: str
    iterations: int
    planning_times_s: list[float]
    total_time_s: float
    distance_m: float
    #: gap between the vehicle's hull and the nearest obstacle over the flight
    min_clearance_m: float
    trajectory: np.ndarray
    log: list[Iteration] = field(default_factory=list)

    @property
    def mean_planning_time_s(self) -> float:
        return float(np.mean(self.planning_times_s)) if self.planning_times_s else 0.0

    @property
    def total_planning_time_s(self) -> float:
        return float(np.sum(self.planning_times_s))

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["trajectory"] = self.trajectory.tolist()
        d["mean_planning_time_s"] = self.mean_planning_time_s
        d["total_planning_time_s"] = self.total_planning_time_s
        if not np.isfinite(self.min_clearance_m):
            d["min_clearance_m"] = None
        return d

    def save_json(self, path: str | Path) -> Path:
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=1))
        return path


def fly(
    scene: Scene | str,
    planner: str = "prm",
    params: PlannerParams | dict[str, Any] | None = None,
    seed: int = 0,
    limits: LoopLimits = LoopLimits(),
) -> FlightResult:
    """Fly `scene` with `planner` on the ground-truth map. `params` may be a
    parameter object, or a dict of overrides on top of the scene's preset."""
    scene = load_scene(scene) if isinstance(scene, (str, Path)) else scene
    check_seed(seed)
    if not isinstance(params, PlannerParams):
        params = planner_params(planner, scene.preset(planner), params)
    params.check_fits(scene)
    truth = GroundTruth.of(scene)
    grid = ground_truth_grid(truth)
    check_endpoints(truth, grid)
    return _run(scene, truth, grid, params, seed, limits)


def _run(scene, truth, grid, params, seed, limits) -> FlightResult:
    core_planner = params.build(seed)
    goal = np.asarray(scene.goal, dtype=np.float64)
    position = np.asarray(scene.start, dtype=np.float64)
    trajectory = [position]
    log: list[Iteration] = []
    times: list[float] = []
    distance, min_gap = 0.0, np.inf
    failures_in_a_row = 0
    started = time.perf_counter()
    success, reason = False, ""
    while True:
        if np.linalg.norm(goal - position) <= scene.goal_tolerance:
            success, reason = True, "goal reached"
            break
        if len(log) >= limits.max_iterations:
            reason = f"no goal after the cap of {limits.max_iterations} iterations"
            break
        if time.perf_counter() - started > limits.max_wall_time_s:
            reason = f"no goal within the wall-time cap of {limits.max_wall_time_s:g} s"
            break
        t = time.perf_counter()
        plan = core_planner.plan(position.tolist(), goal.tolist(), grid)
        dt = time.perf_counter() - t
        times.append(dt)
        if not plan["ok"]:
            log.append(Iteration(position.tolist(), False, None, dt, None, plan["stats"], plan["reason"],
                                 plan.get("pprm")))
            failures_in_a_row += 1
            if failures_in_a_row >= limits.max_consecutive_failures:
                reason = f"no path found in {failures_in_a_row} consecutive iterations ({plan['reason']})"
                break
            continue
        failures_in_a_row = 0
        waypoint = plan["path"][1]
        log.append(Iteration(position.tolist(), True, waypoint.tolist(), dt, plan["length"], plan["stats"],
                             pprm=plan.get("pprm")))
        gap = float(truth.segments_distance(position, waypoint)[0]) - scene.vehicle.radius
        min_gap = min(min_gap, gap)
        distance += float(np.linalg.norm(waypoint - position))
        trajectory.append(waypoint)
        if not truth.segments_free(position, waypoint)[0]:
            reason = (f"collision on the segment {np.round(position, 3).tolist()} -> "
                      f"{np.round(waypoint, 3).tolist()} (clearance {gap:.3f} m)")
            break
        position = waypoint
    return FlightResult(
        scene=scene.name,
        planner=params.name,
        params=params.model_dump(),
        seed=seed,
        success=success,
        reason=reason,
        iterations=len(log),
        planning_times_s=times,
        total_time_s=time.perf_counter() - started,
        distance_m=distance,
        min_clearance_m=min_gap,
        trajectory=np.asarray(trajectory),
        log=log,
    )
