"""Simulated sensors of the thesis' first layer (sec. 2 of the spec): the
laser scanner on the airframe and the vehicle's pose estimate.

* :class:`Scanner`: casts scans against a scene's TRUE obstacles (the core's
  BVH ray caster, multi-threaded, GIL released) and returns them as a mapper
  sees them: points in the world frame computed from the (possibly noisy)
  ESTIMATED pose. Its parameters are the scene file's ``sensor`` entry
  (:mod:`sarpath.scenario.sensors`).

Frames and angles: roll/pitch/yaw in degrees, ``R = Rz(yaw) Ry(pitch)
Rx(roll)`` (as :func:`sarpath.scenario.rpy_to_matrix`). In the laser frame
a beam at azimuth ``a`` and elevation ``e`` points along ``(cos e cos a,
cos e sin a, sin e)``; azimuths are centred on the laser x axis. The default
mount looks along the body x axis with the beams in the body x-y plane;
``mount: {rpy: [90, 0, 0]}`` makes a Hokuyo scan the vertical x-z plane.

Beams are ordered channel-major: ``points.reshape(channels, beams, 3)``.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from sarpath import _core
from sarpath.scenario import Scene
from sarpath.scenario.fields import fmt as _fmt, is_number as _is_number
from sarpath.scenario.sensors import SensorParams, SensorSpec, sensor_params
from sarpath.sim import GroundTruth, core_obstacles, scene_geometry

__all__ = ["Pose", "Scan", "Scanner", "make_sensor", "ray_scene"]


def make_sensor(spec: SensorSpec | SensorParams | dict | str) -> _core.Sensor:
    """The core sensor for a spec (a :class:`SensorSpec`, a parameter model,
    or the raw mapping of a scene file)."""
    p = sensor_params(spec)
    return _core.Sensor(p.type, p.model_dump_json(exclude={"type"}))


def ray_scene(world: Any) -> _core.RayScene:
    """A ray-casting scene from a :class:`sarpath._core.RayScene` (returned
    as is), the core ``Obstacles``, a :class:`sarpath.sim.GroundTruth` or a
    :class:`sarpath.scenario.Scene` (its true obstacles, OctoMap boxes
    included)."""
    if isinstance(world, _core.RayScene):
        return world
    if isinstance(world, _core.Obstacles):
        return _core.RayScene(world)
    if isinstance(world, GroundTruth):
        return _core.RayScene(world.obstacles)
    if isinstance(world, Scene):
        return _core.RayScene(core_obstacles(scene_geometry(world)))
    raise TypeError(
        f"expected the true obstacles (sarpath._core.Obstacles, RayScene, GroundTruth or Scene), "
        f"got {type(world).__name__}"
    )


# --------------------------------------------------------------------------
# scans
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Pose:
    """A vehicle pose: position (m) and roll, pitch, yaw (degrees)."""

    position: np.ndarray
    rpy_deg: np.ndarray

    @property
    def yaw_deg(self) -> float:
        return float(self.rpy_deg[2])


def _from_core(name: str) -> cached_property[Any]:
    """A :class:`Scan` attribute read from its core scan once."""
    def read(scan: "Scan") -> Any:
        return getattr(scan.core, name)

    return cached_property(read)


class Scan:
    """One sweep, in the world frame as a mapper computes it from
    ``est_pose``. It stays in the core (``core``, a :class:`sarpath._core.Scan`:
    the map inserts it from there); its arrays are read from it on first use.

    ``points[i]`` is the hit point of beam ``i`` when ``hit[i]``; for a
    no-return beam (nothing within ``max_range``) it is the end point at
    ``max_range``, which still clears free space; for an invalid beam
    (``valid[i]`` false: blocked closer than the sensor's minimum range) it
    is ``origin`` and says nothing. ``ranges`` are the measured ranges
    (noisy for hits, ``max_range`` for no-return, 0 for invalid beams).
    ``shape`` is (channels, beams per channel): ``points.reshape(*shape, 3)``.
    """

    def __init__(self, core: _core.Scan, true_pose: Pose, shape: tuple[int, int]):
        self.core = core
        self.true_pose = true_pose
        self.shape = shape
        self.max_range = float(core.max_range)

    # the arrays, read from the core on first use
    origin = _from_core("origin")
    true_origin = _from_core("true_origin")
    points = _from_core("points")
    hit = _from_core("hit")
    valid = _from_core("valid")
    ranges = _from_core("ranges")

    @cached_property
    def est_pose(self) -> Pose:
        return Pose(self.core.est_position, self.core.est_rpy)

    @property
    def hit_points(self) -> np.ndarray:
        """(H, 3) world points of the beams that hit."""
        return self.points[self.hit]

    @property
    def free_endpoints(self) -> np.ndarray:
        """(F, 3) end points of the no-return beams (free up to max range)."""
        return self.points[self.valid & ~self.hit]


def _vec(v: Any, what: str) -> list[float]:
    a = np.asarray(v, dtype=np.float64).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be 3 finite numbers, got {_fmt(v)}")
    return a.tolist()


class Scanner:
    """Scans a scene's true obstacles with one sensor.

    ``Scanner(world, spec, seed)``: ``world`` the true obstacles (see
    :func:`ray_scene`), ``spec`` a :class:`SensorSpec`, parameter model, or
    raw mapping (``{"type": "hokuyo", ...}``), ``seed`` the seed of the
    noise. Scan ``k`` of a scanner draws its noise from ChaCha8 stream ``k``
    of the seed, so a run is reproducible and two scanners with the same
    seed produce the same sequence of scans. Scan ``k`` is taken at time
    ``k / rate_hz`` (the angle of a spinning mount). ``threads``: None = all cores,
    1 = the calling thread only.
    """

    def __init__(self, world: Any, spec: Any = None, seed: int = 0, *, threads: int | None = None):
        self.params: SensorParams = sensor_params(spec if spec is not None else "hokuyo")
        self.sensor = make_sensor(self.params)
        self.scene = ray_scene(world)
        if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, numbers.Integral) or not 0 <= seed < 2**64:
            raise ValueError(f"seed must be a whole number in [0, 2**64), got {_fmt(seed)}")
        if threads is not None and (not isinstance(threads, numbers.Integral) or threads < 1):
            raise ValueError(f"threads must be None or at least 1, got {_fmt(threads)}")
        self.seed = int(seed)
        self.threads = threads
        self.scans_taken = 0

    @property
    def rate_hz(self) -> float:
        return self.params.rate_hz

    @property
    def period_s(self) -> float:
        return 1.0 / self.params.rate_hz

    @property
    def max_range(self) -> float:
        return self.params.max_range

    @property
    def min_range(self) -> float:
        return self.params.min_range

    @property
    def beam_count(self) -> int:
        return self.params.beam_count

    @property
    def shape(self) -> tuple[int, int]:
        return self.params.shape

    def directions(self) -> np.ndarray:
        """(N, 3) unit beam directions in the laser frame."""
        return self.sensor.directions()

    def scan(self, position: Any, yaw_deg: float = 0.0, *, rpy_deg: Any = None) -> Scan:
        """One sweep from the true pose: ``position`` and heading
        ``yaw_deg`` (a hovering multirotor), or a full ``rpy_deg``."""
        pos = _vec(position, "position")
        if rpy_deg is None:
            if not _is_number(yaw_deg) or not math.isfinite(float(yaw_deg)):
                raise ValueError(f"yaw_deg must be a finite number, got {_fmt(yaw_deg)}")
            rpy = [0.0, 0.0, float(yaw_deg)]
        else:
            rpy = _vec(rpy_deg, "rpy_deg")
        d = self.sensor.scan(self.scene, pos, rpy, seed=self.seed, stream=self.scans_taken, threads=self.threads,
                             time_s=self.scans_taken * self.period_s)
        self.scans_taken += 1
        return Scan(d, Pose(np.asarray(pos), np.asarray(rpy)), self.shape)

