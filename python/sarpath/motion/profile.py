"""Ruckig's profiles as sarpath keeps them: the limits, the sampled
states and peaks, a profile of one to three degrees of freedom as
stretches of constant jerk placed in space, and the shares of a limit per
axis that keep a vector within it.

Ruckig's profile is kept as it computed it (phases of constant jerk and
the state at the start of each); sampling evaluates those phases for all
sample times at once instead of asking Ruckig one time at a time.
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


class Profile:
    """A Ruckig profile placed in space: `origin` plus its degrees of
    freedom along the orthonormal rows of `basis` (one row: a distance
    along a segment; three: x, y, z)."""

    def __init__(self, origin: _F64, basis: _F64, phases: Phases):
        self.origin, self.basis, self._phases = origin, basis, phases

    @property
    def duration(self) -> float:
        return float(self._phases.ends[-1])

    def at(self, t: npt.ArrayLike) -> Samples:
        """The state at times `t` (s; clamped to the profile)."""
        times = np.clip(np.asarray(t, dtype=np.float64).reshape(-1), 0.0, self.duration)
        p, v, a, j = self._phases.at(times)
        b = self.basis
        return Samples(times, self.origin + p @ b, v @ b, a @ b, j @ b)

    def peaks(self, until: float = np.inf) -> Peaks:
        # the basis is orthonormal: sizes in it are sizes in space
        return self._phases.peaks(until)


#: the least share of a limit an axis gets (its square, of one)
FLOOR = 0.01


#: how `shares` gives out what is left: to the frame's first axis, or alike
FIRST, EVEN = np.array([1.0, 0.0, 0.0]), np.full(3, 1 / 3)


def shares(fit: list[_F64], rest: _F64 = FIRST) -> _F64:
    """Per axis of a frame, shares w of a limit with sum(w^2) = 1, so that
    per-axis limits of w times the limit keep the vector within it: each
    large enough for the states `fit` (as fractions of the limit, together
    fitting) and a floor, what is left given out in the proportions `rest`."""
    # a hair over the states' own sizes: Ruckig refuses a state a rounding beyond a limit
    need = np.maximum(np.max(np.square(fit), axis=0) * (1 + 1e-9) if fit else np.zeros(3), FLOOR)
    left = 1.0 - need.sum()
    if left < -1e-12:
        raise ValueError(f"the states {[f.round(6).tolist() for f in fit]} do not fit one limit together")
    out: _F64 = np.sqrt(need + max(left, 0.0) * rest)
    return out


def frame_of(first: _F64, towards: _F64) -> _F64:
    """Orthonormal rows: along `first` (x where it is zero), then towards
    `towards`'s part across it (any direction across where it has none)."""
    n = float(np.linalg.norm(first))
    e1 = first / n if n > 0 else np.array([1.0, 0.0, 0.0])
    across = towards - (towards @ e1) * e1
    if np.linalg.norm(across) <= 1e-9 * max(float(np.linalg.norm(towards)), 1.0):
        across = np.eye(3)[int(np.argmin(np.abs(e1)))]
        across = across - (across @ e1) * e1
    e2 = across / np.linalg.norm(across)
    return np.stack([e1, e2, np.cross(e1, e2)])


@dataclass(frozen=True)
class Phases:
    """A Ruckig profile of d degrees of freedom as stretches in which every
    one has constant jerk: when each starts and ends, (m,), and the jerk and
    the state at its start, (m, d)."""

    starts: _F64
    ends: _F64
    jerk: _F64
    p: _F64
    v: _F64
    a: _F64

    def at(self, t: _F64) -> tuple[_F64, _F64, _F64, _F64]:
        """Position, velocity, acceleration and jerk at times `t`, (N, d) each."""
        k = np.minimum(np.searchsorted(self.ends, t, side="right"), len(self.ends) - 1)
        dt = (t - self.starts[k])[:, None]
        j, a0, v0, p0 = self.jerk[k], self.a[k], self.v[k], self.p[k]
        a = a0 + j * dt
        v = v0 + a0 * dt + j * dt**2 / 2
        p = p0 + v0 * dt + a0 * dt**2 / 2 + j * dt**3 / 6
        return p, v, a, j

    def peaks(self, until: float = np.inf) -> Peaks:
        """Exact: the acceleration is linear in each stretch, so its largest
        size is at a stretch's ends; the speed's square is a quartic, largest
        at an end or where its slope, v . a, a cubic, is zero inside."""
        span = np.clip(np.minimum(self.ends, until) - self.starts, 0.0, None)
        live = span > 0
        if not live.any():
            return Peaks(float(np.linalg.norm(self.v[0])), float(np.linalg.norm(self.a[0])), 0.0)
        T, j, a0, v0 = span[live], self.jerk[live], self.a[live], self.v[live]
        a1 = a0 + j * T[:, None]
        v1 = v0 + a0 * T[:, None] + j * T[:, None] ** 2 / 2
        tz = _cubic_roots(np.stack([(j * j).sum(1) / 2, 1.5 * (a0 * j).sum(1), (v0 * j).sum(1) + (a0 * a0).sum(1),
                                    (v0 * a0).sum(1)], axis=1))
        inside = (tz > 0) & (tz < T[:, None])
        tz = np.where(inside, tz, 0.0)[..., None]
        vz = v0[:, None] + a0[:, None] * tz + j[:, None] * tz**2 / 2
        speeds = np.concatenate([np.linalg.norm(v0, axis=1), np.linalg.norm(v1, axis=1),
                                 np.linalg.norm(vz, axis=2).ravel()])
        return Peaks(float(speeds.max()), float(np.linalg.norm(np.concatenate([a0, a1]), axis=1).max()),
                     float(np.linalg.norm(j, axis=1).max()))


