"""A flight as a Rerun recording (`.rrd`), for Rerun's viewer: the scene,
the map as it grows, the scans, each plan with its roadmap and `P(2)`, the
vehicle on a timeline of simulated time, and what went wrong when.

It reads a flight's :class:`~sarpath.recorder.FlightRecord` (``fly(...,
record=True)``), never the loop. The recording is written with the
`rerun-sdk` that pyproject.toml pins (0.41.0): an `.rrd` opens in the viewer
of the same version or the next one.

Entities, all under ``world`` (z up, metres) but the plots and the log:
``world/scene`` (boxes, meshes, an OctoMap's voxels; start, goal, the flight
volume), ``world/map/<brick>`` (the occupied cells of the map built in
flight, by bricks of 16 cells a side, each logged again when a change
touches it), ``world/scan`` (each scan's returns), ``world/plan`` and
``world/waypoint`` (each iteration's plan and `P(2)`), ``world/roadmap``,
``world/vehicle`` (its sphere and heading), ``world/flown`` (the whole
timed trajectory), ``plots/speed``, ``plots/distance_to_goal``, ``events``.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from sarpath.recorder import BRICK_BITS, FlightRecord, Step, unpack_cells

if TYPE_CHECKING:
    import rerun as rr

    from sarpath.flight import FlightResult
    from sarpath.scenario import Scene

_F64 = npt.NDArray[np.float64]

#: the simulated-time timeline of every recording
TIMELINE = "sim_time"
#: changes are gathered over this much simulated time (s) before a brick is logged again
MAP_PERIOD_S = 0.25
#: obstacles are drawn translucent, so the map and the flight inside them show
OBSTACLE_RGBA = (160, 160, 170, 90)


def write_rrd(result: FlightResult, scene: Scene, path: str | Path) -> Path:
    """Write `result`'s flight (flown with ``record=True``) over `scene` as
    a Rerun recording at `path`."""
    import rerun as rr

    if result.record is None:
        raise ValueError("the flight kept no record: fly it with record=True (sarpath run --rerun FILE)")
    path = Path(path)
    rec = rr.RecordingStream("sarpath", recording_id=f"{result.scene}-{result.planner}-{result.seed}")
    rec.save(path, default_blueprint=_layout())
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    _scene(rec, scene)
    record = result.record
    _vehicle(rec, record, scene)
    _scans(rec, record)
    _map(rec, record)
    for step in record.steps:
        _step(rec, step)
    _ending(rec, result, record)
    rec.flush()
    rec.disconnect()
    return path


def _layout() -> rr.blueprint.Blueprint:
    """The viewer's layout: the flight in 3D, beside it speed, distance to
    the goal and the events."""
    import rerun.blueprint as rrb

    return rrb.Blueprint(rrb.Horizontal(
        rrb.Spatial3DView(origin="world", name="flight"),
        rrb.Vertical(rrb.TimeSeriesView(origin="plots/speed", name="speed (m/s)"),
                     rrb.TimeSeriesView(origin="plots/distance_to_goal", name="distance to the goal (m)"),
                     rrb.TextLogView(origin="events", name="events")),
        column_shares=[3, 1]), collapse_panels=True)


def _scene(rec: rr.RecordingStream, scene: Scene) -> None:
    import rerun as rr

    from sarpath.sim import scene_geometry

    g = scene_geometry(scene)
    if g.n_boxes:
        rec.log("world/scene/boxes", rr.Boxes3D(
            centers=g.box_centers, half_sizes=g.box_half_extents, quaternions=_quaternions(g.box_rotations),
            colors=OBSTACLE_RGBA, fill_mode="solid"), static=True)
    for i, (vertices, triangles) in enumerate(zip(g.mesh_vertices, g.mesh_triangles)):
        rec.log(f"world/scene/meshes/{i}", rr.Mesh3D(vertex_positions=vertices, triangle_indices=triangles,
                                                     albedo_factor=OBSTACLE_RGBA), static=True)
    lo, hi = np.asarray(scene.bounds.min, dtype=np.float64), np.asarray(scene.bounds.max, dtype=np.float64)
    rec.log("world/scene/volume", rr.Boxes3D(centers=[(lo + hi) / 2], half_sizes=[(hi - lo) / 2],
                                             colors=(90, 90, 90, 255)), static=True)
    rec.log("world/scene/start", rr.Points3D([scene.start], radii=0.15, colors=(40, 160, 40), labels=["start"]),
            static=True)
    rec.log("world/scene/goal", rr.Points3D([scene.goal], radii=max(scene.goal_tolerance, 0.15), colors=(200, 40, 40),
                                            labels=["goal"]), static=True)


def _quaternions(rotations: _F64) -> _F64:
    """Unit quaternions (x, y, z, w) of (N, 3, 3) rotation matrices."""
    m = np.asarray(rotations, dtype=np.float64).reshape(-1, 3, 3)
    d0, d1, d2 = m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]
    w = 0.5 * np.sqrt(np.maximum(0.0, 1 + d0 + d1 + d2))
    x = np.copysign(0.5 * np.sqrt(np.maximum(0.0, 1 + d0 - d1 - d2)), m[:, 2, 1] - m[:, 1, 2])
    y = np.copysign(0.5 * np.sqrt(np.maximum(0.0, 1 - d0 + d1 - d2)), m[:, 0, 2] - m[:, 2, 0])
    z = np.copysign(0.5 * np.sqrt(np.maximum(0.0, 1 - d0 - d1 + d2)), m[:, 1, 0] - m[:, 0, 1])
    q: _F64 = np.column_stack([x, y, z, w])
    unit: _F64 = q / np.linalg.norm(q, axis=1, keepdims=True)
    return unit


def _vehicle(rec: rr.RecordingStream, record: FlightRecord, scene: Scene) -> None:
    import rerun as rr

    poses = record.poses
    t, position = poses["t"], poses["position"]
    times = [rr.TimeColumn(TIMELINE, duration=t)]
    yaw = np.radians(poses["yaw_deg"])
    heading = np.column_stack([np.cos(yaw), np.sin(yaw), np.zeros_like(yaw)]) * max(2 * scene.vehicle.radius, 0.3)
    rec.log("world/vehicle", rr.Points3D.from_fields(radii=scene.vehicle.radius, colors=(30, 110, 230)), static=True)
    rec.send_columns("world/vehicle", indexes=times, columns=rr.Points3D.columns(positions=position))
    rec.log("world/vehicle/heading", rr.Arrows3D.from_fields(colors=(30, 110, 230)), static=True)
    rec.send_columns("world/vehicle/heading", indexes=times,
                     columns=rr.Arrows3D.columns(origins=position, vectors=heading))
    rec.log("world/flown", rr.LineStrips3D([position], colors=(30, 110, 230), radii=0.02), static=True)
    rec.send_columns("plots/speed", indexes=times,
                     columns=rr.Scalars.columns(scalars=np.linalg.norm(poses["velocity"], axis=1)))
    to_goal = np.linalg.norm(position - np.asarray(scene.goal, dtype=np.float64), axis=1)
    rec.send_columns("plots/distance_to_goal", indexes=times, columns=rr.Scalars.columns(scalars=to_goal))


def _scans(rec: rr.RecordingStream, record: FlightRecord) -> None:
    import rerun as rr

    if not record.scans:
        return
    hits = np.concatenate([s.hits for s in record.scans])
    sizes = np.array([len(s.hits) for s in record.scans])
    rec.log("world/scan", rr.Points3D.from_fields(radii=0.02, colors=(250, 170, 30)), static=True)
    rec.send_columns("world/scan", indexes=[rr.TimeColumn(TIMELINE, duration=[s.t for s in record.scans])],
                     columns=rr.Points3D.columns(positions=hits).partition(sizes))


def _map(rec: rr.RecordingStream, record: FlightRecord) -> None:
    """The occupied cells as they change, brick by brick: every brick a
    period's changes touched is logged again whole."""
    import rerun as rr

    held: dict[int, npt.NDArray[np.int64]] = {}
    for period in record.map_periods(MAP_PERIOD_S):
        c, o = period.keys, period.occupied
        bricks = c >> (3 * BRICK_BITS)
        rec.set_time(TIMELINE, duration=period.last_t)
        for brick in np.unique(bricks).tolist():
            mine = bricks == brick
            now = np.setdiff1d(np.union1d(held.get(brick, _NONE), c[mine & o]), c[mine & ~o])
            held[brick] = now
            centres = (unpack_cells(now) + 0.5).astype(np.float64) * record.resolution
            rec.log(f"world/map/{brick}", rr.Boxes3D(centers=centres, half_sizes=[(record.resolution / 2,) * 3],
                                                    colors=_height_colours(centres), fill_mode="solid"))


