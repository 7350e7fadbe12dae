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
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import numpy.typing as npt
import ruckig

from sarpath.motion.profile import (EVEN, FLOOR, AxisLimits, Limits, Peaks, Phases, Profile, Samples, brake_phases,
                                    frame_of, rest_to_rest, shares, solved)

_F64 = npt.NDArray[np.float64]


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


class _Timed(Profile):
    """A move from Ruckig, scanning every 1 / `rate_hz` s (no scans at 0),
    with the per-axis limits it was solved under (`axis_limits`, in its
    degrees of freedom), and braking under them where it stops short, at
    most `reach` along them."""

    limits: Limits
    rate_hz: float
    axis_limits: AxisLimits
    reach: float = np.inf

    def scans(self) -> _F64:
        if self.rate_hz == 0.0:
            return np.empty((0, 3))
        return self.at(np.arange(1, int(self.duration * self.rate_hz) + 1) / self.rate_hz).position

    def stopped(self, k: int) -> Piece:
        """Braking from the state of the `k`-th scan (or the end) to rest
        under the same axis limits (Ruckig's velocity interface, in phase
        where the state allows it: on a straight line)."""
        t = min(k / self.rate_hz, self.duration) if k else 0.0
        s = self._phases.at(np.array([t]))
        return Braked(self, t, brake_phases(s[1][0], s[2][0], self.axis_limits), self.reach)


class StopMove(_Timed):
    """Rest to rest from `start` to `end` along the straight segment,
    scanning every 1 / `rate_hz` s on the way (no scans at 0)."""

    def __init__(self, start: npt.ArrayLike, end: npt.ArrayLike, limits: Limits, rate_hz: float = 0.0):
        self.start = _point(start, "a move's start")
        self.end = _point(end, "a move's end")
        self.length = float(np.linalg.norm(self.end - self.start))
        self.direction = (self.end - self.start) / self.length if self.length > 0 else np.zeros(3)
        self.limits, self.rate_hz = limits, rate_hz
        # one degree of freedom, the distance along the segment; its own profile stops at
        # the end from any of its states
        self.axis_limits, self.reach = ([limits.speed], [limits.accel], [limits.jerk]), self.length
        super().__init__(self.start, self.direction[None], rest_to_rest(self.length, limits))

    def sampled(self, rate_hz: float) -> Samples:
        """Samples every 1 / `rate_hz` s, the end of the move included."""
        n = int(np.ceil(self.duration * rate_hz - 1e-9))
        return self.at(np.append(np.arange(n) / rate_hz, self.duration))

    def path(self, t0: float = 0.0) -> tuple[_F64, float]:
        # it runs along the segment and never back: the straight piece from where it is holds all of it
        return np.stack([self.at([t0]).position[0], self.end]), 0.0

    def ahead(self, t: float) -> _F64:
        return self.path(t)[0]  # at rest at the end


class SmoothMove(_Timed):
    """From the vehicle's state (`start`, `velocity`, `acceleration`) to
    `end`, arriving with `end_velocity` (towards the next point of the plan)
    at zero acceleration: Ruckig's time-synchronised state-to-state motion
    in three axes, the first along the move's chord, the second towards
    the end velocity's part across it; scanning every 1 / `rate_hz` s.
    Ruckig limits each axis; the axes' limits are shares of the vehicle's
    whose squares sum to one, so the limits hold on the vehicle's speed,
    acceleration and jerk. The shares fit the start's and the end's states,
    and what is left goes to the chord's axis."""

    def __init__(self, start: npt.ArrayLike, velocity: npt.ArrayLike, acceleration: npt.ArrayLike,
                 end: npt.ArrayLike, end_velocity: npt.ArrayLike, limits: Limits, rate_hz: float = 0.0):
        self.start = _point(start, "a move's start")
        self.end = _point(end, "a move's end")
        v0, a0 = _point(velocity, "the velocity"), _point(acceleration, "the acceleration")
        self.end_velocity = _point(end_velocity, "the end velocity")
        self.limits, self.rate_hz = limits, rate_hz
        self._arrival: _F64 | None = None
        chord = self.end - self.start
        self.length = float(np.linalg.norm(chord))
        frame = frame_of(chord, self.end_velocity)
        v0, a0, vf = frame @ v0, frame @ a0, frame @ self.end_velocity
        # acceleration and jerk alike to every axis, so that the velocity across the chord
        # turns as fast as along it and the curve stays near the chord
        accel, jerk = limits.accel * shares([a0 / limits.accel], EVEN), limits.jerk * shares([], EVEN)
        move = ruckig.InputParameter(3)
        move.current_position, move.current_velocity, move.current_acceleration = [0.0] * 3, v0, a0
        move.target_position, move.target_velocity = frame @ chord, vf
        what = f"a move to {self.end.round(3).tolist()}"
        # First the whole speed along the chord and across it only what the ends need: the
        # speed across is mostly at the ends, where the speed along is less. Where that
        # overshoots the limit on the vehicle's speed, shares that cannot.
        across = np.maximum(np.maximum(np.abs(v0), np.abs(vf)) * (1 + 1e-9), np.sqrt(FLOOR) * limits.speed)
        self.axis_limits = (np.array([limits.speed, *across[1:]]), accel, jerk)
        phases = solved(move, self.axis_limits, what)
        if phases.peaks().speed > limits.speed * (1 + 1e-9):
            self.axis_limits = (limits.speed * shares([v0 / limits.speed, vf / limits.speed]), accel, jerk)
            phases = solved(move, self.axis_limits, what)
        super().__init__(self.start, frame, phases)

    def path(self, t0: float = 0.0) -> tuple[_F64, float]:
        return _curve(self, t0, self.limits.accel)

    def ahead(self, t: float) -> _F64:
        """The rest of the curve, then braking from the end velocity."""
        if self._arrival is None:
            self._arrival = Brake(State(self.end, self.end_velocity), self.limits).path()[0]
        return np.vstack([self.path(t)[0], self._arrival[1:]])


