"""The loop's moves under `loop.motion`: which move flies the vehicle
from its state to `P(2)`, and, under `smooth`, with what velocity it
arrives there."""

from __future__ import annotations

from typing import Callable

import numpy as np
import numpy.typing as npt

from sarpath import _core
from sarpath.motion.moves import Brake, LinearMove, Move, SmoothMove, State, StopMove, _point
from sarpath.motion.profile import Limits
from sarpath.scenario.schema import Vehicle

_F64 = npt.NDArray[np.float64]


#: of the shares of the speed limit the axes get (their squares, of one),
#: what a smooth move's arrival velocity leaves to the next move's turn
TURN_ROOM: float = _core.TURN_ROOM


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
        `room(end, direction)` metres (asked once, by the core), and than
        leaves the next move TURN_ROOM; a straight move from rest otherwise
        (from rest to rest, the `stop` move)."""
        if self.name != "smooth":
            return self.straight(state.position, end)
        return self.curve(state, end, after, room)

    def curve(self, state: State, end: _F64, after: _F64 | None = None,
              room: Callable[[_F64, _F64], float] | None = None) -> SmoothMove | StopMove:
        """The smooth move `toward` makes (under any `loop.motion`): from
        rest to rest, the stop move (one degree of freedom under the whole
        limits, not three under their shares)."""
        core = _core.TimedMove.toward(_point(state.position), _point(state.velocity), _point(state.acceleration),
                                      _point(end), None if after is None else _point(after), room,
                                      self.limits.values(), self.rate_hz)
        kind = StopMove if core.kind == "stop" else SmoothMove
        return kind._of(core, self.limits, self.rate_hz)

    def brake(self, state: State) -> Brake:
        return Brake(state, self.limits, self.rate_hz)
