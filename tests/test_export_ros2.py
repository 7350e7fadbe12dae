"""The ROS 2 bag of a recorded flight (`sarpath.export.ros2.write_mcap`),
read back with `rosbags`, a reader that shares no code with the writer:
its topics and types, one message per recorded event, stamps in simulated
time, the paths, the TF tree, and the map."""

from __future__ import annotations

import dataclasses
from collections import defaultdict

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from scipy.spatial.transform import Rotation

from sarpath.export.ros2 import tree_data, write_mcap
from sarpath.loop import fly
from sarpath.scenario import load_scene

TYPES = {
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


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    """The window scene flown blind (a Hokuyo on a mount spinning about x),
    its bag, and the bag's messages by topic: (log time, message)."""
    scene = load_scene("window")
    result = fly(scene, map_mode="sensor", seed=0, record=True)
    path = write_mcap(result, scene, tmp_path_factory.mktemp("ros2") / "flight.mcap")
    messages: dict[str, list] = defaultdict(list)
    humble = get_typestore(Stores.ROS2_HUMBLE)
    with AnyReader([path], default_typestore=humble) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        # the bag's own definitions, as rosbags parsed them
        fields = {t: reader.typestore.fielddefs[t] for t in types.values()}
        for connection, log_time, raw in reader.messages():
            messages[connection.topic].append((log_time, reader.deserialize(raw, connection.msgtype)))
    return scene, result, types, fields, messages


def _ns(t) -> np.ndarray:
    return np.round(np.asarray(t, dtype=np.float64) * 1e9).astype(np.int64)


def _stamp(header) -> int:
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def _xyz(cloud) -> np.ndarray:
    assert [f.name for f in cloud.fields] == ["x", "y", "z"] and cloud.point_step == 12
    return np.frombuffer(cloud.data.tobytes(), dtype="<f4").reshape(-1, 3)


def _positions(path) -> np.ndarray:
    return np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z] for p in path.poses]).reshape(-1, 3)


def _quat(q) -> np.ndarray:
    return np.array([q.x, q.y, q.z, q.w])


def test_topics_and_types_as_ros_2_defines_them(bag):
    _, _, types, fields, _ = bag
    assert types == TYPES
    humble = get_typestore(Stores.ROS2_HUMBLE)
    for typ in set(TYPES.values()) - {"octomap_msgs/msg/Octomap"}:
        assert fields[typ] == humble.fielddefs[typ], typ
    assert [name for name, _ in fields["octomap_msgs/msg/Octomap"][1]] == ["header", "binary", "id", "resolution",
                                                                          "data"]


def test_one_message_per_pose_scan_and_step(bag):
    _, result, _, _, messages = bag
    record = result.record
    poses, scans = len(record.poses["t"]), len(record.scans)
    counts = {topic: len(m) for topic, m in messages.items()}
    assert counts["/clock"] == counts["/odom"] == poses
    # odom -> base_link at each pose, and the spinning mount's base_link -> laser at each scan
    assert counts["/tf"] == poses + scans
    assert counts["/points"] == scans > 100
    assert counts["/plan"] == len(record.steps)
    assert counts["/tf_static"] == counts["/trajectory"] == counts["/map"] == 1
    assert counts["/map/points"] >= 2


def test_stamps_are_the_records_times_in_order(bag):
    _, result, _, _, messages = bag
    record = result.record
    for topic, m in messages.items():
        log_times = np.array([t for t, _ in m])
        assert np.all(np.diff(log_times) >= 0), topic
        if topic == "/clock":
            stamps = np.array([msg.clock.sec * 1_000_000_000 + msg.clock.nanosec for _, msg in m])
        elif topic in ("/tf", "/tf_static"):
            stamps = np.array([_stamp(msg.transforms[0].header) for _, msg in m])
        else:
            stamps = np.array([_stamp(msg.header) for _, msg in m])
        assert np.array_equal(stamps, log_times), topic
    assert np.array_equal([t for t, _ in messages["/clock"]], _ns(record.poses["t"]))
    assert np.array_equal([t for t, _ in messages["/points"]], _ns([s.t for s in record.scans]))
    assert np.array_equal([t for t, _ in messages["/plan"]], _ns([s.t for s in record.steps]))


def test_scans_and_plans_are_the_records(bag):
    _, result, _, _, messages = bag
    record = result.record
    for (_, cloud), scan in zip(messages["/points"], record.scans):
        assert cloud.header.frame_id == "map"
        assert np.array_equal(_xyz(cloud), scan.hits)
    for (_, plan), step in zip(messages["/plan"], record.steps):
        expected = step.path if step.path is not None else np.zeros((0, 3))
        assert plan.header.frame_id == "map"
        assert np.array_equal(_positions(plan), expected)
    assert sum(len(p.poses) > 0 for _, p in messages["/plan"]) == sum(s.path is not None for s in record.steps) > 0


