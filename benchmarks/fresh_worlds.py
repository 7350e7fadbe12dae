"""The generalization suite's recipes at seeds the suite does not hold:
worlds nobody has flown, flown blind by one planner with unknown space
free and occupied, to check that the suite's success is not the luck of its
seeds.

    .venv/bin/python benchmarks/fresh_worlds.py [--seeds 7,8,9] [--planner gprm_route] [--jobs 2] [--out DIR]

Every generated kind and real OctoMap site of ``sarpath/scenegen/suite.py``
(the Moving AI crops are fixed queries and are left out) is made again at
each seed given, with the rest of its recipe as the suite has it. The
scenes and a resumable store live in ``--out`` (default
``/tmp/sarpath-fresh-worlds``). Prints, per kind, the flights, the goals
reached, the median distance over the reference, and each failure with
its reason.
"""

from __future__ import annotations

import argparse
import statistics
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

from sarpath.bench import Store, expand, run_campaign
from sarpath.bench.report import map_label
from sarpath.scenegen.suite import SUITE, Generated, OctoMapSite


def fresh_entries(seeds: list[int]) -> list[Generated | OctoMapSite]:
    """One entry per recipe of the suite (its first seed's) and seed."""
    recipes: dict[str, Generated | OctoMapSite] = {}
    for e in SUITE:
        if isinstance(e, (Generated, OctoMapSite)):
            recipes.setdefault(e.name.rsplit("-s", 1)[0], e)
    held = {(e.name.rsplit("-s", 1)[0], e.seed) for e in SUITE if isinstance(e, (Generated, OctoMapSite))}
    clash = sorted(f"{r}-s{s}" for r in recipes for s in seeds if (r, s) in held)
    if clash:
        raise SystemExit(f"--seeds: the suite holds {', '.join(clash)}; give seeds it does not")
    return [replace(e, name=f"{r}-s{s}", seed=s) for r, e in recipes.items() for s in seeds]


def scene_files(entries, folder: Path) -> list[str]:
    folder.mkdir(parents=True, exist_ok=True)
    files = []
    for e in entries:
        path = folder / f"{e.name}.yaml"
        if not path.exists():
            print(f"making {e.name}", flush=True)
            e.make().replace(name=e.name).dump(path)
        files.append(str(path))
    return files


def kind_of(scene: str) -> str:
    name = scene.rsplit("-s", 1)[0]
    return "octomap" if name.startswith("octomap") else name.split("-")[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", default="7,8,9")
    ap.add_argument("--planner", default="gprm_route")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path("/tmp/sarpath-fresh-worlds"))
    a = ap.parse_args()
    seeds = [int(s) for s in a.seeds.split(",")]
    files = scene_files(fresh_entries(seeds), a.out / "scenes")
    specs = expand(files, [a.planner], [], [0], "sensor", unknown=["free", "occupied"])
    with Store(a.out / "bench.db") as store:
        run_campaign(specs, store, jobs=a.jobs,
                     on_record=lambda r: print(f"{r.run.scene:<28} {map_label(r.run):<26} "
                                               f"{'reached' if r.run.success else r.run.reason}", flush=True))
        runs = [r for r in store.runs() if r.config == a.planner]
    by = defaultdict(list)
    for r in runs:
        by[(kind_of(r.scene), map_label(r))].append(r)
    print(f"\n{a.planner}, blind, seeds {a.seeds} of every recipe (scenes in {a.out / 'scenes'})\n")
    print("| kind | map | flights | reached | distance / reference (median) |\n|---|---|---:|---:|---:|")
    for (kind, mode), rs in sorted(by.items()):
        ratios = [r.distance_ratio for r in rs if r.success and r.distance_ratio]
        median = f"{statistics.median(ratios):.2f}" if ratios else "-"
        print(f"| {kind} | {mode} | {len(rs)} | {sum(r.success for r in rs)} | {median} |")
    failed = sorted((r.scene, map_label(r), r.reason) for r in runs if not r.success)
    print(f"\n{sum(r.success for r in runs)} of {len(runs)} reached the goal; failures:")
    for scene, mode, reason in failed:
        print(f"- {scene}, {mode}: {reason}")


if __name__ == "__main__":
    main()