_NONE = np.zeros(0, dtype=np.int64)


@cache
def _viridis() -> npt.NDArray[np.uint8]:
    """Viridis in 256 steps, 8-bit RGB."""
    from matplotlib import colormaps

    steps: npt.NDArray[np.uint8] = (colormaps["viridis"](np.linspace(0, 1, 256))[:, :3] * 255).astype(np.uint8)
    return steps


def _height_colours(centres: _F64) -> npt.NDArray[np.uint8]:
    """Cells coloured by height (viridis over 0-6 m), as the figures do."""
    colours: npt.NDArray[np.uint8] = _viridis()[np.clip(centres[:, 2] / 6.0 * 255, 0, 255).astype(np.int64)]
    return colours


def _step(rec: rr.RecordingStream, step: Step) -> None:
    import rerun as rr

    rec.set_time(TIMELINE, duration=step.t)
    if step.path is not None:
        rec.log("world/plan", rr.LineStrips3D([step.path], colors=(230, 60, 200), radii=0.03))
    else:
        rec.log("world/plan", rr.Clear(recursive=False))
    if step.waypoint is not None:
        rec.log("world/waypoint", rr.Points3D([step.waypoint], radii=0.12, colors=(230, 60, 200), labels=["P(2)"]))
    else:
        rec.log("world/waypoint", rr.Clear(recursive=False))
    if step.roadmap is not None:
        nodes, edges = step.roadmap
        rec.log("world/roadmap/nodes", rr.Points3D(nodes, radii=0.04, colors=(120, 120, 255)))
        rec.log("world/roadmap/edges", rr.LineStrips3D(nodes[edges].astype(np.float32), radii=0.008, colors=(120, 120, 255, 120)))
    else:
        rec.log("world/roadmap", rr.Clear(recursive=True))
    for what, level, text in _events(step):
        rec.log("events", rr.TextLog(f"{what}: {text}" if text else what, level=level))


