"""The thesis' own results (tables 6.3-6.5: one run per configuration,
Matlab on an Intel i7-4700HQ), shown beside ours in the report."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class ThesisRun:
    mean_planning_s: float
    total_planning_s: float
    iterations: int
    distance_m: float
    #: the thesis' configuration, by the row labels of our parameter tables
    config: dict[str, str] = field(default_factory=dict)


def _prm(samples: int, k: int) -> dict[str, str]:
    return {"Samples": str(samples), "Neighbours": str(k)}


def _gprm(k: int, cells: str) -> dict[str, str]:
    return {"Samples per cell": "1", "Neighbours": str(k), "Grid (X*Y cells)": cells, "Cell size (m)": "1"}


THESIS_RESULTS: dict[tuple[str, str], ThesisRun] = {
    ("window", "prm"): ThesisRun(0.1646, 2.140, 13, 64.97, _prm(50, 10)),
    ("window", "gprm"): ThesisRun(0.0846, 2.284, 27, 51.74, _gprm(10, "6x8")),
    ("window", "pprm"): ThesisRun(0.1193, 0.597, 5, 40.76,
                                  _prm(50, 10) | {"Paths": "2", "Accept probability": "0.5"}),
    ("maze", "prm"): ThesisRun(0.1694, 7.454, 44, 143.12, _prm(50, 15)),
    ("maze", "gprm"): ThesisRun(0.4899, 33.31, 68, 77.72, _gprm(15, "8x24")),
    ("maze", "pprm"): ThesisRun(0.1457, 2.331, 16, 97.30,
                                _prm(50, 15) | {"Paths": "2", "Accept probability": "0.5"}),
    ("rescue", "prm"): ThesisRun(9.218, 294.98, 32, 47.63, _prm(400, 15)),
    ("rescue", "gprm"): ThesisRun(2.877, 89.17, 31, 44.24, _gprm(15, "12x24")),
    ("rescue", "pprm"): ThesisRun(9.425, 405.28, 43, 40.91,
                                  _prm(400, 15) | {"Paths": "2", "Accept probability": "0.25"}),
}


def thesis_result(scene: str, planner: str) -> ThesisRun | None:
    """The thesis' run of `planner` (its default configuration) in `scene`, if it has one."""
    return THESIS_RESULTS.get((scene, planner))
