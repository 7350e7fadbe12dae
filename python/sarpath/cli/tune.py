"""`sarpath tune`: the command-line front of :mod:`sarpath.tune`."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Optional

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from sarpath.cli.common import console, fail, split_list, writable_folder
from sarpath.planners import ParameterError
from sarpath.scenario import SceneError

if TYPE_CHECKING:
    import optuna

    from sarpath.tune.flights import Fleet
    from sarpath.tune.study import Settings

#: the suites whose scenes a study can be tuned on, by kind
TUNE_SUITES = ("generalization", "heldout")


def tune(
    scenes: Optional[str] = typer.Option(None, help="comma-separated scene names or files; with --suite, names "
                                                    "of its scenes"),
    suite: Optional[str] = typer.Option(None, help="tune on a suite's scenes: generalization | heldout"),
    kind: Optional[str] = typer.Option(None, help="with --suite: only its scenes of these kinds (maze,building)"),
    planner: str = typer.Option(..., help="the planner to tune (`sarpath planners` lists them)"),
    trials: int = typer.Option(20, help="trials in the study, counting those already stored"),
    seeds_per_trial: int = typer.Option(3, help="K: a trial flies seeds 0..K-1 of every scene"),
    eval_seeds: Optional[str] = typer.Option(None, help="held-out seeds of the evaluation (default K..K+4)"),
    eval_scenes: Optional[str] = typer.Option(None, help="scenes of the evaluation (default: the tuning "
                                                         "scenes); with --suite, names of its scenes"),
    space: Optional[Path] = typer.Option(None, help="YAML file narrowing the search space (docs/tuning.md)"),
    map_mode: Optional[str] = typer.Option(None, "--map", help="sensor | ground_truth (default: each scene's)"),
    multi: bool = typer.Option(False, "--multi", help="a multi-objective study (success, distance, planning "
                                                      "time): no pruning, the Pareto front reported"),
    seed: int = typer.Option(0, help="the sampler's seed: the same seed draws the same trials"),
    jobs: int = typer.Option(1, "--jobs", "-j", help="flights in parallel on this machine"),
    executor: str = typer.Option("local", help="local (process pool) or dask://HOST:PORT"),
    storage: Optional[str] = typer.Option(None, help="Optuna storage: an RDB URL (sqlite:///x.db, "
                                                     "postgresql://...) or a journal file (default: "
                                                     "OUT/study.journal); the study resumes from it"),
    out: Path = typer.Option(Path("out/tune"), help="folder for bench.db, the journal, tune.md and plots"),
    write_preset: Optional[Path] = typer.Option(None, help="write the best parameters as a preset file that "
                                                           "`sarpath run SCENE --preset FILE` flies"),
) -> None:
    """Tune a planner's parameters to scenes with Optuna: flights flown as
    `sarpath bench` flies them, the best trial evaluated on held-out seeds."""
    import optuna

    from sarpath.bench import Interrupted, Store
    from sarpath.bench.store import FolderLock
    from sarpath.tune.flights import Fleet

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        settings, held_out, eval_refs = _settings(scenes, suite, kind, planner, seeds_per_trial, eval_seeds,
                                                  eval_scenes, space, map_mode, multi, seed, out)
        _check(settings, executor, jobs, trials, write_preset, out)
        study = _open(settings, storage, out)
        lock = FolderLock(out).__enter__()
    except (SceneError, ParameterError, ValueError) as e:
        fail(e)
    with lock, Store(out / "bench.db") as store:
        fleet = Fleet(settings.planner, settings.map_mode, store, executor, jobs)
        try:
            _optimise(study, settings, fleet, trials)
            _finish(study, settings, fleet, eval_refs, held_out, out, storage, write_preset)
        except (ValueError, RuntimeError) as e:
            fail(e)
        except Interrupted as e:
            fail(f"{e}; rerun the same command to resume the study", 130 if e.signal_name == "SIGINT" else 143)
        except KeyboardInterrupt:
            fail("interrupted: rerun the same command to resume the study", 130)


def _settings(scenes, suite, kind, planner, k, eval_seeds, eval_scenes, space, map_mode, multi, seed, out):
    """The study's settings, the evaluation's seeds and scenes, from the command line (all validated)."""
    from sarpath.bench import expand, parse_seeds
    from sarpath.bench.campaign import scene_reference
    from sarpath.planners import planner_class
    from sarpath.tune.space import declared_space
    from sarpath.tune.spacefile import read_space
    from sarpath.tune.study import Settings

    cls = planner_class(planner)
    if k < 1:
        raise ValueError(f"--seeds-per-trial must be at least 1, got {k}")
    chosen = read_space(space, cls) if space is not None else declared_space(cls)
    if not any(d.kind != "fixed" for d in chosen.values()):
        raise ValueError(f"{cls.name} has no parameter to tune with a finite range: give ranges in --space")
    refs = [scene_reference(s) for s in _scenes(scenes, suite, kind, out)]
    held_out = parse_seeds(eval_seeds) if eval_seeds else list(range(k, k + 5))
    if set(held_out) & set(range(k)):
        raise ValueError(f"--eval-seeds must be held out: seeds 0-{k - 1} tune the study")
    eval_refs = [scene_reference(s) for s in _scenes(eval_scenes, suite, None, out)] if eval_scenes else refs
    expand(sorted(set(refs + eval_refs)), [cls.name], [], [0], map_mode)  # every scene loads and fits, now
    return Settings(cls.name, tuple(refs), k, map_mode, chosen, multi, seed), held_out, eval_refs


def _scenes(names: Optional[str], suite: Optional[str], kind: Optional[str], out: Path) -> list[str]:
    """Scene names or files, or a suite's files (its kinds, its scenes named), made in OUT/scenes."""
    if suite is None:
        if kind is not None:
            raise ValueError("--kind filters a --suite's scenes: give --suite too")
        if not names:
            raise ValueError("give the scenes to tune on: --scenes a,b or --suite generalization --kind maze")
        return split_list(names)
    from sarpath.bench.generalization import suite_scenes
    from sarpath.scenegen.heldout import held_out_entries
    from sarpath.scenegen.suite import entries

    if suite not in TUNE_SUITES:
        raise ValueError(f"--suite must be one of {', '.join(TUNE_SUITES)}, got {suite!r}")
    pool = entries(split_list(names) if names else None, among=held_out_entries() if suite == "heldout" else None)
    kinds = split_list(kind) if kind else None
    chosen = [e.name for e in pool if kinds is None or getattr(e, "kind", None) in kinds]
    if not chosen:
        raise ValueError(f"--suite {suite} has no scene of kind {kind}")
    with console.status("making the suite's scene files (once)..."):
        files, _ = suite_scenes(out / "scenes", chosen, held_out=suite == "heldout")
    return files


