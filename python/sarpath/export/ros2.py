"""A recorded flight as a ROS 2 bag: one `.mcap` file of CDR messages in
simulated time, written with `mcap` and `mcap-ros2-support`, for Foxglove,
RViz 2 (through `ros2 bag play`) and any rosbag2 reader.

Frames follow REP-103 (x forward, y left, z up; sarpath's world is the
`map` frame) and REP-105: `map -> odom` is the identity (the simulated
vehicle's odometry does not drift), `odom -> base_link` the flown pose
(yaw only: the vehicle model neither rolls nor pitches), `base_link ->
laser` the sensor's mount, turned by a spinning mount at each scan.

The scans are published as `/points` (sensor_msgs/PointCloud2) in the `map`
frame, for the Hokuyo as for the 3D lidar, because that is what the record
keeps: the returns that hit, placed in the map from the ESTIMATED pose, as
the mapper inserted them. A LaserScan would need every beam's range in
order, no-returns included, which the record does not keep; rebuilding
them in the laser frame from the true pose would misplace the returns of a
flight with pose noise.
"""

from __future__ import annotations

import array
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from sarpath.export.ros2_msgs import msgdef
from sarpath.recorder import FlightRecord, unpack_cells

if TYPE_CHECKING:
    from mcap_ros2.writer import Writer

    from sarpath.flight import FlightResult
    from sarpath.scenario import Scene

_F64 = npt.NDArray[np.float64]

MAP_FRAME, ODOM_FRAME, BODY_FRAME, LASER_FRAME = "map", "odom", "base_link", "laser"
#: the map's occupied voxels are published again after this much simulated time (s)
MAP_CLOUD_PERIOD_S = 5.0
#: the topics and their types
TOPICS = {
    "/clock": "rosgraph_msgs/msg/Clock",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/odom": "nav_msgs/msg/Odometry",
    "/points": "sensor_msgs/msg/PointCloud2",
    "/plan": "nav_msgs/msg/Path",
    "/trajectory": "nav_msgs/msg/Path",
    "/map": "octomap_msgs/msg/Octomap",
    "/map/points": "sensor_msgs/msg/PointCloud2",
}
_XYZ_FIELDS = [{"name": axis, "offset": 4 * i, "datatype": 7, "count": 1} for i, axis in enumerate("xyz")]  # FLOAT32


def write_mcap(result: FlightResult, scene: Scene, path: str | Path) -> Path:
    """Write `result`'s flight over `scene` (flown with ``record=True``) as
    a ROS 2 bag, one `.mcap` file at `path`."""
    from mcap_ros2.writer import Writer

    record = result.record
    if record is None:
        raise ValueError("the flight kept no record: fly it with record=True")
    path = Path(path)
    bag = _Bag()
    poses = record.poses
    end = float(poses["t"][-1]) if len(poses.get("t", ())) else result.sim_time_s
    _vehicle(bag, poses)
    _mount(bag, scene, record)
    for step in record.steps:
        bag.add(step.t, "/plan", _path(step.t, step.path if step.path is not None else np.zeros((0, 3))))
    if len(poses.get("t", ())):
        bag.add(end, "/trajectory", _path(end, poses["position"], poses["t"], poses["yaw_deg"]))
    for s in record.scans:
        bag.add(s.t, "/points", _cloud(s.t, s.hits))
    _map_clouds(bag, record, end)
    if record.map_bt is not None:
        bag.add(end, "/map", _octomap(end, record.map_bt, record.resolution))
    with path.open("wb") as f:
        writer = Writer(f)
        bag.write(writer)
        writer.finish()
    return path


@dataclass
class _Bag:
    """The messages, gathered topic by topic and written in time order (a
    player streams an MCAP in the order of its messages)."""

    messages: list[tuple[int, int, str, dict[str, Any]]] = field(default_factory=list)

    def add(self, t: float, topic: str, message: dict[str, Any]) -> None:
        self.messages.append((_ns(t), len(self.messages), topic, message))

    def write(self, writer: Writer) -> None:
        schemas = {topic: writer.register_msgdef(typ, msgdef(typ)) for topic, typ in TOPICS.items()}
        for ns, _, topic, message in sorted(self.messages, key=lambda m: (m[0], m[1])):
            writer.write_message(topic, schemas[topic], message, log_time=ns, publish_time=ns)


def _ns(t: float) -> int:
    return int(round(t * 1e9))


