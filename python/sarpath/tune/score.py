"""How a set of flights is judged: success rate, then distance, then
planning time, as three objectives or one lexicographic score.

    score = 10^4 (1 - s) + d / (1 + d) + 10^-6 t / (1 + t)

s: the share of flights that reached the goal (the exact checker's
verdict), d: the median over reaching flights of distance / reference (the
distance in metres for a scene without a reference; infinite, so the term
is 1, when none reached), t: the median over flights of the mean planning
time per iteration, in seconds. Each term is below 1 and the weights step
by 10^4 to 10^6, so with up to 10^4 flights in a trial one more success
outweighs any distance, and a distance difference outweighs planning time
unless it is below about 10^-6 (then it is a tie that time breaks). Lower
is better.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Literal

import numpy as np

from sarpath.bench.record import RunRow

SUCCESS_WEIGHT = 1e4
TIME_WEIGHT = 1e-6
#: the multi-objective study's directions: success, distance, planning time
DIRECTIONS: tuple[Literal["maximize", "minimize"], ...] = ("maximize", "minimize", "minimize")
#: a multi-objective trial's distance when no flight reached, and its planning time when nothing flew
WORST_VALUE = 1e6


def distance(run: RunRow) -> float | None:
    """Distance / reference, or the distance in metres without a reference."""
    return run.distance_ratio if run.distance_ratio is not None else run.distance_m


@dataclass(frozen=True)
class Judged:
    flights: int
    success: float
    #: median distance / reference of the flights that reached (inf: none did)
    distance: float
    #: median of the flights' mean planning time per iteration (s)
    plan_s: float

    @property
    def score(self) -> float:
        d_term = 1.0 if math.isinf(self.distance) else self.distance / (1.0 + self.distance)
        t_term = 1.0 if math.isinf(self.plan_s) else self.plan_s / (1.0 + self.plan_s)
        return SUCCESS_WEIGHT * (1.0 - self.success) + d_term + TIME_WEIGHT * t_term

    @property
    def values(self) -> tuple[float, float, float]:
        """The multi-objective study's values, infinities as a large finite value
        (Optuna's Pareto front needs finite values to compare)."""
        return self.success, min(self.distance, WORST_VALUE), min(self.plan_s, WORST_VALUE)


#: what no flight (parameters the planner refuses together) scores: worse than any flown
INVALID = Judged(0, 0.0, math.inf, math.inf)


def judge(runs: Iterable[RunRow]) -> Judged:
    rows = list(runs)
    if not rows:
        return INVALID
    reached = [d for r in rows if r.success and (d := distance(r)) is not None]
    times = [r.plan_mean_s for r in rows if r.plan_mean_s is not None]
    return Judged(len(rows), sum(r.success for r in rows) / len(rows),
                  float(np.median(reached)) if reached else math.inf,
                  float(np.median(times)) if times else 0.0)


def score_of_values(values: tuple[float, float, float]) -> float:
    """The lexicographic score of a multi-objective trial's values, to pick one trial from its Pareto front."""
    s, d, t = values
    return Judged(1, s, math.inf if d >= WORST_VALUE else d, math.inf if t >= WORST_VALUE else t).score
