"""The study's overhead per trial of `sarpath tune`: the time Optuna's
sampler, pruner and storage take, as a share of the time of the trial's
flights (target <= 5 %).

    .venv/bin/python benchmarks/bench_tune.py [--planner gprm] [--scenes maze,rescue] [--trials 30] [--seeds 2]

A study as `sarpath tune` runs it (TPE, the median pruner, a journal file,
flights through the bench's store), in a fresh temporary folder so every
flight is flown. A trial's flights are the time inside `Fleet.fly` (the
bench's specifications, flights and store writes); everything else in the
study's wall time (drawing parameters, reporting, pruning, the journal's
writes, judging the flights) is counted as overhead. Prints the share over
the first 10 trials (TPE's random start) and over the rest (TPE's model).
"""

from __future__ import annotations

import argparse
import os

# One core per flight, as `sarpath bench` flies them; before the core loads.
os.environ.setdefault("RAYON_NUM_THREADS", "1")

import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import optuna  # noqa: E402

from common import machine  # noqa: E402
from sarpath.bench import Store  # noqa: E402
from sarpath.planners import planner_class  # noqa: E402
from sarpath.tune.flights import Fleet  # noqa: E402
from sarpath.tune.space import declared_space  # noqa: E402
from sarpath.tune.spacefile import narrow  # noqa: E402
from sarpath.tune.study import Settings, objective, open_storage, open_study, run_study  # noqa: E402

#: a space of flights that take tenths of a second, not minutes (the declared one reaches 10^5 samples)
NARROW = {"gprm": {"samples_per_cell": {"low": 1, "high": 4}, "k_neighbours": {"low": 5, "high": 30},
                   "cell_size": {"low": 0.5, "high": 2.0, "log": True}}}


class TimedFleet(Fleet):
    """A fleet that adds up the wall time of each trial's flights."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.per_trial: list[float] = [0.0]

    def fly(self, scene, overrides, seeds):
        started = time.perf_counter()
        try:
            return super().fly(scene, overrides, seeds)
        finally:
            self.per_trial[-1] += time.perf_counter() - started


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--planner", default="gprm")
    ap.add_argument("--scenes", default="maze,rescue")
    ap.add_argument("--trials", type=int, default=30)
    ap.add_argument("--seeds", type=int, default=2)
    a = ap.parse_args()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    cls = planner_class(a.planner)
    space = narrow(declared_space(cls), NARROW.get(a.planner, {}), cls)
    settings = Settings(cls.name, tuple(a.scenes.split(",")), a.seeds, "ground_truth", space)
    with tempfile.TemporaryDirectory() as tmp, Store(Path(tmp) / "bench.db") as store:
        fleet = TimedFleet(cls.name, "ground_truth", store)
        study = open_study(settings, open_storage(None, Path(tmp)))
        ends: list[float] = []

        def on_trial(s: optuna.Study, t: optuna.trial.FrozenTrial) -> None:
            ends.append(time.perf_counter())
            fleet.per_trial.append(0.0)

        started = time.perf_counter()
        run_study(study, a.trials, objective(settings, fleet), on_trial)
        pruned = sum(t.state.name == "PRUNED" for t in study.trials)
    walls = [b - e for b, e in zip(ends, [started, *ends])]
    flights = fleet.per_trial[:len(walls)]
    print(machine())
    print(f"{a.planner} on {a.scenes}, ground truth, {a.seeds} seeds a trial, {len(walls)} trials "
          f"({pruned} pruned), {fleet.tally.flown} flights")
    for label, lo, hi in (("trials 1-10 (random start)", 0, 10), (f"trials 11-{len(walls)} (TPE)", 10, len(walls)),
                          ("all trials", 0, len(walls))):
        wall, flown = sum(walls[lo:hi]), sum(flights[lo:hi])
        if flown > 0:
            print(f"{label}: flights {1e3 * flown / (hi - lo):.1f} ms a trial, study overhead "
                  f"{1e3 * (wall - flown) / (hi - lo):.1f} ms a trial = {100 * (wall - flown) / flown:.2f} % "
                  f"of the flights (target <= 5 %)")


if __name__ == "__main__":
    main()
