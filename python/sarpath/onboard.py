"""What the vehicle carries through the loop: the map it plans on (the
true one, :class:`KnownMap`, or the one its laser builds in flight,
:class:`SensedMap`), sensing at the laser's rate while it flies a segment,
stopping short of what it sees, and looking round where unknown space
blocks."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from sarpath.mapping import FlightMap, cluster_grid
from sarpath.perception import Scanner
from sarpath.planners import PlannerParams
from sarpath.scenario import Scene
from sarpath.sim import GroundTruth

if TYPE_CHECKING:
    from sarpath import _core
    from sarpath.motion import Move, Piece

    #: what the planners plan on
    _World = _core.VoxelGrid | _core.SensorMap

#: a point, or (N, 3) points
_F64 = npt.NDArray[np.float64]

#: where unknown space blocks, a failed plan lacks space seen round the
#: vehicle: it hovers this long (s), scanning, turning at LOOK_YAW_RATE
#: (deg/s, PX4's MPC_YAWRAUTO_MAX), so that a spinning laser's scan planes,
#: which repeat every turn of its mount, fall between the earlier ones
LOOK_S = 1.0
LOOK_YAW_RATE = 45.0


class KnownMap:
    """The planners see the true obstacles; flying a segment senses nothing."""

    mode = "ground_truth"
    mapper = None

    def __init__(self, grid: _core.VoxelGrid):
        self.world = grid

    def planning_world(self) -> tuple[_core.VoxelGrid, float]:
        return self.world, 0.0

    def sense(self, position: _F64, yaw_deg: float) -> tuple[float, float]:
        return 0.0, 0.0

    def frontier_toward(self, planning_world: _World, start: list[float], goal: list[float]) -> None:
        return None  # everything is known

    def fly(self, move: Move, yaw_deg: float, stop_short: bool, max_scans: int) -> tuple[Piece, Sensing]:
        return move, Sensing()

    def turn(self, position: _F64, yaw_deg: float, yaw_rate: float, periods: int,
             max_scans: int) -> tuple[Sensing, float]:
        return Sensing(), yaw_deg  # nothing to sense: the heading is the loop's


@dataclass
class Sensed:
    """What the scan at the start of an iteration cost: scans (1 on a map
    built in flight, 0 on a known one), their casting and mapping time, and
    turning the map into cluster boxes."""

    scans: int
    sensing_s: float
    mapping_s: float
    clustering_s: float


@dataclass
class Sensing:
    scans: int = 0
    sensing_s: float = 0.0
    mapping_s: float = 0.0
    #: the rest of the segment was found blocked and the flight stopped short
    stopped_short: bool = False


class SensedMap:
    """The planners see the OctoMap built from the laser; the vehicle scans
    at the sensor's rate while it flies and stops short of what it sees."""

    mode = "sensor"

    def __init__(self, scene: Scene, truth: GroundTruth, seed: int, params: PlannerParams):
        self.scene = scene
        self.scanner = Scanner(truth, scene.sensor, seed=seed)
        self.mapper = FlightMap(scene)
        self.world = self.mapper.grid
        # OctoMapSettings is made at run time from the core's declaration: mypy knows no fields of it
        if scene.mapping.unknown == "occupied":  # type: ignore[attr-defined]
            # The start is checked free of the true obstacles to the
            # inflation's reach: the vehicle may plan from it before it has
            # seen all round.
            self.mapper.seen_free_around(scene.start)
        self.params = params

    def planning_world(self) -> tuple[_World, float]:
        """What the planners check against, and the time it took to make."""
        p = self.params
        if p.obstacles == "voxels":
            return self.world, 0.0
        t = time.perf_counter()
        grid = cluster_grid(self.scene, self.mapper.occupied_centres(), p.cluster_fit, p.cluster_small, p.cluster_pad,
                            p.cluster_order)
        return grid, time.perf_counter() - t

    def frontier_toward(self, planning_world: _World, start: list[float], goal: list[float]) -> list[float] | None:
        """Where unknown space blocks, the reachable free voxel bordering it
        nearest to `goal`, on the map built in flight; None when planning on
        cluster boxes, which keep no unknown space."""
        return self.world.frontier_toward(start, goal) if planning_world is self.world else None

    def sense(self, position: _F64, yaw_deg: float) -> tuple[float, float]:
        t = time.perf_counter()
        scan = self.scanner.scan(position, yaw_deg)
        t1 = time.perf_counter()
        self.mapper.insert(scan)
        return t1 - t, time.perf_counter() - t1

    def look_around(self, position: _F64, yaw_deg: float, max_scans: int) -> tuple[Sensing, float]:
        """Hover at `position` for LOOK_S seconds of scans (at most
        `max_scans`), turning at LOOK_YAW_RATE; what was sensed, and the
        heading at the end."""
        return self.turn(position, yaw_deg, LOOK_YAW_RATE, round(LOOK_S * self.scanner.rate_hz), max_scans)

    def turn(self, position: _F64, yaw_deg: float, yaw_rate: float, periods: int,
             max_scans: int) -> tuple[Sensing, float]:
        """Hover at `position` for `periods` sensor periods, turning at
        `yaw_rate` (deg/s) and scanning at the end of each (at most
        `max_scans`); what was sensed, and the heading at the end."""
        done = Sensing()
        step = yaw_rate / self.scanner.rate_hz
        for _ in range(min(periods, max_scans)):
            yaw_deg += step
            sensing, mapping = self.sense(position, yaw_deg)
            done.scans += 1
            done.sensing_s += sensing
            done.mapping_s += mapping
        return done, yaw_deg

    def fly(self, move: Move, yaw_deg: float, stop_short: bool, max_scans: int) -> tuple[Piece, Sensing]:
        """Fly `move`, scanning where it scans; stop short where the map shows
        the rest blocked (`stop_short`), or where the scan budget
        `max_scans` runs out. What the vehicle flew, and what it sensed."""
        done = Sensing()
        for k, here in enumerate(move.scans(), start=1):
            if done.scans >= max_scans:
                return move.stopped(k - 1), done
            sensing, mapping = self.sense(here, yaw_deg)
            done.scans += 1
            done.sensing_s += sensing
            done.mapping_s += mapping
            if stop_short and not self.world.segments_free(here.reshape(1, 3), move.end.reshape(1, 3))[0]:
                done.stopped_short = True
                return move.stopped(k), done
        return move, done
