"""The held-out evaluation: the best parameters and the planner's defaults
flown on seeds the study never saw (and on any scenes given), compared
with the scene as the unit: seeds are averaged within a scene, and the
intervals are bootstraps over scenes (:mod:`sarpath.bench.significance`)."""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from sarpath.bench.record import RunRow
from sarpath.bench.significance import bootstrap_ci, median_ci, sign_test
from sarpath.tune.flights import Fleet
from sarpath.tune.score import distance


@dataclass(frozen=True)
class SceneResult:
    scene: str
    flights: int
    #: share of its seeds that reached the goal
    success: float
    #: mean distance / reference of the seeds that reached (None: none did)
    distance: float | None


def by_scene(rows: list[RunRow]) -> list[SceneResult]:
    groups: dict[str, list[RunRow]] = defaultdict(list)
    for r in rows:
        groups[r.scene].append(r)
    out = []
    for scene, runs in groups.items():
        reached = [d for r in runs if r.success and (d := distance(r)) is not None]
        out.append(SceneResult(scene, len(runs), sum(r.success for r in runs) / len(runs),
                               float(np.mean(reached)) if reached else None))
    return out


@dataclass(frozen=True)
class Comparison:
    """The tuned parameters against the defaults, scene by scene."""

    tuned: list[SceneResult]
    default: list[SceneResult]

    def success(self) -> tuple[float, float, float]:
        """Mean success over scenes, tuned minus default, with its 95 % bootstrap interval."""
        return bootstrap_ci([s.success for s in self.tuned], [s.success for s in self.default], stat=np.mean)

    def ratios(self) -> list[float]:
        """Per scene where both reached: tuned distance / default distance (below 1: tuned is shorter)."""
        default = {s.scene: s.distance for s in self.default}
        return [s.distance / d for s in self.tuned if s.distance is not None and (d := default.get(s.scene))]

    def distance(self) -> tuple[float, float, float]:
        """The median over scenes of the paired ratio, with its 95 % bootstrap interval."""
        return median_ci(self.ratios())

    def sign_p(self) -> float:
        return sign_test(self.ratios()).p


def evaluate(fleet: Fleet, scenes: list[str], tuned: dict[str, str], seeds: list[int]) -> Comparison:
    """Fly the tuned overrides and the defaults (with each scene's preset) on `scenes` x `seeds`."""
    tuned_rows: list[RunRow] = []
    default_rows: list[RunRow] = []
    for scene in scenes:
        tuned_rows += fleet.fly(scene, tuned, seeds)
        default_rows += fleet.fly(scene, {}, seeds)
    return Comparison(by_scene(tuned_rows), by_scene(default_rows))


def mean_success(results: list[SceneResult]) -> float:
    return float(np.mean([s.success for s in results])) if results else math.nan


def median_distance(results: list[SceneResult]) -> float:
    values = [s.distance for s in results if s.distance is not None]
    return float(np.median(values)) if values else math.nan
