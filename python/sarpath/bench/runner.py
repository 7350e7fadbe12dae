"""A benchmark session: skip what the store already has, run the rest on
an executor, store each record as it arrives (so an interrupted campaign
resumes where it stopped)."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import Callable, Iterator

from sarpath.bench.campaign import RunSpec
from sarpath.bench.execute import Record, executor, machine
from sarpath.bench.store import Store
from sarpath.scenario import load_scene


@dataclass
class SessionResult:
    done: int
    skipped: int
    failed: int
    wall_s: float


def run_campaign(specs: list[RunSpec], store: Store, executor_name: str = "local", jobs: int = 1,
                 on_record: Callable[[Record], None] | None = None) -> SessionResult:
    started = time.time()
    for spec in {s.scene_hash: s for s in specs}.values():
        store.add_scene(spec.scene_hash, load_scene(spec.scene_ref), spec.scene_ref)
    have = store.done_keys()
    # seed by seed, so an interrupted campaign has every pair at about the same number of seeds
    todo = sorted((s for s in specs if s.key not in have), key=lambda s: s.seed)
    run: Callable[[list[RunSpec]], Iterator[Record]] = executor(executor_name, jobs)
    done = failed = 0
    for record in run(todo) if todo else ():
        store.add(record)
        done += 1
        failed += not record["run"]["success"]
        if on_record is not None:
            on_record(record)
    store.add_session(started, done, len(specs) - len(todo), jobs, executor_name, machine(), " ".join(sys.argv))
    return SessionResult(done, len(specs) - len(todo), failed, time.time() - started)
