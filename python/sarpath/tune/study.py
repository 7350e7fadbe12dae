"""The Optuna study: its storage (a journal file in the output folder, or
any RDB URL many workers share), its sampler (TPE, seeded), its pruner and
the objective that flies a trial scene by scene."""

from __future__ import annotations

import hashlib
import json
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import optuna
from optuna.storages import BaseStorage, JournalStorage, RDBStorage, RetryHeartbeatStaleTrialCallback
from optuna.storages.journal import JournalFileBackend
from optuna.trial import FrozenTrial, TrialState

from sarpath.planners import ParameterError, planner_class
from sarpath.tune.flights import Fleet
from sarpath.tune.score import DIRECTIONS, INVALID, judge, score_of_values
from sarpath.tune.space import Space, default_values, overrides

#: the default storage's file in the output folder
JOURNAL = "study.journal"
#: trials that count towards --trials
FINISHED = (TrialState.COMPLETE, TrialState.PRUNED)
#: an RDB worker that stops beating for this long (s) lost its trial, which is flown again
HEARTBEAT_S, GRACE_S = 30, 120


class StorageError(ValueError):
    """A storage that cannot be opened: one plain line."""


def open_storage(url: str | None, out: Path) -> BaseStorage:
    """`url` as Optuna storage: an RDB URL (`sqlite:///x.db`, `postgresql://...`), else a journal file
    path; None is OUT/study.journal."""
    try:
        if url is not None and "://" in url:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)  # heartbeats, since 2.8
                return RDBStorage(url, heartbeat_interval=HEARTBEAT_S, grace_period=GRACE_S,
                                  heartbeat_stale_trial_callback=RetryHeartbeatStaleTrialCallback())
        path = Path(url) if url is not None else out / JOURNAL
        if not path.parent.is_dir():
            raise OSError(f"there is no folder {path.parent}")
        return JournalStorage(JournalFileBackend(str(path)))
    except Exception as e:  # noqa: BLE001 - drivers raise their own kinds (sqlalchemy, psycopg, OSError)
        first = (str(e).strip().splitlines() or [type(e).__name__])[0]
        raise StorageError(f"cannot open the study storage {url or out / JOURNAL}: {first}") from None


@dataclass(frozen=True)
class Settings:
    """What defines a study: a resumed study must be the same one."""

    planner: str
    #: scene references as the bench takes them (built-in names, absolute paths)
    scenes: tuple[str, ...]
    seeds_per_trial: int
    map_mode: str | None
    space: Space
    multi: bool = False
    #: the sampler's seed
    seed: int = 0

    @property
    def tuning_seeds(self) -> list[int]:
        return list(range(self.seeds_per_trial))

    def name(self) -> str:
        """The study's name: the planner and a digest of what it is tuned on and over."""
        what = {"scenes": self.scenes, "k": self.seeds_per_trial, "map": self.map_mode, "multi": self.multi,
                "space": {k: d.show() for k, d in sorted(self.space.items())}}
        return f"{self.planner}-{hashlib.sha256(json.dumps(what).encode()).hexdigest()[:10]}"


def open_study(settings: Settings, storage: BaseStorage) -> optuna.Study:
    """The study, created or resumed. In a journal file one process runs the study (the output
    folder is locked), so a trial left running was killed: it is failed and flown again."""
    sampler = optuna.samplers.TPESampler(seed=settings.seed)
    if settings.multi:
        study = optuna.create_study(storage=storage, study_name=settings.name(), sampler=sampler,
                                    directions=list(DIRECTIONS), load_if_exists=True)
    else:
        study = optuna.create_study(storage=storage, study_name=settings.name(), sampler=sampler,
                                    pruner=optuna.pruners.MedianPruner(n_startup_trials=3),
                                    direction="minimize", load_if_exists=True)
    if not study.get_trials(deepcopy=False):
        study.enqueue_trial(default_values(planner_class(settings.planner), settings.space))
    if isinstance(storage, JournalStorage):
        for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
            storage.set_trial_state_values(t._trial_id, TrialState.FAIL)
            study.enqueue_trial(t.params)
    return study


def objective(settings: Settings, fleet: Fleet,
              on_scene: Callable[[int], None] = lambda step: None) -> Callable[[optuna.Trial], Any]:
    """A trial: parameters from the space, then each scene's tuning seeds flown; a single-objective
    trial reports its score after each scene so the pruner can stop it."""

    def run(trial: optuna.Trial) -> Any:
        chosen = overrides({name: d.suggest(trial) for name, d in settings.space.items()})
        trial.set_user_attr("overrides", chosen)
        rows = []
        for step, scene in enumerate(settings.scenes):
            try:
                rows += fleet.fly(scene, chosen, settings.tuning_seeds)
            except ParameterError as e:
                # parameters valid alone but not together (max_samples < n_samples), or not in this scene
                trial.set_user_attr("refused", str(e))
                return INVALID.values if settings.multi else INVALID.score
            on_scene(step)
            judged = judge(rows)
            if not settings.multi:
                trial.report(judged.score, step)
                if trial.should_prune():
                    raise optuna.TrialPruned()
        trial.set_user_attr("success", judged.success)
        trial.set_user_attr("distance", judged.distance)
        trial.set_user_attr("plan_s", judged.plan_s)
        return judged.values if settings.multi else judged.score

    return run


def finished(study: optuna.Study) -> int:
    return len(study.get_trials(deepcopy=False, states=FINISHED))


def run_study(study: optuna.Study, trials: int, run: Callable[[optuna.Trial], Any],
              on_trial: Callable[[optuna.Study, FrozenTrial], None]) -> None:
    """Run trials until the study has `trials` finished ones (counting those stored before,
    and those of other workers on a shared storage)."""
    left = trials - finished(study)
    if left > 0:
        stop = optuna.study.MaxTrialsCallback(trials, states=FINISHED)
        study.optimize(run, n_trials=left, callbacks=[on_trial, stop])


def best_trial(study: optuna.Study) -> FrozenTrial:
    """The best trial; of a multi-objective study, the one of its Pareto front with the best
    lexicographic score."""
    if len(study.directions) > 1:
        return min(study.best_trials, key=lambda t: score_of_values(tuple(t.values)))
    return study.best_trial
