"""A lower bound on the time to fly a path: time-optimal motion along it,
from rest to rest, under the vehicle's speed and acceleration limits, by a
second method, TOPP-RA (the `toppra` package), not by Ruckig.

It is a bound, not a flight: the jerk limit is left out, and the limit on
the acceleration's size is widened to a polytope round its ball (128
faces, at most 3 % wider), so no motion that keeps the real limits along
the same path is quicker (to TOPP-RA's grid, finer towards the ends). The
speed's size is bounded exactly (along the path, the speed is the path's
rate of travel).

The path is the one flown, as the flight's own states give it: at each
sample, where it is, its direction of travel (the velocity's) and its
curvature (the acceleration across the velocity over the speed squared),
so the bound runs on the curve flown, not on an interpolant of its points
(a cubic spline through a flight's chords overshoots where a long chord
meets millimetre ones, and slowed the bound far below the flight). Where
the flight turned at rest (a `stop` move's corner, a reversal) no motion
along the path passes at speed: the bound stops there too, and is the sum
of its parts.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
import toppra
import toppra.algorithm
import toppra.constraint

from sarpath.motion.moves import Piece
from sarpath.motion.profile import Limits

_F64 = npt.NDArray[np.float64]

#: the spacing of TOPP-RA's grid along the path (m), and its most points (less
#: the finer steps towards either end)
GRID_STEP = 0.05
MOST_GRIDPOINTS = 4000
#: the flight's states are sampled at most this far apart along it (m)
SAMPLE_STEP = 0.01
#: below this speed (m/s) the vehicle is at rest; a turn there of more than TURN_AT_REST (rad) is a corner
#: no motion along the path passes at speed
AT_REST = 1e-6
TURN_AT_REST = 1e-3
#: the curvature (1/m) is capped here, near rest: a cap only lets the bound go faster
MOST_CURVATURE = 1e4

# toppra logs each solve at INFO
logging.getLogger("toppra").setLevel(logging.WARNING)

#: the outward normals of the polytope round the acceleration's ball: a
#: Fibonacci sphere of them, so the polytope widens the ball by at most WIDENING
_N = 128
_k = np.arange(_N) + 0.5
_z = 1 - 2 * _k / _N
_FACES = np.column_stack([np.sqrt(1 - _z**2) * np.cos(np.pi * (1 + 5**0.5) * _k),
                          np.sqrt(1 - _z**2) * np.sin(np.pi * (1 + 5**0.5) * _k), _z])
WIDENING = 1.03


class _Speed(toppra.constraint.LinearConstraint):  # type: ignore[misc]
    """|p'(s)| sdot <= the top speed, as TOPP-RA's bound on sdot^2."""

    def __init__(self, top: float):
        super().__init__()
        self.top = top

    def compute_constraint_params(self, path: toppra.interpolator.AbstractGeometricPath,
                                  gridpoints: _F64) -> tuple[None, None, None, None, None, None, _F64]:
        rate = np.linalg.norm(path(gridpoints, 1), axis=1)
        xbound = np.column_stack([np.zeros(len(gridpoints)), self.top**2 / np.maximum(rate, 1e-12) ** 2])
        return None, None, None, None, None, None, xbound


class Curve(toppra.interpolator.AbstractGeometricPath):  # type: ignore[misc]
    """A curve by its arc length: at the increasing arc lengths `s` (M,),
    where it is, its unit tangent and its curvature vector (M, 3); linear
    in between."""

    def __init__(self, s: _F64, position: _F64, tangent: _F64, curvature: _F64):
        super().__init__()
        self.s = np.asarray(s, dtype=np.float64)
        self._tables = tuple(np.asarray(t, dtype=np.float64).reshape(-1, 3) for t in (position, tangent, curvature))

    def __call__(self, path_positions: npt.ArrayLike, order: int = 0) -> _F64:
        if order not in (0, 1, 2):
            raise ValueError(f"a curve has derivatives of order 0 to 2, not {order}")
        table, at = self._tables[order], np.asarray(path_positions, dtype=np.float64)
        out = np.column_stack([np.interp(at.ravel(), self.s, table[:, i]) for i in range(3)])
        return out[0] if at.ndim == 0 else out

    @property
    def dof(self) -> int:
        return 3

    @property
    def path_interval(self) -> _F64:
        return np.array([self.s[0], self.s[-1]])

    @property
    def waypoints(self) -> tuple[_F64, _F64]:
        return self.s, self._tables[0]


def time_optimal_s(curve: Curve, limits: Limits, end_speed: float = 0.0) -> float:
    """The least time (s) along `curve` from rest to `end_speed` (m/s; at
    rest by default) under `limits`' speed and (widened) acceleration; 0
    for a curve of no length."""
    s0, length = float(curve.s[0]), float(curve.s[-1] - curve.s[0])
    if length <= 0.0:
        return 0.0
    accel = toppra.constraint.SecondOrderConstraint(
        lambda q, qd, qdd: qdd, lambda q: _FACES, lambda q: np.full(len(_FACES), limits.accel), dof=3)
    n = int(np.clip(length / GRID_STEP, 100, MOST_GRIDPOINTS))
    # finer towards the ends, where it starts and stops: a grid step longer than the way to
    # speed up would make the bound slower than the motion it bounds
    near = np.geomspace(1e-4, GRID_STEP, 24) * min(1.0, length / (4 * GRID_STEP))
    grid = s0 + np.unique(np.concatenate([np.linspace(0.0, length, n + 1), near, length - near]))
    solver = toppra.algorithm.TOPPRA([_Speed(limits.speed), accel], curve, gridpoints=grid,
                                     parametrizer="ParametrizeConstAccel")
    trajectory = solver.compute_trajectory(0.0, end_speed)
    if trajectory is None:
        raise RuntimeError(f"TOPP-RA found no motion along the {length:.1f} m path under {limits}")
    return float(trajectory.duration)


def flight_bound_s(moves: Sequence[Piece], limits: Limits) -> float:
    """The least time (s) any motion under `limits` takes along what
    `moves` flew, one after the other from rest: the sum over the parts
    between the turns it made at rest (`flown_curves`), each from rest, the
    last to the speed the flight ended at."""
    parts = flown_curves(moves, limits)
    end = moves[-1].at([moves[-1].duration]) if moves else None
    # to the rounding, a flight's speed may pass the limit TOPP-RA holds at the end
    end_speed = min(float(np.linalg.norm(end.velocity[0])), limits.speed) if end is not None else 0.0
    return sum(time_optimal_s(part, limits, end_speed if i == len(parts) - 1 else 0.0)
               for i, part in enumerate(parts))


def flown_curves(moves: Sequence[Piece], limits: Limits) -> list[Curve]:
    """What `moves` flew, as curves from the flight's own states (sampled
    at most `SAMPLE_STEP` apart), cut where the vehicle turned at rest by
    more than `TURN_AT_REST` or turned back."""
    samples = [piece.at(np.linspace(0.0, piece.duration, 2 + int(piece.duration * limits.speed / SAMPLE_STEP)))
               for piece in moves]
    if not samples:
        return []
    p, v, a = (np.vstack([getattr(x, k) for x in samples]) for k in ("position", "velocity", "acceleration"))
    speed = np.linalg.norm(v, axis=1)
    moving = np.flatnonzero(speed > AT_REST)
    if len(moving) < 2:
        return []
    u = v[moving] / speed[moving, None]
    across = a[moving] - np.sum(a[moving] * u, axis=1, keepdims=True) * u
    k = across / speed[moving, None] ** 2
    k *= np.minimum(1.0, MOST_CURVATURE / np.maximum(np.linalg.norm(k, axis=1), 1e-300))[:, None]
    # a gap in the moving samples is a rest, and the direction on either side says whether it turned
    # there; a reversal between two samples passed through rest unsampled
    turn = np.sum(u[:-1] * u[1:], axis=1)
    turned = np.flatnonzero(((np.diff(moving) > 1) & (turn < np.cos(TURN_AT_REST))) | (turn < 0.0))
    curves = []
    for lo, hi in zip(np.concatenate([[0], turned + 1]), np.concatenate([turned + 1, [len(moving)]])):
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p[moving[lo:hi]], axis=0), axis=1))])
        keep = np.concatenate([[True], np.diff(s) > 1e-12])
        if keep.sum() >= 2:
            curves.append(Curve(s[keep], p[moving[lo:hi]][keep], u[lo:hi][keep], k[lo:hi][keep]))
    return curves
