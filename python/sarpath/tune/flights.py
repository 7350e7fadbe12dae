"""Flying one configuration of the tuned planner, through `sarpath
bench`'s own path: its run specifications, executors and store, so each
flight is judged by the exact checker, kept in `bench.db`, and never flown
twice (a trial that repeats parameters, a resumed study and the evaluation
reuse what is stored)."""

from __future__ import annotations

from dataclasses import dataclass, field

from sarpath.bench import Store, expand, run_campaign
from sarpath.bench.campaign import Assignment
from sarpath.bench.record import RunRow


@dataclass
class Tally:
    flown: int = 0
    reused: int = 0


@dataclass
class Fleet:
    """Where the tuned planner flies: map, store and executor, shared by every trial and the evaluation."""

    planner: str
    map_mode: str | None
    store: Store
    executor: str = "local"
    jobs: int = 1
    tally: Tally = field(default_factory=Tally)

    def fly(self, scene: str, overrides: dict[str, str], seeds: list[int]) -> list[RunRow]:
        """The flights of `scene` with the planner at `overrides` (its defaults and the scene's
        preset otherwise), one per seed; ParameterError when the planner refuses them."""
        grid = [Assignment(self.planner, k, (v,)) for k, v in overrides.items()]
        specs = expand([scene], [self.planner], grid, seeds, self.map_mode)
        session = run_campaign(specs, self.store, self.executor, self.jobs)
        self.tally.flown += session.done
        self.tally.reused += session.skipped
        keys = [s.key for s in specs]
        return self.store.runs(f"run_key IN ({', '.join('?' * len(keys))})", keys)
