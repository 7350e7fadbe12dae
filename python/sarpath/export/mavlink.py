"""A flight over MAVLink, as a companion computer or a ground station
speaks to an autopilot (docs/px4.md): the trajectory streamed as offboard
setpoints (`stream_setpoints`), and the mission uploaded with the mission
protocol (`upload_mission`).

Both speak MAVLink 2 with the `common` dialect, whatever dialect and
version the rest of the process set `pymavlink` to, since `mavutil` keeps
those in globals and PX4 speaks MAVLink 2."""

from __future__ import annotations

import math
import socket
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial

import numpy as np
import numpy.typing as npt
from pymavlink import mavutil
from pymavlink.dialects.v20 import common as mavlink

from sarpath.export.frames import enu_to_ned, enu_yaw_to_ned
from sarpath.export.mission import MissionItem

_F64 = npt.NDArray[np.float64]

#: every field of SET_POSITION_TARGET_LOCAL_NED is used except the yaw rate
#: (the yaw itself is given); the force bit stays clear, so the
#: acceleration is an acceleration (PX4 does not take forces)
TYPE_MASK = mavlink.POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE

_SCHEMES = ("udpin", "udpout", "tcp", "tcpin")
_MOTION = ("position", "velocity", "acceleration")


class MavlinkError(ValueError):
    """The link or the vehicle did not do what the exchange needs: a bad
    url, no answer in time, or a refusal."""


@dataclass(frozen=True)
class StreamReport:
    setpoints: int
    heartbeats: int
    #: from the first setpoint sent to the last (s)
    duration_s: float
    rate_hz: float
    #: the largest |interval between two sends - 1 / rate| (s)
    max_jitter_s: float
    #: each command sent (MAV_CMD name) and its COMMAND_ACK's result
    #: (MAV_RESULT name), None where none came within the timeout
    acks: dict[str, str | None]
    #: when each setpoint left, from the stream's start (s)
    send_s: _F64 = field(repr=False)

    @staticmethod
    def of(times: _F64, period: float, heartbeats: int, acks: dict[str, str | None]) -> StreamReport:
        """The report of setpoints sent at `times` (s), one every `period` s meant."""
        span = float(times[-1] - times[0]) if len(times) > 1 else 0.0
        return StreamReport(setpoints=len(times), heartbeats=heartbeats, duration_s=span,
                            rate_hz=(len(times) - 1) / span if span > 0 else 0.0,
                            max_jitter_s=float(np.max(np.abs(np.diff(times) - period), initial=0.0)),
                            acks=acks, send_s=times)


@dataclass(frozen=True)
class UploadReport:
    items: int
    #: the vehicle's ids, as its heartbeat gave them
    system: int
    component: int
    #: messages sent again after a timeout
    resends: int


def stream_setpoints(
    samples: Mapping[str, npt.ArrayLike],
    url: str,
    *,
    rate_hz: float = 20.0,
    arm: bool = True,
    warmup_s: float = 1.5,
    duration_s: float | None = None,
    origin_enu: npt.ArrayLike | None = None,
    target_system: int = 1,
    target_component: int = 1,
    source_system: int = 255,
    source_component: int = mavlink.MAV_COMP_ID_ONBOARD_COMPUTER,
    timeout_s: float = 3.0,
    progress: Callable[[float, float], None] | None = None,
) -> StreamReport:
    """Stream a trajectory to a vehicle as PX4's offboard mode takes it, in
    real time, and return what was sent.

    `samples` is `Timeline.samples()`: `t` (s), `position`, `velocity`,
    `acceleration` (N, 3) in the scene's ENU frame and `yaw_deg` (N,), from
    east counter-clockwise; it is resampled at `rate_hz` by linear
    interpolation. The vehicle's local NED origin is where it armed, so each
    position is sent relative to `origin_enu`, by default the first sample's
    position: the flight is flown from wherever the vehicle stands. Pass the
    scene point under the start on the ground (x, y, 0) to fly it at the
    scene's heights from a vehicle armed on the ground there.

    A heartbeat goes out every second throughout, as an onboard controller.
    The vehicle first holds the start for `warmup_s` (PX4 takes offboard
    control only after more than a second of setpoints at > 2 Hz); then,
    with `arm`, the arm command and the switch to PX4's OFFBOARD mode go out
    one after the other, each waiting up to `timeout_s` for its COMMAND_ACK,
    still holding; then the trajectory plays, at most `duration_s` of it.
    Every second, `progress` gets the trajectory's time last sent and its
    total (s). A refused command raises `MavlinkError`; a missing ack is
    only reported. Over `udpin:`/`tcpin:` nothing can be sent before the
    vehicle has spoken, so the stream waits up to `timeout_s` for it first.
    When the stream ends the vehicle gets no more setpoints, and PX4 takes
    its offboard-loss failsafe."""
    _check_timing(rate_hz, warmup_s, timeout_s, duration_s)
    position, velocity, acceleration, yaw = _setpoints(samples, rate_hz, duration_s, origin_enu)
    commands = OFFBOARD_COMMANDS if arm else []
    period, total_s = 1.0 / rate_hz, (len(yaw) - 1) / rate_hz

    conn = _connect(url, source_system, source_component)
    try:
        _await_peer(conn, url, timeout_s)
        handshake = _Commands(conn, commands, target_system, target_component, timeout_s)
        send: list[float] = []
        heartbeats, played, holding = 0, 0, True
        start = time.monotonic()
        while played < len(yaw):
            deadline = start + len(send) * period
            now = time.monotonic()
            if deadline > now:
                time.sleep(deadline - now)
            now = time.monotonic()
            if holding and now - start >= warmup_s:
                holding = not handshake.step(now)
            # the hold: the start, still
            i, moving = (0, 0.0) if holding else (played, 1.0)
            conn.mav.set_position_target_local_ned_send(
                int((now - start) * 1000), target_system, target_component, mavlink.MAV_FRAME_LOCAL_NED,
                TYPE_MASK, *position[i], *(moving * velocity[i]), *(moving * acceleration[i]), yaw[i], 0.0)
            send.append(now - start)
            played += not holding
            if now - start >= heartbeats:
                conn.mav.heartbeat_send(mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_AUTOPILOT_INVALID,
                                        0, 0, mavlink.MAV_STATE_ACTIVE)
                heartbeats += 1
                if progress is not None:
                    progress(max(played - 1, 0) / rate_hz, total_s)
    finally:
        conn.close()
    return StreamReport.of(np.asarray(send), period, heartbeats, handshake.acks)


