"""A lower bound on the time to fly a path: time-optimal motion along it,
from rest to rest, under the vehicle's speed and acceleration limits, by a
second method, TOPP-RA (the `toppra` package), not by Ruckig.

It is a bound, not a flight: the jerk limit is left out, and the limit on
the acceleration's size is widened to a polytope round its ball (128
faces, at most 3 % wider), so no motion that keeps the real limits along
the same path is quicker (to TOPP-RA's grid, finer towards the ends). The
speed's size is bounded exactly (along the path, the speed is the path's
rate of travel). The path is the flown one, as the cubic spline through
its points by their distance along it.
"""

from __future__ import annotations

import logging

import numpy as np
import numpy.typing as npt
import toppra
import toppra.algorithm
import toppra.constraint

from sarpath.motion.profile import Limits

_F64 = npt.NDArray[np.float64]

#: the spacing of TOPP-RA's grid along the path (m), and its most points (less
#: the finer steps towards either end)
GRID_STEP = 0.05
MOST_GRIDPOINTS = 4000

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


def time_optimal_s(points: npt.ArrayLike, limits: Limits) -> float:
    """The least time (s) from rest to rest along the path through `points`
    (N, 3) under `limits`' speed and (widened) acceleration; 0 for a path
    of no length."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    keep = np.concatenate([[True], steps > 1e-9])
    p = p[keep]
    if len(p) < 2:
        return 0.0
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    path = toppra.SplineInterpolator(s, p)
    accel = toppra.constraint.SecondOrderConstraint(
        lambda q, qd, qdd: qdd, lambda q: _FACES, lambda q: np.full(len(_FACES), limits.accel), dof=3)
    n = int(np.clip(s[-1] / GRID_STEP, 100, MOST_GRIDPOINTS))
    # finer towards the ends, where it starts and stops: a grid step longer than the way to
    # speed up would make the bound slower than the motion it bounds
    near = np.geomspace(1e-4, GRID_STEP, 24) * min(1.0, s[-1] / (4 * GRID_STEP))
    grid = np.unique(np.concatenate([np.linspace(0.0, s[-1], n + 1), near, s[-1] - near]))
    solver = toppra.algorithm.TOPPRA([_Speed(limits.speed), accel], path, gridpoints=grid,
                                     parametrizer="ParametrizeConstAccel")
    trajectory = solver.compute_trajectory(0.0, 0.0)
    if trajectory is None:
        raise RuntimeError(f"TOPP-RA found no motion along the {s[-1]:.1f} m path under {limits}")
    return float(trajectory.duration)
