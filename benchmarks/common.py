"""Shared timing helpers for the benchmarks: medians over repeats, and a
machine yardstick measured in the same run so figures compare as ratios."""

from __future__ import annotations

import os
import platform
import statistics
import time

import numpy as np


def machine() -> str:
    cpu = "unknown cpu"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def timings(fn, repeats: int, warmup: int = 3) -> np.ndarray:
    for _ in range(warmup):
        fn()
    out = np.empty(repeats)
    for i in range(repeats):
        t = time.perf_counter()
        fn()
        out[i] = time.perf_counter() - t
    return out


def describe(name: str, seconds: np.ndarray) -> str:
    ms = seconds * 1e3
    return (f"{name:<44} median {statistics.median(ms):9.3f} ms   p95 {np.percentile(ms, 95):9.3f} ms"
            f"   n={len(ms)}")


def yardstick(grid) -> np.ndarray:
    """One million batched point queries on `grid`: the same-run reference."""
    rng = np.random.default_rng(0)
    lo = np.asarray(grid.origin)
    hi = lo + np.asarray(grid.dims) * grid.resolution
    pts = lo + rng.random((1_000_000, 3)) * (hi - lo)
    return timings(lambda: grid.points_free(pts), repeats=5, warmup=1)