class Braked:
    """A move flown until `t`, then braking to rest (`braking`, in the
    move's degrees of freedom), carried at most `reach` along them (a stop
    move's own profile stops at its end from any of its states)."""

    def __init__(self, move: _Timed, t: float, braking: Phases, reach: float = np.inf):
        self.move, self.t = move, t
        here = move._phases.at(np.array([t]))[0][0]
        rest = braking.at(braking.ends[-1:])[0][0]
        self._braking = Profile(move.origin + here @ move.basis, move.basis, braking)
        self.end = move.origin + np.minimum(here + rest, reach) @ move.basis

    @property
    def duration(self) -> float:
        return self.t + self._braking.duration

    def at(self, t: npt.ArrayLike) -> Samples:
        times = np.clip(np.asarray(t, dtype=np.float64).reshape(-1), 0.0, self.duration)
        flown = self.move.at(np.minimum(times, self.t))
        braking = self._braking.at(np.maximum(times - self.t, 0.0))
        late = (times > self.t)[:, None]
        return Samples(times, *(np.where(late, getattr(braking, k), getattr(flown, k))
                                for k in ("position", "velocity", "acceleration", "jerk")))

    def path(self, t0: float = 0.0) -> tuple[_F64, float]:
        if isinstance(self.move, StopMove):
            return np.stack([self.at([t0]).position[0], self.end]), 0.0
        return _curve(self, t0, self.move.limits.accel)

    def peaks(self) -> Peaks:
        return Peaks.of([self.move.peaks(until=self.t), self._braking.peaks()])


#: the largest distance (m) between a curve and the chords the judge and
#: the map check it by (`path`)
CHORD_ERROR = 0.005


def _curve(piece: Piece, t0: float, accel: float) -> tuple[_F64, float]:
    """`piece` from `t0` as chords within CHORD_ERROR of it: a curve whose
    acceleration is at most `accel` strays at most accel h^2 / 8 from the
    chord of a step of h seconds."""
    h = np.sqrt(8.0 * CHORD_ERROR / accel)
    n = max(int(np.ceil((piece.duration - t0) / h)), 1)
    return piece.at(np.linspace(t0, piece.duration, n + 1)).position, CHORD_ERROR


def _point(p: npt.ArrayLike, what: str) -> _F64:
    q = np.asarray(p, dtype=np.float64).reshape(3)
    if not np.isfinite(q).all():
        raise ValueError(f"{what} must be finite, got {q.tolist()}")
    return q


class Brake(_Timed):
    """From a moving `state` to rest at once, under the limits shared out
    along its velocity (in phase: on a straight line when the acceleration
    lies along the velocity, as at the end of a move)."""

    def __init__(self, state: State, limits: Limits, rate_hz: float = 0.0):
        self.start, self.limits, self.rate_hz = state.position, limits, rate_hz
        frame = frame_of(state.velocity, state.acceleration)
        v, a = frame @ state.velocity, frame @ state.acceleration
        self.axis_limits = (limits.speed * shares([v / limits.speed]), limits.accel * shares([a / limits.accel]),
                            limits.jerk * shares([]))
        super().__init__(self.start, frame, brake_phases(v, a, self.axis_limits))
        self.end = self.at([self.duration]).position[0]

    def path(self, t0: float = 0.0) -> tuple[_F64, float]:
        return _curve(self, t0, self.limits.accel)

    def ahead(self, t: float) -> _F64:
        return self.path(t)[0]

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
        return cls(piece.end, np.array(getattr(piece, "end_velocity", np.zeros(3)), dtype=np.float64))

    @property
    def moving(self) -> bool:
        return bool(np.any(self.velocity != 0.0) or np.any(self.acceleration != 0.0))


def stopping_distance(speed: float, limits: Limits) -> float:
    """How far a vehicle at `speed` and no acceleration goes braking to rest
    in a straight line under `limits` (time-optimal: the jerk limit alone
    below accel^2 / jerk, then the acceleration limit as well)."""
    A, J = limits.accel, limits.jerk
    if speed <= A * A / J:
        return float(speed * np.sqrt(speed / J))
    return speed * speed / (2 * A) + speed * A / (2 * J)


def stopping_speed(distance: float, limits: Limits) -> float:
    """The largest speed from which `stopping_distance` is at most `distance`."""
    A, J = limits.accel, limits.jerk
    if distance <= 0:
        return 0.0
    if distance <= A**3 / J**2:
        return float((distance * distance * J) ** (1 / 3))
    return float(-A * A / (2 * J) + np.sqrt(A**4 / (4 * J * J) + 2 * A * distance))
