"""The receding-horizon loop of the thesis: plan from the current position,
fly the straight segment to `P(2)`, replan, until the goal is reached.

Every executed segment is judged by the exact checker against the ground
truth, not by the planner's own grid: a collision ends the run as failed.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from sarpath.mapping import OctoMapper, cluster_grid, ground_truth_grid
from sarpath.perception import Scanner
from sarpath.planners import ParameterError, PlannerParams, PlanStats, planner_params
from sarpath.scenario import MAP_MODES, Scene, load_scene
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
    stats: PlanStats
    reason: str | None = None
    #: what the planner adds (PPRM: particles used, paths found, weights, resampled, carried)
    details: dict[str, Any] | None = None
    #: ray casting and map updates of this iteration's scans (0 on a known map)
    sensing_s: float = 0.0
    mapping_s: float = 0.0
    #: turning the map into cluster boxes (obstacles=clusters)
    clustering_s: float = 0.0
    scans: int = 0
    #: the vehicle stopped before `P(2)` because the map showed it blocked
    stopped_short: bool = False



@dataclass
class FlightResult:
    scene: str
    planner: str
    params: dict[str, Any]
    seed: int
    map_mode: str
    success: bool
    reason: str
    iterations: int
    planning_times_s: list[float]
    total_time_s: float
    distance_m: float
    #: the scene's near-optimal path length, when it has one
    reference_length_m: float | None
    #: gap between the vehicle's hull and the nearest obstacle over the flight
    min_clearance_m: float
    trajectory: np.ndarray
    log: list[Iteration] = field(default_factory=list)
    #: the map built in flight (sensor mode), for saving and figures
    mapper: OctoMapper | None = field(default=None, repr=False, compare=False)

    @property
    def distance_ratio(self) -> float | None:
        """Distance flown over the scene's reference length."""
        return self.distance_m / self.reference_length_m if self.reference_length_m else None

    @property
    def sensing_time_s(self) -> float:
        return float(sum(i.sensing_s for i in self.log))

    @property
    def mapping_time_s(self) -> float:
        return float(sum(i.mapping_s for i in self.log))

    @property
    def clustering_time_s(self) -> float:
        return float(sum(i.clustering_s for i in self.log))

    @property
    def scans(self) -> int:
        return sum(i.scans for i in self.log)

    @property
    def mean_planning_time_s(self) -> float:
        return float(np.mean(self.planning_times_s)) if self.planning_times_s else 0.0

    @property
    def total_planning_time_s(self) -> float:
        return float(np.sum(self.planning_times_s))

    def to_dict(self) -> dict[str, Any]:
        d = asdict(replace(self, mapper=None))
        del d["mapper"]
        d["trajectory"] = self.trajectory.tolist()
        d["distance_ratio"] = self.distance_ratio
        d["sensing_time_s"] = self.sensing_time_s
        d["mapping_time_s"] = self.mapping_time_s
        d["clustering_time_s"] = self.clustering_time_s
        d["scans"] = self.scans
        d["mean_planning_time_s"] = self.mean_planning_time_s
        d["total_planning_time_s"] = self.total_planning_time_s
        if not np.isfinite(self.min_clearance_m):
            d["min_clearance_m"] = None
        return d

    def save_json(self, path: str | Path) -> Path:
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=1))
        return path


def check_seed(seed: int) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise ParameterError(f"seed must be an integer in [0, 2^64), got {seed!r}")
    return int(seed)


def fly(
    scene: Scene | str,
    planner: str = "prm",
    params: PlannerParams | dict[str, Any] | None = None,
    seed: int = 0,
    limits: LoopLimits = LoopLimits(),
    map_mode: str | None = None,
) -> FlightResult:
    """Fly `scene` with `planner`. `params` may be a parameter object, or a
    dict of overrides on top of the scene's preset. `map_mode` overrides the
    scene's `map.mode`: `ground_truth` plans on the true obstacles, `sensor`
    on the OctoMap the laser builds in flight."""
    scene = load_scene(scene) if isinstance(scene, (str, Path)) else scene
    check_seed(seed)
    if not isinstance(params, PlannerParams):
        params = planner_params(planner, scene.preset(planner), params)
    params.check_fits(scene)
    mode = map_mode or scene.map.mode
    if mode not in MAP_MODES:
        raise ValueError(f"map mode must be one of {', '.join(MAP_MODES)}, got {mode!r}")
    truth = GroundTruth.of(scene)
    known = ground_truth_grid(truth)
    check_endpoints(truth, known)
    if params.obstacles == "clusters" and mode != "sensor":
        raise ParameterError("obstacles=clusters clusters the map built in flight: use it with map mode sensor")
    world = _SensedMap(scene, truth, seed, params) if mode == "sensor" else _KnownMap(known)
    return _run(scene, truth, world, params, seed, limits)


class _KnownMap:
    """The planners see the true obstacles; flying a segment senses nothing."""

    mode = "ground_truth"
    mapper = None

    def __init__(self, grid):
        self.world = grid

    def planning_world(self):
        return self.world, 0.0

    def sense(self, position, yaw_deg) -> tuple[float, float]:
        return 0.0, 0.0

    def fly(self, position, waypoint, yaw_deg):
        return waypoint, _Sensing()


