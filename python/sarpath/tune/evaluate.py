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
from sarpath.bench.significance import median_ci, sign_test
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


#: scenes a verdict reads an interval over, at the least
MIN_SCENES = 3


@dataclass(frozen=True)
class Comparison:
    """The tuned parameters against the defaults, scene by scene."""

    tuned: list[SceneResult]
    default: list[SceneResult]

    def success(self) -> tuple[float, float, float]:
        """Tuned minus default success, the mean over scenes of each scene's difference (the same scenes
        flown both ways: paired), with its 95 % bootstrap interval."""
        default = {s.scene: s.success for s in self.default}
        return median_ci([s.success - default[s.scene] for s in self.tuned if s.scene in default], stat=np.mean)

    def ratios(self) -> list[float]:
        """Per scene where both reached: tuned distance / default distance (below 1: tuned is shorter)."""
        default = {s.scene: s.distance for s in self.default}
        return [s.distance / d for s in self.tuned if s.distance is not None and (d := default.get(s.scene))]

    def distance(self) -> tuple[float, float, float]:
        """The median over scenes of the paired ratio, with its 95 % bootstrap interval."""
        return median_ci(self.ratios())

    def sign_p(self) -> float:
        return sign_test(self.ratios()).p

    def verdict(self) -> str:
        """`ahead` when the tuned parameters beat the defaults by the scene-level intervals: in success
        (its interval above 0), or in distance at a success not lower (the ratio's interval below 1);
        `behind` the mirror image; `level` otherwise. Each reading needs `MIN_SCENES` scenes: a bootstrap
        over one or two is no interval."""
        gain, low, high = self.success() if len(self.tuned) >= MIN_SCENES else (math.nan,) * 3
        _, ratio_low, ratio_high = self.distance() if len(self.ratios()) >= MIN_SCENES else (math.nan,) * 3
        if low > 0 or (gain >= 0 and ratio_high < 1):
            return "ahead"
        if high < 0 or (gain <= 0 and ratio_low > 1):
            return "behind"
        return "level"

    def summary(self) -> dict[str, object]:
        """The comparison as plain data (`tune.json`)."""
        default = {s.scene: s for s in self.default}
        return {"verdict": self.verdict(),
                "success": {"tuned": mean_success(self.tuned), "default": mean_success(self.default),
                            "difference": self.success()},
                "distance_ratio": {"median": self.distance(), "scenes": len(self.ratios()),
                                   "sign_p": self.sign_p()},
                "scenes": [{"scene": s.scene, "flights": s.flights,
                            "tuned": {"success": s.success, "distance": s.distance},
                            "default": {"success": default[s.scene].success, "distance": default[s.scene].distance}}
                           for s in self.tuned if s.scene in default]}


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