def _header(t: float, frame: str) -> dict[str, Any]:
    ns = _ns(t)
    return {"stamp": {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}, "frame_id": frame}


def _vector(v: Any) -> dict[str, float]:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def _quaternion(q: Any) -> dict[str, float]:
    return {"x": float(q[0]), "y": float(q[1]), "z": float(q[2]), "w": float(q[3])}


def _yaw_quaternions(yaw_deg: _F64) -> _F64:
    """Unit quaternions (x, y, z, w) of headings `yaw_deg` about z."""
    half = np.radians(np.asarray(yaw_deg, dtype=np.float64)) / 2
    zero = np.zeros_like(half)
    q: _F64 = np.column_stack([zero, zero, np.sin(half), np.cos(half)])
    return q


def _multiply(a: _F64, b: _F64) -> _F64:
    """Hamilton products a * b of quaternions (x, y, z, w), row by row."""
    ax, ay, az, aw = np.moveaxis(np.atleast_2d(a), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.atleast_2d(b), -1, 0)
    q: _F64 = np.column_stack([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                               aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz])
    return q


def _axis_angle(axis: Any, angle: _F64) -> _F64:
    u = np.asarray(axis, dtype=np.float64)
    u = u / np.linalg.norm(u)
    half = np.asarray(angle, dtype=np.float64).reshape(-1) / 2
    q: _F64 = np.column_stack([np.outer(np.sin(half), u), np.cos(half)])
    return q


def _transform(t: float, parent: str, child: str, translation: Any, rotation: Any) -> dict[str, Any]:
    return {"header": _header(t, parent), "child_frame_id": child,
            "transform": {"translation": _vector(translation), "rotation": _quaternion(rotation)}}


def _vehicle(bag: _Bag, poses: dict[str, _F64]) -> None:
    """`/clock`, `/tf` odom -> base_link and `/odom` at every pose of the
    record; the twist in base_link, as REP-105 has it."""
    t, position, velocity, yaw_deg = poses["t"], poses["position"], poses["velocity"], poses["yaw_deg"]
    if not len(t):
        return
    q = _yaw_quaternions(yaw_deg)
    yaw = np.radians(yaw_deg)
    # the record keeps the heading, not its rate: the rate is the headings' slope
    yaw_rate = np.gradient(np.unwrap(yaw), t) if len(t) > 1 else np.zeros(1)
    cos, sin = np.cos(yaw), np.sin(yaw)
    forward = cos * velocity[:, 0] + sin * velocity[:, 1]
    left = -sin * velocity[:, 0] + cos * velocity[:, 1]
    covariance = [0.0] * 36
    for i, ti in enumerate(t.tolist()):
        bag.add(ti, "/clock", {"clock": _header(ti, "")["stamp"]})
        bag.add(ti, "/tf", {"transforms": [_transform(ti, ODOM_FRAME, BODY_FRAME, position[i], q[i])]})
        bag.add(ti, "/odom", {
            "header": _header(ti, ODOM_FRAME), "child_frame_id": BODY_FRAME,
            "pose": {"pose": {"position": _vector(position[i]), "orientation": _quaternion(q[i])},
                     "covariance": covariance},
            "twist": {"twist": {"linear": {"x": float(forward[i]), "y": float(left[i]), "z": float(velocity[i, 2])},
                                "angular": {"x": 0.0, "y": 0.0, "z": float(yaw_rate[i])}},
                      "covariance": covariance}})


def mount_rotations(scene: Scene, scans: int) -> _F64:
    """The laser frame's rotation in base_link (quaternions x, y, z, w) at
    each of the first `scans` scans. The scanner turns a spinning mount by
    its scan count, scan `k` at `k / rate_hz` of the sensor, not by the
    loop's clock; the mount is `R = Rz(yaw) Ry(pitch) Rx(roll)` of its rpy,
    turned about the spin axis (the core's `RangeSensor::mount_rotation`)."""
    from sarpath.scenario.sensors import sensor_params

    p = sensor_params(scene.sensor)
    roll, pitch, yaw = np.radians(np.asarray(p.mount.rpy, dtype=np.float64))
    rigid = _multiply(_multiply(_axis_angle([0, 0, 1], np.array([yaw])), _axis_angle([0, 1, 0], np.array([pitch]))),
                      _axis_angle([1, 0, 0], np.array([roll])))
    if p.mount.spin is None:
        return np.repeat(rigid, scans, axis=0)
    turns = p.mount.spin.rate_hz * np.arange(scans) / p.rate_hz
    return _multiply(_axis_angle(p.mount.spin.axis, np.mod(turns, 1.0) * 2 * np.pi), rigid)


