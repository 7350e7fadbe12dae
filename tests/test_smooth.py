"""`smooth` motion: Ruckig's state-to-state moves chained across replans
keep the vehicle's limits at every sample, are continuous from one move to
the next, are judged along the curve within the stated chord error, fall
back to `stop` where the curve leaves what the map shows free, and never
fly faster than the vehicle can stop inside what it has seen free."""

import numpy as np
import pytest
import ruckig
from hypothesis import given, settings
from hypothesis import strategies as st

from sarpath import fly
from sarpath.motion import CHORD_ERROR, Limits, Motion, State, StopMove, stopping_distance, stopping_speed

from helpers import wall_scene

coords = st.floats(-20, 20, allow_nan=False)
points = st.tuples(coords, coords, coords).map(np.array)
vehicles = st.builds(lambda v, a, j: wall_scene(vehicle={"radius": 0.5, "speed": v, "max_accel": a,
                                                         "max_jerk": j}).vehicle,
                     st.floats(0.2, 10), st.floats(0.5, 10), st.floats(0.5, 50))


def _within(samples, lim: Limits) -> None:
    rel = 1 + 1e-6
    assert np.linalg.norm(samples.velocity, axis=1).max() <= lim.speed * rel
    assert np.linalg.norm(samples.acceleration, axis=1).max() <= lim.accel * rel
    assert np.linalg.norm(samples.jerk, axis=1).max() <= lim.jerk * rel


def _fine(piece, n: int = 4001):
    return piece.at(np.linspace(0.0, piece.duration, n))


def _flown_continuously_within_limits(r, vehicle) -> None:
    """Position, velocity and acceleration carry over from each piece of
    flight `r` to the next, it hovers only at rest, and every piece keeps
    the vehicle's limits."""
    from sarpath.motion import Hover

    stretches = r.motion.stretches
    for before, after in zip(stretches[:-1], stretches[1:]):
        end, start = before.piece.at([before.piece.duration]), after.piece.at([0.0])
        for k in ("position", "velocity", "acceleration"):
            np.testing.assert_allclose(getattr(start, k), getattr(end, k), atol=1e-9)
        if isinstance(after.piece, Hover):
            assert np.abs(end.velocity).max() <= 1e-9
    lim = Limits.cruise(vehicle)
    for s in stretches:
        _within(_fine(s.piece, 501), lim)


@settings(max_examples=80, deadline=None)
@given(vehicles, st.lists(points, min_size=3, max_size=6, unique_by=lambda p: tuple(np.round(p, 3))),
       st.floats(0, 1))
def test_chained_smooth_moves_keep_the_limits_and_are_continuous(vehicle, plan, where):
    motion = Motion("smooth", vehicle, 10.0)
    state = State(plan[0])
    for end, after in zip(plan[1:], [*plan[2:], None]):
        move = motion.toward(state, end, after)
        s = _fine(move)
        _within(s, motion.limits)
        # from the state it was in, to `end` at the arrival velocity and no acceleration
        np.testing.assert_allclose(s.position[0], state.position, atol=1e-9)
        np.testing.assert_allclose(s.velocity[0], state.velocity, atol=1e-9)
        np.testing.assert_allclose(s.acceleration[0], state.acceleration, atol=1e-9)
        scale = max(1.0, float(np.linalg.norm(end - state.position)))
        np.testing.assert_allclose(s.position[-1], end, atol=1e-8 * scale)
        np.testing.assert_allclose(s.velocity[-1], move.end_velocity, atol=1e-8 * scale)
        assert np.abs(s.acceleration[-1]).max() <= 1e-8 * scale
        if after is None:
            assert not move.end_velocity.any()  # the plan's last point is reached at rest
        # braking from any scan keeps the limits too, and ends at rest
        braked = move.stopped(int(where * len(move.scans())))
        b = _fine(braked)
        _within(b, motion.limits)
        assert np.abs(b.velocity[-1]).max() <= 1e-8 * max(1.0, vehicle.speed)
        state = State.end_of(move)


