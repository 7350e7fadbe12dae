"""Summary statistics across seeds: mean with a Student-t 95 % confidence
interval, median and 95th percentile.

The t quantiles are the textbook table (two-sided 95 %); between tabulated
degrees of freedom the next lower one is used, which widens the interval a
little rather than narrowing it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable

import numpy as np

# two-sided 95 % Student-t quantiles t_{0.975, df}
_T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262,
         10: 2.228, 11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131, 16: 2.120, 17: 2.110,
         18: 2.101, 19: 2.093, 20: 2.086, 21: 2.080, 22: 2.074, 23: 2.069, 24: 2.064, 25: 2.060,
         26: 2.056, 27: 2.052, 28: 2.048, 29: 2.045, 30: 2.042, 40: 2.021, 60: 2.000, 120: 1.980}
_Z975 = 1.960


def t_quantile_975(df: int) -> float:
    """t_{0.975} for `df` degrees of freedom (df >= 1)."""
    if df < 1:
        raise ValueError(f"degrees of freedom must be at least 1, got {df}")
    if df in _T975:
        return _T975[df]
    lower = [d for d in _T975 if d < df]
    return _T975[max(lower)] if df <= 120 else _Z975


@dataclass(frozen=True)
class Summary:
    n: int
    mean: float
    #: half-width of the 95 % confidence interval of the mean (nan when n < 2)
    ci95: float
    median: float
    p95: float
    std: float

    def show(self, scale: float = 1.0) -> str:
        """`mean ± ci` in the given unit scale, `-` without data."""
        if self.n == 0:
            return "-"
        if self.n < 2 or not math.isfinite(self.ci95):
            return fmt(self.mean * scale)
        decimals = _decimals(self.mean * scale)
        return f"{self.mean * scale:.{decimals}f} ± {self.ci95 * scale:.{decimals}f}"


def _decimals(x: float) -> int:
    """Enough decimals for three significant digits, none beyond 100."""
    a = abs(x)
    if a >= 100 or a == 0:
        return 0 if a >= 100 else 2
    return max(0, 2 - int(math.floor(math.log10(a))))


def fmt(x: float) -> str:
    """A number with about three significant digits, without exponents."""
    return f"{x:.{_decimals(x)}f}"


def summarize(values: Iterable[float | None]) -> Summary:
    """Mean, 95 % CI half-width, median, p95 and standard deviation of
    the finite values (NaN and None are left out)."""
    a = np.asarray([v for v in values if v is not None], dtype=np.float64)
    a = a[np.isfinite(a)]
    n = len(a)
    if n == 0:
        nan = float("nan")
        return Summary(0, nan, nan, nan, nan, nan)
    std = float(a.std(ddof=1)) if n > 1 else float("nan")
    ci = t_quantile_975(n - 1) * std / math.sqrt(n) if n > 1 else float("nan")
    return Summary(n, float(a.mean()), ci, float(np.median(a)), float(np.percentile(a, 95)), std)
