"""The receding-horizon loop of the thesis: sense, map, plan from the
current position, check the first segment on the planner's own map, fly it
to `P(2)`, replan, until the goal is reached.

Every executed segment is judged by the exact checker against the ground
truth, not by the planner's own grid: a collision ends the run as failed.
The loop's caps are deterministic (iterations, scans, simulated flight
time), so a run's result depends on (scene, planner, parameters, seed) only,
not on how loaded the machine is; a wall-clock guard remains as a safety net
and marks the run as no result when it trips. What the loop does around the
thesis' steps is `scene.loop` (:class:`sarpath.scenario.LoopOptions`,
``docs/loop.md``).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import numpy as np
import numpy.typing as npt

from sarpath.flight import FlightResult, Iteration, LoopLimits, Progress
from sarpath.mapping import ground_truth_grid
from sarpath.motion import Hover, Motion, Move, Piece, SmoothMove, State, StopMove, stopping_distance
from sarpath.onboard import LOOK_YAW_RATE, KnownMap, Sensed, SensedMap, Sensing, planning_goal, way_out
from sarpath.planners import RECOMMENDED, ParameterError, PlannerParams, PlanOutcome, PlanStats, planner_params
from sarpath.recorder import FlightRecord, Recorder
from sarpath.scenario import MAP_MODES, LoopOptions, Scene, load_scene
from sarpath.scenario.advice import never_left
from sarpath.sim import GroundTruth, check_endpoints
from sarpath.timeline import Timeline

__all__ = ["FlightResult", "Iteration", "LoopLimits", "Progress", "check_seed", "fly"]

if TYPE_CHECKING:
    from sarpath import _core

    #: what the planners plan on
    _World = _core.VoxelGrid | _core.SensorMap

#: a point, or (N, 3) points
_F64 = npt.NDArray[np.float64]

#: the reason of a run the wall-clock guard stopped: not a result
WALL_GUARD = "wall-clock guard"
#: a segment shorter than this (m) is no progress: the guarded plan failed
MIN_STEP = 1e-3
#: how far the vehicle turns after a failed plan (deg)
TURN_DEG = 90.0
#: planning again on the move (`loop.replan_every_s`) leaves a move only in
#: a state within these shares of the speed and acceleration limits, which
#: the next move's shares of the limits can start from (TURN_ROOM's margin)
LEAVE_SPEED = 0.85
LEAVE_ACCEL = 0.5


def check_seed(seed: int) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise ParameterError(f"seed must be an integer in [0, 2^64), got {seed!r}")
    return int(seed)


def fly(
    scene: Scene | str | Path,
    planner: str = RECOMMENDED,
    params: PlannerParams | dict[str, Any] | None = None,
    seed: int = 0,
    limits: LoopLimits = LoopLimits(),
    map_mode: str | None = None,
    loop: LoopOptions | dict[str, Any] | str | None = None,
    record: bool = False,
    progress: Callable[[Progress], None] | None = None,
) -> FlightResult:
    """Fly `scene` with `planner` (by default the one `sarpath run` flies,
    recommended for a site nobody tuned for). `params` may be a parameter object, or a
    dict of overrides on top of the scene's preset. `map_mode` overrides the
    scene's `map.mode`: `ground_truth` plans on the true obstacles, `sensor`
    on the OctoMap the laser builds in flight. `loop` overrides the scene's
    loop options: a profile name (`thesis`), a dict of options or
    :class:`LoopOptions`. `record` keeps what the flight sensed, planned
    and changed in its map (`FlightResult.record`, for the replay);
    `progress` is told where the flight stands at each iteration."""
    scene = load_scene(scene) if isinstance(scene, (str, Path)) else scene
    check_seed(seed)
    if loop is not None:
        scene = scene.replace(loop=loop.model_dump() if isinstance(loop, LoopOptions) else loop)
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
    _check_flight_time(scene, limits)
    world: KnownMap | SensedMap = SensedMap(scene, truth, seed, params) if mode == "sensor" else KnownMap(known)
    return _Flight(scene, truth, world, params, seed, limits, record, progress).run()


def _check_flight_time(scene: Scene, limits: LoopLimits) -> None:
    """A flight that cannot reach the goal within the simulated-time cap,
    even in a straight line, is refused before it starts."""
    straight = float(np.linalg.norm(np.subtract(scene.goal, scene.start)))
    least = max(straight - scene.goal_tolerance, 0.0) / scene.vehicle.speed
    if least > limits.max_flight_time_s:
        raise ParameterError(
            f"vehicle.speed {scene.vehicle.speed:g} m/s needs at least {least:,.0f} s of simulated flight for the "
            f"{straight:.1f} m from start to goal, over the cap of {limits.max_flight_time_s:g} s")


def _heading(a: _F64, b: _F64, default: float) -> float:
    """The heading from `a` to `b` (deg), or `default` where `b` lies over
    `a`: within MIN_STEP, so that a rounding in where a move ended never
    turns the vehicle to face a point a nanometre away."""
    d = b - a
    if np.hypot(d[0], d[1]) < MIN_STEP:
        return default
    return float(np.degrees(np.arctan2(d[1], d[0])))


def _collision_point(truth: GroundTruth, scene: Scene, a: _F64, b: _F64) -> list[float]:
    """Where along a-b the hull first touches a true obstacle (to a
    hundredth of the segment)."""
    t = np.linspace(0.0, 1.0, 101)[:, None]
    points = a + (b - a) * t
    gaps = truth.checker.segments_distance(points, points) - scene.vehicle.radius
    hit = int(np.argmax(gaps <= 0)) if np.any(gaps <= 0) else len(points) - 1
    point: list[float] = points[hit].round(3).tolist()
    return point


class _Flight:
    """One flight of the receding-horizon loop: sense, plan from the
    vehicle, fly to `P(2)`, until the goal or a cap; what it has flown so
    far, and the result."""

    def __init__(self, scene: Scene, truth: GroundTruth, world: KnownMap | SensedMap, params: PlannerParams,
                 seed: int, limits: LoopLimits, record: bool = False,
                 progress: Callable[[Progress], None] | None = None):
        self.scene, self.truth, self.world, self.params, self.seed, self.limits = (
            scene, truth, world, params, seed, limits)
        self.options: LoopOptions = scene.loop
        self.planner = params.build(seed)
        self.goal = np.asarray(scene.goal, dtype=np.float64)
        self.position = np.asarray(scene.start, dtype=np.float64)
        self.heading = _heading(self.position, self.goal, 0.0)
        # the sensors' parameter models are made at run time from the core's declaration: mypy knows no fields of them
        self.period = 1.0 / scene.sensor.params.rate_hz  # type: ignore[attr-defined]
        self.motion = Motion(self.options.motion, scene.vehicle, scene.sensor.params.rate_hz)  # type: ignore[attr-defined]
        self.state = State(self.position)
        self.trajectory = [self.position]
        #: the way the vehicle went, curves as their chords (the trajectory holds the moves' ends)
        self.flown = [self.position]
        self.log: list[Iteration] = []
        self.times: list[float] = []
        self.distance, self.min_gap, self.sim_time = 0.0, np.inf, 0.0
        self.timeline = Timeline()
        self.failures_in_a_row = 0
        self.started = time.perf_counter()
        self.success, self.reason, self.guard = False, "", False
        self.collision: list[float] | None = None
        # only where unknown space blocks does looking round open space to plan in
        # OctoMapSettings: its fields are made at run time from the core's declaration
        self.looks = world.mode == "sensor" and scene.mapping.unknown == "occupied"  # type: ignore[attr-defined]
        self.recorder = Recorder(scene.grid.resolution, lambda: self.sim_time) if record else None
        self.progress = progress
        if self.recorder is not None:
            self.recorder.watch(self.planner)
            world.record(self.recorder)

    def scans(self) -> int:
        return sum(i.scans for i in self.log)

    def hover(self, seconds: float, yaw_rate: float = 0.0, yaw_deg: float | None = None) -> None:
        """Stay in place `seconds` (scanning), turning at `yaw_rate` from `yaw_deg` (the heading)."""
        self.timeline.add(Hover(self.position, seconds), self.heading if yaw_deg is None else yaw_deg, yaw_rate)
        self.sim_time += seconds

    def turn(self, heading: float) -> tuple[float, float]:
        """How to turn to `heading` at the vehicle's `max_yaw_rate`: the rate
        (deg/s, signed) and the time it takes (s)."""
        turn = (heading - self.heading + 180.0) % 360.0 - 180.0
        return float(np.copysign(self.scene.vehicle.max_yaw_rate, turn)), abs(turn) / self.scene.vehicle.max_yaw_rate

    def turn_to(self, heading: float, max_scans: int) -> Sensing:
        """Face `heading` before a move: at once under `linear` motion (the
        thesis' ideal), as it flies under `smooth` (`advance`), else at the
        vehicle's `max_yaw_rate`, hovering and scanning each sensor period
        while it turns."""
        if self.options.motion == "linear":
            self.heading = heading
            return Sensing()
        if self.options.motion == "smooth":
            return Sensing()
        rate, seconds = self.turn(heading)
        turned, _ = self.world.turn(self.position, self.heading, rate, int(seconds / self.period), max_scans)
        self.hover(seconds, rate)
        self.heading = heading
        return turned

    def facing(self, heading: float) -> tuple[float, float]:
        """Under `smooth` motion, the yaw rate and turning time that face
        `heading` while the vehicle flies; none otherwise (it faces its
        move before it)."""
        return self.turn(heading) if self.options.motion == "smooth" else (0.0, 0.0)

    def advance(self, piece: Piece, it: Iteration, heading: float | None = None) -> bool:
        """Fly `piece` (judged against the truth along it), turning to
        `heading` on the way under `smooth` motion; False on a collision."""
        to = piece.end
        rate, turn_s = self.facing(self.heading if heading is None else heading)
        self.timeline.add(piece, self.heading, rate, turn_s)
        self.heading += rate * min(turn_s, piece.duration)
        path, chord = piece.path()
        a, b = path[:-1], path[1:]
        gaps = self.truth.segments_distance(a, b) - self.scene.vehicle.radius - chord
        self.min_gap = min(self.min_gap, float(gaps.min()))
        self.distance += float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
        self.sim_time += piece.duration
        it.sim_time_s = self.sim_time
        self.trajectory.append(to)
        self.flown.extend(path[1:])
        hit = ~self.truth.segments_free(a, b) | (gaps <= 0 if chord > 0 else False)
        if hit.any():
            k = int(np.argmax(hit))
            self.reason = (f"collision on the segment {np.round(a[k], 3).tolist()} -> "
                           f"{np.round(b[k], 3).tolist()} (clearance {gaps[k]:.3f} m)")
            self.collision = _collision_point(self.truth, self.scene, a[k], b[k])
            return False
        self.position, self.state = to, State.end_of(piece)
        return True

    def yaw(self, heading: float) -> Callable[[float], float]:
        """The heading `t` s into the next move that turns to `heading`."""
        rate, turn_s = self.facing(heading)
        return lambda t: self.heading + rate * min(t, turn_s)

    def room(self, planning_world: _World) -> Callable[[_F64, _F64], float]:
        """How far the vehicle can brake from a point along a direction:
        what the map shows free (and seen free) there, less a voxel."""
        most = stopping_distance(self.motion.limits.speed, self.motion.limits) + 2 * self.scene.grid.resolution
        return lambda at, d: max(self.world.room(planning_world, at, d, most) - self.scene.grid.resolution, 0.0)

    def move_to(self, plan: PlanOutcome, waypoint: _F64, guarded: bool, planning_world: _World) -> tuple[Move, bool]:
        """The move to `waypoint` (`P(2)`); under `smooth` motion a curve
        that arrives moving towards `P(3)`, unless the curve, or a way to
        rest from one of its scans, leaves what the planner's own map shows
        free: then the `stop` move (after braking to rest when the vehicle
        is moving). True when it fell back. The ways to rest count because
        the vehicle brakes from the scan at which it stops short, and a
        brake can leave the curve (down through the floor, say) where the
        curve itself stays clear."""
        assert plan.path is not None  # an ok plan has its path
        after = plan.path[2] if len(plan.path) > 2 and not guarded else None
        if self.options.motion != "smooth":
            return self.motion.toward(self.state, waypoint), False
        try:
            move = self.motion.curve(self.state, waypoint, after, self.room(planning_world))
            path, _ = move.path()
            if planning_world.segments_free(path[:-1], path[1:]).all() and planning_world.segments_free(
                    *move.brakes()).all():
                return move, False
        except (RuntimeError, ValueError):
            pass  # no motion Ruckig can find: the stop move
        if self.state.moving:
            return self.motion.brake(self.state), True
        return self.motion.straight(self.position, waypoint), True

    def replan(self, move: Move) -> tuple[float, Callable[[int], Piece | None]] | None:
        """When and how the vehicle leaves `move` to plan again on the move
        (`loop.replan_every_s`): a move to P(2), not a brake to rest."""
        every = self.options.replan_every_s
        if every is None or not isinstance(move, (StopMove, SmoothMove)):
            return None
        lim = self.motion.limits

        def leave(k: int) -> Piece | None:
            # a state the next move can start from within the limits: the
            # speed it gains shedding its acceleration at a third of the jerk
            # (the share each of a move's axes gets) leaves it under the limit
            s = move.at([k * self.period])
            v, a = float(np.linalg.norm(s.velocity[0])), float(np.linalg.norm(s.acceleration[0]))
            gains = a * a / (2 * lim.jerk / np.sqrt(3))
            return move.until(k) if v + gains <= LEAVE_SPEED * lim.speed and a <= LEAVE_ACCEL * lim.accel else None
        return every, leave

    def over(self) -> bool:
        """Whether the flight ends here: the goal reached, or a cap."""
        limits = self.limits
        if np.linalg.norm(self.goal - self.position) <= self.scene.goal_tolerance:
            self.success, self.reason = True, "goal reached"
        elif len(self.log) >= limits.max_iterations:
            self.reason = f"no goal after the cap of {limits.max_iterations} iterations"
        elif self.scans() >= limits.max_scans:
            self.reason = f"no goal after the cap of {limits.max_scans} scans"
        elif self.sim_time >= limits.max_flight_time_s:
            self.reason = f"no goal within the cap of {limits.max_flight_time_s:g} s of simulated flight"
        elif time.perf_counter() - self.started > limits.wall_guard_s:
            self.reason = f"{WALL_GUARD}: stopped after {limits.wall_guard_s:g} s of wall time (not a result)"
            self.guard = True
        else:
            return False
        return True

    def plan(self, planning_world: _World) -> tuple[PlanOutcome, float, list[float] | None]:
        """A plan from the vehicle (to the frontier nearest the goal when
        the goal is out of reach and the loop says so), its time, and the
        frontier it went to."""
        options, position = self.options, self.position
        aim = planning_goal(planning_world, self.goal, self.scene) if options.recover else self.goal
        t = time.perf_counter()
        plan = self.planner.plan(position.tolist(), aim.tolist(), planning_world)
        subgoal = None
        if not plan.ok and options.subgoal:
            subgoal = self.world.frontier_toward(planning_world, position.tolist(), aim.tolist(), options.frontier)
            if subgoal is not None and np.linalg.norm(np.subtract(subgoal, position)) > MIN_STEP:
                toward = self.planner.plan(position.tolist(), list(subgoal), planning_world)
                plan = toward if toward.ok else PlanOutcome.failed(
                    f"{plan.reason}; to the frontier nearest the goal: {toward.reason}", plan.stats, plan.details)
            subgoal = subgoal if plan.ok else None
        dt = time.perf_counter() - t
        self.times.append(dt)
        if self.recorder is not None:
            self.recorder.planned(plan.path, self.planner)
        return plan, dt, subgoal

    def first_step(self, plan: PlanOutcome, planning_world: _World) -> tuple[PlanOutcome, _F64 | None, bool]:
        """`P(2)`, cut where the planner's own map blocks the way to it
        (`guard_segment`); the plan failed when nothing of it is left."""
        if not plan.ok:
            return plan, None, False
        assert plan.path is not None  # an ok plan has its path
        position, waypoint = self.position, plan.path[1]
        if not (self.options.guard_segment and not planning_world.segments_free(
                position.reshape(1, 3), waypoint.reshape(1, 3))[0]):
            return plan, waypoint, False
        reach = float(planning_world.segments_reach(position.reshape(1, 3), waypoint.reshape(1, 3))[0])
        waypoint = position + (waypoint - position) * reach
        if np.linalg.norm(waypoint - position) < MIN_STEP:
            plan = PlanOutcome.failed("the plan's first segment is blocked on the planner's own map", plan.stats,
                                      plan.details)
        return plan, waypoint, True

    def failed(self, plan: PlanOutcome, dt: float, sensed: Sensed, guarded: bool) -> bool:
        """Log a failed iteration (looking round first where that opens
        space to plan in); True when the failures in a row end the flight."""
        options, limits = self.options, self.limits
        self.failures_in_a_row += 1
        looked = Sensing()
        if options.look_around and self.looks and self.failures_in_a_row < limits.max_consecutive_failures:
            assert isinstance(self.world, SensedMap)  # looks: the map is built in flight
            before = self.heading
            looked, self.heading = self.world.look_around(self.position, self.heading,
                                                          limits.max_scans - self.scans() - sensed.scans)
            self.hover(looked.scans * self.period, LOOK_YAW_RATE, before)
        self.log.append(Iteration(self.position.tolist(), False, None, dt, None, plan.stats, plan.reason,
                                  details=plan.details, sensing_s=sensed.sensing_s + looked.sensing_s,
                                  mapping_s=sensed.mapping_s + looked.mapping_s, clustering_s=sensed.clustering_s,
                                  scans=sensed.scans + looked.scans, guarded=guarded, sim_time_s=self.sim_time))
        if self.failures_in_a_row >= limits.max_consecutive_failures:
            self.reason = f"no path found in {self.failures_in_a_row} consecutive iterations ({plan.reason})"
            return True
        if options.turn_on_failure and not looked.scans:
            # A fixed laser does not see behind it: turn to look around.
            self.heading += TURN_DEG
        return False

    def run(self) -> FlightResult:
        world, options, limits = self.world, self.options, self.limits
        while not self.over():
            if self.progress is not None:
                self.progress(Progress(len(self.log), float(np.linalg.norm(self.goal - self.position)), self.scans(),
                                       self.sim_time, time.perf_counter() - self.started))
            sensing_s, mapping_s = world.sense(self.position, self.heading)
            if not self.state.moving:
                self.hover(self.period)  # a smooth move's arrival scans on the way on
            planning_world, clustering_s = world.planning_world()
            sensed = Sensed(int(world.mode == "sensor"), sensing_s, mapping_s, clustering_s)
            if options.recover and not planning_world.points_free(self.position.reshape(1, 3))[0]:
                moves = way_out(planning_world, self.flown, self.scene)
                if moves is not None:
                    it = Iteration(self.position.tolist(), False, moves[-1].tolist(), 0.0, None, PlanStats(),
                                   "recovery: the map blocks the vehicle's own voxel", sensing_s=sensing_s,
                                   mapping_s=mapping_s, clustering_s=clustering_s, scans=sensed.scans,
                                   recovered=True)
                    self.log.append(it)
                    # the way out starts from rest, and the recovery is rare: brake first
                    braked = not self.state.moving or self.advance(self.motion.brake(self.state), it)
                    if not (braked and all(self.advance(self.motion.straight(self.position, m), it) for m in moves)):
                        break
                    continue
            plan, dt, subgoal = self.plan(planning_world)
            plan, waypoint, guarded = self.first_step(plan, planning_world)
            if not plan.ok:
                if self.failed(plan, dt, sensed, guarded):
                    break
                if self.state.moving and not self.advance(self.motion.brake(self.state), self.log[-1]):
                    break
                continue
            assert waypoint is not None  # the plan is ok
            self.failures_in_a_row = 0
            heading = _heading(self.position, waypoint, self.heading)
            turned = self.turn_to(heading, limits.max_scans - self.scans() - sensed.scans)
            move, fell_back = self.move_to(plan, waypoint, guarded, planning_world)
            piece, flown = world.fly(move, self.yaw(heading), options.stop_short,
                                     limits.max_scans - self.scans() - sensed.scans - turned.scans,
                                     brakes=options.motion != "linear", replan=self.replan(move))
            it = Iteration(self.position.tolist(), True, piece.end.tolist(), dt, plan.length, plan.stats,
                           details=plan.details, sensing_s=sensing_s + turned.sensing_s + flown.sensing_s,
                           mapping_s=mapping_s + turned.mapping_s + flown.mapping_s, clustering_s=clustering_s,
                           scans=flown.scans + sensed.scans + turned.scans, stopped_short=flown.stopped_short,
                           guarded=guarded, subgoal=subgoal is not None, fell_back=fell_back)
            self.log.append(it)
            start = self.position
            if not self.advance(piece, it, heading):
                break
            if flown.stopped_short and np.linalg.norm(self.position - start) < MIN_STEP and self.stuck():
                break
        if not self.success and self.looks and self.reason and self.within_start():
            self.reason += f"; {never_left(self.scene, self.world.mode)}"
        return self.result()

    def within_start(self) -> bool:
        """Whether the vehicle never got a body's radius from the start."""
        flown = np.asarray(self.flown)
        return bool(np.linalg.norm(flown - flown[0], axis=1).max() < self.scene.vehicle.radius)

    def stuck(self) -> bool:
        """A move the vehicle stopped short of before it got anywhere (it
        could not brake inside what it had seen free) counts as a failure in
        a row; True when those end the flight."""
        self.failures_in_a_row += 1
        if self.failures_in_a_row >= self.limits.max_consecutive_failures:
            self.reason = (f"no way on in {self.failures_in_a_row} consecutive iterations: each move stopped short "
                           "before it got anywhere")
            return True
        if self.options.turn_on_failure:
            self.heading += TURN_DEG
        return False

    def _record(self, log: list[Iteration]) -> FlightRecord | None:
        if self.recorder is None:
            return None
        mapper = self.world.mapper
        return self.recorder.finish(log, self.timeline, None if mapper is None else mapper.to_bt())

    def result(self) -> FlightResult:
        log, options = self.log, self.options
        counted = len(log) if options.count_failed_iterations else sum(1 for i in log if i.planned)
        return FlightResult(
            scene=self.scene.name,
            planner=self.params.name,
            params=self.params.model_dump(),
            seed=self.seed,
            map_mode=self.world.mode,
            success=self.success,
            reason=self.reason,
            iterations=counted,
            planning_times_s=self.times,
            total_time_s=time.perf_counter() - self.started,
            distance_m=self.distance,
            reference_length_m=self.scene.reference_length,
            min_clearance_m=self.min_gap,
            trajectory=np.asarray(self.trajectory),
            log=log,
            loop=options.model_dump(),
            sim_time_s=self.sim_time,
            collision_point=self.collision,
            guard_tripped=self.guard,
            mapper=self.world.mapper,
            motion=self.timeline,
            record=self._record(log),
        )
