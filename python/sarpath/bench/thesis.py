"""The thesis' own results (tables 6.3-6.5: one run per configuration,
Matlab on an Intel i7-4700HQ), shown beside ours in the report."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ThesisRun:
    mean_planning_s: float
    total_planning_s: float
    iterations: int
    distance_m: float
    #: the configuration rows as the thesis prints them
    samples_neighbours: str
    grid: str
    paths_accept: str


THESIS_RESULTS: dict[tuple[str, str], ThesisRun] = {
    ("window", "prm"): ThesisRun(0.1646, 2.140, 13, 64.97, "50, 10", "-", "1"),
    ("window", "gprm"): ThesisRun(0.0846, 2.284, 27, 51.74, "1 per cell, 10", "6x8, 1 m", "1"),
    ("window", "pprm"): ThesisRun(0.1193, 0.597, 5, 40.76, "50, 10", "-", "2, 50 %"),
    ("maze", "prm"): ThesisRun(0.1694, 7.454, 44, 143.12, "50, 15", "-", "1"),
    ("maze", "gprm"): ThesisRun(0.4899, 33.31, 68, 77.72, "1 per cell, 15", "8x24, 1 m", "1"),
    ("maze", "pprm"): ThesisRun(0.1457, 2.331, 16, 97.30, "50, 15", "-", "-"),
    ("rescue", "prm"): ThesisRun(9.218, 294.98, 32, 47.63, "400, 15", "-", "1"),
    ("rescue", "gprm"): ThesisRun(2.877, 89.17, 31, 44.24, "1 per cell, 15", "12x24, 1 m", "1"),
    ("rescue", "pprm"): ThesisRun(9.425, 405.28, 43, 40.91, "400, 15", "-", "2, 25 %"),
}


def thesis_result(scene: str, planner: str) -> ThesisRun | None:
    """The thesis' run of `planner` (its default configuration) in `scene`, if it has one."""
    return THESIS_RESULTS.get((scene, planner))
