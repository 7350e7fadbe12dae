"""Vehicle ends for the MAVLink tests that share no code with
`sarpath.export.mavlink`: a scripted endpoint over a bare socket that
parses with pymavlink's own v2 parser."""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from pymavlink.dialects.v20 import common as mavlink


class Vehicle:
    """A scripted vehicle end on a free UDP port: keeps what arrives with its
    arrival time, answers through `react(vehicle, message)`, and with
    `heartbeat` sends an autopilot's heartbeat twice a second once it knows
    whom to send to (the first sender)."""

    def __init__(self, react: Callable[[Vehicle, object], None] | None = None, heartbeat: bool = False) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.02)
        self.url = f"udpout:127.0.0.1:{self.sock.getsockname()[1]}"
        self.mav = mavlink.MAVLink(self, srcSystem=1, srcComponent=1)
        self.react, self.heartbeat = react, heartbeat
        self.peer: tuple[str, int] | None = None
        self.got: list[tuple[float, object]] = []
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)

    def write(self, buf: bytes) -> None:
        if self.peer is not None:
            self.sock.sendto(buf, self.peer)

    def of(self, kind: str) -> list:
        return [m for _, m in self.got if m.get_type() == kind]

    def __enter__(self) -> Vehicle:
        self.thread.start()
        return self

    def __exit__(self, *_: object) -> None:
        self.stop.set()
        self.thread.join()
        self.sock.close()

    def _run(self) -> None:
        beat = 0.0
        while not self.stop.is_set():
            if self.heartbeat and self.peer is not None and time.monotonic() - beat >= 0.5:
                self.mav.heartbeat_send(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4, 0, 0, 0)
                beat = time.monotonic()
            try:
                data, self.peer = self.sock.recvfrom(65536)
            except TimeoutError:
                continue
            now = time.monotonic()
            for msg in self.mav.parse_buffer(data) or []:
                self.got.append((now, msg))
                if self.react is not None:
                    self.react(self, msg)


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def answer_commands(result: int | None) -> Callable[[Vehicle, object], None]:
    def react(v: Vehicle, msg) -> None:
        if msg.get_type() == "COMMAND_LONG" and result is not None:
            v.mav.command_ack_send(msg.command, result)
    return react


@contextmanager
def mission_server() -> Iterator[tuple[str, list, threading.Event]]:
    """MAVSDK as an autopilot, its mission server (`mission_raw_server`, in
    C++) on a free UDP port: the url to send to, the (result, plan) of each
    mission that arrived, and an event set when one does."""
    from mavsdk import ComponentType, Configuration, Mavsdk
    from mavsdk.plugins.mission_raw_server import MissionRawServer

    port = free_port()
    sdk = Mavsdk(Configuration.create_with_component_type(ComponentType.AUTOPILOT))
    try:
        assert sdk.add_any_connection(f"udpin://127.0.0.1:{port}").name == "SUCCESS"
        server = MissionRawServer(sdk.server_component())
        incoming: list = []
        arrived = threading.Event()
        server.subscribe_incoming_mission(lambda result, plan, _: (incoming.append((result, plan)), arrived.set()))
        yield f"udpout:127.0.0.1:{port}", incoming, arrived
    finally:
        sdk.destroy()