def _events(step: Step) -> list[tuple[str, str, str | None]]:
    """What of an iteration the log should say: (what, level, reason)."""
    out = []
    if step.kind == "failed":
        out.append(("plan failed", "WARN", step.reason))
    if step.kind == "recovery":
        out.append(("recovery", "WARN", step.reason))
    if step.guarded:
        out.append(("guard cut the segment to P(2) where the map blocks it", "INFO", None))
    if step.stopped_short:
        out.append(("stopped short of P(2)", "INFO", None))
    if step.fell_back:
        out.append(("the curve left what the map shows free: the stop move", "INFO", None))
    if step.subgoal:
        out.append(("planned to the frontier nearest the goal", "INFO", None))
    return out


def _ending(rec: rr.RecordingStream, result: FlightResult, record: FlightRecord) -> None:
    import rerun as rr

    end = float(record.poses["t"][-1]) if len(record.poses.get("t", ())) else result.sim_time_s
    rec.set_time(TIMELINE, duration=end)
    level = "INFO" if result.success else "ERROR"
    rec.log("events", rr.TextLog(f"{'reached the goal' if result.success else 'failed'}: {result.reason}",
                                 level=level))
    if result.collision_point is not None:
        rec.log("world/collision", rr.Points3D([result.collision_point], radii=0.2, colors=(255, 0, 0),
                                               labels=["collision"]))