@dataclass
class _Sensing:
    scans: int = 0
    sensing_s: float = 0.0
    mapping_s: float = 0.0
    #: the rest of the segment was found blocked and the flight stopped short
    stopped_short: bool = False


class _SensedMap:
    """The planners see the OctoMap built from the laser; the vehicle scans
    at the sensor's rate while it flies and stops short of what it sees."""

    mode = "sensor"

    def __init__(self, scene, truth, seed, params: PlannerParams):
        self.scene = scene
        self.scanner = Scanner(truth, scene.sensor, seed=seed)
        self.mapper = OctoMapper(scene)
        self.world = self.mapper.grid
        self.params = params
        # Distance flown between two scans.
        self.spacing = scene.vehicle.speed / self.scanner.rate_hz

    def planning_world(self):
        """What the planners check against, and the time it took to make."""
        p = self.params
        if p.obstacles == "voxels":
            return self.world, 0.0
        t = time.perf_counter()
        grid = cluster_grid(self.scene, self.mapper.occupied_centres(), p.cluster_fit, p.cluster_small, p.cluster_pad)
        return grid, time.perf_counter() - t

    def sense(self, position, yaw_deg) -> tuple[float, float]:
        t = time.perf_counter()
        scan = self.scanner.scan(position, yaw_deg)
        t1 = time.perf_counter()
        self.mapper.insert(scan)
        return t1 - t, time.perf_counter() - t1

    def fly(self, position, waypoint, yaw_deg):
        done = _Sensing()
        length = float(np.linalg.norm(waypoint - position))
        n = int(length // self.spacing)
        for k in range(1, n + 1):
            here = position + (waypoint - position) * (k * self.spacing / length)
            sensing, mapping = self.sense(here, yaw_deg)
            done.scans += 1
            done.sensing_s += sensing
            done.mapping_s += mapping
            if not self.world.segments_free(here.reshape(1, 3), waypoint.reshape(1, 3))[0]:
                done.stopped_short = True
                return here, done
        return waypoint, done


def _heading(a: np.ndarray, b: np.ndarray, default: float) -> float:
    d = b - a
    if np.hypot(d[0], d[1]) < 1e-9:
        return default
    return float(np.degrees(np.arctan2(d[1], d[0])))


def _gap(truth, scene, a, b) -> float:
    """Clearance between the vehicle's hull and the true obstacles along a-b."""
    return float(truth.segments_distance(a, b)[0]) - scene.vehicle.radius


def _run(scene, truth, world, params, seed, limits) -> FlightResult:
    core_planner = params.build(seed)
    goal = np.asarray(scene.goal, dtype=np.float64)
    position = np.asarray(scene.start, dtype=np.float64)
    heading = _heading(position, goal, 0.0)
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
        sensing_s, mapping_s = world.sense(position, heading)
        planning_world, clustering_s = world.planning_world()
        t = time.perf_counter()
        plan = core_planner.plan(position.tolist(), goal.tolist(), planning_world)
        dt = time.perf_counter() - t
        times.append(dt)
        if not plan.ok:
            log.append(Iteration(position.tolist(), False, None, dt, None, plan.stats, plan.reason,
                                 details=plan.details, sensing_s=sensing_s, mapping_s=mapping_s,
                                 clustering_s=clustering_s,
                                 scans=int(world.mode == "sensor")))
            failures_in_a_row += 1
            if failures_in_a_row >= limits.max_consecutive_failures:
                reason = f"no path found in {failures_in_a_row} consecutive iterations ({plan.reason})"
                break
            # A fixed laser does not see behind it: turn to look around.
            heading += 90.0
            continue
        failures_in_a_row = 0
        waypoint = plan.path[1]
        heading = _heading(position, waypoint, heading)
        reached, flown = world.fly(position, waypoint, heading)
        log.append(Iteration(position.tolist(), True, reached.tolist(), dt, plan.length, plan.stats,
                             details=plan.details, sensing_s=sensing_s + flown.sensing_s,
                             mapping_s=mapping_s + flown.mapping_s, clustering_s=clustering_s, scans=flown.scans + (world.mode == "sensor"),
                             stopped_short=flown.stopped_short))
        gap = _gap(truth, scene, position, reached)
        min_gap = min(min_gap, gap)
        distance += float(np.linalg.norm(reached - position))
        trajectory.append(reached)
        if not truth.segments_free(position, reached)[0]:
            reason = (f"collision on the segment {np.round(position, 3).tolist()} -> "
                      f"{np.round(reached, 3).tolist()} (clearance {gap:.3f} m)")
            break
        position = reached
    return FlightResult(
        scene=scene.name,
        planner=params.name,
        params=params.model_dump(),
        seed=seed,
        map_mode=world.mode,
        success=success,
        reason=reason,
        iterations=len(log),
        planning_times_s=times,
        total_time_s=time.perf_counter() - started,
        distance_m=distance,
        reference_length_m=scene.reference_length,
        min_clearance_m=min_gap,
        trajectory=np.asarray(trajectory),
        log=log,
        mapper=world.mapper,
    )