def _mount(bag: _Bag, scene: Scene, record: FlightRecord) -> None:
    """`/tf_static` map -> odom, and base_link -> laser when the mount is
    rigid; a spinning mount's base_link -> laser goes on `/tf` at each scan."""
    from sarpath.scenario.sensors import sensor_params

    p = sensor_params(scene.sensor)
    static = [_transform(0.0, MAP_FRAME, ODOM_FRAME, (0, 0, 0), (0, 0, 0, 1))]
    if p.mount.spin is None:
        static.append(_transform(0.0, BODY_FRAME, LASER_FRAME, p.mount.translation, mount_rotations(scene, 1)[0]))
    bag.add(0.0, "/tf_static", {"transforms": static})
    if p.mount.spin is not None:
        for s, q in zip(record.scans, mount_rotations(scene, len(record.scans))):
            bag.add(s.t, "/tf", {"transforms": [_transform(s.t, BODY_FRAME, LASER_FRAME, p.mount.translation, q)]})


def _path(t: float, points: _F64, times: _F64 | None = None, yaw_deg: _F64 | None = None) -> dict[str, Any]:
    """A nav_msgs/Path in the map frame stamped `t`; its poses stamped
    `times` and turned to `yaw_deg` when given (a plan's points carry no
    heading: identity)."""
    q = _yaw_quaternions(yaw_deg) if yaw_deg is not None else np.tile([0.0, 0.0, 0.0, 1.0], (len(points), 1))
    stamps = times.tolist() if times is not None else [t] * len(points)
    return {"header": _header(t, MAP_FRAME),
            "poses": [{"header": _header(ti, MAP_FRAME),
                       "pose": {"position": _vector(p), "orientation": _quaternion(qi)}}
                      for ti, p, qi in zip(stamps, np.asarray(points).tolist(), q.tolist())]}


def _cloud(t: float, points: Any) -> dict[str, Any]:
    """An unorganised PointCloud2 of `points` (x, y, z float32) in the map frame."""
    xyz = np.ascontiguousarray(points, dtype="<f4").reshape(-1, 3)
    return {"header": _header(t, MAP_FRAME), "height": 1, "width": len(xyz), "fields": _XYZ_FIELDS,
            "is_bigendian": False, "point_step": 12, "row_step": 12 * len(xyz), "data": xyz.tobytes(),
            "is_dense": True}


def _map_clouds(bag: _Bag, record: FlightRecord, end: float) -> None:
    """`/map/points`: the occupied voxels' centres at the end of every
    MAP_CLOUD_PERIOD_S of the flight that changed the map, and at its end,
    replayed from the map's changes."""
    held = np.zeros(0, dtype=np.int64)
    periods = list(record.map_periods(MAP_CLOUD_PERIOD_S))
    for i, period in enumerate(periods):
        k, o = period.keys, period.occupied
        held = np.setdiff1d(np.union1d(held, k[o]), k[~o])
        at = end if i == len(periods) - 1 else (period.index + 1) * MAP_CLOUD_PERIOD_S
        bag.add(at, "/map/points", _cloud(at, (unpack_cells(held) + 0.5) * record.resolution))


def _octomap(t: float, bt: bytes, resolution: float) -> dict[str, Any]:
    """octomap_msgs/Octomap of the map built in flight: the tree's binary
    data as `octomap_msgs::binaryMapToMsg` fills it (`writeBinaryData`,
    the `.bt` file without its header)."""
    return {"header": _header(t, MAP_FRAME), "binary": True, "id": "OcTree", "resolution": resolution,
            "data": array.array("b", tree_data(bt))}


def tree_data(bt: bytes) -> bytes:
    """The tree data of a `.bt` file: what follows its header, the lines
    up to and including `data` (the comment lines, `id`, `size`, `res`)."""
    if not bt.startswith(b"# Octomap OcTree binary file"):
        raise ValueError("not an OctoMap .bt file: its first line is not OctoMap's")
    at = 0
    while True:
        end = bt.find(b"\n", at)
        if end < 0:
            raise ValueError("not an OctoMap .bt file: its header has no 'data' line")
        if bt[at:end].strip() == b"data":
            return bt[end + 1:]
        at = end + 1
