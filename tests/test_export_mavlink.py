"""The flight over MAVLink (`sarpath.export.mavlink`), spoken to vehicle
ends that share no code with it: MAVSDK's `mission_raw_server` (an
autopilot's mission server, in C++) takes the mission upload, and a
scripted endpoint over a bare socket and pymavlink's own parser takes the
setpoint stream, answers its commands, and plays the vehicle's side of the
mission protocol where MAVSDK cannot be made to misbehave (the legacy
request, a lost item, a refusal, silence)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from mavsdk.plugins.mission_raw_server import MissionRawServerResult
from pymavlink.dialects.v20 import common as mavlink

from mavlink_ends import Vehicle, answer_commands, free_port, mission_server
from sarpath.export.mavlink import MavlinkError, stream_setpoints, upload_mission
from sarpath.export.mission import NAV_LAND, NAV_TAKEOFF, NAV_WAYPOINT, MissionItem
from sarpath.loop import fly
from sarpath.scenario import load_scene

RATE = 20.0
#: MAVLink's POSITION_TARGET_TYPEMASK bits, from the message set's definition
IGNORE_YAW_RATE, FORCE = 1 << 11, 1 << 9

ITEMS = [
    MissionItem(0, NAV_TAKEOFF, 411780000, -86080000, 10.0),
    MissionItem(1, NAV_WAYPOINT, 411781234, -86081234, 12.5, param4=45.0),
    MissionItem(2, NAV_WAYPOINT, 411782000, -86079000, 12.5, param1=2.0, autocontinue=False),
    MissionItem(3, NAV_LAND, 411782000, -86079000, 0.0),
]


def ned(enu: np.ndarray) -> np.ndarray:
    return np.stack([enu[:, 1], enu[:, 0], -enu[:, 2]], axis=1)


def same_angle(a, b) -> np.ndarray:
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b))))) < 1e-5


@pytest.fixture(scope="module")
def flight():
    """A real short flight's trajectory, sampled at the stream's rate."""
    result = fly(load_scene("demo"), planner="prm", map_mode="ground_truth", seed=0)
    return result.motion.samples(RATE)


def line(n: int, rate: float, yaw_deg: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """A straight climb east at 1 m/s from (2, 3, 1.5), yawing as given."""
    t = np.arange(n) / rate
    return {"t": t, "position": np.c_[2.0 + t, np.full(n, 3.0), 1.5 + 0.5 * t],
            "velocity": np.tile([1.0, 0.0, 0.5], (n, 1)), "acceleration": np.zeros((n, 3)),
            "yaw_deg": np.zeros(n) if yaw_deg is None else yaw_deg}


def test_stream_follows_px4_offboard_rules(flight):
    played_s = 2.0
    with Vehicle(answer_commands(mavlink.MAV_RESULT_ACCEPTED)) as v:
        report = stream_setpoints(flight, v.url, rate_hz=RATE, duration_s=played_s)
        time.sleep(0.1)
    heartbeats = v.of("HEARTBEAT")
    assert heartbeats and all(h.type == mavlink.MAV_TYPE_ONBOARD_CONTROLLER and
                              h.autopilot == mavlink.MAV_AUTOPILOT_INVALID for h in heartbeats)
    assert len(heartbeats) == report.heartbeats >= math.floor(report.duration_s)
    # the order things arrived in: setpoints, then the arm, then the mode, each after its ack
    kinds = [m.get_type() for _, m in v.got if m.get_type() != "HEARTBEAT"]
    arm_at = kinds.index("COMMAND_LONG")
    arm, mode = v.of("COMMAND_LONG")
    assert (arm.command, arm.param1) == (400, 1.0)  # MAV_CMD_COMPONENT_ARM_DISARM, arm
    # MAV_CMD_DO_SET_MODE with MAV_MODE_FLAG_CUSTOM_MODE_ENABLED and PX4's OFFBOARD main mode
    assert (mode.command, mode.param1, mode.param2) == (176, 1.0, 6.0)
    assert all((c.target_system, c.target_component) == (1, 1) for c in (arm, mode))
    assert report.acks == {"MAV_CMD_COMPONENT_ARM_DISARM": "MAV_RESULT_ACCEPTED",
                           "MAV_CMD_DO_SET_MODE": "MAV_RESULT_ACCEPTED"}
    setpoints = v.of("SET_POSITION_TARGET_LOCAL_NED")
    stamps = np.array([s.time_boot_ms for s in setpoints])
    # >= 1 s of setpoints at >= 2 Hz before the arm, by the stream's own clock
    before = stamps[:arm_at]
    assert before[0] < 50 and stamps[arm_at] >= 1000 and np.all(np.diff(before) < 500)
    assert len(setpoints) == report.setpoints
    assert (len(stamps) - 1) / ((stamps[-1] - stamps[0]) / 1e3) >= 0.95 * RATE
    arrived = np.array([t for t, m in v.got if m.get_type() == "SET_POSITION_TARGET_LOCAL_NED"])
    assert (len(arrived) - 1) / (arrived[-1] - arrived[0]) >= 0.95 * RATE
    assert report.rate_hz >= 0.95 * RATE

    assert all(s.coordinate_frame == mavlink.MAV_FRAME_LOCAL_NED and s.type_mask == IGNORE_YAW_RATE and
               not s.type_mask & FORCE and (s.target_system, s.target_component) == (1, 1) for s in setpoints)
    got = {k: np.array([[getattr(s, f) for f in fields] for s in setpoints])
           for k, fields in (("position", "xyz"), ("velocity", ("vx", "vy", "vz")),
                             ("acceleration", ("afx", "afy", "afz")))}
    yaw = np.array([s.yaw for s in setpoints])
    # the trajectory is the last of them, relative to the start, after the hold at the start
    n = int(played_s * RATE) + 1
    start = flight["position"][0]
    np.testing.assert_allclose(got["position"][-n:], ned(flight["position"][:n] - start), atol=1e-4)
    np.testing.assert_allclose(got["velocity"][-n:], ned(flight["velocity"][:n]), atol=1e-4)
    np.testing.assert_allclose(got["acceleration"][-n:], ned(flight["acceleration"][:n]), atol=1e-4)
    assert np.all(same_angle(yaw[-n:], np.radians(90.0 - flight["yaw_deg"][:n])))
    hold = slice(0, len(setpoints) - n)
    assert hold.stop >= RATE and np.all(got["position"][hold] == 0) and np.all(got["velocity"][hold] == 0)
    assert np.all(got["acceleration"][hold] == 0) and np.all(same_angle(yaw[hold], math.radians(90 - flight["yaw_deg"][0])))
    assert np.ptp(np.linalg.norm(got["position"][-n:], axis=1)) > 0.5  # it moved


def test_stream_resamples_at_its_rate_and_takes_an_origin():
    # 10 Hz samples for 1 s, yawing through 180 deg (ENU 170 -> -170, the short way)
    samples = line(11, 10.0, yaw_deg=np.r_[np.full(5, 170.0), np.full(6, -170.0)])
    seen: list[tuple[float, float]] = []
    with Vehicle() as v:
        report = stream_setpoints(samples, v.url, rate_hz=RATE, arm=False, warmup_s=0.0,
                                  origin_enu=(2.0, 3.0, 0.0), progress=lambda t, total: seen.append((t, total)))
        time.sleep(0.1)
    setpoints = v.of("SET_POSITION_TARGET_LOCAL_NED")
    assert not v.of("COMMAND_LONG") and report.acks == {}
    assert len(setpoints) == report.setpoints == 21
    t = np.arange(21) / RATE
    position = np.array([[s.x, s.y, s.z] for s in setpoints])
    # relative to the origin given: north 0, east as flown, down = -height above the ground
    np.testing.assert_allclose(position, np.c_[np.zeros(21), t, -(1.5 + 0.5 * t)], atol=1e-5)
    yaw = np.array([s.yaw for s in setpoints])
    # ENU 180 between the two, halfway: NED -90 deg
    assert np.all(same_angle(yaw[[0, 8, 9, 10, 20]], np.radians([-80.0, -80.0, -90.0, -100.0, -100.0])))
    assert seen == [(0.0, 1.0), (1.0, 1.0)]  # at 0 s and 1 s of the stream


@pytest.mark.parametrize("answer", [None, mavlink.MAV_RESULT_DENIED])
def test_stream_reports_a_missing_ack_and_stops_on_a_refusal(answer):
    with Vehicle(answer_commands(answer)) as v:
        began = time.monotonic()
        if answer is None:
            report = stream_setpoints(line(5, RATE), v.url, warmup_s=0.2, timeout_s=0.3)
            assert report.acks == {"MAV_CMD_COMPONENT_ARM_DISARM": None, "MAV_CMD_DO_SET_MODE": None}
            assert len(v.of("COMMAND_LONG")) == 2
        else:
            with pytest.raises(MavlinkError, match="refused MAV_CMD_COMPONENT_ARM_DISARM: MAV_RESULT_DENIED"):
                stream_setpoints(line(5, RATE), v.url, warmup_s=0.2, timeout_s=0.3)
        assert time.monotonic() - began < 3.0


@pytest.mark.parametrize("change, match", [
    (lambda s: s["position"].__setitem__((3, 1), np.nan), r"samples\['position'\] is not finite: nan at \(3, 1\)"),
    (lambda s: s["yaw_deg"].__setitem__(0, np.inf), r"samples\['yaw_deg'\] is not finite"),
    (lambda s: [s.__setitem__(k, v[:0]) for k, v in list(s.items())], "samples is empty"),
    (lambda s: s.pop("velocity"), "samples has no 'velocity'"),
    (lambda s: s.__setitem__("t", s["t"][::-1]), r"samples\['t'\] does not increase"),
])
def test_stream_refuses_bad_samples(change, match):
    samples = line(5, RATE)
    change(samples)
    with pytest.raises(ValueError, match=match):
        stream_setpoints(samples, "udpout:127.0.0.1:9")


@pytest.mark.parametrize("kwargs, match", [
    ({"rate_hz": 0.0}, "rate_hz must be a positive number, got 0.0"),
    ({"rate_hz": float("nan")}, "rate_hz must be a positive number, got nan"),
    ({"duration_s": -1.0}, "duration_s must be a positive number or None, got -1.0"),
    ({"origin_enu": (0.0, 1.0)}, "origin_enu must be 3 finite numbers"),
])
def test_stream_refuses_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        stream_setpoints(line(5, RATE), "udpout:127.0.0.1:9", **kwargs)


@pytest.mark.parametrize("url", ["udpout:127.0.0.1", "/dev/ttyACM0", "udpout:127.0.0.1:99999",
                                 "udpout:no-such-host.invalid:14580", "http://127.0.0.1:14580"])
def test_bad_urls_are_refused(url):
    with pytest.raises(MavlinkError, match="url"):
        stream_setpoints(line(5, RATE), url, arm=False)
    with pytest.raises(MavlinkError, match="url"):
        upload_mission(ITEMS, url)


def test_upload_to_mavsdk_mission_server():
    with mission_server() as (url, incoming, arrived):
        report = upload_mission(ITEMS, url, timeout_s=1.0)
        assert arrived.wait(5.0)
    assert (report.items, report.system, report.component, report.resends) == (4, 1, 1, 0)
    result, plan = incoming[0]
    assert result == MissionRawServerResult.SUCCESS
    got = [(i.seq, i.frame, i.command, i.current, i.autocontinue, i.x, i.y, i.z, i.mission_type)
           for i in plan.mission_items]
    assert got == [(i.seq, i.frame, i.command, int(i.seq == 0), int(i.autocontinue), i.lat_e7, i.lon_e7,
                    i.alt_m, 0) for i in ITEMS]
    params = np.array([[i.param1, i.param2, i.param3, i.param4] for i in plan.mission_items])
    np.testing.assert_array_equal(params, [[i.param1, i.param2, i.param3, i.param4] for i in ITEMS])


def mission_vehicle(*, legacy: bool = False, lose: int | None = None, refuse: int | None = None):
    """The vehicle's side of the mission protocol: asks for each item
    (with MISSION_REQUEST if `legacy`), ignores item `lose` the first time
    it comes, answers the count with `refuse` if given; keeps the items."""
    state = {"count": 0, "lost": False, "items": {}}

    def ask(v: Vehicle, seq: int) -> None:
        if seq == state["count"]:
            v.mav.mission_ack_send(255, 190, mavlink.MAV_MISSION_ACCEPTED, 0)
        else:
            (v.mav.mission_request_send if legacy else v.mav.mission_request_int_send)(255, 190, seq, 0)

    def react(v: Vehicle, msg) -> None:
        if msg.get_type() == "MISSION_COUNT":
            state["count"] = msg.count
            if refuse is not None:
                v.mav.mission_ack_send(255, 190, refuse, 0)
            else:
                ask(v, 0)
        elif msg.get_type() == "MISSION_ITEM_INT":
            if msg.seq == lose and not state["lost"]:
                state["lost"] = True
                return
            state["items"][msg.seq] = msg
            ask(v, msg.seq + 1)
    return react, state


def test_upload_answers_the_legacy_request_and_resends_a_lost_item():
    react, state = mission_vehicle(legacy=True, lose=2)
    with Vehicle(react, heartbeat=True) as v:
        report = upload_mission(ITEMS, v.url, timeout_s=0.3)
    assert report.resends == 1 and report.items == 4
    assert [(m.seq, m.command, m.x, m.y, m.z, m.current) for m in state["items"].values()] == \
        [(i.seq, i.command, i.lat_e7, i.lon_e7, np.float32(i.alt_m), int(i.seq == 0)) for i in ITEMS]


def test_upload_refused_names_the_result():
    react, _ = mission_vehicle(refuse=mavlink.MAV_MISSION_NO_SPACE)
    with Vehicle(react, heartbeat=True) as v, pytest.raises(MavlinkError, match="refused the mission: MAV_MISSION_NO_SPACE"):
        upload_mission(ITEMS, v.url, timeout_s=0.3)


@pytest.mark.parametrize("heartbeat, match", [
    (False, r"no heartbeat from a vehicle on udpout:127\.0\.0\.1:\d+ within 0\.9 s"),
    (True, r"no MISSION_REQUEST_INT for item 0 of 4 from system 1 .*: 3 waits of 0\.3 s"),
])
def test_upload_to_a_silent_vehicle_times_out(heartbeat, match):
    with Vehicle(heartbeat=heartbeat) as v:
        began = time.monotonic()
        with pytest.raises(MavlinkError, match=match):
            upload_mission(ITEMS, v.url, timeout_s=0.3, retries=2)
        assert time.monotonic() - began < 0.9 + 0.5 + (0.9 if heartbeat else 0.0)
    if heartbeat:
        assert len(v.of("MISSION_COUNT")) == 3


def test_upload_refuses_bad_items():
    with pytest.raises(ValueError, match="items is empty"):
        upload_mission([], "udpout:127.0.0.1:9")
    with pytest.raises(ValueError, match="seq must be 0, 1, ..."):
        upload_mission(ITEMS[1:], "udpout:127.0.0.1:9")


def test_a_listening_link_waits_for_the_vehicle_to_speak():
    # as with PX4 SITL's offboard link, the vehicle sends first, to where sarpath listens
    port = free_port()
    react, state = mission_vehicle()
    with Vehicle(react, heartbeat=True) as v:
        v.peer = ("127.0.0.1", port)
        report = stream_setpoints(line(5, RATE), f"udpin:127.0.0.1:{port}", arm=False, warmup_s=0.0)
        assert upload_mission(ITEMS, f"udpin:127.0.0.1:{port}", timeout_s=0.5).items == 4
    assert report.setpoints == len(v.of("SET_POSITION_TARGET_LOCAL_NED")) == 5
    assert sorted(state["items"]) == [0, 1, 2, 3]
    began = time.monotonic()
    with pytest.raises(MavlinkError, match=r"nothing arrived on udpin:127\.0\.0\.1:\d+ within 0\.3 s"):
        stream_setpoints(line(5, RATE), f"udpin:127.0.0.1:{free_port()}", arm=False, timeout_s=0.3)
    assert time.monotonic() - began < 1.0
