"""The loop's moves under `loop.motion`: which move flies the vehicle
from its state to `P(2)`, and, under `smooth`, with what velocity it
arrives there."""

from __future__ import annotations

from typing import Callable

import numpy as np
import numpy.typing as npt

from sarpath.motion.moves import Brake, LinearMove, Move, SmoothMove, State, StopMove, stopping_speed
from sarpath.motion.profile import FLOOR, Limits, frame_of
from sarpath.scenario.schema import Vehicle

_F64 = npt.NDArray[np.float64]


#: of the shares of the speed limit the axes get (their squares, of one),
#: what a smooth move's arrival velocity leaves to the next move's turn
TURN_ROOM = 0.25


class Motion:
    """The loop's moves under `loop.motion` (`linear`, `stop` or `smooth`),
    for a vehicle scanning at `rate_hz`."""

    def __init__(self, name: str, vehicle: Vehicle, rate_hz: float):
        if name not in ("linear", "stop", "smooth"):
            raise ValueError(f"loop.motion must be linear, stop or smooth, got {name!r}")
        self.name, self.vehicle, self.rate_hz = name, vehicle, rate_hz
        self.limits = Limits.cruise(vehicle)

    def straight(self, a: _F64, b: _F64) -> Move:
        """From rest at `a` to rest at `b` on the segment (at the cruise
        speed throughout under `linear`)."""
        if self.name == "linear":
            return LinearMove(a, b, self.vehicle.speed, self.rate_hz)
        return StopMove(a, b, self.limits, self.rate_hz)

    def toward(self, state: State, end: _F64, after: _F64 | None = None,
               room: Callable[[_F64, _F64], float] | None = None) -> Move:
        """The move from `state` to `end`: under `smooth`, arriving moving
        along the bisector of the corner `end` makes towards `after` (the
        next point of the plan), no faster than the turn there allows, than
        the move's length lets it gain, than it can stop from within
        `room(end, direction)` metres, and than leaves the next move
        TURN_ROOM; a straight move from rest otherwise."""
        if self.name != "smooth":
            return self.straight(state.position, end)
        chord = end - state.position
        length = float(np.linalg.norm(chord))
        limits = self.limits
        arrive = np.zeros(3)
        if after is not None and np.linalg.norm(after - end) > 0 and length > 0:
            out = (after - end) / np.linalg.norm(after - end)
            # through the corner along its bisector, so each move takes half of the turn,
            # at the speed the turn allows (all of it straight on, none turning back)
            half = chord / length + out
            if np.linalg.norm(half) > 1e-9:
                u = half / np.linalg.norm(half)
                cos = float(chord @ out) / length
                speed = limits.speed * (1 + cos) / 2
                # a short move gains no more than it could lose again on its length
                speed = min(speed, max(float(np.linalg.norm(state.velocity)), stopping_speed(length, limits)))
                if room is not None:
                    speed = min(speed, stopping_speed(room(end, u), _along(limits)))
                # in the frame the move will have: along the chord, then towards the arrival
                frame = frame_of(chord, u)
                fit = _fitting(frame @ state.velocity / limits.speed, frame @ u, speed / limits.speed)
                arrive = fit * limits.speed * u
        return SmoothMove(state.position, state.velocity, state.acceleration, end, arrive, limits, self.rate_hz)

    def brake(self, state: State) -> Brake:
        return Brake(state, self.limits, self.rate_hz)

def _along(limits: Limits) -> Limits:
    """The limits of a `Brake` from a velocity and no acceleration: the
    share its frame's first axis (along the velocity) gets."""
    k = float(np.sqrt(1.0 - 2 * FLOOR))
    return Limits(limits.speed * k, limits.accel * k, limits.jerk * k)


def _fitting(v0: _F64, u: _F64, most: float) -> float:
    """The largest c <= `most` for which the start's velocity `v0` and an
    arrival of c `u` (fractions of the speed limit) fit one limit with
    TURN_ROOM to spare: sum over the axes of max(v0^2, (c u)^2, floor) at
    most 1 - TURN_ROOM. It is piecewise linear in c^2 and rising, so it is
    solved between the axes' breakpoints."""
    budget = 1.0 - TURN_ROOM
    base = np.maximum(np.square(v0), FLOOR)
    u2 = np.square(u)
    x = most * most
    if np.maximum(base, x * u2).sum() <= budget:
        return most
    breaks = sorted(b / w for b, w in zip(base, u2) if w > 0)
    for lo, hi in zip([0.0, *breaks], [*breaks, np.inf]):
        over = u2 * (lo + hi) / 2 > base if np.isfinite(hi) else u2 > 0
        slope, fixed = float(u2[over].sum()), float(base[~over].sum())
        c2 = (budget - fixed) / slope if slope > 0 else np.inf
        if lo <= c2 <= hi:
            return float(np.sqrt(min(max(c2, 0.0), x)))
    return 0.0