#: what PX4 needs to fly setpoints: armed, then in its OFFBOARD mode
OFFBOARD_COMMANDS = [
    (mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1.0, 0.0, 0.0)),
    (mavlink.MAV_CMD_DO_SET_MODE,
     (float(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED), float(mavutil.PX4_CUSTOM_MAIN_MODE_OFFBOARD), 0.0)),
]


def _check_timing(rate_hz: float, warmup_s: float, timeout_s: float, duration_s: float | None) -> None:
    if not (math.isfinite(rate_hz) and rate_hz > 0):
        raise ValueError(f"rate_hz must be a positive number, got {rate_hz!r}")
    for name, value in (("warmup_s", warmup_s), ("timeout_s", timeout_s)):
        if not (math.isfinite(value) and value >= 0):
            raise ValueError(f"{name} must be a number >= 0, got {value!r}")
    if duration_s is not None and not (math.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"duration_s must be a positive number or None, got {duration_s!r}")


def _setpoints(samples: Mapping[str, npt.ArrayLike], rate_hz: float, duration_s: float | None,
               origin_enu: npt.ArrayLike | None) -> tuple[_F64, _F64, _F64, _F64]:
    """The trajectory at `rate_hz`, at most `duration_s` of it, in NED about
    `origin_enu`: positions, velocities, accelerations and yaws (rad)."""
    track = _resample(_checked(samples), rate_hz, duration_s)
    origin = track["position"][0] if origin_enu is None else np.asarray(origin_enu, dtype=np.float64)
    if origin.shape != (3,) or not np.all(np.isfinite(origin)):
        raise ValueError(f"origin_enu must be 3 finite numbers, got {origin_enu!r}")
    return (enu_to_ned(track["position"] - origin), enu_to_ned(track["velocity"]),
            enu_to_ned(track["acceleration"]), np.radians(enu_yaw_to_ned(track["yaw_deg"])))


class _Commands:
    """COMMAND_LONGs sent one after the other, each once its predecessor is
    acknowledged or has waited `timeout_s`, without blocking the stream."""

    def __init__(self, conn: mavutil.mavfile, commands: Sequence[tuple[int, tuple[float, ...]]],
                 target_system: int, target_component: int, timeout_s: float) -> None:
        self.conn, self.pending, self.timeout_s = conn, list(commands), timeout_s
        self.target = (target_system, target_component)
        self.acks: dict[str, str | None] = {}
        self.sent_at: float | None = None

    def step(self, now: float) -> bool:
        """Read what came, send the next command if due; True once all are done."""
        while self.pending and (msg := self.conn.recv_match(type="COMMAND_ACK", blocking=False)) is not None:
            if msg.command != self.pending[0][0] or msg.result == mavlink.MAV_RESULT_IN_PROGRESS:
                continue
            if msg.result != mavlink.MAV_RESULT_ACCEPTED:
                raise MavlinkError(f"the vehicle refused {_name('MAV_CMD', msg.command)}: "
                                   f"{_name('MAV_RESULT', msg.result)}")
            self._done(_name("MAV_RESULT", msg.result))
        if self.sent_at is not None and now - self.sent_at > self.timeout_s:
            self._done(None)
        if self.pending and self.sent_at is None:
            command, params = self.pending[0]
            self.conn.mav.command_long_send(*self.target, command, 0, *params, 0.0, 0.0, 0.0, 0.0)
            self.sent_at = now
        return not self.pending

    def _done(self, result: str | None) -> None:
        self.acks[_name("MAV_CMD", self.pending.pop(0)[0])] = result
        self.sent_at = None


