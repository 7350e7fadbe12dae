"""The exact checker (the independent judge of every flown segment): how
long it takes per segment among many obstacles, as a real OctoMap site has
them (10^4-10^5 boxes). Medians of 5 rounds, wall and CPU time.

    .venv/bin/python benchmarks/bench_exact.py [--core PATH]

`--core` times another build of the compiled core (a `_core` shared
library, e.g. one built at another commit), the same obstacles and the same
segments, so two builds compare as a ratio measured in one sitting; the
checksum of the distances must then agree.
"""

from __future__ import annotations

import argparse
import importlib.machinery
import importlib.util
import time

import numpy as np


def load_core(path: str | None):
    if path is None:
        from sarpath import _core
        return _core
    loader = importlib.machinery.ExtensionFileLoader("sarpath._core", path)
    spec = importlib.util.spec_from_loader("sarpath._core", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--core", help="path of another build of sarpath._core")
    ap.add_argument("--boxes", type=int, default=20_000)
    ap.add_argument("--segments", type=int, default=20_000)
    args = ap.parse_args()
    core = load_core(args.core)
    rng = np.random.default_rng(0)
    centres = rng.uniform([0, 0, 0], [60, 60, 6], (args.boxes, 3))
    obstacles = core.Obstacles(centres, np.full((args.boxes, 3), 0.05), np.tile(np.eye(3), (args.boxes, 1, 1)),
                               [], [], [])
    judge = core.ExactChecker(obstacles, [0, 0, 0], [60, 60, 6], 0.3)
    a = rng.uniform([0, 0, 0], [60, 60, 6], (args.segments, 3))
    b = a + rng.normal(0, 1.0, a.shape)
    judge.segments_distance(a[:100], b[:100])
    rounds = []
    for _ in range(5):
        wall, cpu = time.perf_counter(), time.process_time()
        d = judge.segments_distance(a, b)
        rounds.append((time.perf_counter() - wall, time.process_time() - cpu))
    wall, cpu = np.median(np.array(rounds), axis=0)
    print(f"{args.boxes} boxes, {args.segments} segments of ~1.7 m: median wall {wall:.4f} s, cpu {cpu:.4f} s "
          f"({1e6 * cpu / args.segments:.2f} us cpu per segment); checksum {np.sum(np.minimum(d, 1e3)):.12g}")


if __name__ == "__main__":
    main()