def test_from_rest_to_rest_a_smooth_move_is_the_stop_move():
    vehicle = wall_scene().vehicle
    smooth, stop = Motion("smooth", vehicle, 10.0), Motion("stop", vehicle, 10.0)
    a, b = np.zeros(3), np.array([3.0, 1.0, 0.5])
    move, straight = smooth.toward(State(a), b), stop.toward(State(a), b)
    assert isinstance(move, StopMove) and move.duration == straight.duration
    # with a corner to take, and moving, it curves
    assert not isinstance(smooth.toward(State(a), b, np.array([3.0, 5.0, 0.5])), StopMove)
    assert not isinstance(smooth.toward(State(a, np.array([0.0, 0.5, 0.0])), b), StopMove)


@settings(max_examples=30, deadline=None)
@given(vehicles, points, points, points, points)
def test_peaks_are_exact_and_the_chords_stay_within_the_stated_error(vehicle, a, b, c, d):
    motion = Motion("smooth", vehicle, 10.0)
    move = motion.toward(State.end_of(motion.toward(State(a), b, c)), c, d)
    n = 8001
    fine = _fine(move, n)
    dt = move.duration / (n - 1)
    peaks = move.peaks()
    lim = motion.limits
    # a fine sampling misses the exact peak by at most one step of its slope
    assert -1e-9 <= peaks.speed - np.linalg.norm(fine.velocity, axis=1).max() <= lim.accel * dt + 1e-9
    assert -1e-9 <= peaks.accel - np.linalg.norm(fine.acceleration, axis=1).max() <= lim.jerk * dt + 1e-9
    # the reference: every fine sample within CHORD_ERROR of the chords the judge checks
    path, chord = move.path()
    # from rest to rest the move is the stop move, whose segment is exact
    assert chord == (0.0 if isinstance(move, StopMove) else CHORD_ERROR)
    p0, p1 = path[:-1], path[1:]
    ab = p1 - p0
    w = fine.position[:, None, :] - p0[None]
    u = np.clip((w * ab[None]).sum(2) / np.maximum((ab * ab).sum(1), 1e-300)[None], 0, 1)
    assert np.linalg.norm(w - u[..., None] * ab[None], axis=2).min(axis=1).max() <= CHORD_ERROR


@settings(max_examples=100, deadline=None)
@given(st.floats(0.01, 20), st.floats(0.5, 10), st.floats(0.5, 50))
def test_the_stopping_distance_is_ruckigs_and_its_inverse(speed, accel, jerk):
    lim = Limits(speed, accel, jerk)
    brake = ruckig.InputParameter(1)
    brake.control_interface = ruckig.ControlInterface.Velocity
    brake.current_velocity, brake.target_velocity = [speed], [0.0]
    brake.max_velocity, brake.max_acceleration, brake.max_jerk = [speed], [accel], [jerk]
    trajectory = ruckig.Trajectory(1)
    ruckig.Ruckig(1).calculate(brake, trajectory)
    theirs = trajectory.at_time(trajectory.duration)[0][0]
    assert stopping_distance(speed, lim) == pytest.approx(theirs, rel=1e-9)
    assert stopping_speed(theirs, lim) == pytest.approx(speed, rel=1e-9)


def test_the_loop_flies_smooth_motion_continuously_within_the_limits():
    scene = wall_scene(sensor={"type": "hokuyo", "mount": {"spin": {"axis": [1, 0, 0], "rate_hz": 1}}},
                       mapping={"max_range": 6})
    for mode in ("ground_truth", "sensor"):
        r = fly(scene, "gprm_route", seed=2, map_mode=mode, loop={"motion": "smooth"})
        assert r.success and r.min_clearance_m > 0
        assert any(type(s.piece).__name__ == "SmoothMove" and s.piece.end_velocity.any() for s in r.motion.stretches)
        _flown_continuously_within_limits(r, scene.vehicle)
        lim = Limits.cruise(scene.vehicle)
        d = r.to_dict()["motion"]
        assert d["peak_speed"] <= lim.speed * (1 + 1e-6) and d["peak_accel"] <= lim.accel * (1 + 1e-6)
        # smooth is not stopping at every P(2): quicker than stop on the same plans' scene
        stop = fly(scene, "gprm_route", seed=2, map_mode=mode, loop={"motion": "stop"})
        assert r.sim_time_s < stop.sim_time_s