def upload_mission(
    items: Sequence[MissionItem],
    url: str,
    *,
    timeout_s: float = 1.5,
    retries: int = 3,
    source_system: int = 255,
    source_component: int = mavlink.MAV_COMP_ID_MISSIONPLANNER,
) -> UploadReport:
    """Upload `items` to the vehicle on `url` as a ground station does,
    with MAVLink's mission protocol: MISSION_COUNT, then each item the
    vehicle asks for (MISSION_REQUEST_INT, or the older MISSION_REQUEST,
    both answered with MISSION_ITEM_INT), then its MISSION_ACK.

    The vehicle's ids come from its heartbeat (the first not from a ground
    station or a companion), which it is waited for while sending ours.
    Where an answer does not come within `timeout_s`, the last message is
    sent again, up to `retries` times; then, or on a refusal, `MavlinkError`
    says what was missing."""
    if not items:
        raise ValueError("items is empty: a mission has at least one item")
    if [item.seq for item in items] != list(range(len(items))):
        raise ValueError(f"items' seq must be 0, 1, ... in order, got {[item.seq for item in items]}")
    if not (math.isfinite(timeout_s) and timeout_s > 0):
        raise ValueError(f"timeout_s must be a positive number, got {timeout_s!r}")
    if retries < 0:
        raise ValueError(f"retries must be >= 0, got {retries!r}")
    conn = _connect(url, source_system, source_component)
    try:
        link = _Ground(conn)
        heartbeat = link.wait(None, {"HEARTBEAT"}, timeout_s * (retries + 1), vehicle=True)
        if heartbeat is None:
            raise MavlinkError(f"no heartbeat from a vehicle on {url} within {timeout_s * (retries + 1):.1f} s")
        target = (heartbeat.get_srcSystem(), heartbeat.get_srcComponent())
        answers = {"MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"}
        resend: Callable[[], None] = partial(conn.mav.mission_count_send, *target, len(items),
                                             mavlink.MAV_MISSION_TYPE_MISSION)
        resend()
        resends, tries, asked = 0, 0, -1
        while True:
            msg = link.wait(target, answers, timeout_s)
            if msg is None:
                if tries == retries:
                    wanted = (f"MISSION_REQUEST_INT for item 0 of {len(items)}" if asked < 0 else
                              f"MISSION_ACK after item {asked}" if asked == len(items) - 1 else
                              f"MISSION_REQUEST_INT for item {asked + 1} of {len(items)}")
                    raise MavlinkError(f"no {wanted} from system {target[0]} on {url}: "
                                       f"{retries + 1} waits of {timeout_s} s")
                resend()
                resends, tries = resends + 1, tries + 1
                continue
            tries = 0
            if msg.get_type() == "MISSION_ACK":
                if msg.type != mavlink.MAV_MISSION_ACCEPTED:
                    raise MavlinkError(f"the vehicle refused the mission: {_name('MAV_MISSION_RESULT', msg.type)}")
                if asked != len(items) - 1:
                    raise MavlinkError(f"the vehicle acknowledged the mission after {asked + 1} of {len(items)} items")
                return UploadReport(len(items), *target, resends)
            if not 0 <= msg.seq < len(items):
                raise MavlinkError(f"the vehicle asked for item {msg.seq} of a mission of {len(items)}")
            asked = max(asked, msg.seq)
            resend = partial(_send_item, conn, target, items[msg.seq])
            resend()
    finally:
        conn.close()


def _send_item(conn: mavutil.mavfile, target: tuple[int, int], item: MissionItem) -> None:
    conn.mav.mission_item_int_send(
        *target, item.seq, item.frame, item.command, int(item.seq == 0), int(item.autocontinue),
        item.param1, item.param2, item.param3, item.param4, item.lat_e7, item.lon_e7, item.alt_m,
        mavlink.MAV_MISSION_TYPE_MISSION)


