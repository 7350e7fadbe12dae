"""The flight recorder and the Rerun replay: what recording costs a blind
flight, and how large and how slow to write its `.rrd` is.

    .venv/bin/python benchmarks/bench_recorder.py [--scenes rescue,window,maze,demo] [--seeds 0,1] [--rounds 2]

Each flight (`sarpath run SCENE --map sensor`, the recommended planner) is
flown with the recorder off and on, the two alternating within a round so
that a change in the machine's load falls on both. Printed: per flight,
the median CPU time (process time, one core) off and on and their ratio,
then the median of the ratios; then, for each scene's seed-0 flight, the
`.rrd`'s size and the CPU time to write it.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("RAYON_NUM_THREADS", "1")
os.environ.setdefault("RERUN_ANALYTICS", "0")

from common import machine  # noqa: E402
from sarpath import fly  # noqa: E402
from sarpath.replay import write_rrd  # noqa: E402
from sarpath.scenario import load_scene  # noqa: E402


def flight_cpu(scene, seed: int, record: bool):
    t = time.process_time()
    result = fly(scene, map_mode="sensor", seed=seed, record=record)
    return time.process_time() - t, result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", default="rescue,window,maze,demo")
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args()
    print(machine())
    ratios = []
    for name in args.scenes.split(","):
        scene = load_scene(name)
        for seed in (int(s) for s in args.seeds.split(",")):
            off, on = [], []
            for _ in range(args.rounds):
                off.append(flight_cpu(scene, seed, False)[0])
                cpu, result = flight_cpu(scene, seed, True)
                on.append(cpu)
            ratio = statistics.median(on) / statistics.median(off)
            ratios.append(ratio)
            print(f"{name} seed {seed}: {result.scans} scans, {result.sim_time_s:.1f} s simulated; CPU off "
                  f"{statistics.median(off):.2f} s, on {statistics.median(on):.2f} s, on / off {ratio:.3f}")
            if seed == int(args.seeds.split(",")[0]):
                with tempfile.TemporaryDirectory() as folder:
                    t = time.process_time()
                    path = write_rrd(result, scene, Path(folder) / "flight.rrd")
                    print(f"  {name} .rrd: {path.stat().st_size / 1e6:.1f} MB, written in "
                          f"{time.process_time() - t:.2f} s CPU")
    print(f"recorder on / off, median over {len(ratios)} flights: {statistics.median(ratios):.3f} "
          f"(range {min(ratios):.3f} to {max(ratios):.3f})")


if __name__ == "__main__":
    main()