def _cubic_roots(c: _F64) -> _F64:
    """The real roots of c0 x^3 + c1 x^2 + c2 x + c3, (m, 4) rows, as (m, 3)
    (NaN where fewer): a companion matrix's eigenvalues where c0 is not
    zero, else the quadratic's or the line's."""
    out = np.full((len(c), 3), np.nan)
    scale = np.abs(c).max(axis=1)
    cubic = np.abs(c[:, 0]) > 1e-12 * np.maximum(scale, 1e-300)
    if cubic.any():
        m = c[cubic, 1:] / c[cubic, :1]
        companion = np.zeros((len(m), 3, 3))
        companion[:, 0, :] = -m
        companion[:, 1, 0] = companion[:, 2, 1] = 1.0
        roots = np.linalg.eigvals(companion)
        out[cubic] = np.where(np.abs(roots.imag) <= 1e-9 * np.maximum(np.abs(roots.real), 1.0), roots.real, np.nan)
    rest = ~cubic
    b, cc, d = c[rest, 1], c[rest, 2], c[rest, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(cc * cc - 4 * b * d)
        quad = np.abs(b) > 0
        out[rest, 0] = np.where(quad, (-cc + disc) / (2 * b), -d / cc)
        out[rest, 1] = np.where(quad, (-cc - disc) / (2 * b), np.nan)
    return out


#: per-axis limits: speed, acceleration and jerk, one value per degree of freedom
AxisLimits = tuple[npt.ArrayLike, npt.ArrayLike, npt.ArrayLike]


def rest_to_rest(length: float, limits: Limits) -> Phases:
    if length == 0.0:
        zero = np.zeros((1, 1))
        return Phases(np.zeros(1), np.zeros(1), zero, zero, zero, zero)
    move = ruckig.InputParameter(1)
    move.current_position, move.target_position = [0.0], [length]
    return solved(move, ([limits.speed], [limits.accel], [limits.jerk]), f"a move of {length:g} m")


def brake_phases(v: _F64, a: _F64, limits: AxisLimits) -> Phases:
    """From velocity `v` and acceleration `a` to rest, the distance left
    free (position 0 at the start): in phase, so on a straight line, where
    the state allows it."""
    move = ruckig.InputParameter(len(v))
    move.control_interface = ruckig.ControlInterface.Velocity
    move.synchronization = ruckig.Synchronization.Phase
    move.current_position, move.current_velocity, move.current_acceleration = [0.0] * len(v), v, a
    move.target_velocity, move.target_acceleration = [0.0] * len(v), [0.0] * len(v)
    return solved(move, limits, f"braking from {np.round(v, 3).tolist()} m/s")


def solved(move: ruckig.InputParameter, limits: AxisLimits, what: str) -> Phases:
    move.max_velocity, move.max_acceleration, move.max_jerk = (np.asarray(x, dtype=np.float64).tolist() for x in limits)
    dofs = move.degrees_of_freedom
    trajectory = ruckig.Trajectory(dofs)
    try:
        result = ruckig.Ruckig(dofs).calculate(move, trajectory)
    except ruckig.RuckigError as e:
        raise RuntimeError(f"Ruckig refused {what} under {limits}: {str(e).strip().splitlines()[0]}") from e
    if result != ruckig.Result.Working:
        raise RuntimeError(f"Ruckig found no motion for {what} under {limits}: {result}")
    # each axis's stretches of constant jerk (a state a hair beyond the
    # limits, a sampled state's rounding, gets Ruckig's braking pre-phases
    # first), then all of them cut where any one's phase changes
    axes = [Phases(*_stretches(profile)) for profile in trajectory.profiles[0]]
    ends = np.unique(np.concatenate([x.ends for x in axes]))
    starts = np.concatenate([[0.0], ends[:-1]])
    states = [x.at(starts) for x in axes]
    p, v, a, j = (np.concatenate([s[i] for s in states], axis=1) for i in range(4))
    return Phases(starts, ends, j, p, v, a)


def _stretches(profile: ruckig.Profile) -> tuple[_F64, ...]:
    brake = profile.brake
    t = np.concatenate([brake.t, profile.t])
    ends = np.cumsum(t)
    def column(x: npt.ArrayLike) -> _F64:
        return np.asarray(x, dtype=np.float64)[:, None]

    return (np.concatenate([[0.0], ends[:-1]]), ends, column(np.concatenate([brake.j, profile.j])),
            column(np.concatenate([brake.p, profile.p[:-1]])), column(np.concatenate([brake.v, profile.v[:-1]])),
            column(np.concatenate([brake.a, profile.a[:-1]])))