class _Ground:
    """Waits for messages while sending a ground station's heartbeat every
    second, which also tells a listening vehicle where to answer."""

    def __init__(self, conn: mavutil.mavfile) -> None:
        self.conn, self.next_heartbeat = conn, 0.0

    def wait(self, source: tuple[int, int] | None, types: set[str], timeout_s: float,
             vehicle: bool = False) -> mavlink.MAVLink_message | None:
        """The next message of `types` from `source` (or, with `vehicle`, the
        first autopilot's), None after `timeout_s`."""
        end = time.monotonic() + timeout_s
        while (now := time.monotonic()) < end:
            if now >= self.next_heartbeat:
                self.conn.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID,
                                             0, 0, mavlink.MAV_STATE_ACTIVE)
                self.next_heartbeat = now + 1.0
            msg = self.conn.recv_match(type=types, blocking=True,
                                       timeout=min(end, self.next_heartbeat) - now)
            if msg is None:
                continue
            if vehicle and msg.autopilot == mavlink.MAV_AUTOPILOT_INVALID:
                continue
            if source is None or (msg.get_srcSystem(), msg.get_srcComponent()) == source:
                return msg
        return None


def _checked(samples: Mapping[str, npt.ArrayLike]) -> dict[str, _F64]:
    out: dict[str, _F64] = {}
    for key in ("t", *_MOTION, "yaw_deg"):
        if key not in samples:
            raise ValueError(f"samples has no {key!r}: it takes Timeline.samples()'s keys")
        a = np.asarray(samples[key], dtype=np.float64)
        if not np.all(np.isfinite(a)):
            bad = np.argwhere(~np.isfinite(a))[0]
            raise ValueError(f"samples[{key!r}] is not finite: {a[tuple(bad)]} at {tuple(int(b) for b in bad)}")
        out[key] = a
    n = len(out["t"])
    if n == 0:
        raise ValueError("samples is empty")
    for key, shape in (("t", (n,)), ("yaw_deg", (n,)), *((k, (n, 3)) for k in _MOTION)):
        if out[key].shape != shape:
            raise ValueError(f"samples[{key!r}] has shape {out[key].shape}, not {shape}")
    if np.any(np.diff(out["t"]) <= 0):
        raise ValueError("samples['t'] does not increase")
    return out


def _resample(samples: dict[str, _F64], rate_hz: float, duration_s: float | None) -> dict[str, _F64]:
    """`samples` every 1 / `rate_hz` s from their start, the last at or past
    their end (held there), at most `duration_s` of them."""
    t = samples["t"] - samples["t"][0]
    end = t[-1] if duration_s is None else min(t[-1], duration_s)
    grid = np.arange(int(np.ceil(end * rate_hz - 1e-9)) + 1) / rate_hz
    # unwrapped, so that interpolating across +-180 deg turns the short way
    yaw = np.unwrap(samples["yaw_deg"], period=360.0)
    out = {key: np.stack([np.interp(grid, t, samples[key][:, j]) for j in range(3)], axis=1) for key in _MOTION}
    return {"t": grid, **out, "yaw_deg": np.interp(grid, t, yaw)}


def _connect(url: str, source_system: int, source_component: int) -> mavutil.mavfile:
    scheme, _, address = url.partition(":")
    host, _, port = address.rpartition(":")
    if scheme not in _SCHEMES or not host or not port.isdigit() or int(port) > 65535:
        raise MavlinkError(f"url {url!r} is not one of {', '.join(s + ':HOST:PORT' for s in _SCHEMES)} "
                           "(e.g. udpout:127.0.0.1:14580)")
    try:
        socket.getaddrinfo(host, int(port))  # mavutil drops packets to a host it cannot resolve, silently
        conn = mavutil.mavlink_connection(url, source_system=source_system, source_component=source_component)
    except OSError as e:
        raise MavlinkError(f"url {url!r}: {e}") from e
    # MAVLink 2 and the common dialect for this link alone (see the module's docstring)
    conn.mav = mavlink.MAVLink(conn, srcSystem=source_system, srcComponent=source_component)
    conn.mav.robust_parsing = True
    conn.WIRE_PROTOCOL_VERSION = mavlink.WIRE_PROTOCOL_VERSION
    conn.first_byte = False
    return conn


def _await_peer(conn: mavutil.mavfile, url: str, timeout_s: float) -> None:
    """A listening link learns whom to send to from what arrives first."""
    if url.split(":", 1)[0] in ("udpin", "tcpin") and conn.recv_match(blocking=True, timeout=timeout_s) is None:
        raise MavlinkError(f"nothing arrived on {url} within {timeout_s} s: a listening link "
                           "can send only once the vehicle has spoken")


def _name(enum: str, value: int) -> str:
    entry = mavlink.enums[enum].get(value)
    return entry.name if entry is not None else f"{enum} {value}"
