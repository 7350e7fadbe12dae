"""The core's moves against the Python `ruckig` package (Ruckig's
community edition, the same 0.19 sources built apart): the same inputs,
in the move's own degrees of freedom, give the same duration (to 1e-9 s
relative) and the same states at any time (to 1e-9 of the move's scale),
and the jerk the core recovers from Ruckig's states is the jerk of
Ruckig's own profile phases (to 1e-6 of the jerk limit)."""

import numpy as np
import ruckig
from hypothesis import given, settings
from hypothesis import strategies as st

from sarpath.motion import Brake, Limits, SmoothMove, State, StopMove

coords = st.floats(-20, 20, allow_nan=False)
points = st.tuples(coords, coords, coords).map(np.array)
limits = st.builds(Limits, st.floats(0.2, 10), st.floats(0.5, 10), st.floats(0.5, 50))
fractions = st.lists(st.floats(0, 1), min_size=1, max_size=12)


def _theirs(move, current, target=None, velocity_interface=False):
    """Ruckig's (the package's) trajectory for `move`'s inputs: `current`
    and `target` (position, velocity) in its degrees of freedom, under its
    axis limits."""
    dofs = len(move.basis)
    inp = ruckig.InputParameter(dofs)
    inp.current_position = [0.0] * dofs
    inp.current_velocity, inp.current_acceleration = current
    if velocity_interface:
        inp.control_interface = ruckig.ControlInterface.Velocity
        inp.synchronization = ruckig.Synchronization.Phase
    else:
        inp.target_position, inp.target_velocity = target
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = move.axis_limits
    trajectory = ruckig.Trajectory(dofs)
    assert ruckig.Ruckig(dofs).calculate(inp, trajectory) == ruckig.Result.Working
    return trajectory


def _jerk(trajectory, t: float) -> np.ndarray | None:
    """The jerk of Ruckig's own phases at `t`, per degree of freedom (None
    within a millionth of the motion of a change: a phase may last a
    rounding, and the core finds no stretch shorter than its recovery's
    reach, recover.rs)."""
    out = []
    near = max(1e-9, 1e-6 * trajectory.duration)
    for profile in trajectory.profiles[0]:
        ends = np.cumsum(np.concatenate([profile.brake.t, profile.t]))
        if np.abs(ends - t).min() <= near or t <= near:
            return None
        jerks = np.concatenate([profile.brake.j, profile.j])
        out.append(jerks[min(int(np.searchsorted(ends, t, side="right")), len(jerks) - 1)])
    return np.array(out)


def _agree(move, trajectory, fractions, scale: float, jerk: float) -> None:
    assert abs(move.duration - trajectory.duration) <= 1e-9 * max(trajectory.duration, 1.0)
    basis = move.basis
    times = np.asarray(fractions) * move.duration
    mine = move.at(times)
    for i, t in enumerate(times):
        p, v, a = (np.asarray(x) for x in trajectory.at_time(t))
        np.testing.assert_allclose(basis @ (mine.position[i] - move.start), p, atol=1e-9 * scale)
        np.testing.assert_allclose(basis @ mine.velocity[i], v, atol=1e-9 * scale)
        # where an axis hardly moves (a target a rounding off zero), Ruckig may give it a jerk
        # for a rounding's time: its acceleration may then differ by the jerk over that time
        np.testing.assert_allclose(basis @ mine.acceleration[i], a, atol=1e-9 * (scale + jerk * max(move.duration, 1.0)))
        theirs = _jerk(trajectory, t)
        if theirs is not None:
            np.testing.assert_allclose(basis @ mine.jerk[i], theirs, atol=1e-6 * jerk)


@settings(max_examples=60, deadline=None)
@given(points, points, limits, fractions)
def test_stop_moves_are_the_packages(a, b, lim, fractions):
    move = StopMove(a, b, lim)
    if move.length == 0:
        return
    theirs = _theirs(move, ([0.0], [0.0]), ([move.length], [0.0]))
    _agree(move, theirs, fractions, max(1.0, move.length), lim.jerk)


@settings(max_examples=60, deadline=None)
@given(points, points, points, st.floats(0, 0.5), limits, fractions)
def test_smooth_moves_are_the_packages(a, b, c, share, lim, fractions):
    # from rest at a to b, arriving at a share of the speed limit towards c
    out = c - b
    if np.linalg.norm(out) == 0 or np.linalg.norm(b - a) == 0:
        return
    vf = share * lim.speed * out / np.linalg.norm(out)
    move = SmoothMove(a, np.zeros(3), np.zeros(3), b, vf, lim)
    frame = move.basis
    theirs = _theirs(move, (np.zeros(3), np.zeros(3)), (frame @ (b - a), frame @ vf))
    _agree(move, theirs, fractions, max(1.0, float(np.linalg.norm(b - a))), lim.jerk)


@settings(max_examples=60, deadline=None)
@given(points, points, limits, fractions)
def test_braking_is_the_packages(v, acc, lim, fractions):
    v = v * min(0.9 * lim.speed / max(float(np.linalg.norm(v)), 1e-9), 1.0)
    acc = acc * min(0.5 * lim.accel / max(float(np.linalg.norm(acc)), 1e-9), 1.0)
    move = Brake(State(np.zeros(3), v, acc), lim)
    frame = move.basis
    theirs = _theirs(move, (frame @ v, frame @ acc), velocity_interface=True)
    _agree(move, theirs, fractions, max(1.0, lim.speed), lim.jerk)
