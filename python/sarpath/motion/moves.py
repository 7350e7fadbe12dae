"""The pieces of a flight: hovering, and the moves of each motion with
where they scan, the way they stop short, and the path the judge checks.

- `LinearMove` (the thesis' ideal): the cruise speed from the first
  instant, a scan every `speed / rate` metres, stopping dead where it must.
- `StopMove`: rest to rest along the segment, time-optimal under the
  speed, acceleration and jerk limits (Ruckig, one degree of freedom, the
  distance along the segment: the motion stays on the segment exactly and
  the limits hold on the vehicle's speed, not per axis).
- `SmoothMove`: from the vehicle's state to a point and a velocity there
  (Ruckig, three degrees of freedom, time-synchronised).
- `Braked` and `Brake`: braking to rest under the same limits.

Every move but the ideal is the core's (`sarpath._core.TimedMove`, Ruckig
through the `ruckig` crate); these classes keep sarpath's names for it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, Self

import numpy as np
import numpy.typing as npt

from sarpath import _core
from sarpath.motion.profile import Limits, Peaks, Samples, times

_F64 = npt.NDArray[np.float64]

# How far apart in time (s) the scans are whose braking a curve is checked
# for before it is flown. The fly loop checks the next scan's braking at
# every scan (`SensedMap.can_stop`), which keeps the vehicle safe; this
# check only foresees the stops a curve would force, and nearby scans'
# brakes nearly coincide, while checking every one of them cost a move
# about sixteen times the move and its curve's check (docs/performance.md,
# "Motion").
FORESIGHT_S = 0.25


class Hover:
    """In place at `end` for `duration` seconds (a scan, a look round)."""

    def __init__(self, at: _F64, duration: float):
        self.end, self._duration = at, duration

    @property
    def duration(self) -> float:
        return self._duration

    def at(self, t: npt.ArrayLike) -> Samples:
        times = np.clip(np.asarray(t, dtype=np.float64).reshape(-1), 0.0, self._duration)
        zero = np.zeros((len(times), 3))
        return Samples(times, np.broadcast_to(self.end, (len(times), 3)).copy(), zero, zero.copy(), zero.copy())

    def peaks(self) -> Peaks:
        return Peaks(0.0, 0.0, 0.0)

    def path(self, t0: float = 0.0) -> tuple[_F64, float]:
        return np.stack([self.end, self.end]), 0.0


class Piece(Protocol):
    """A stretch of flight in time: from its start, `duration` seconds, to
    rest or on at `end`."""

    end: _F64

    @property
    def duration(self) -> float:
        """Its time (s)."""
        ...

    def at(self, t: npt.ArrayLike) -> Samples:
        """The state at times `t` (s from its start; clamped to it)."""
        ...

    def peaks(self) -> Peaks:
        ...

    def path(self, t0: float = 0.0) -> tuple[_F64, float]:
        """Where it goes from time `t0` on: (N, 3) points whose chords stay
        within the bound it returns (m) of it."""
        ...


class Move(Piece, Protocol):
    """One move of the loop, from the vehicle to `P(2)`."""

    start: _F64

    def scans(self) -> _F64:
        """Where the vehicle scans on the way, (N, 3), the start left out."""
        ...

    def ahead(self, t: float) -> _F64:
        """Where the vehicle goes from `t` s into the move if it flies the
        rest and then stops as soon as it can, a polyline (within
        CHORD_ERROR): the way to rest it keeps in store while it flies."""
        ...

    def stopped(self, k: int) -> Piece:
        """What the vehicle flies when, at its `k`-th scan (from 1; 0 is the
        start), it sees the rest of the move blocked: to where it comes to
        rest."""
        ...


class LinearMove:
    """At the cruise speed from the first instant to the last."""

    def __init__(self, start: _F64, end: _F64, speed: float, rate_hz: float):
        self.start, self.end, self.speed, self.rate_hz = start, end, speed, rate_hz
        self.length = float(np.linalg.norm(end - start))

    @property
    def duration(self) -> float:
        return self.length / self.speed

    def scans(self) -> _F64:
        """Every `speed / rate` metres."""
        spacing = self.speed / self.rate_hz
        k = np.arange(1, int(self.length // spacing) + 1)
        return self.start + (self.end - self.start) * (k * spacing / self.length)[:, None]

    def at(self, t: npt.ArrayLike) -> Samples:
        times = np.clip(np.asarray(t, dtype=np.float64).reshape(-1), 0.0, self.duration)
        d = (self.end - self.start) / self.length if self.length > 0 else np.zeros(3)
        zero = np.zeros((len(times), 3))
        return Samples(times, self.start + (times * self.speed)[:, None] * d,
                       np.broadcast_to(d * self.speed, (len(times), 3)).copy(), zero, zero.copy())

    def peaks(self) -> Peaks:
        # from rest to the cruise speed at once, and turning at once: no finite acceleration
        return Peaks(self.speed, None, None) if self.length > 0 else Peaks(0.0, 0.0, 0.0)

    def path(self, t0: float = 0.0) -> tuple[_F64, float]:
        return np.stack([self.at([t0]).position[0], self.end]), 0.0

    def ahead(self, t: float) -> _F64:
        return self.path(t)[0]  # it stops dead at the end

    def stopped(self, k: int) -> LinearMove:
        """Stopping dead at the scan."""
        return LinearMove(self.start, self.scans()[k - 1] if k else self.start, self.speed, self.rate_hz)


class _Timed:
    """A move from Ruckig (the core's `TimedMove`), scanning every 1 /
    `rate_hz` s (no scans at 0), braking under the per-axis limits it was
    solved under where it stops short."""

    start: _F64
    end: _F64
    #: the velocity it arrives with (zero but for a smooth move)
    end_velocity: _F64
    limits: Limits
    rate_hz: float
    _it: _core.TimedMove

    def _wrap(self, core: _core.TimedMove, limits: Limits, rate_hz: float) -> None:
        self._it, self.limits, self.rate_hz = core, limits, rate_hz
        self.start, self.end, self.end_velocity = core.start, core.end, core.end_velocity

    @classmethod
    def _of(cls, core: _core.TimedMove, limits: Limits, rate_hz: float) -> Self:
        out = cls.__new__(cls)
        out._wrap(core, limits, rate_hz)
        return out

    @property
    def duration(self) -> float:
        return self._it.duration

    @property
    def length(self) -> float:
        """The chord from `start` to `end` (m)."""
        return self._it.length

    @property
    def basis(self) -> _F64:
        """The orthonormal rows its degrees of freedom run along, from
        `start` (one: along the segment; three: the frame it was solved in)."""
        return self._it.basis

    @property
    def axis_limits(self) -> tuple[list[float], list[float], list[float]]:
        """Speed, acceleration and jerk per degree of freedom (1 along a
        segment, 3 in the move's frame)."""
        return self._it.axis_limits

    def at(self, t: npt.ArrayLike) -> Samples:
        """The state at times `t` (s; clamped to the move)."""
        return Samples(*self._it.at(times(t)))

    def peaks(self, until: float = np.inf) -> Peaks:
        return Peaks(*self._it.peaks(until))

    def scans(self) -> _F64:
        return self._it.scans()

    def path(self, t0: float = 0.0) -> tuple[_F64, float]:
        return self._it.path(t0)

    def ahead(self, t: float) -> _F64:
        return self._it.ahead(t)

    def stopped(self, k: int) -> Piece:
        """Braking from the state of the `k`-th scan (or the end) to rest
        under the same axis limits (Ruckig's velocity interface, in phase
        where the state allows it: on a straight line)."""
        return Braked(self, self._it.stopped(k))

    def until(self, k: int) -> Braked:
        """Flown until the `k`-th scan, not braking: where the loop plans
        again on the move. It ends moving, in the move's state there."""
        return Braked(self, self._it.until(k), moving=True)

    def brakes(self, every_s: float = FORESIGHT_S) -> tuple[_F64, _F64]:
        """The chords (starts, ends) of braking to rest from its first scan,
        a scan every `every_s` s after it and its last: the ways the vehicle
        can stop short once flying it, foreseen (0: every scan's)."""
        return self._it.brakes(max(1, round(every_s * self.rate_hz)))


class StopMove(_Timed):
    """Rest to rest from `start` to `end` along the straight segment,
    scanning every 1 / `rate_hz` s on the way (no scans at 0): one degree
    of freedom, the distance along the segment, whose own profile stops at
    the end from any of its states."""

    def __init__(self, start: npt.ArrayLike, end: npt.ArrayLike, limits: Limits, rate_hz: float = 0.0):
        self._wrap(_core.TimedMove.stop(_point(start), _point(end), limits.values(), rate_hz), limits, rate_hz)

    @property
    def direction(self) -> _F64:
        d: _F64 = (self.end - self.start) / self.length if self.length > 0 else np.zeros(3)
        return d

    def sampled(self, rate_hz: float) -> Samples:
        """Samples every 1 / `rate_hz` s, the end of the move included."""
        n = int(np.ceil(self.duration * rate_hz - 1e-9))
        return self.at(np.append(np.arange(n) / rate_hz, self.duration))


class SmoothMove(_Timed):
    """From the vehicle's state (`start`, `velocity`, `acceleration`) to
    `end`, arriving with `end_velocity` (towards the next point of the plan)
    at zero acceleration: Ruckig's time-synchronised state-to-state motion
    in three axes, the first along the move's chord, the second towards
    the end velocity's part across it; scanning every 1 / `rate_hz` s.
    Ruckig limits each axis; the axes' limits are shares of the vehicle's
    whose squares sum to one, so the limits hold on the vehicle's speed,
    acceleration and jerk. The shares fit the start's and the end's states,
    and what is left goes to the chord's axis (first the whole speed along
    the chord; where that overshoots the vehicle's speed, shares that
    cannot). `ahead` flies the rest, then brakes from the end velocity."""

    def __init__(self, start: npt.ArrayLike, velocity: npt.ArrayLike, acceleration: npt.ArrayLike,
                 end: npt.ArrayLike, end_velocity: npt.ArrayLike, limits: Limits, rate_hz: float = 0.0):
        core = _core.TimedMove.smooth(_point(start), _point(velocity), _point(acceleration), _point(end),
                                      _point(end_velocity), limits.values(), rate_hz)
        self._wrap(core, limits, rate_hz)


class Braked:
    """A move flown until `t`, then braking to rest in the move's degrees of
    freedom (a stop move's carried at most to its end: its own profile stops
    there from any of its states); or, cut short on the move (`until`), not
    braking."""

    def __init__(self, move: _Timed, core: _core.BrakedMove, moving: bool = False):
        self.move, self._it = move, core
        self.t, self.end = core.t, core.end
        # cut short without braking (`until`), it ends in the move's state at `t`, exactly
        end = move.at([self.t]) if moving else None
        self.end_velocity = end.velocity[0] if end is not None else np.zeros(3)
        self.end_acceleration = end.acceleration[0] if end is not None else np.zeros(3)

    @property
    def duration(self) -> float:
        return self._it.duration

    def at(self, t: npt.ArrayLike) -> Samples:
        return Samples(*self._it.at(times(t)))

    def path(self, t0: float = 0.0) -> tuple[_F64, float]:
        return self._it.path(t0)

    def peaks(self) -> Peaks:
        return Peaks(*self._it.peaks())


#: the largest distance (m) between a curve and the chords the judge and
#: the map check it by (`path`)
CHORD_ERROR: float = _core.CHORD_ERROR


def _point(p: npt.ArrayLike) -> list[float] | _F64:
    """A point as the core takes it (it checks it is finite): three numbers."""
    if isinstance(p, list) and len(p) == 3:
        return p
    out: _F64 = np.asarray(p, dtype=np.float64).reshape(3)
    return out


class Brake(_Timed):
    """From a moving `state` to rest at once, under the limits shared out
    along its velocity (in phase: on a straight line when the acceleration
    lies along the velocity, as at the end of a move)."""

    def __init__(self, state: State, limits: Limits, rate_hz: float = 0.0):
        core = _core.TimedMove.brake(_point(state.position), _point(state.velocity), _point(state.acceleration),
                                     limits.values(), rate_hz)
        self._wrap(core, limits, rate_hz)

    def stopped(self, k: int) -> Brake:
        return self  # braking already, from its start


@dataclass(frozen=True)
class State:
    """Where the vehicle is and how it moves (m, m/s, m/s^2)."""

    position: _F64
    velocity: _F64 = field(default_factory=lambda: np.zeros(3))
    acceleration: _F64 = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def end_of(cls, piece: Piece) -> State:
        """At the end of `piece`: every piece ends at rest (the ideal's
        stopping dead), but a smooth move, which ends at its end velocity;
        all at no acceleration. Exactly, not as sampled: Ruckig reaches a
        target to a rounding, and a rounding is not a state to start from."""
        return cls(piece.end, np.array(getattr(piece, "end_velocity", np.zeros(3)), dtype=np.float64),
                   np.array(getattr(piece, "end_acceleration", np.zeros(3)), dtype=np.float64))

    @property
    def moving(self) -> bool:
        return bool(np.any(self.velocity != 0.0) or np.any(self.acceleration != 0.0))


def stopping_distance(speed: float, limits: Limits) -> float:
    """How far a vehicle at `speed` and no acceleration goes braking to rest
    in a straight line under `limits` (time-optimal: the jerk limit alone
    below accel^2 / jerk, then the acceleration limit as well)."""
    return _core.stopping_distance(float(speed), limits.values())


def stopping_speed(distance: float, limits: Limits) -> float:
    """The largest speed from which `stopping_distance` is at most `distance`."""
    return _core.stopping_speed(float(distance), limits.values())
