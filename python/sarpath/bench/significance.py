"""Statistical tests for comparing planners across seeds, without SciPy:
Mann-Whitney U (exact for small samples without ties, normal otherwise),
the exact sign test of paired ratios, a seeded bootstrap confidence
interval of a difference, and a seeded permutation Kruskal-Wallis test
across several groups."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable, Sequence

import numpy as np


@dataclass(frozen=True)
class TestResult:
    statistic: float
    p: float
    #: what the statistic is ("U", "H", ...)
    name: str


def _ranks(values: np.ndarray) -> np.ndarray:
    """Ranks 1..n, ties given their mean rank."""
    order = np.argsort(values, kind="stable")
    ranks = np.empty(len(values))
    sorted_v = values[order]
    i = 0
    while i < len(values):
        j = i
        while j + 1 < len(values) and sorted_v[j + 1] == sorted_v[i]:
            j += 1
        ranks[order[i:j + 1]] = 0.5 * (i + j) + 1.0
        i = j + 1
    return ranks


@lru_cache(maxsize=256)
def _u_counts(m: int, n: int) -> tuple[int, ...]:
    """How many of the C(m+n, m) orderings give each U = 0..m n (no ties)."""
    if m == 0 or n == 0:
        return (1,)
    # f(m, n, u) = f(m - 1, n, u - n) + f(m, n - 1, u)
    a, b = _u_counts(m - 1, n), _u_counts(m, n - 1)
    out = [0] * (m * n + 1)
    for u, c in enumerate(a):
        out[u + n] += c
    for u, c in enumerate(b):
        out[u] += c
    return tuple(out)


def mann_whitney(a: Sequence[float], b: Sequence[float]) -> TestResult:
    """Two-sided Mann-Whitney U test of `a` against `b`; U counts the pairs
    where `a` is larger (ties half). Exact without ties for up to 50 values,
    else the normal approximation with tie and continuity corrections."""
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    m, n = len(x), len(y)
    if m == 0 or n == 0:
        return TestResult(math.nan, math.nan, "U")
    ranks = _ranks(np.concatenate([x, y]))
    u = float(ranks[:m].sum() - m * (m + 1) / 2)
    tied = len(np.unique(np.concatenate([x, y]))) < m + n
    if not tied and m + n <= 50:
        counts = np.asarray(_u_counts(m, n), dtype=np.float64)
        total = counts.sum()
        k = int(round(min(u, m * n - u)))
        p = min(1.0, 2.0 * counts[:k + 1].sum() / total)
        return TestResult(u, p, "U")
    values = np.concatenate([x, y])
    _, tie_sizes = np.unique(values, return_counts=True)
    big_n = m + n
    var = m * n / 12.0 * ((big_n + 1) - (tie_sizes ** 3 - tie_sizes).sum() / (big_n * (big_n - 1)))
    if var <= 0:
        return TestResult(u, 1.0, "U")
    z = (abs(u - m * n / 2.0) - 0.5) / math.sqrt(var)
    p = min(1.0, math.erfc(max(z, 0.0) / math.sqrt(2.0)))
    return TestResult(u, p, "U")


def sign_test(ratios: Sequence[float]) -> TestResult:
    """Exact two-sided sign test that paired ratios lie above 1 as often as
    below (ties dropped); the statistic is how many lie above. With few
    pairs it says whether a lead in the median could be chance."""
    x = np.asarray(ratios, dtype=np.float64)
    above, below = int((x > 1).sum()), int((x < 1).sum())
    n = above + below
    if n == 0:
        return TestResult(0.0, 1.0, "above 1")
    tail = sum(math.comb(n, k) for k in range(max(above, below), n + 1)) / 2 ** n
    return TestResult(float(above), min(1.0, 2.0 * tail), "above 1")


def bootstrap_ci(a: Sequence[float], b: Sequence[float], stat: Callable[[np.ndarray], float] = np.median,
                 n_boot: int = 2000, seed: int = 0, level: float = 0.95) -> tuple[float, float, float]:
    """`stat(a) - stat(b)` and its percentile bootstrap interval at `level`,
    resampling each group with replacement (seeded: the same data give the
    same interval)."""
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if len(x) == 0 or len(y) == 0:
        return math.nan, math.nan, math.nan
    rng = np.random.default_rng(seed)
    diffs = np.array([stat(rng.choice(x, len(x))) - stat(rng.choice(y, len(y))) for _ in range(n_boot)])
    lo, hi = np.percentile(diffs, [50 * (1 - level), 50 * (1 + level)])
    return float(stat(x) - stat(y)), float(lo), float(hi)


def median_ci(a: Sequence[float], n_boot: int = 2000, seed: int = 0, level: float = 0.95,
              stat: Callable[..., np.ndarray] = np.median) -> tuple[float, float, float]:
    """The median (or `stat`, taking numpy's `axis`) of `a` and its
    percentile bootstrap interval at `level` (seeded), for one sample such
    as paired ratios or paired differences."""
    x = np.asarray(a, dtype=np.float64)
    if len(x) == 0:
        return math.nan, math.nan, math.nan
    rng = np.random.default_rng(seed)
    values = stat(rng.choice(x, (n_boot, len(x))), axis=1)
    lo, hi = np.percentile(values, [50 * (1 - level), 50 * (1 + level)])
    return float(stat(x)), float(lo), float(hi)


def kruskal_wallis(groups: Sequence[Sequence[float]], n_perm: int = 2000, seed: int = 0) -> TestResult:
    """Kruskal-Wallis H across `groups`, its p-value by permutation of the
    pooled values (seeded)."""
    data = [np.asarray(g, dtype=np.float64) for g in groups if len(g)]
    if len(data) < 2:
        return TestResult(math.nan, math.nan, "H")
    pooled = np.concatenate(data)
    sizes = np.array([len(g) for g in data])
    bounds = np.cumsum(sizes)[:-1]

    def h(values: np.ndarray) -> float:
        ranks = _ranks(values)
        n = len(values)
        means = np.array([r.mean() for r in np.split(ranks, bounds)])
        return float(12.0 / (n * (n + 1)) * (sizes * (means - (n + 1) / 2.0) ** 2).sum())

    observed = h(pooled)
    rng = np.random.default_rng(seed)
    at_least = sum(h(rng.permutation(pooled)) >= observed - 1e-12 for _ in range(n_perm))
    return TestResult(observed, (at_least + 1) / (n_perm + 1), "H")
