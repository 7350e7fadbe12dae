"""A benchmark session: skip what the store already has, run the rest on
an executor, store each record as it arrives (so an interrupted campaign
resumes where it stopped). SIGINT and SIGTERM stop it cleanly: the workers
are stopped, the runs that ended are stored, and :class:`Interrupted` says
how many."""

from __future__ import annotations

import signal
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from types import FrameType
from typing import Callable, Iterator

from sarpath.bench.campaign import RunSpec
from sarpath.bench.execute import executor, machine
from sarpath.bench.record import RunRecord
from sarpath.bench.store import Store
from sarpath.scenario import load_scene


@dataclass
class SessionResult:
    done: int
    skipped: int
    failed: int
    wall_s: float
    #: runs the wall-clock guard stopped: not stored, flown again next time
    no_result: int = 0


class Interrupted(Exception):
    """The campaign was stopped by a signal after storing `stored` runs."""

    def __init__(self, stored: int, signal_name: str):
        super().__init__(f"interrupted by {signal_name}: {stored} runs stored, rerun the same command to resume")
        self.stored = stored
        self.signal_name = signal_name


class _Terminated(BaseException):
    """SIGTERM, raised where the main thread is, like KeyboardInterrupt."""


@contextmanager
def _sigterm_raises() -> Iterator[None]:
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: FrameType | None) -> None:
        raise _Terminated()

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run_campaign(specs: list[RunSpec], store: Store, executor_name: str = "local", jobs: int = 1,
                 on_record: Callable[[RunRecord], None] | None = None) -> SessionResult:
    started = time.time()
    for spec in {s.scene_hash: s for s in specs}.values():
        store.add_scene(spec.scene_hash, load_scene(spec.scene_ref), spec.scene_ref)
    have = store.done_keys()
    # seed by seed, so an interrupted campaign has every pair at about the same number of seeds
    todo = sorted((s for s in specs if s.key not in have), key=lambda s: s.seed)
    run: Callable[[list[RunSpec]], Iterator[RunRecord]] = executor(executor_name, jobs)
    done = failed = no_result = 0
    stopped_by = None
    with _sigterm_raises():
        try:
            for record in run(todo) if todo else ():
                if record.no_result:
                    no_result += 1
                else:
                    store.add(record)
                    done += 1
                    failed += not record.run.success
                if on_record is not None:
                    on_record(record)
        except KeyboardInterrupt:
            stopped_by = "SIGINT"
        except _Terminated:
            stopped_by = "SIGTERM"
    store.add_session(started, done, len(specs) - len(todo), jobs, executor_name, machine(), " ".join(sys.argv))
    if stopped_by is not None:
        # counted in the store: the signal may land between a run's commit and `done += 1`
        raise Interrupted(len(store.done_keys() & {s.key for s in specs}), stopped_by)
    return SessionResult(done, len(specs) - len(todo), failed, time.time() - started, no_result)