@pytest.mark.parametrize("unknown", ["free", "occupied"])
def test_planning_again_on_the_move_leaves_moves_moving_continuously_and_safely(unknown):
    from sarpath.motion import Braked

    scene = wall_scene(sensor={"type": "hokuyo", "mount": {"spin": {"axis": [1, 0, 0], "rate_hz": 1}}},
                       mapping={"max_range": 6, "unknown": unknown})
    r = fly(scene, "gprm_route", seed=2, map_mode="sensor", loop={"motion": "smooth", "replan_every_s": 0.5})
    assert r.success and r.min_clearance_m > 0
    left = [s for s in r.motion.stretches if isinstance(s.piece, Braked) and s.piece.end_velocity.any()]
    assert left, "no move was left on the move"
    _flown_continuously_within_limits(r, scene.vehicle)
    # each plan made on the move is an iteration of its own
    assert len(r.log) >= len(left) + 1


@pytest.mark.parametrize("value, says", [(0.0, "positive"), (-1.0, "positive"), (float("nan"), "positive"),
                                         (1.0, "needs loop.motion smooth")])
def test_planning_again_on_the_move_refuses_a_bad_period_or_a_motion_that_stops(value, says):
    from sarpath.scenario import LoopOptions, SceneError

    with pytest.raises((SceneError, ValueError), match="replan_every_s"):
        LoopOptions.model_validate({"motion": "stop" if value == 1.0 else "smooth", "replan_every_s": value})
    with pytest.raises((SceneError, ValueError), match=says):
        LoopOptions.model_validate({"motion": "stop" if value == 1.0 else "smooth", "replan_every_s": value})


def test_the_curve_that_cuts_a_corner_the_segment_clears_falls_back_to_stop():
    from sarpath.loop import LoopLimits, _Flight
    from sarpath.mapping import ground_truth_grid
    from sarpath.onboard import KnownMap
    from sarpath.planners import PlanOutcome, PlanStats, planner_params
    from sarpath.sim import GroundTruth

    # from rest at a, along x to the corner b, then up y to c: arriving at b moving along
    # the corner's bisector, the curve swings out to -y first; a box just below the
    # segment, clear of it, is in the way of the curve
    a, b, c = np.array([2.0, 5.0, 2.0]), np.array([10.0, 5.0, 2.0]), np.array([10.0, 9.0, 2.0])
    fast = {"radius": 0.5, "speed": 3.0, "max_accel": 1.0}
    clear = wall_scene(obstacles=[], vehicle=fast, loop={"motion": "smooth"})
    motion = Motion("smooth", clear.vehicle, 10.0)
    swing = motion.toward(State(a), b, c).path()[0]
    assert swing[:, 1].min() < 4.0  # it does swing out
    # its face 0.4 m below the body flying the segment, which clears it
    box = {"type": "box", "center": [7.0, 3.8, 2.0], "size": [6.0, 0.6, 3.0]}
    scene = wall_scene(obstacles=[box], vehicle=fast, loop={"motion": "smooth"})
    truth = GroundTruth.of(scene)
    grid = ground_truth_grid(truth)
    assert grid.segments_free(a.reshape(1, 3), b.reshape(1, 3))[0]
    assert not grid.segments_free(swing[:-1], swing[1:]).all()
    flight = _Flight(scene, truth, KnownMap(grid), planner_params("prm", scene.preset("prm")), 0, LoopLimits())
    flight.position, flight.state = a, State(a)
    plan = PlanOutcome.found(np.stack([a, b, c]), PlanStats())
    move, fell_back = flight.move_to(plan, b, False, grid)
    assert fell_back and type(move).__name__ == "StopMove" and (move.end == b).all()
    # without the box the curve is flown
    open_grid = ground_truth_grid(GroundTruth.of(clear))
    move, fell_back = flight.move_to(plan, b, False, open_grid)
    assert not fell_back and type(move).__name__ == "SmoothMove"
    # moving, the fallback brakes to rest first
    flight.state = State(a, np.array([0.5, 0.0, 0.0]))
    move, fell_back = flight.move_to(plan, b, False, grid)
    assert fell_back and type(move).__name__ == "Brake"


