"""Timed motion: how a multirotor with the vehicle's limits moves along a
plan, from the real Ruckig library (its community edition, through the
`ruckig` package).

A `stop` move flies rest-to-rest along one straight segment, time-optimal
under the speed, acceleration and jerk limits. It is one degree of freedom,
the distance along the segment, so the motion stays on the segment
exactly and the limits hold on the vehicle's speed, not per axis.

Ruckig's profile is kept as it computed it (seven phases of constant jerk
and the state at the start of each); sampling evaluates those phases for
all sample times at once instead of asking Ruckig one time at a time.
"""

from __future__ import annotations

from dataclasses import dataclass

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


class StopMove:
    """Rest to rest from `start` to `end` along the straight segment."""

    def __init__(self, start: npt.ArrayLike, end: npt.ArrayLike, limits: Limits):
        self.start = np.asarray(start, dtype=np.float64).reshape(3)
        self.end = np.asarray(end, dtype=np.float64).reshape(3)
        if not (np.isfinite(self.start).all() and np.isfinite(self.end).all()):
            raise ValueError(f"a move needs finite end points, got {self.start.tolist()} -> {self.end.tolist()}")
        self.length = float(np.linalg.norm(self.end - self.start))
        self.direction = (self.end - self.start) / self.length if self.length > 0 else np.zeros(3)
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


def _rest_to_rest(length: float, limits: Limits) -> _Phases:
    if length == 0.0:
        zero = np.zeros(1)
        return _Phases(zero, zero, zero, zero, zero, zero)
    move = ruckig.InputParameter(1)
    move.current_position, move.target_position = [0.0], [length]
    move.max_velocity, move.max_acceleration, move.max_jerk = [limits.speed], [limits.accel], [limits.jerk]
    trajectory = ruckig.Trajectory(1)
    result = ruckig.Ruckig(1).calculate(move, trajectory)
    if result != ruckig.Result.Working:
        raise RuntimeError(f"Ruckig found no move of {length:g} m under {limits}: {result}")
    profile = trajectory.profiles[0][0]
    ends = np.cumsum(profile.t)
    return _Phases(np.concatenate([[0.0], ends[:-1]]), ends, np.asarray(profile.j), np.asarray(profile.p[:-1]),
                   np.asarray(profile.v[:-1]), np.asarray(profile.a[:-1]))