def test_trajectory_and_odometry_are_the_flight(bag):
    _, result, _, _, messages = bag
    poses = result.record.poses
    (_, flown), = messages["/trajectory"]
    assert np.array_equal(_positions(flown), poses["position"])
    assert np.array_equal([_stamp(p.header) for p in flown.poses], _ns(poses["t"]))
    assert np.allclose(result.trajectory[-1], poses["position"][-1])
    yaw = Rotation.from_quat([_quat(p.pose.orientation) for p in flown.poses]).as_euler("xyz", degrees=True)[:, 2]
    assert np.allclose(np.mod(yaw - poses["yaw_deg"] + 180, 360) - 180, 0, atol=1e-6)
    for i, (_, odom) in enumerate(messages["/odom"]):
        assert (odom.header.frame_id, odom.child_frame_id) == ("odom", "base_link")
        twist = odom.twist.twist.linear
        body = Rotation.from_quat(_quat(odom.pose.pose.orientation))
        # REP-105: the twist is in the child frame
        assert np.allclose(body.apply([twist.x, twist.y, twist.z]), poses["velocity"][i], atol=1e-9)


def _rt(transform) -> tuple[Rotation, np.ndarray]:
    v = transform.transform.translation
    return Rotation.from_quat(_quat(transform.transform.rotation)), np.array([v.x, v.y, v.z])


def test_tf_tree_puts_each_scan_in_the_lasers_plane(bag):
    """map -> odom -> base_link -> laser resolves at every scan's time, and
    the returns, taken back into the laser frame through it, lie in the
    Hokuyo's x-y plane: the spinning mount's angle is the one the scanner
    turned it to."""
    _, _, _, _, messages = bag
    static = {t.child_frame_id: t for _, m in messages["/tf_static"] for t in m.transforms}
    moving = [t for _, m in messages["/tf"] for t in m.transforms]
    parents = {t.child_frame_id: t.header.frame_id for t in list(static.values()) + moving}
    assert parents == {"odom": "map", "base_link": "odom", "laser": "base_link"}
    body = {_stamp(t.header): t for t in moving if t.child_frame_id == "base_link"}
    # the loop scans twice at some instants (the mount turned between the
    # two): a scan's mount is the laser transform of the same rank
    lasers = [t for t in moving if t.child_frame_id == "laser"]
    assert [_stamp(t.header) for t in lasers] == [stamp for stamp, _ in messages["/points"]]
    checked = 0
    for (stamp, cloud), laser in zip(messages["/points"], lasers):
        # scans at a pose's time: no interpolation between poses needed
        if stamp not in body or cloud.width < 50:
            continue
        rotation, origin = Rotation.identity(), np.zeros(3)
        for r, t in (_rt(static["odom"]), _rt(body[stamp]), _rt(laser)):
            origin, rotation = origin + rotation.apply(t), rotation * r
        in_laser = rotation.inv().apply(_xyz(cloud) - origin)
        assert np.median(np.abs(in_laser[:, 2])) < 0.01, stamp
        checked += 1
    assert checked > 50


def test_map_as_octomap_and_as_occupied_voxels(bag, tmp_path):
    scene, result, _, _, messages = bag
    (_, octomap), = messages["/map"]
    assert (octomap.binary, octomap.id, octomap.header.frame_id) == (True, "OcTree", "map")
    assert octomap.resolution == scene.grid.resolution
    bt = result.mapper.save(tmp_path / "map.bt").read_bytes()
    header_end = bt.index(b"\ndata\n") + len(b"\ndata\n")
    assert len(octomap.data) > 1000
    assert octomap.data.tobytes() == bt[header_end:]
    _, final = messages["/map/points"][-1]
    voxels = _xyz(final)
    assert len(np.unique(voxels, axis=0)) == len(voxels) == final.width
    # the whole map, as the record's own replay of its changes gives it
    replayed = ((result.record.occupied_at(np.inf) + 0.5) * result.record.resolution).astype(np.float32)
    assert np.array_equal(np.unique(voxels, axis=0), np.unique(replayed, axis=0))
    # and within the flight volume, the map the flight built
    lo, hi = np.asarray(scene.bounds.min), np.asarray(scene.bounds.max)
    inside = voxels[np.all((voxels >= lo) & (voxels < hi), axis=1)]
    centres = result.mapper.occupied_centres().astype(np.float32)
    assert np.array_equal(np.unique(inside, axis=0), np.unique(centres, axis=0))
    # the map grows over the flight
    sizes = [m.width for _, m in messages["/map/points"]]
    assert sizes[0] < sizes[-1]


def test_a_flight_without_a_record_is_refused(bag, tmp_path):
    scene, result, _, _, _ = bag
    with pytest.raises(ValueError, match="record=True"):
        write_mcap(dataclasses.replace(result, record=None), scene, tmp_path / "none.mcap")


def test_tree_data_is_what_follows_the_bt_header():
    header = b"# Octomap OcTree binary file\n# a comment\nid OcTree\nsize 3\nres 0.1\ndata\n"
    assert tree_data(header + b"\x00data\n\x01") == b"\x00data\n\x01"
    with pytest.raises(ValueError, match="OctoMap"):
        tree_data(b"# something else\ndata\n")