def test_a_curve_whose_braking_would_leave_the_volume_falls_back_to_stop():
    from sarpath.loop import LoopLimits, _Flight
    from sarpath.mapping import ground_truth_grid
    from sarpath.onboard import KnownMap
    from sarpath.planners import PlanOutcome, PlanStats, planner_params
    from sarpath.sim import GroundTruth

    # diving from a to level flight at b, 0.1 m over the volume's floor (z 0.5): the curve
    # stays in the volume, but braking from a scan on the way down would not
    a, b, c = np.array([2.0, 5.0, 2.5]), np.array([6.0, 5.0, 0.6]), np.array([10.0, 5.0, 0.6])
    fast = {"radius": 0.5, "speed": 3.0, "max_accel": 1.0}
    scene = wall_scene(obstacles=[], vehicle=fast, loop={"motion": "smooth"})
    truth = GroundTruth.of(scene)
    grid = ground_truth_grid(truth)
    flight = _Flight(scene, truth, KnownMap(grid), planner_params("prm", scene.preset("prm")), 0, LoopLimits())
    plan = PlanOutcome.found(np.stack([a, b, c]), PlanStats())
    for state, fallback in ((State(a), "StopMove"), (State(a, np.array([1.0, 0.0, -1.0])), "Brake")):
        flight.position, flight.state = a, state
        curve = flight.motion.toward(state, b, c, flight.room(grid))
        path, _ = curve.path()
        starts, ends = curve.brakes()
        assert grid.segments_free(path[:-1], path[1:]).all() and path[:, 2].min() >= 0.5
        assert ends[:, 2].min() < 0.5 and not grid.segments_free(starts, ends).all()
        move, fell_back = flight.move_to(plan, b, False, grid)
        assert fell_back and type(move).__name__ == fallback
    # level at b's height, braking stays in the volume: the curve is flown
    high = np.array([2.0, 5.0, 0.6])
    flight.position, flight.state = high, State(high)
    move, fell_back = flight.move_to(PlanOutcome.found(np.stack([high, b, c]), PlanStats()), b, False, grid)
    assert not fell_back and type(move).__name__ == "SmoothMove"


def test_on_the_way_the_vehicle_keeps_braking_from_the_next_scan_where_the_map_shows_free():
    from sarpath.mapping import ground_truth_grid
    from sarpath.onboard import SensedMap
    from sarpath.planners import planner_params
    from sarpath.sim import GroundTruth

    # the dive of the test above, flown on a map that shows the whole volume as it is (unknown
    # space occupied, so free is seen free): the rest of the curve stays clear all the way, but
    # from some scan on, braking from the next one would cross the floor, and the vehicle must
    # not fly on into a stretch where a map that changed would leave it no way to rest
    a, b, c = np.array([2.0, 5.0, 2.5]), np.array([6.0, 5.0, 0.6]), np.array([10.0, 5.0, 0.6])
    fast = {"radius": 0.5, "speed": 3.0, "max_accel": 1.0}
    scene = wall_scene(obstacles=[], vehicle=fast, start=a.tolist(), loop={"motion": "smooth"},
                       mapping={"unknown": "occupied"})
    truth = GroundTruth.of(scene)
    world = SensedMap(scene, truth, 0, planner_params("prm", scene.preset("prm")))
    world.world = grid = ground_truth_grid(truth)
    room = lambda at, d: world.room(grid, at, d, 10.0) - scene.grid.resolution  # noqa: E731  (as the loop's)
    curve = Motion("smooth", scene.vehicle, world.scanner.rate_hz).toward(State(a), b, c, room)
    scans, rate = curve.scans(), world.scanner.rate_hz
    verdicts = []
    for k in range(1, len(scans) + 1):
        rest = np.vstack([scans[k - 1], curve.ahead(k / rate)[1:]])
        braking = curve.stopped(k + 1).path(k / rate)[0]
        assert world.seen_free(rest)
        assert world.can_stop(curve, k, rest) == world.free(braking)
        verdicts.append(world.free(braking))
    assert verdicts[0] and not all(verdicts)
    # so flying it, the vehicle brakes at the last scan whose braking it checked, inside the volume
    piece, done = world.fly(curve, lambda t: 0.0, True, 10**6, brakes=True)
    assert done.stopped_short and world.free(piece.path()[0])
    assert piece.path()[0][:, 2].min() >= scene.bounds.min[2]


