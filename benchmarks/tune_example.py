"""The honest example of docs/tuning.md: each thesis planner tuned to each
generated kind of the generalization suite, then judged on seeds and on
scenes the study never saw.

    .venv/bin/python benchmarks/tune_example.py [--planners prm,gprm,pprm] [--kinds maze,building,...]
        [--trials 40] [--seeds-per-trial 3] [--scenes-per-kind 4] [--held-out-per-kind 10] [--eval-seeds 3]
        [--map ground_truth] [--jobs 2] [--out out/tune-example]

For every planner x kind, one `sarpath tune` study on the suite's scenes of
that kind (at most `--scenes-per-kind`, spread over its recipes; seeds
0..K-1; the space file `benchmarks/tune_spaces/PLANNER.yaml`), whose best
trial is evaluated twice against the planner's defaults: on seeds
K..K+N-1 of the tuning scenes (`P-KIND/tune-seeds.json`), and on the same
seeds of the held-out suite's scenes of that kind (at most
`--held-out-per-kind`; `P-KIND/tune.json`, its preset `P-KIND.yaml`). The second run of the command only evaluates: the
study and its flights are stored. Writes `OUT/tune-example.md`, a table of
both verdicts per planner and kind, and the issue's target (ahead of the
defaults on held-out scenes on at least 3 kinds) per planner.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

import optuna

from sarpath.bench.generalization import suite_scenes
from sarpath.planners import planner_class
from sarpath.scenegen.heldout import held_out_entries
from sarpath.scenegen.suite import SUITE, Generated
from sarpath.tune.space import as_text
from sarpath.tune.study import open_storage

SPACES = Path(__file__).parent / "tune_spaces"
KINDS = ("maze", "building", "cave", "forest", "rubble", "rooms")
#: kinds on which the target asks each planner to be ahead on held-out scenes
TARGET_KINDS = 3


def spread(items: list, at_most: int) -> list:
    """At most `at_most` of `items`, evenly spaced in their order (the suite's recipes in turn)."""
    if len(items) <= at_most:
        return items
    return [items[round(i * (len(items) - 1) / (at_most - 1))] for i in range(at_most)] if at_most > 1 else items[:1]


def scene_files(folder: Path, kinds: list[str], held_out: bool, per_kind: int) -> dict[str, list[str]]:
    """The suite's (or the held-out suite's) generated scene files of each kind, at most `per_kind` of
    each spread over its recipes, made once in `folder`."""
    pool = held_out_entries(with_crops=False) if held_out else SUITE
    chosen = [e for k in kinds for e in spread([e for e in pool if isinstance(e, Generated) and e.kind == k], per_kind)]
    files, failed = suite_scenes(folder, [e.name for e in chosen], held_out=held_out)
    made = {Path(f).stem: f for f in files}
    for m in failed:
        print(f"  not made: {m.name}: {m.reason}")
    return {k: [made[e.name] for e in chosen if e.kind == k and e.name in made] for k in kinds}


def study(planner: str, kind: str, tuning: list[str], held: list[str], args: argparse.Namespace) -> None:
    """One study, evaluated on held-out seeds of its scenes, then on the held-out scenes."""
    out = args.out / f"{planner}-{kind}"
    k = args.seeds_per_trial
    common = [str(Path(sys.executable).parent / "sarpath"), "tune", "--scenes", ",".join(tuning), "--planner", planner,
              "--space", str(SPACES / f"{planner}.yaml"), "--map", args.map, "--trials", str(args.trials),
              "--seeds-per-trial", str(k), "--eval-seeds", f"{k}-{k + args.eval_seeds - 1}", "--jobs", str(args.jobs),
              "--out", str(out)]
    subprocess.run([*common, "--eval-scenes", ",".join(tuning)], check=True)
    for ext in ("md", "json"):
        shutil.copyfile(out / f"tune.{ext}", out / f"tune-seeds.{ext}")
    preset = args.out / f"{planner}-{kind}.yaml"
    subprocess.run([*common, "--eval-scenes", ",".join(held), "--write-preset", str(preset)], check=True)


def _interval(x: list[float | None], points: bool = False) -> str:
    """An estimate and its interval: a share as signed points, a ratio as it is (null: none measured)."""
    if x[0] is None:
        return "-"
    if points:
        est, lo, hi = (100 * v for v in x)
        return f"{est:+.0f} [{lo:+.0f}, {hi:+.0f}]"
    return f"{x[0]:.3f} [{x[1]:.3f}, {x[2]:.3f}]"


def _short(value: str) -> str:
    """A drawn real to 3 figures (the preset keeps it whole)."""
    try:
        return f"{float(value):.3g}" if "." in value else value
    except ValueError:
        return value


def planning_ms(folder: Path, study_name: str, best: int) -> str:
    """Median planning per iteration over the tuning flights, best trial / the defaults' (trial 0)."""
    trials = optuna.load_study(study_name=study_name, storage=open_storage(None, folder)).trials
    best_s, default_s = trials[best].user_attrs.get("plan_s"), trials[0].user_attrs.get("plan_s")
    return "-" if best_s is None or default_s is None else f"{1e3 * best_s:.2f} / {1e3 * default_s:.2f}"


def row(planner: str, kind: str, folder: Path) -> tuple[str, str]:
    seeds = json.loads((folder / "tune-seeds.json").read_text())["evaluation"]
    held = json.loads((folder / "tune.json").read_text())
    plan = planning_ms(folder, held["study"], held["best"]["trial"])
    e = held["evaluation"]
    s = e["success"]
    defaults = planner_class(planner).model_fields
    changed = {k: v for k, v in held["best"]["parameters"].items() if as_text(defaults[k].default) != v}
    params = ", ".join(f"{k}={_short(v)}" for k, v in changed.items()) or "the defaults"
    line = (f"| {planner} | {kind} | {seeds['verdict']} | {e['verdict']} | {len(e['scenes'])} | "
            f"{s['tuned']:.2f} / {s['default']:.2f} | {_interval(s['difference'], points=True)} | "
            f"{_interval(e['distance_ratio']['median'])} ({e['distance_ratio']['scenes']}) | {plan} | {params} |")
    return line, e["verdict"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planners", default="prm,gprm,pprm")
    parser.add_argument("--kinds", default=",".join(KINDS))
    parser.add_argument("--trials", type=int, default=40)
    parser.add_argument("--seeds-per-trial", type=int, default=3)
    parser.add_argument("--scenes-per-kind", type=int, default=4, help="suite scenes a study tunes on")
    parser.add_argument("--held-out-per-kind", type=int, default=10, help="held-out scenes it is judged on")
    parser.add_argument("--eval-seeds", type=int, default=3, help="held-out seeds K..K+N-1 of the evaluation")
    parser.add_argument("--map", default="ground_truth")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("out/tune-example"))
    args = parser.parse_args()
    planners, kinds = args.planners.split(","), args.kinds.split(",")
    for kind in kinds:
        if kind not in KINDS:
            raise SystemExit(f"--kinds: {kind!r} is not a generated kind of the suite ({', '.join(KINDS)})")
    args.out.mkdir(parents=True, exist_ok=True)
    print("making the scenes (once)...")
    tuning = scene_files(args.out / "suite", kinds, False, args.scenes_per_kind)
    held = scene_files(args.out / "heldout", kinds, True, args.held_out_per_kind)
    for planner in planners:
        for kind in kinds:
            print(f"== {planner} on {kind}: {len(tuning[kind])} scenes to tune on, {len(held[kind])} held out")
            study(planner, kind, tuning[kind], held[kind], args)
    k = args.seeds_per_trial
    lines = ["# Tuned against the defaults, per planner and kind", "",
             f"`{' '.join(sys.argv)}`: {args.trials} trials of {args.seeds_per_trial} seeds a scene, map "
             f"{args.map}; evaluated on seeds {k}-{k + args.eval_seeds - 1}. Success "
             "difference in points (tuned minus default, mean over scenes), distance as tuned / default "
             "(median over the scenes both reached), 95 % bootstrap intervals over scenes; the verdicts as "
             "`tune.md` gives them. Planning: the median over the tuning flights of the mean time per "
             "iteration, the best trial's and the defaults' (the study's first trial).", "",
             "| planner | kind | held-out seeds | held-out scenes | scenes | success tuned / default | "
             "difference | distance ratio (scenes) | planning ms, tuned / default | best parameters |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    ahead: dict[str, int] = {}
    for planner in planners:
        for kind in kinds:
            line, verdict = row(planner, kind, args.out / f"{planner}-{kind}")
            lines.append(line)
            ahead[planner] = ahead.get(planner, 0) + (verdict == "ahead")
    lines += ["", "Target: ahead on held-out scenes on at least 3 kinds per planner."] + [
        f"- {p}: ahead on {n} of {len(kinds)} kinds ({'met' if n >= TARGET_KINDS else 'missed'})"
        for p, n in ahead.items()]
    report = args.out / "tune-example.md"
    report.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {report}")


if __name__ == "__main__":
    main()
