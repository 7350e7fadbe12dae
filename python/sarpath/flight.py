"""What a flight is and what it leaves: the loop's caps
(:class:`LoopLimits`), where it stands as it flies (:class:`Progress`), its
log, one :class:`Iteration` per planning step, and its
:class:`FlightResult`. The loop (:mod:`sarpath.loop`) fills them; the
bench, the figures, the replay and the exports read them."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from sarpath.mapping import FlightMap
from sarpath.planners import PlanStats
from sarpath.recorder import FlightRecord
from sarpath.timeline import Timeline

#: a point, or (N, 3) points
_F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class LoopLimits:
    max_iterations: int = 1000
    #: planning failures in a row before the run is given up
    max_consecutive_failures: int = 50
    #: scans taken in flight (map built in flight)
    max_scans: int = 100_000
    #: simulated flight time: the moves' times (`loop.motion`) plus one
    #: sensor period per iteration
    max_flight_time_s: float = 3600.0
    #: wall-clock safety net; a run it stops is recorded as no result
    wall_guard_s: float = 3600.0

    def __post_init__(self) -> None:
        for name in ("max_iterations", "max_consecutive_failures", "max_scans"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"{name} must be a whole number of at least 1, got {v!r}")
        for name in ("max_flight_time_s", "wall_guard_s"):
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive number of seconds, got {v!r}")


@dataclass(frozen=True)
class Progress:
    """Where a flight stands at the start of an iteration, for a live line."""

    iteration: int
    to_goal_m: float
    scans: int
    sim_time_s: float
    wall_s: float

    def __str__(self) -> str:
        return (f"iteration {self.iteration}, {self.to_goal_m:.1f} m to the goal, {self.scans:,} scans, "
                f"{self.sim_time_s:.1f} s simulated, {self.wall_s:.1f} s wall")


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
    #: the segment to `P(2)` was cut where the planner's own map blocks it
    guarded: bool = False
    #: not a plan: the map had closed in on the vehicle and it moved out
    recovered: bool = False
    #: planned to a frontier nearer the goal, the goal being out of reach
    subgoal: bool = False
    #: simulated time at the end of the iteration (s)
    sim_time_s: float = 0.0
    #: under `smooth` motion, the curve left what the map shows free: the `stop` move (or braking) instead
    fell_back: bool = False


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
    trajectory: _F64
    log: list[Iteration] = field(default_factory=list)
    #: the loop options flown (scene.loop, profile included)
    loop: dict[str, Any] = field(default_factory=dict)
    #: simulated flight time (s): the moves' times (`loop.motion`) plus a sensor period per iteration
    sim_time_s: float = 0.0
    #: where the vehicle's hull first touched a true obstacle, if it did
    collision_point: list[float] | None = None
    #: the wall-clock guard stopped the run: it is no result
    guard_tripped: bool = False
    #: the map built in flight (sensor mode), for saving and figures
    mapper: FlightMap | None = field(default=None, repr=False, compare=False)
    #: the flight in time: what the vehicle flew, hovered and turned, for its samples and peaks
    motion: Timeline | None = field(default=None, repr=False, compare=False)
    #: what the flight sensed, planned and changed in its map, when recorded (`fly(record=True)`)
    record: FlightRecord | None = field(default=None, repr=False, compare=False)

    @property
    def planning_failures(self) -> int:
        return sum(1 for i in self.log if not i.planned and not i.recovered)

    @property
    def recoveries(self) -> int:
        return sum(1 for i in self.log if i.recovered)

    @property
    def guarded_segments(self) -> int:
        return sum(1 for i in self.log if i.guarded)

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
        d = asdict(replace(self, mapper=None, motion=None, record=None))
        del d["mapper"], d["record"]
        d["motion"] = self.motion.to_dict() if self.motion is not None else None
        for it, logged in zip(self.log, d["log"]):
            logged["stats"] = it.stats.as_dict()
        d["trajectory"] = self.trajectory.tolist()
        d["distance_ratio"] = self.distance_ratio
        d["sensing_time_s"] = self.sensing_time_s
        d["mapping_time_s"] = self.mapping_time_s
        d["clustering_time_s"] = self.clustering_time_s
        d["scans"] = self.scans
        d["mean_planning_time_s"] = self.mean_planning_time_s
        d["total_planning_time_s"] = self.total_planning_time_s
        d["planning_failures"] = self.planning_failures
        d["recoveries"] = self.recoveries
        d["guarded_segments"] = self.guarded_segments
        if not np.isfinite(self.min_clearance_m):
            d["min_clearance_m"] = None
        return d

    def save_json(self, path: str | Path) -> Path:
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=1))
        return path

    @staticmethod
    def load_json(path: str | Path) -> FlightResult:
        """A result as `save_json` wrote it, without what the file does not
        hold: the map, the motion and the record."""
        d = json.loads(Path(path).read_text())
        kept = {f.name: d[f.name] for f in fields(FlightResult) if f.name in d and f.name not in _NOT_IN_JSON}
        kept["trajectory"] = np.asarray(d["trajectory"], dtype=np.float64).reshape(-1, 3)
        kept["log"] = [Iteration(**{**it, "stats": PlanStats(**it["stats"])}) for it in d["log"]]
        if kept["min_clearance_m"] is None:
            kept["min_clearance_m"] = float("inf")
        return FlightResult(**kept)


_NOT_IN_JSON = {"mapper", "motion", "record"}