def _check(settings: Settings, executor: str, jobs: int, trials: int, preset: Optional[Path], out: Path) -> None:
    from sarpath.bench.execute import executor as executor_for
    from sarpath.tune.preset import check_target

    if trials < 1:
        raise ValueError(f"--trials must be at least 1, got {trials}")
    executor_for(executor, jobs)
    writable_folder(out)
    if preset is not None:
        check_target(preset)


def _open(settings: Settings, storage: Optional[str], out: Path) -> optuna.Study:
    from sarpath.tune.study import StorageError, open_storage, open_study

    opened = open_storage(storage, out)
    try:
        return open_study(settings, opened)
    except Exception as e:  # noqa: BLE001 - a storage may fail only when first written (a read-only database)
        raise StorageError(f"cannot open the study in {storage or out}: {str(e).splitlines()[0]}") from None


def _optimise(study: optuna.Study, settings: Settings, fleet: Fleet, trials: int) -> None:
    from sarpath.tune.study import finished, objective, run_study

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=console) as progress:
        task = progress.add_task("trials", total=trials, completed=min(trials, finished(study)))

        def on_scene(step: int) -> None:
            progress.update(task, description=f"trial: scene {step + 1}/{len(settings.scenes)} flown")

        def on_trial(s: optuna.Study, t: optuna.trial.FrozenTrial) -> None:
            progress.update(task, completed=min(trials, finished(s)),
                            description=f"trial {t.number} {t.state.name.lower()}")

        run_study(study, trials, objective(settings, fleet, on_scene), on_trial)
    console.print(f"{finished(study)} trials in study {study.study_name}; flights flown {fleet.tally.flown}, "
                  f"reused from bench.db {fleet.tally.reused}", highlight=False)


def _finish(study: optuna.Study, settings: Settings, fleet: Fleet, eval_refs: list[str], held_out: list[int],
            out: Path, storage: Optional[str], preset: Optional[Path]) -> None:
    from optuna.trial import TrialState

    from sarpath.tune.evaluate import evaluate
    from sarpath.tune.preset import write_preset
    from sarpath.tune.report import write_report, write_summary
    from sarpath.tune.study import JOURNAL, best_trial

    if not study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        raise ValueError("no trial completed (all pruned or failed): no best parameters")
    best = best_trial(study)
    tuned = best.user_attrs.get("overrides", {})
    with console.status("flying the held-out evaluation..."):
        comparison = evaluate(fleet, eval_refs, tuned, held_out)
    path = write_report(study, settings, comparison, held_out, out, storage or str(out / JOURNAL))
    write_summary(study, settings, comparison, held_out, out)
    console.print(f"best trial {best.number}: " + ", ".join(f"{k}={v}" for k, v in tuned.items()), highlight=False)
    console.print(f"wrote {path}", highlight=False)
    if preset is not None:
        console.print(f"wrote {write_preset(preset, settings.planner, tuned)}", highlight=False)

