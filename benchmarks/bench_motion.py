"""Timed motion (`loop.motion`): what one move costs, and what a whole blind
flight costs per simulated second, under each motion.

    .venv/bin/python benchmarks/bench_motion.py [--moves 2000] [--scene rescue]

One move is what the loop does with it: the move made (Ruckig for `stop`
and `smooth`), where it scans at the sensor's rate, where it would come to
rest braking at its middle scan, and its path checked on the planning grid
(one `segments_free` call over its chords), and, for a smooth one, its
ways to rest (braking from its first scan, one every FORESIGHT_S s and
its last) checked the same way, as the loop does before it flies a
curve; and how many of the ways to rest from every scan that leave the
map that sparser set foresees; and what a call on a small batch of
segments costs. The moves are random segments
of 0.2 to 4 m in the scene's volume (a `P(2)` is of that length); a smooth
one starts from the state a smooth move to its start arrived in, and
arrives moving towards a next random point. Medians of
process CPU time, on one core, beside the same-run yardstick (one million
batched grid point queries). The flights are `sarpath run SCENE --map
sensor` with each motion, CPU time over simulated time.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("RAYON_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from common import machine, yardstick  # noqa: E402
from sarpath import fly  # noqa: E402
from sarpath.mapping import ground_truth_grid  # noqa: E402
from sarpath.motion import Motion, State  # noqa: E402
from sarpath.motion.moves import FORESIGHT_S  # noqa: E402
from sarpath.scenario import load_scene  # noqa: E402
from sarpath.sim import GroundTruth  # noqa: E402


def one_move_cpu(motion: Motion, grid, before, starts, ends, after) -> np.ndarray:
    out = np.empty(len(starts))
    for i, (z, a, b, c) in enumerate(zip(before, starts, ends, after)):
        state = State.end_of(motion.toward(State(z), a, b)) if motion.name == "smooth" else State(a)
        t = time.process_time()
        move = motion.toward(state, b, c)
        scans = move.scans()
        move.stopped(len(scans) // 2)
        path, _ = move.path()
        grid.segments_free(path[:-1], path[1:])
        if motion.name == "smooth":
            grid.segments_free(*move.brakes())
        out[i] = time.process_time() - t
    return out


def foresight(motion: Motion, grid, before, starts, ends, after) -> None:
    """Of the smooth curves whose chords are clear, how many have a way to
    rest that leaves the map, braking from every scan, and how many of
    those a sparser set of scans foresees (the loop's is FORESIGHT_S)."""
    curves = [motion.toward(State.end_of(motion.toward(State(z), a, b)), b, c)
              for z, a, b, c in zip(before, starts, ends, after)]
    clear = [m for m in curves if grid.segments_free(m.path()[0][:-1], m.path()[0][1:]).all()]
    blocked = [not grid.segments_free(*m.brakes(0.0)).all() for m in clear]
    sets = [(f"every {s:g} s", s) for s in (0.1, FORESIGHT_S, 0.5)] + [("first and last scans only", 1e9)]
    caught = []
    for name, every_s in sets:
        seen = sum(b and not grid.segments_free(*m.brakes(every_s)).all() for m, b in zip(clear, blocked))
        caught.append(f"{name}: {seen}")
    print(f"  ways to rest foreseen: of {len(clear)} clear curves, {sum(blocked)} have one that leaves the map "
          f"braking from every scan; caught {', '.join(caught)}")


def small_batches(grid, lo, hi, rng) -> None:
    """Wall time of one `segments_free` call on a few short segments (the
    loop's size of batch at every scan) and on a thousand."""
    for n in (4, 64, 1024):
        a = lo + rng.random((n, 3)) * (hi - lo)
        b = a + rng.normal(size=(n, 3)) * 0.1
        wall = []
        for _ in range(300):
            t = time.perf_counter()
            grid.segments_free(a, b)
            wall.append(time.perf_counter() - t)
        print(f"  segments_free of {n:>4} short segments: median {np.median(wall) * 1e6:.1f} us wall")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--moves", type=int, default=2000)
    ap.add_argument("--scene", default="rescue")
    args = ap.parse_args()
    scene = load_scene(args.scene)
    grid = ground_truth_grid(GroundTruth.of(scene))
    print(f"machine: {machine()}")
    ref = yardstick(grid)
    print(f"yardstick (1e6 grid point queries): median {statistics.median(ref) * 1e3:.1f} ms wall")

    rng = np.random.default_rng(0)
    lo, hi = np.asarray(scene.bounds.min), np.asarray(scene.bounds.max)
    starts = lo + rng.random((args.moves, 3)) * (hi - lo)
    def steps() -> np.ndarray:
        s = rng.normal(size=(args.moves, 3))
        return s * (rng.uniform(0.2, 4.0, args.moves) / np.linalg.norm(s, axis=1))[:, None]

    ends = starts + steps()
    before, after = starts - steps(), ends + steps()
    rate = scene.sensor.params.rate_hz
    print(f"{args.moves} moves of 0.2-4 m, scans at {rate:g} Hz, cruise {scene.vehicle.speed:g} m/s, "
          f"{scene.vehicle.max_accel:g} m/s^2, {scene.vehicle.max_jerk:g} m/s^3")
    for motion in ("linear", "stop", "smooth"):
        cpu = one_move_cpu(Motion(motion, scene.vehicle, rate), grid, before, starts, ends, after)
        print(f"  one move + its check, {motion:<6}: median {np.median(cpu) * 1e3:.3f} ms CPU, "
              f"p95 {np.percentile(cpu, 95) * 1e3:.3f} ms")

    foresight(Motion("smooth", scene.vehicle, rate), grid, before, starts, ends, after)
    small_batches(grid, lo, hi, rng)

    for motion in ("linear", "stop", "smooth"):
        flown = scene.replace(loop={**scene.loop.model_dump(), "motion": motion})
        t = time.process_time()
        r = fly(flown, seed=0, map_mode="sensor")
        cpu = time.process_time() - t
        print(f"  blind flight of {scene.name}, {motion:<6}: {'reached' if r.success else 'FAILED'}, "
              f"{r.sim_time_s:.1f} s simulated, {cpu:.2f} s CPU, {cpu / r.sim_time_s:.4f} s CPU per simulated s")


if __name__ == "__main__":
    main()
