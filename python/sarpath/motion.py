"""Timed motion: how the vehicle moves along a segment of the plan, and
when it scans on the way (`loop.motion`).

- `linear` (the thesis' ideal): the cruise speed from the first instant,
  a scan every `speed / rate` metres, stopping dead where it must.
- `stop`: rest to rest along the segment, time-optimal under the speed,
  acceleration and jerk limits, from the real Ruckig library (its
  community edition, through the `ruckig` package); a scan every sensor
  period, and stopping short is braking under the same limits. It is one
  degree of freedom, the distance along the segment, so the motion stays
  on the segment exactly and the limits hold on the vehicle's speed, not
  per axis.

Ruckig's profile is kept as it computed it (seven phases of constant jerk
and the state at the start of each); sampling evaluates those phases for
all sample times at once instead of asking Ruckig one time at a time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np
import numpy.typing as npt
import ruckig

from sarpath.scenario.schema import Vehicle

_F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Limits:
    """What the vehicle can do: top speed (m/s), acceleration (m/s^2), jerk
    (m/s^3)."""

    speed: float
    accel: float
    jerk: float

    @classmethod
    def cruise(cls, vehicle: Vehicle) -> "Limits":
        """The limits a move to a waypoint flies under: the cruise speed."""
        return cls(vehicle.speed, vehicle.max_accel, vehicle.max_jerk)


@dataclass(frozen=True)
class Samples:
    """A motion sampled in time: (N,) times (s) and (N, 3) position,
    velocity, acceleration and jerk."""

    t: _F64
    position: _F64
    velocity: _F64
    acceleration: _F64
    jerk: _F64


@dataclass(frozen=True)
class Peaks:
    """The largest speed (m/s), acceleration (m/s^2) and jerk (m/s^3) of a
    motion; None where it is unbounded (the ideal's instant starts and turns)."""

    speed: float
    accel: float | None
    jerk: float | None

    @staticmethod
    def of(parts: list[Peaks]) -> Peaks:
        def most(values: list[float | None]) -> float | None:
            return None if any(v is None for v in values) else max([0.0, *(v for v in values if v is not None)])

        return Peaks(max([0.0, *(p.speed for p in parts)]), most([p.accel for p in parts]),
                     most([p.jerk for p in parts]))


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


class Move(Piece, Protocol):
    """One move of the loop, from the vehicle to `P(2)`."""

    start: _F64

    def scans(self) -> _F64:
        """Where the vehicle scans on the way, (N, 3), the start left out."""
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

    def stopped(self, k: int) -> LinearMove:
        """Stopping dead at the scan."""
        return LinearMove(self.start, self.scans()[k - 1] if k else self.start, self.speed, self.rate_hz)


class StopMove:
    """Rest to rest from `start` to `end` along the straight segment,
    scanning every 1 / `rate_hz` s on the way (no scans at 0)."""

    def __init__(self, start: npt.ArrayLike, end: npt.ArrayLike, limits: Limits, rate_hz: float = 0.0):
        self.start = np.asarray(start, dtype=np.float64).reshape(3)
        self.end = np.asarray(end, dtype=np.float64).reshape(3)
        if not (np.isfinite(self.start).all() and np.isfinite(self.end).all()):
            raise ValueError(f"a move needs finite end points, got {self.start.tolist()} -> {self.end.tolist()}")
        self.length = float(np.linalg.norm(self.end - self.start))
        self.direction = (self.end - self.start) / self.length if self.length > 0 else np.zeros(3)
        self.limits, self.rate_hz = limits, rate_hz
        self._phases = _rest_to_rest(self.length, limits)

    @property
    def duration(self) -> float:
        return float(self._phases.ends[-1])

    def at(self, t: npt.ArrayLike) -> Samples:
        """The state at times `t` (s; clamped to the move)."""
        times = np.clip(np.asarray(t, dtype=np.float64).reshape(-1), 0.0, self.duration)
        s, v, a, j = self._phases.at(times)
        d = self.direction
        return Samples(times, self.start + s[:, None] * d, v[:, None] * d, a[:, None] * d, j[:, None] * d)

    def sampled(self, rate_hz: float) -> Samples:
        """Samples every 1 / `rate_hz` s, the end of the move included."""
        n = int(np.ceil(self.duration * rate_hz - 1e-9))
        return self.at(np.append(np.arange(n) / rate_hz, self.duration))

    def scans(self) -> _F64:
        if self.rate_hz == 0.0:
            return np.empty((0, 3))
        return self.at(np.arange(1, int(self.duration * self.rate_hz) + 1) / self.rate_hz).position

    def peaks(self) -> Peaks:
        return self._phases.peaks()

    def stopped(self, k: int) -> Braked:
        """Braking from the state of the `k`-th scan to rest, under the same
        limits (Ruckig's velocity interface)."""
        return Braked(self, k / self.rate_hz if k else 0.0)


class Braked:
    """A `StopMove` flown until `t`, then braking to rest under its limits."""

    def __init__(self, move: StopMove, t: float):
        self.move, self.t = move, t
        s, v, a, _ = move._phases.at(np.array([t]))
        self.s0 = float(s[0])
        self._braking = _brake(float(v[0]), float(a[0]), move.limits)
        along = self.s0 + float(self._braking.at(self._braking.ends[-1:])[0][0])
        # never past the move's end: its own profile stops there from any of its states
        self.end = move.start + min(along, move.length) * move.direction

    @property
    def duration(self) -> float:
        return self.t + float(self._braking.ends[-1])

    def at(self, t: npt.ArrayLike) -> Samples:
        times = np.clip(np.asarray(t, dtype=np.float64).reshape(-1), 0.0, self.duration)
        flown = self.move.at(np.minimum(times, self.t))
        s, v, a, j = self._braking.at(np.maximum(times - self.t, 0.0))
        late, d = (times > self.t)[:, None], self.move.direction
        return Samples(times, np.where(late, self.move.start + (self.s0 + s)[:, None] * d, flown.position),
                       np.where(late, v[:, None] * d, flown.velocity), np.where(late, a[:, None] * d, flown.acceleration),
                       np.where(late, j[:, None] * d, flown.jerk))

    def peaks(self) -> Peaks:
        return Peaks.of([self.move._phases.peaks(until=self.t), self._braking.peaks()])


def moves(motion: str, vehicle: Vehicle, rate_hz: float) -> Callable[[_F64, _F64], Move]:
    """The loop's moves under `motion` (`linear` or `stop`), for a vehicle
    scanning at `rate_hz`."""
    if motion == "linear":
        return lambda a, b: LinearMove(a, b, vehicle.speed, rate_hz)
    if motion == "stop":
        limits = Limits.cruise(vehicle)
        return lambda a, b: StopMove(a, b, limits, rate_hz)
    raise ValueError(f"loop.motion must be linear or stop, got {motion!r}")


@dataclass(frozen=True)
class _Phases:
    """One degree of freedom of a Ruckig profile: when each phase of
    constant jerk starts and ends, its jerk, and the state at its start."""

    starts: _F64
    ends: _F64
    jerk: _F64
    p: _F64
    v: _F64
    a: _F64

    def at(self, t: _F64) -> tuple[_F64, _F64, _F64, _F64]:
        k = np.minimum(np.searchsorted(self.ends, t, side="right"), len(self.jerk) - 1)
        dt = t - self.starts[k]
        j, a0, v0, p0 = self.jerk[k], self.a[k], self.v[k], self.p[k]
        a = a0 + j * dt
        v = v0 + a0 * dt + j * dt**2 / 2
        p = p0 + v0 * dt + a0 * dt**2 / 2 + j * dt**3 / 6
        return p, v, a, j

    def peaks(self, until: float = np.inf) -> Peaks:
        """Exact: acceleration is linear in each phase, so its largest size
        is at a phase's ends; speed is quadratic, so at an end or where the
        acceleration crosses zero inside."""
        span = np.clip(np.minimum(self.ends, until) - self.starts, 0.0, None)
        live = span > 0
        if not live.any():
            return Peaks(float(abs(self.v[0])), float(abs(self.a[0])), 0.0)
        T, j, a0, v0 = span[live], self.jerk[live], self.a[live], self.v[live]
        a1 = a0 + j * T
        v1 = v0 + a0 * T + j * T**2 / 2
        with np.errstate(divide="ignore", invalid="ignore"):
            tz = np.where(j != 0, -a0 / j, -1.0)
        inside = (tz > 0) & (tz < T)
        vz = np.where(inside, v0 + a0 * tz + j * tz**2 / 2, 0.0)
        return Peaks(float(np.abs(np.concatenate([v0, v1, vz])).max()), float(np.abs(np.concatenate([a0, a1])).max()),
                     float(np.abs(j).max()))


def _rest_to_rest(length: float, limits: Limits) -> _Phases:
    if length == 0.0:
        zero = np.zeros(1)
        return _Phases(zero, zero, zero, zero, zero, zero)
    move = ruckig.InputParameter(1)
    move.current_position, move.target_position = [0.0], [length]
    return _solved(move, limits, f"a move of {length:g} m")


def _brake(v: float, a: float, limits: Limits) -> _Phases:
    """From speed `v` and acceleration `a` along the segment to rest, the
    distance left free (position 0 at the start)."""
    move = ruckig.InputParameter(1)
    move.control_interface = ruckig.ControlInterface.Velocity
    move.current_position, move.current_velocity, move.current_acceleration = [0.0], [v], [a]
    move.target_velocity, move.target_acceleration = [0.0], [0.0]
    return _solved(move, limits, f"braking from {v:g} m/s")


def _solved(move: ruckig.InputParameter, limits: Limits, what: str) -> _Phases:
    move.max_velocity, move.max_acceleration, move.max_jerk = [limits.speed], [limits.accel], [limits.jerk]
    trajectory = ruckig.Trajectory(1)
    result = ruckig.Ruckig(1).calculate(move, trajectory)
    if result != ruckig.Result.Working:
        raise RuntimeError(f"Ruckig found no motion for {what} under {limits}: {result}")
    profile = trajectory.profiles[0][0]
    # a state a hair beyond the limits (a sampled state's rounding) gets Ruckig's braking pre-phases first
    brake = profile.brake
    t = np.concatenate([brake.t, profile.t])
    ends = np.cumsum(t)
    return _Phases(np.concatenate([[0.0], ends[:-1]]), ends, np.concatenate([brake.j, profile.j]),
                   np.concatenate([brake.p, profile.p[:-1]]), np.concatenate([brake.v, profile.v[:-1]]),
                   np.concatenate([brake.a, profile.a[:-1]]))
