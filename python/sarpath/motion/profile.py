"""What sarpath keeps of a timed motion: the limits, the sampled states and
the peaks. The motions themselves are Ruckig's, solved and sampled in the
core (`sarpath._core.TimedMove`, crates/sarpath-core/src/motion/)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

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

    def values(self) -> tuple[float, float, float]:
        """(speed, accel, jerk), as the core takes them."""
        return (float(self.speed), float(self.accel), float(self.jerk))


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


def times(t: npt.ArrayLike) -> _F64:
    """Times as the core takes them: a flat float64 array."""
    return np.ascontiguousarray(np.asarray(t, dtype=np.float64).reshape(-1))
