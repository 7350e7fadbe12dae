"""What the vehicle carries through the loop: the map it plans on (the
true one, :class:`KnownMap`, or the one its laser builds in flight,
:class:`SensedMap`), sensing at the laser's rate while it flies a segment,
stopping short of what it sees, and looking round where unknown space
blocks."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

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
    from sarpath.recorder import Recorder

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

    def frontier_toward(self, planning_world: _World, start: list[float], goal: list[float],
                        to_go: str = "straight") -> None:
        return None  # everything is known

    def fly(self, move: Move, yaw: Callable[[float], float], stop_short: bool, max_scans: int,
            brakes: bool = False, replan: tuple[float, Callable[[int], Piece | None]] | None = None
            ) -> tuple[Piece, Sensing]:
        return move, Sensing()  # the map never changes: no plan to make again on the way

    def room(self, planning_world: _World, at: _F64, direction: _F64, most: float) -> float:
        """How far (m, at most `most`) from `at` along `direction` the map shows free."""
        return _reach(planning_world, at, direction, most)

    def turn(self, position: _F64, yaw_deg: float, yaw_rate: float, periods: int,
             max_scans: int) -> tuple[Sensing, float]:
        return Sensing(), yaw_deg  # nothing to sense: the heading is the loop's

    def record(self, recorder: Recorder) -> None:
        pass  # nothing is sensed, and the map never changes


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
        self.recorder: Recorder | None = None

    def record(self, recorder: Recorder) -> None:
        """Hand every scan, and the cells it flips, to `recorder`."""
        self.recorder = recorder
        self.world.keep_changes(True)

    def planning_world(self) -> tuple[_World, float]:
        """What the planners check against, and the time it took to make."""
        p = self.params
        if p.obstacles == "voxels":
            return self.world, 0.0
        t = time.perf_counter()
        grid = cluster_grid(self.scene, self.mapper.occupied_centres(), p.cluster_fit, p.cluster_small, p.cluster_pad,
                            p.cluster_order)
        return grid, time.perf_counter() - t

    def frontier_toward(self, planning_world: _World, start: list[float], goal: list[float],
                        to_go: str = "straight") -> list[float] | None:
        """Where unknown space blocks, the reachable free voxel bordering it
        nearest to `goal` (`loop.frontier`: by the straight line or the way
        round), on the map built in flight; None when planning on cluster
        boxes, which keep no unknown space."""
        return self.world.frontier_toward(start, goal, to_go) if planning_world is self.world else None

    def sense(self, position: _F64, yaw_deg: float, after_s: float = 0.0) -> tuple[float, float]:
        """Scan at `position` facing `yaw_deg`, `after_s` s after the loop's
        present, and map it; the time each took (s)."""
        t = time.perf_counter()
        scan = self.scanner.scan(position, yaw_deg)
        t1 = time.perf_counter()
        self.mapper.insert(scan)
        mapping_s = time.perf_counter() - t1
        if self.recorder is not None:
            self.recorder.scan(after_s, scan.origin, scan.hit_points, self.world)
        return t1 - t, mapping_s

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
        for k in range(1, min(periods, max_scans) + 1):
            yaw_deg += step
            sensing, mapping = self.sense(position, yaw_deg, k / self.scanner.rate_hz)
            done.scans += 1
            done.sensing_s += sensing
            done.mapping_s += mapping
        return done, yaw_deg

    def fly(self, move: Move, yaw: Callable[[float], float], stop_short: bool, max_scans: int,
            brakes: bool = False, replan: tuple[float, Callable[[int], Piece | None]] | None = None
            ) -> tuple[Piece, Sensing]:
        """Fly `move`, scanning where it scans (facing `yaw(t)`); stop short
        where the map shows the rest blocked (`stop_short`), or, with
        `brakes`, where the vehicle has no way to rest left in what the map
        shows free and seen free (`can_stop`), or where the scan budget
        `max_scans` runs out; with `replan` (s, `until`), leave the move,
        moving, at the first scan that long into it with scans left, as
        `until(k)` flies it, to plan again there. What the vehicle flew, and
        what it sensed."""
        done = Sensing()
        rate = self.scanner.rate_hz
        if brakes and not self.free(move.stopped(1).path(0.0)[0]):
            return move.stopped(0), done  # not even braking from the first scan stays clear: brake at once
        if replan is not None and np.any(move.at([0.0]).velocity) and not self.can_stop(
                move, 0, np.vstack([move.start, move.ahead(0.0)[1:]])):
            # moving from where a move was left, the vehicle brakes, as it
            # could from there in what it had seen free, unless this move keeps a way to rest too
            return move.stopped(0), done
        scans = move.scans()
        for k, here in enumerate(scans, start=1):
            if done.scans >= max_scans:
                return move.stopped(k - 1), done
            sensing, mapping = self.sense(here, yaw(k / rate), k / rate)
            done.scans += 1
            done.sensing_s += sensing
            done.mapping_s += mapping
            rest = np.vstack([here, move.ahead(k / rate)[1:]])
            if not self.can_stop(move, k, rest) if brakes else (
                    stop_short and not self.world.segments_free(rest[:-1], rest[1:]).all()):
                done.stopped_short = True
                return move.stopped(k), done
            if replan is not None and k / rate >= replan[0] and k < len(scans):
                left = replan[1](k)
                # a move is left only where braking at once stays in what was seen free
                if left is not None and self.seen_free(move.stopped(k).path(k / rate)[0]):
                    return left, done
        return move, done

    def can_stop(self, move: Move, k: int, rest: _F64) -> bool:
        """At the `k`-th scan of `move`, whether the vehicle keeps a way to
        rest inside what the map shows free and seen free: the rest of the
        move then braking (`rest`), or, at the edge of what it has seen,
        braking from where it will be at the next scan. Braking from the
        next scan must run where the map shows free either way: it is where
        the vehicle brakes if the next scan finds neither, and a brake runs
        on along the velocity where a curve turns away (diving to level
        flight just over the volume's floor, the curve stays in the volume
        and braking on the way down does not)."""
        braking = move.stopped(k + 1).path(k / self.scanner.rate_hz)[0]
        return self.free(braking) and (self.seen_free(rest) or self.seen_free(braking))

    def free(self, path: _F64) -> bool:
        """Whether the polyline `path` runs where the map shows free."""
        return bool(self.world.segments_free(path[:-1], path[1:]).all())

    def seen_free(self, path: _F64) -> bool:
        """Whether the polyline `path` runs where the map shows free, and,
        where unknown space counts as free, through voxels seen (every half
        voxel along it)."""
        if not self.free(path):
            return False
        if self.scene.mapping.unknown == "occupied":  # type: ignore[attr-defined]
            return True  # free is seen free
        return bool(self.seen(_along(path, 0.5 * self.mapper.resolution)).all())

    def room(self, planning_world: _World, at: _F64, direction: _F64, most: float) -> float:
        """How far (m, at most `most`) from `at` along `direction` the map
        shows free and, where unknown space counts as free, seen."""
        reach = _reach(planning_world, at, direction, most)
        if self.scene.mapping.unknown == "occupied" or reach == 0.0:  # type: ignore[attr-defined]
            return reach
        points = _along(np.stack([at, at + direction * reach]), 0.5 * self.mapper.resolution)
        seen = self.seen(points)
        return reach if seen.all() else float(np.linalg.norm(points[int(np.argmin(seen))] - at))

    def seen(self, points: _F64) -> npt.NDArray[np.bool_]:
        """Per point, whether a beam has updated its voxel (lattice index:
        OctoMap's key less 32768, the floor of the coordinate over the
        resolution)."""
        return self.world.known(np.floor(points / self.mapper.resolution).astype(np.int64))


def _reach(world: _World, at: _F64, direction: _F64, most: float) -> float:
    far = at + direction * most
    return most * float(world.segments_reach(at.reshape(1, 3), far.reshape(1, 3))[0])


def _along(path: _F64, step: float) -> _F64:
    """Points every `step` metres along the polyline `path`, its ends included."""
    run = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    at = np.append(np.arange(0.0, run[-1], step), run[-1])
    return np.column_stack([np.interp(at, run, path[:, a]) for a in range(3)])


def way_out(world: _World, trajectory: list[_F64], scene: Scene) -> list[_F64] | None:
    """The moves out of a voxel the map has closed: back along the flown
    path (flown once, so free in truth) to its nearest point the map shows
    free, read every half voxel, or, with no such point, straight to the
    nearest free voxel. Backing off no further than that matters: the map
    mostly closes a voxel by a voxel's width, and the flown path's last
    corner can lie metres back."""
    flown = np.asarray(trajectory, dtype=np.float64)[::-1]
    behind = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(flown, axis=0), axis=1))])
    reads = np.arange(0.5 * scene.grid.resolution, behind[-1], 0.5 * scene.grid.resolution)
    reads = np.append(reads, behind[-1]) if behind[-1] > 0 else reads
    points = np.column_stack([np.interp(reads, behind, flown[:, a]) for a in range(3)])
    free = world.points_free(np.ascontiguousarray(points)) if len(points) else np.zeros(0, dtype=bool)
    if free.any():
        k = int(np.argmax(free))
        return [*flown[1:][behind[1:] < reads[k]], points[k]]
    q = world.nearest_free(flown[0].tolist(), 2.0 * scene.vehicle.radius + 1.0)
    return None if q is None else [np.asarray(q, dtype=np.float64)]


def planning_goal(world: _World, goal: _F64, scene: Scene) -> _F64:
    """Where to plan to: the goal, or, where the map has closed the goal's
    own voxel (noise and inflation close it as they close the vehicle's),
    the nearest voxel within the goal tolerance the map shows free, seen
    free on a map built in flight. A flight that reaches it has reached the
    goal."""
    if world.points_free(goal.reshape(1, 3))[0]:
        return goal
    # Inside the tolerance by a hair: reaching the aim is reaching the goal.
    q = world.nearest_free(goal.tolist(), scene.goal_tolerance * (1 - 1e-9))
    return goal if q is None else np.asarray(q, dtype=np.float64)
