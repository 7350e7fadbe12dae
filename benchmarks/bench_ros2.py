"""The ROS 2 bag: how long writing a blind flight's `.mcap` takes, and how
large it is.

    .venv/bin/python benchmarks/bench_ros2.py [--scene rescue] [--seed 0] [--repeats 5]

The flight (`sarpath.fly(scene, map_mode="sensor", record=True)`, the
recommended planner) is flown once; its bag is then written `--repeats`
times. Printed: the median CPU time (process time) and wall time of
`write_mcap`, their ranges, the bag's size and its messages by topic. The
target filed (issue 31): a blind Rescue flight's bag in at most 2 s.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from collections import Counter
from pathlib import Path

os.environ.setdefault("RAYON_NUM_THREADS", "1")

from common import machine  # noqa: E402
from sarpath import fly  # noqa: E402
from sarpath.export.ros2 import write_mcap  # noqa: E402
from sarpath.scenario import load_scene  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="rescue")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    scene = load_scene(args.scene)
    result = fly(scene, map_mode="sensor", seed=args.seed, record=True)
    record = result.record
    print(f"{machine()}\n{args.scene} seed {args.seed}: {'reached' if result.success else 'failed'}, "
          f"{result.sim_time_s:.1f} s simulated, {len(record.scans):,} scans "
          f"({sum(len(s.hits) for s in record.scans):,} returns), {len(record.steps)} steps")
    cpu, wall = [], []
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "flight.mcap"
        for _ in range(args.repeats):
            c, w = time.process_time(), time.perf_counter()
            write_mcap(result, scene, path)
            cpu.append(time.process_time() - c)
            wall.append(time.perf_counter() - w)
        size = path.stat().st_size
        counts = topic_counts(path)
    print(f"write_mcap over {args.repeats} repeats: CPU median {statistics.median(cpu):.2f} s "
          f"({min(cpu):.2f}-{max(cpu):.2f}), wall median {statistics.median(wall):.2f} s "
          f"({min(wall):.2f}-{max(wall):.2f}); the bag {size / 1e6:.1f} MB")
    print(", ".join(f"{topic} {n:,}" for topic, n in sorted(counts.items())))


def topic_counts(path: Path) -> Counter[str]:
    from mcap.reader import make_reader

    with path.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None
    return Counter({summary.channels[i].topic: n for i, n in summary.statistics.channel_message_counts.items()})


if __name__ == "__main__":
    main()
