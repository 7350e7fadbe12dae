"""`DIR/tune.md`: the study, its best trial (or Pareto front), the
held-out evaluation beside the defaults, and Optuna's history and
importance plots (its matplotlib backend) as PNGs beside it."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from typing import Callable

import optuna
from optuna.trial import FrozenTrial, TrialState

from sarpath.bench.stats import fmt
from sarpath.tune.evaluate import MIN_SCENES, Comparison, mean_success, median_distance
from sarpath.tune.score import score_of_values
from sarpath.tune.study import Settings, best_trial


def _show(x: float | None) -> str:
    return "-" if x is None or not math.isfinite(x) else fmt(x)


def _interval(est: tuple[float, float, float], scale: float = 1.0) -> str:
    mid, lo, hi = est
    if not math.isfinite(mid):
        return "-"
    return f"{fmt(mid * scale)} [{fmt(lo * scale)}, {fmt(hi * scale)}]"


def _plot(draw: Callable[[], object], path: Path) -> str:
    """Save one of Optuna's figures, or say why it could not be drawn.
    Optuna's plots set pyplot's style for the whole process (ggplot's grey):
    the rc context puts the caller's back."""
    import matplotlib
    import matplotlib.pyplot as plt

    figure = None
    with matplotlib.rc_context():
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # Optuna marks its matplotlib backend experimental
                ax = draw()
            figure = ax.figure if hasattr(ax, "figure") else ax.flat[0].figure  # type: ignore[attr-defined]
            figure.tight_layout()
            figure.savefig(path, dpi=110)
            return f"![{path.stem}]({path.name})"
        except (ValueError, RuntimeError, ZeroDivisionError) as e:
            return f"({path.stem} not drawn: {e})"
        finally:
            if figure is not None:
                plt.close(figure)


def _plots(study: optuna.Study, folder: Path) -> list[str]:
    from optuna.visualization import matplotlib as ovm

    multi = len(study.directions) > 1

    def target(t: FrozenTrial) -> float:
        return score_of_values(tuple(t.values))

    # a multi-objective study is drawn by the lexicographic score of its three values
    chosen, name = (target, "lexicographic score") if multi else (None, "Objective Value")
    lines = [_plot(lambda: ovm.plot_optimization_history(study, target=chosen, target_name=name),
                   folder / "tune_history.png"),
             _plot(lambda: ovm.plot_param_importances(study, target=chosen, target_name=name),
                   folder / "tune_importances.png")]
    if multi:
        lines.append(_plot(lambda: ovm.plot_pareto_front(study, target_names=["success", "distance", "plan s"]),
                           folder / "tune_pareto.png"))
    return lines


def _trials_line(study: optuna.Study) -> str:
    counts = {s.name.lower(): len(study.get_trials(deepcopy=False, states=(s,)))
              for s in (TrialState.COMPLETE, TrialState.PRUNED, TrialState.FAIL)}
    return ", ".join(f"{n} {state}" for state, n in counts.items() if n)


def _best(study: optuna.Study, best: FrozenTrial) -> list[str]:
    lines = ["## Best trial", "", f"Trial {best.number}: " +
             ("values (success, distance, planning s) " + ", ".join(_show(v) for v in best.values)
              if len(study.directions) > 1 else f"score {best.value:.6g}") +
             f"; tuning flights: success {_show(best.user_attrs.get('success'))}, median distance / reference "
             f"{_show(best.user_attrs.get('distance'))}, median planning {_show(best.user_attrs.get('plan_s'))} s.",
             "", "| parameter | value |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in best.user_attrs.get("overrides", {}).items()]
    if len(study.directions) > 1:
        lines += ["", "### Pareto front", "", "| trial | success | distance / reference | planning (s) |",
                  "|---|---|---|---|"]
        lines += [f"| {t.number} | {' | '.join(_show(v) for v in t.values)} |"
                  for t in sorted(study.best_trials, key=lambda t: t.number)]
    return lines


VERDICTS = {"ahead": "ahead of", "behind": "behind", "level": "level with"}


def _evaluation(cmp: Comparison, seeds: list[int]) -> list[str]:
    default = {s.scene: s for s in cmp.default}
    lines = ["## Held-out evaluation", "",
             f"Seeds {', '.join(map(str, seeds))} (none seen by the study), each scene one unit: its seeds "
             "averaged, intervals 95 % bootstraps over scenes.", "",
             "| scene | success tuned | success default | distance / reference tuned | default |",
             "|---|---|---|---|---|"]
    for s in cmp.tuned:
        d = default.get(s.scene)
        lines.append(f"| {s.scene} | {fmt(s.success)} | {fmt(d.success) if d else '-'} | {_show(s.distance)} | "
                     f"{_show(d.distance) if d else '-'} |")
    ratios = cmp.ratios()
    lines += ["", f"- success over scenes: tuned {_show(mean_success(cmp.tuned))}, default "
                  f"{_show(mean_success(cmp.default))}; tuned minus default {_interval(cmp.success())}",
              f"- median distance / reference over scenes: tuned {_show(median_distance(cmp.tuned))}, default "
              f"{_show(median_distance(cmp.default))}",
              f"- tuned distance / default distance, median over the {len(ratios)} scenes both reached: "
              f"{_interval(cmp.distance())} (sign test p = {_show(cmp.sign_p())})",
              f"- verdict: the tuned parameters are **{VERDICTS[cmp.verdict()]}** the defaults (ahead: the "
              "success interval above 0, or the distance ratio's below 1 at a success not lower; each over at least "
              f"{MIN_SCENES} scenes)"]
    return lines


def _plain(value: object) -> object:
    """JSON has no NaN: a missing figure is null."""
    if isinstance(value, float):
        return None if math.isnan(value) else value
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def write_summary(study: optuna.Study, settings: Settings, cmp: Comparison, eval_seeds: list[int],
                  folder: Path) -> Path:
    """`DIR/tune.json`: the best parameters and the held-out evaluation as data, for scripts that gather
    many studies (benchmarks/tune_example.py)."""
    best = best_trial(study)
    data = {"planner": settings.planner, "study": study.study_name, "map": settings.map_mode,
            "scenes": [Path(s).stem for s in settings.scenes], "seeds_per_trial": settings.seeds_per_trial,
            "best": {"trial": best.number, "parameters": best.user_attrs.get("overrides", {})},
            "eval_seeds": eval_seeds, "evaluation": cmp.summary()}
    path = folder / "tune.json"
    path.write_text(json.dumps(_plain(data), indent=1) + "\n")
    return path


def write_report(study: optuna.Study, settings: Settings, cmp: Comparison, eval_seeds: list[int],
                 folder: Path, storage: str) -> Path:
    best = best_trial(study)
    lines = [f"# Tuning {settings.planner}", "",
             f"Study `{study.study_name}` in `{storage}`: {_trials_line(study)}. Tuned on "
             f"{len(settings.scenes)} scenes ({', '.join(Path(s).stem for s in settings.scenes)}) x seeds 0-"
             f"{settings.seeds_per_trial - 1}, map {settings.map_mode or 'of each scene'}, TPE seed {settings.seed}"
             f"{', multi-objective' if settings.multi else ''}.", "",
             "Search space: " + "; ".join(f"{k} {d.show()}" for k, d in settings.space.items()) + ".", "",
             *_best(study, best), "", *_evaluation(cmp, eval_seeds), "", "## Plots", "", *_plots(study, folder), ""]
    path = folder / "tune.md"
    path.write_text("\n".join(lines))
    return path
