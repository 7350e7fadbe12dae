"""`sarpath bench --suite audit` (`make audit`): small generated scenes of
every kind flown three ways, every flown path judged again afterwards by the
exact checker; the count of collisions is the figure that matters
(docs/reliability.md):

* short flights: every native planner and OMPL's RRTConnect x seeds, on the
  true map and on the map built in flight (more than 10,000);
* short flights blind with unknown space occupied, for each laser the audit
  knows, from the rigid level Hokuyo to one that sees little, which must
  keep the whole body in space seen free;
* whole blind flights of the recommended planner, to the goal or the
  loop's own caps, with both unknown-space policies (more than 1,000),
  under the scene's motion and again under each timed one (`stop`,
  `smooth`), whose curves and braking short the judge must clear too."""

from __future__ import annotations

from collections import defaultdict
from dataclasses import replace
from pathlib import Path
from typing import Iterable

from sarpath.bench.campaign import RunSpec, expand
from sarpath.bench.record import RunRow
from sarpath.bench.report import map_label
from sarpath.bench.store import Store

#: small sites, so that ten thousand flights fit in an hour or two
SIZES: dict[str, tuple[float, float, float]] = {
    "maze": (12.0, 12.0, 3.0), "rooms": (12.0, 16.0, 3.5), "rubble": (12.0, 16.0, 4.0),
    "forest": (12.0, 20.0, 5.0), "building": (12.0, 14.0, 5.0), "cave": (12.0, 20.0, 5.0),
}
SCENE_SEEDS = range(10)
FLIGHT_SEEDS = range(5)
#: short flights: the caps of every audited run but the whole ones
LIMITS = {"max_iterations": 25, "max_scans": 300}
PEERS = ("ompl:RRTConnect",)
#: blind with unknown space occupied: these lasers (scenario.sensors.PRESETS), these planners, these seeds
OCCUPIED_SENSORS = ("hokuyo", "spinning-hokuyo", "narrow-hokuyo")
OCCUPIED_PLANNERS = ("gprm_route", "prm", "rrt", "astar", "ompl:RRTConnect")
OCCUPIED_SEEDS = range(2)
#: whole blind flights of the recommended planner: these seeds, each unknown-space policy, the
#: scene's motion and these
WHOLE_SEEDS = range(9)
WHOLE_MOTIONS = ("stop", "smooth")


def audit_scenes(folder: Path) -> list[str]:
    """The audit's scene files in `folder`, generated once (a file already
    there is kept: generation is deterministic)."""
    from sarpath.scenegen import generate

    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for kind, size in SIZES.items():
        for seed in SCENE_SEEDS:
            path = folder / f"audit-{kind}-{seed}.yaml"
            if not path.is_file():
                generate(kind, seed, size).replace(name=f"audit-{kind}-{seed}").dump(path)  # type: ignore[arg-type]
            out.append(str(path))
    return out


def audit_planners() -> list[str]:
    """Every registered planner of sarpath's own (thesis, baselines, variants) and the peers above."""
    from sarpath.planners import planners

    return [name for name, cls in planners().items() if cls.kind in ("thesis", "baseline", "variant")] + list(PEERS)


def audit_specs(scenes: list[str], planners: list[str] | None = None, seeds: list[int] | None = None) -> list[RunSpec]:
    """The three parts above; `planners` and `seeds` narrow each part to
    those it flies among them (a part left with none is left out)."""
    from sarpath.planners import RECOMMENDED

    def chosen(names: Iterable[str], part_seeds: Iterable[int]) -> tuple[list[str], list[int]]:
        return ([p for p in names if planners is None or p in planners],
                [s for s in part_seeds if seeds is None or s in seeds])

    short_planners, short_seeds = chosen(planners or audit_planners(), FLIGHT_SEEDS)
    short = expand(scenes, short_planners, [], short_seeds, ["ground_truth", "sensor"])
    specs = [replace(s, limits=dict(LIMITS)) for s in short]
    occupied_planners, occupied_seeds = chosen(OCCUPIED_PLANNERS, OCCUPIED_SEEDS)
    if occupied_planners and occupied_seeds:
        for sensor in OCCUPIED_SENSORS:
            specs += [replace(s, limits=dict(LIMITS)) for s in expand(
                scenes, occupied_planners, [], occupied_seeds, "sensor", unknown=["occupied"], sensor=sensor)]
    whole_planners, whole_seeds = chosen([RECOMMENDED], WHOLE_SEEDS)
    if whole_planners and whole_seeds:
        specs += expand(scenes, whole_planners, [], whole_seeds, "sensor", unknown=["free", "occupied"])
        specs += expand(scenes, whole_planners, [], whole_seeds, "sensor", unknown=["free", "occupied"],
                        motion=list(WHOLE_MOTIONS))
    return specs


def _part(run: RunRow) -> str:
    """`short` for a run under the audit's caps, else `whole`."""
    return "short" if run.limits_dict() == LIMITS else "whole"


def write_audit_report(store: Store, out: Path) -> Path:
    runs = store.runs()
    by: dict[tuple[str, str, str], list[RunRow]] = defaultdict(list)
    for r in runs:
        by[(_part(r), r.planner, map_label(r))].append(r)
    collisions = sum(r.collisions or 0 for r in runs)
    colliding = [r for r in runs if r.collisions]
    errors = [r for r in runs if r.reason.startswith("error")]
    lines = ["# Audit: every flown path judged again", "",
             f"Generated by `make audit` (`sarpath bench --suite audit`) from its database alone: **{len(runs):,} "
             f"flights** ({sum(_part(r) == 'short' for r in runs):,} short ones of at most "
             f"{LIMITS['max_iterations']} iterations and {LIMITS['max_scans']} scans, "
             f"{sum(_part(r) == 'whole' for r in runs):,} whole ones to the goal or the loop's caps) on "
             f"{len({r.scene for r in runs})} generated scenes, "
             f"**{collisions} colliding segments** in {len(colliding)} flights, {len(errors)} runs that raised.",
             "", "| flights | planner | map | flights | reached | colliding segments | guarded segments | recoveries |",
             "|---|---|---|---:|---:|---:|---:|---:|"]
    for (part, planner, mode), rs in sorted(by.items()):
        lines.append(f"| {part} | {planner} | {mode} | {len(rs)} | {sum(r.success for r in rs)} | "
                     f"{sum(r.collisions or 0 for r in rs)} | {sum(r.guarded_segments or 0 for r in rs)} | "
                     f"{sum(r.recoveries or 0 for r in rs)} |")
    if colliding or errors:
        lines += ["", "Runs to look at:", ""]
        lines += [f"- {r.scene} {r.config} {r.map_mode} seed {r.seed}: {r.reason}"
                  for r in (colliding + errors)[:50]]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    return out