def test_the_audit_flight_whose_braking_dipped_below_the_floor_now_stays_in_the_volume():
    from sarpath.scenegen import generate

    # the one colliding flight of the audit's timed part at 2251d8a (audit-forest-5, seed 6,
    # blind, unknown space free): braked short from a scan of a curve diving to the floor,
    # the vehicle's centre went 1 mm below it
    scene = generate("forest", 5, (12.0, 20.0, 5.0)).replace(name="audit-forest-5")
    scene = scene.model_copy(update={"mapping": scene.mapping.model_copy(update={"unknown": "free"})})
    r = fly(scene, "gprm_route", seed=6, map_mode="sensor", loop={"motion": "smooth"})
    assert r.success and r.collision_point is None and r.min_clearance_m > 0
    flown, _ = r.motion.path(scene.start)
    assert flown[:, 2].min() >= scene.bounds.min[2]


def _corridor(motion: str, **vehicle):
    """A 40 m corridor closed by a wall at x = 20 (its face at 19.9) the
    laser sees from 5 m (mapping.max_range), the planning map taking unknown
    space as free, so that the wall appears at the edge of the range."""
    return wall_scene(
        bounds={"min": [0, 0, 0.5], "max": [40, 6, 3.5]}, start=[1, 3, 2], goal=[38, 3, 2],
        obstacles=[{"type": "box", "center": [20, 3, 2], "size": [0.2, 6, 3]}],
        vehicle={"radius": 0.5, "speed": 5.0, **vehicle}, sensor={"type": "hokuyo"},
        mapping={"max_range": 5.0, "unknown": "free"}, loop={"motion": motion})


@pytest.mark.parametrize("motion", ["stop", "smooth"])
def test_braking_stops_inside_what_was_seen_when_a_wall_appears_at_the_edge_of_range(motion):
    from sarpath.mapping import ground_truth_grid
    from sarpath.onboard import SensedMap
    from sarpath.planners import planner_params
    from sarpath.sim import GroundTruth

    scene = _corridor(motion)
    lim = Limits.cruise(scene.vehicle)
    # at 5 m/s under 3 m/s^2 and 4 m/s^3 the vehicle needs over 6 m to stop: more than it sees
    assert stopping_distance(5.0, lim) > 6.0
    truth = GroundTruth.of(scene)
    ground_truth_grid(truth)
    start, end = np.array(scene.start, dtype=float), np.array([30.0, 3.0, 2.0])
    flown = {}
    for brakes in (False, True):
        world = SensedMap(scene, truth, 0, planner_params("prm", scene.preset("prm")))
        world.sense(start, 0.0)
        move = Motion(motion, scene.vehicle, scene.sensor.params.rate_hz).toward(State(start), end)
        piece, sensing = world.fly(move, lambda t: 0.0, True, 10_000, brakes=brakes)
        assert sensing.stopped_short
        path, chord = piece.path()
        clearance = float((truth.segments_distance(path[:-1], path[1:]) - scene.vehicle.radius - chord).min())
        flown[brakes] = (piece, clearance)
    # stopping short only once the wall is on the map, braking from cruise carries it into the wall
    assert flown[False][1] < 0
    # keeping a way to rest inside what it has seen, it stops in front of the wall, never faster
    # than it can stop within the range
    piece, clearance = flown[True]
    assert clearance > 0 and piece.end[0] < 19.9 - scene.vehicle.radius
    assert piece.peaks().speed <= stopping_speed(scene.mapping.max_range, lim) * (1 + 1e-6)


@pytest.mark.parametrize("motion", ["stop", "smooth"])
def test_a_blind_flight_at_speed_towards_a_wall_at_the_edge_of_range_never_collides(motion):
    scene = _corridor(motion)
    gap = scene.to_yaml_dict() | {"obstacles": [{"type": "box", "center": [20, 2, 2], "size": [0.2, 4, 3]}]}
    from sarpath.scenario import parse_scene

    r = fly(parse_scene(gap, label="corridor"), "gprm_route", seed=0, map_mode="sensor")
    assert "collision" not in r.reason and r.min_clearance_m > 0
    assert r.motion.peaks().speed <= stopping_speed(scene.mapping.max_range, Limits.cruise(scene.vehicle)) * 1.000001


