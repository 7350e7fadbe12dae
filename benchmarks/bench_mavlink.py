"""The MAVLink setpoint stream: its rate and the jitter of its intervals,
sent and as they arrive, over ~10 s of a real flight.

    .venv/bin/python benchmarks/bench_mavlink.py [--scene demo] [--seed 0] [--seconds 10] [--rate 20]

The flight (`sarpath.fly(scene, map_mode="ground_truth")`, the recommended
planner) is flown once; `stream_setpoints` then streams `--seconds` of its
trajectory, with the arm and OFFBOARD commands, to a receiver in its own
process (so it takes no time from the sender's interpreter) that
acknowledges the commands and stamps each datagram on arrival with the
same monotonic clock. Printed: the median rate and the p50 / p95 / max of
|interval - 1 / rate| between consecutive setpoints, as sent and as
arrived, and the stream's wall and CPU (process) time. The targets filed
(issue 31): >= 20 Hz and jitter <= 5 ms on this machine.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import socket
import time
from multiprocessing.connection import Connection

import numpy as np

os.environ.setdefault("RAYON_NUM_THREADS", "1")

from common import machine  # noqa: E402
from sarpath import fly  # noqa: E402
from sarpath.export.mavlink import stream_setpoints  # noqa: E402
from sarpath.scenario import load_scene  # noqa: E402


def receive(pipe: Connection) -> None:
    """The vehicle end: every setpoint's arrival time, until 1 s of quiet."""
    from pymavlink.dialects.v20 import common as mavlink

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(5.0)
    pipe.send(sock.getsockname()[1])
    peer: list[tuple[str, int]] = []

    class Reply:
        def write(self, buf: bytes) -> None:
            sock.sendto(buf, peer[-1])

    mav = mavlink.MAVLink(Reply(), srcSystem=1, srcComponent=1)
    arrived: list[float] = []
    try:
        while True:
            data, address = sock.recvfrom(65536)
            now = time.monotonic()
            peer[:] = [address]
            sock.settimeout(1.0)
            for msg in mav.parse_buffer(data) or []:
                if msg.get_type() == "SET_POSITION_TARGET_LOCAL_NED":
                    arrived.append(now)
                elif msg.get_type() == "COMMAND_LONG":
                    mav.command_ack_send(msg.command, mavlink.MAV_RESULT_ACCEPTED)
    except TimeoutError:
        pipe.send(arrived)


def jitter(times: np.ndarray, rate: float) -> str:
    dt = np.diff(times)
    off = np.abs(dt - 1.0 / rate) * 1e3
    return (f"median rate {1.0 / np.median(dt):6.2f} Hz, jitter p50 {np.percentile(off, 50):.3f} ms, "
            f"p95 {np.percentile(off, 95):.3f} ms, max {off.max():.3f} ms")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="demo")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--rate", type=float, default=20.0)
    args = ap.parse_args()
    result = fly(load_scene(args.scene), map_mode="ground_truth", seed=args.seed)
    samples = result.motion.samples(args.rate)
    print(f"{machine()}\n{args.scene} seed {args.seed}: {result.motion.duration:.1f} s flown, "
          f"{min(args.seconds, result.motion.duration):.1f} s of it streamed at {args.rate:g} Hz")
    ours, theirs = mp.Pipe()
    receiver = mp.get_context("spawn").Process(target=receive, args=(theirs,))
    receiver.start()
    port = ours.recv()
    cpu, wall = time.process_time(), time.perf_counter()
    report = stream_setpoints(samples, f"udpout:127.0.0.1:{port}", rate_hz=args.rate, duration_s=args.seconds)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    arrived = np.asarray(ours.recv())
    receiver.join()
    print(f"{report.setpoints} setpoints ({len(arrived)} arrived), {report.heartbeats} heartbeats, "
          f"acks {report.acks}")
    print(f"sent:    {jitter(report.send_s, args.rate)}")
    print(f"arrived: {jitter(arrived, args.rate)}")
    print(f"stream: wall {wall:.2f} s, CPU {cpu:.3f} s ({100 * cpu / wall:.1f} % of a core)")


if __name__ == "__main__":
    main()
