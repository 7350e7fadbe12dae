"""The ROS 2 bag of a recorded flight, read whole by Foxglove's own readers
(@mcap/core, @foxglove/rosmsg, @foxglove/rosmsg2-serialization: the
libraries its app reads ROS 2 MCAP files with), run by
`tools/foxglove-check/check.mjs` in Node.js: every schema parses, every
message decodes, and what they decode to is what the record holds and what
`rosbags` reads from the same file."""

from __future__ import annotations

import json
import shutil
import subprocess
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from mcap.writer import CompressionType, Writer
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from sarpath.export.ros2 import write_mcap
from sarpath.loop import fly
from sarpath.scenario import load_scene

from helpers import REQUIRE_DATA

CHECK = Path(__file__).resolve().parent.parent / "tools" / "foxglove-check"


def _need_the_check() -> str:
    """node's path; a skip when node or the check's modules are missing, or a
    failure when SARPATH_REQUIRE_DATA is set (.ci/run installs them)."""
    node = shutil.which("node")
    if node is None:
        reason = "node is not installed"
    elif not (CHECK / "node_modules").is_dir():
        reason = f"{CHECK / 'node_modules'} is missing (npm ci --prefix tools/foxglove-check)"
    else:
        return node
    if REQUIRE_DATA:
        pytest.fail(f"{reason}, and SARPATH_REQUIRE_DATA says the Foxglove check must run (.ci/run installs it)")
    pytest.skip(reason)


def _run(node: str, path: Path) -> subprocess.CompletedProcess:
    return subprocess.run([node, str(CHECK / "check.mjs"), str(path)], capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def node():
    return _need_the_check()


@pytest.fixture(scope="module")
def bag(node, tmp_path_factory):
    """The window scene flown blind, its bag, what the check printed of it,
    and rosbags' reading of it by topic: (type, [(log time, message)])."""
    scene = load_scene("window")
    result = fly(scene, map_mode="sensor", seed=0, record=True)
    path = write_mcap(result, scene, tmp_path_factory.mktemp("foxglove") / "flight.mcap")
    done = _run(node, path)
    assert done.returncode == 0, done.stderr
    checked = json.loads(done.stdout)
    messages = defaultdict(list)
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for connection, log_time, raw in reader.messages():
            messages[connection.topic].append((log_time, reader.deserialize(raw, connection.msgtype)))
    read = {topic: (typ, messages[topic]) for topic, typ in types.items()}
    return scene, result, checked["topics"], read


def test_every_topic_decodes_with_rosbags_types_counts_and_times(bag):
    _, _, topics, read = bag
    assert topics.keys() == read.keys()
    for topic, (typ, messages) in read.items():
        t = topics[topic]
        assert (t["schema"], t["schema_encoding"], t["message_encoding"]) == (typ, "ros2msg", "cdr"), topic
        assert t["count"] == len(messages) > 0, topic
        assert (t["first_log_time"], t["last_log_time"]) == (messages[0][0], messages[-1][0]), topic


def test_counts_and_times_are_the_records(bag):
    _, result, topics, _ = bag
    record = result.record
    poses, scans = len(record.poses["t"]), len(record.scans)
    counts = {topic: t["count"] for topic, t in topics.items()}
    assert counts["/clock"] == counts["/odom"] == poses
    assert counts["/tf"] == poses + scans  # the window's mount spins: a laser transform at each scan
    assert counts["/points"] == scans
    assert counts["/plan"] == len(record.steps)
    assert counts["/tf_static"] == counts["/trajectory"] == counts["/map"] == 1
    ns = np.round(np.asarray(record.poses["t"]) * 1e9).astype(np.int64)
    assert (topics["/odom"]["first_log_time"], topics["/odom"]["last_log_time"]) == (ns[0], ns[-1])


def test_odometry_clouds_and_paths_are_the_flight(bag):
    _, result, topics, read = bag
    record = result.record
    odom = topics["/odom"]["summary"]
    assert odom["frames"] == ["odom", "base_link"]
    _, messages = read["/odom"]
    for key, i in (("first_position", 0), ("last_position", -1)):
        position = messages[i][1].pose.pose.position
        assert np.allclose(odom[key], [position.x, position.y, position.z], rtol=1e-6, atol=1e-6)
        assert np.allclose(odom[key], record.poses["position"][i], rtol=1e-6, atol=1e-6)
    for topic in ("/points", "/map/points"):
        cloud = topics[topic]["summary"]
        assert cloud["fields"] == ["x", "y", "z"] and cloud["frame_id"] == "map"
        assert cloud["points"] == sum(m.width * m.height for _, m in read[topic][1]), topic
    assert topics["/points"]["summary"]["points"] == sum(len(s.hits) for s in record.scans) > 1000
    assert topics["/trajectory"]["summary"]["last_poses"] == len(record.poses["t"])
    last_plan = record.steps[-1].path
    assert topics["/plan"]["summary"]["last_poses"] == (0 if last_plan is None else len(last_plan))


def test_tf_tree_and_map_as_the_docs_give_them(bag):
    scene, _, topics, read = bag
    pairs = {tuple(p) for topic in ("/tf", "/tf_static") for p in topics[topic]["summary"]["frame_pairs"]}
    # docs/ros2.md: map -> odom -> base_link -> laser
    assert pairs == {("map", "odom"), ("odom", "base_link"), ("base_link", "laser")}
    assert pairs == {(t.header.frame_id, t.child_frame_id) for topic in ("/tf", "/tf_static")
                     for _, m in read[topic][1] for t in m.transforms}
    octomap = topics["/map"]["summary"]
    (_, expected), = read["/map"][1]
    assert (octomap["id"], octomap["binary"], octomap["frame_id"]) == ("OcTree", True, "map")
    assert octomap["resolution"] == expected.resolution == scene.grid.resolution
    assert octomap["data_length"] == len(expected.data) > 1000


def test_a_message_that_does_not_decode_fails_the_check(node, tmp_path):
    """A std_msgs/String whose CDR says 5 bytes of text and holds 2: the
    check exits non-zero and names the topic."""
    path = tmp_path / "broken.mcap"
    with path.open("wb") as f:
        writer = Writer(f, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library="test")
        schema = writer.register_schema("std_msgs/msg/String", "ros2msg", b"string data")
        channel = writer.register_channel("/broken", "cdr", schema)
        writer.add_message(channel, log_time=1, publish_time=1, data=b"\x00\x01\x00\x00\x05\x00\x00\x00ab")
        writer.finish()
    done = _run(node, path)
    assert done.returncode != 0 and done.stdout == ""
    assert "message 0 of /broken (std_msgs/msg/String) does not decode" in done.stderr