@settings(max_examples=20, deadline=None)
@given(points, points, st.floats(0.2, 5), st.floats(0.5, 10), st.floats(0.5, 50))
def test_the_time_optimal_bound_is_below_every_motion_and_tight_on_a_line(a, b, speed, accel, jerk):
    from sarpath.motion.bound import WIDENING, flight_bound_s

    length = float(np.linalg.norm(b - a))
    if length < 0.1:
        return
    lim = Limits(speed, accel, jerk)
    move = StopMove(a, b, lim)
    bound = flight_bound_s([move], lim)
    # TOPP-RA, a second method: below Ruckig's time (which keeps the jerk limit too), and
    # between the jerk-free textbook times it relaxes to (speed up at the acceleration
    # limit, cruise, slow down), at the limit and at the limit widened by the polytope
    assert bound <= move.duration * (1 + 1e-6)

    def textbook(a_max: float) -> float:
        ramp = min(speed, np.sqrt(a_max * length))
        return length / ramp + ramp / a_max

    assert textbook(accel * WIDENING) * (1 - 1e-3) <= bound <= textbook(accel) * (1 + 1e-3)


def test_the_bound_slows_for_a_turn_as_the_acceleration_limit_demands():
    from sarpath.motion.bound import Curve, time_optimal_s

    # half a circle of radius r: no faster than sqrt(a r) round it
    r, lim = 0.2, Limits(1.0, 3.0, 4.0)
    th = np.linspace(0, np.pi, 400)
    out = np.column_stack([np.cos(th), np.sin(th), np.zeros_like(th)])
    tangent = np.column_stack([-np.sin(th), np.cos(th), np.zeros_like(th)])
    arc = Curve(r * th, r * out, tangent, -out / r)
    assert time_optimal_s(arc, lim) >= np.pi * r / np.sqrt(lim.accel * r)
    assert time_optimal_s(Curve(np.zeros(1), out[:1], tangent[:1], out[:1]), lim) == 0.0


def test_the_bound_stops_at_the_corners_a_flight_stopped_at_and_stays_below_it():
    from sarpath.motion.bound import flight_bound_s, flown_curves

    # stop moves round corners, two legs a millimetre long: a cubic spline through
    # these points overshoots, and the bound it gave (15.48 s) was over the flight's
    lim = Limits(1.0, 3.0, 4.0)
    corners = np.array([[0, 0, 0], [4, 0, 0], [4, 0.001, 0], [4, 4, 0], [4, 4.0007, 0], [0, 4.0007, 0]], float)
    moves = [StopMove(a, b, lim) for a, b in zip(corners[:-1], corners[1:])]
    # it turned at rest twice; the three legs along y are one way on
    assert len(flown_curves(moves, lim)) == 3
    bound = flight_bound_s(moves, lim)
    assert bound <= sum(m.duration for m in moves)
    # three legs of 4 m, each from rest to rest: 4 / 1 + 1 / 3 s at least
    assert bound >= 3 * (4.0 + 1.0 / 3.0) / 1.03


@settings(max_examples=30, deadline=None)
@given(vehicles, st.lists(points, min_size=3, max_size=6, unique_by=lambda p: tuple(np.round(p, 3))))
def test_a_smooth_flight_takes_no_less_than_its_bound_nor_its_bound_than_its_length_at_top_speed(vehicle, plan):
    from sarpath.motion.bound import flight_bound_s

    motion = Motion("smooth", vehicle, 10.0)
    state, moves = State(plan[0]), []
    for end, after in zip(plan[1:], [*plan[2:], None]):
        moves.append(motion.toward(state, end, after))
        state = State.end_of(moves[-1])
    bound = flight_bound_s(moves, motion.limits)
    assert bound <= sum(m.duration for m in moves) * (1 + 1e-6)
    # a flight that ends moving (arriving towards the plan's last point) is bounded up to its speed there
    assert flight_bound_s(moves[:-1], motion.limits) <= sum(m.duration for m in moves[:-1]) * (1 + 1e-6)
    length = sum(float(np.linalg.norm(np.diff(m.path()[0], axis=0), axis=1).sum()) for m in moves)
    assert bound >= length / motion.limits.speed * (1 - 1e-3)
