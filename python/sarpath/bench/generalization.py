"""`sarpath bench --suite generalization`: every planner on the project's
suite of scenes nobody tuned for (:mod:`sarpath.scenegen.suite`), on the
true map and on the map built in flight (unknown space free, and
occupied), and the report that sets them side by side per scene kind
(``docs/generalization.md``)."""

from __future__ import annotations

import functools
import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from sarpath.bench.campaign import RunSpec, config_label, expand
from sarpath.bench.record import RunRow
from sarpath.bench.report import map_heading, map_label
from sarpath.bench.significance import median_ci, sign_test
from sarpath.bench.store import Store, UnmadeRow

#: BIT* stopped by a budget of state and motion checks instead of its clock:
#: under a clock its flights change with the machine's load (the same flight
#: can reach the goal or not), at a budget they are the same anywhere. 6,000
#: is the median of what it checks in its timed twin's 0.1 s, planning start
#: to goal on the true maps of one scene of each kind with nothing else
#: running (3,000-21,000 by scene: a long segment costs more to check).
BUDGETED_BITSTAR = config_label("ompl:BITstar", {"max_checks": "6000", "time_limit": "60"})
#: the peers beside the recommended planner; "ahead" is judged against
#: RRTConnect and the budgeted BIT* (the timed one is shown, and decides
#: only in a store without its budgeted twin)
PEERS = ("ompl:RRTConnect", "ompl:BITstar", BUDGETED_BITSTAR)
#: the planners flown on the true map: the thesis', the variants and the peers
GROUND_TRUTH_PLANNERS = ("prm", "gprm", "pprm", "prm_grow", "prm_star", "gprm_route", "pprm_carry", *PEERS)
#: the planners flown blind, where each flight costs seconds of sensing
SENSOR_PLANNERS = ("gprm", "gprm_route", "pprm_carry", *PEERS)
GROUND_TRUTH_SEEDS = 5
#: two seeds of each of the 42 scenes x 2 unknown-space policies: the suite's
#: breadth is in its scenes; a second seed makes "ahead of the peers" rest on
#: two flights per scene (1,008 blind flights of 20 s each on one worker; the
#: whole campaign, 3,108 flights, takes about 3.4 h on two cores)
SENSOR_SEEDS = 2
#: the targets of the recommended planner (issue "Fly any site")
TARGETS = {"success_ground_truth": 0.99, "ratio_median": 1.15, "ratio_p95": 1.4, "plan_ms_median": 10.0,
           "success_sensor": 0.97}
#: on the held-out worlds (issue "Every figure true at HEAD"): blind success per unknown-space policy
#: and planning blind, fresh plans only (the last plan kept costs nothing): median, p95 and max (ms)
HELD_OUT_TARGETS = {**TARGETS, "ratio_median": 1.10, "success_sensor_each_policy": True,
                    "fresh_ms_blind": (5.0, 25.0, 100.0)}
#: the held-out worlds' flights: the recommended planner and the peers, one seed on each map and policy
HELD_OUT_SEEDS = 1


def suite_scenes(folder: Path, names: list[str] | None = None,
                 progress: Callable[[Any], None] | None = None, held_out: bool = False) -> tuple[list[str], list[Any]]:
    """The suite's scene files in `folder` (or, `held_out`, the held-out
    worlds'; made once, then kept: each file's reference length is computed
    when it is made), and the held-out worlds no scene could be made of (a
    suite scene that cannot be made is an error: the suite is fixed)."""
    from sarpath.scenegen.heldout import held_out_entries
    from sarpath.scenegen.suite import materialise

    made = materialise(folder, names, progress=progress, among=held_out_entries() if held_out else None)
    failed = [m for m in made if m.status == "failed"]
    if failed and not held_out:
        raise ValueError("suite scenes could not be made: " + "; ".join(f"{m.name}: {m.reason}" for m in failed))
    return [str(m.path) for m in made if m.status != "failed"], failed


def suite_specs(scenes: list[str], seeds: list[int] | None = None, ground_truth: tuple[str, ...] = GROUND_TRUTH_PLANNERS,
                sensor: tuple[str, ...] = SENSOR_PLANNERS, motion: list[str] | None = None,
                only: list[str] | None = None, frontier: list[str] | None = None) -> list[RunSpec]:
    """The suite's runs: `ground_truth` planners on the true map, `sensor`
    planners blind with unknown space free and occupied, each scene on the
    maps its entry names (a file not in the suite on both), or on those of
    them in `only`; each once per `motion` and per `frontier` rule when
    given (the report keeps them apart, in the map's label)."""
    from sarpath.scenegen.suite import BOTH_MAPS

    for m in only or ():
        if m not in BOTH_MAPS:
            raise ValueError(f"--map must be among {', '.join(BOTH_MAPS)}, got {m!r}")
    maps = {name: e.maps for name, e in _suite_by_name().items()}
    flown_on = {m: [s for s in scenes if m in maps.get(Path(s).stem, BOTH_MAPS) and (only is None or m in only)]
                for m in BOTH_MAPS}
    gt_seeds = seeds if seeds is not None else list(range(GROUND_TRUTH_SEEDS))
    blind_seeds = seeds if seeds is not None else list(range(SENSOR_SEEDS))
    specs = []
    if ground_truth and flown_on["ground_truth"]:
        specs += expand(flown_on["ground_truth"], list(ground_truth), [], gt_seeds, "ground_truth", motion=motion,
                        frontier=frontier)
    if sensor and flown_on["sensor"]:
        specs += expand(flown_on["sensor"], list(sensor), [], blind_seeds, "sensor", unknown=["free", "occupied"],
                        motion=motion, frontier=frontier)
    return specs


# ---- the report ----------------------------------------------------------------------


@functools.cache
def _suite_by_name() -> dict[str, Any]:
    """The entries of the suite and of the held-out worlds, by name (the
    held-out crops only where the data root holds their maps)."""
    from sarpath.scenegen.heldout import held_out_entries
    from sarpath.scenegen.suite import entries

    try:
        held = held_out_entries()
    except (OSError, ValueError):
        held = held_out_entries(with_crops=False)
    return {e.name: e for e in [*entries(), *held]}


def _kind(scene: str) -> str:
    from sarpath.scenegen.suite import Generated, MovingAICrop

    e = _suite_by_name().get(scene)
    if isinstance(e, Generated):
        return e.kind
    if isinstance(e, MovingAICrop):
        return "movingai"
    return "octomap" if e is not None else "other"


@dataclass
class Row:
    kind: str
    planner: str
    mode: str
    runs: list[RunRow]
    plan_s: list[float]
    #: planning times of the iterations that planned anew
    fresh_s: list[float] = field(default_factory=list)

    @property
    def success(self) -> float:
        return sum(r.success for r in self.runs) / len(self.runs) if self.runs else math.nan

    @property
    def collisions(self) -> int:
        return sum(r.collisions or 0 for r in self.runs)

    def ratios(self) -> np.ndarray:
        return np.asarray([r.distance_ratio for r in self.runs if r.success and r.distance_ratio])

    @property
    def stranded(self) -> int:
        """Failed runs that never left the start."""
        return sum(1 for r in self.runs if not r.success and not r.distance_m)


def rows(store: Store) -> list[Row]:
    """Runs grouped by scene kind, planner and map (the newest run of each key)."""
    by: dict[tuple[str, str, str], list[RunRow]] = defaultdict(list)
    for r in store.runs():
        by[(_kind(r.scene), r.config, map_label(r))].append(r)
    out = []
    for (kind, planner, mode), runs in sorted(by.items()):
        keys = [r.run_key for r in runs]
        timed = store.db.execute(
            f"SELECT planning_s, reused, recovered FROM iterations WHERE planning_s IS NOT NULL AND run_key IN "
            f"({', '.join('?' * len(keys))})", keys).fetchall()
        # a recovery's move plans nothing, so it is no iteration's planning time;
        # a fresh plan is also not the last one kept
        plan_s = [t for t, _, recovered in timed if not recovered]
        fresh_s = [t for t, reused, recovered in timed if not reused and not recovered]
        out.append(Row(kind, planner, mode, runs, plan_s, fresh_s))
    return out


def _peer_ratios(store: Store) -> dict[tuple[str, str, str], dict[str, float]]:
    """On the map built in flight, each successful run's distance over the
    shortest distance any planner flew on the same scene, map and seed, by
    (kind, planner, map)."""
    best: dict[tuple, float] = {}
    for r in store.runs():
        if r.success and r.map_mode == "sensor":
            k = (r.scene, map_label(r), r.seed)
            best[k] = min(best.get(k, math.inf), r.distance_m)
    out: dict[tuple[str, str, str], dict[str, float]] = defaultdict(dict)
    for r in store.runs():
        if r.success and r.map_mode == "sensor":
            out[(_kind(r.scene), r.config, map_label(r))][r.run_key] = r.distance_m / best[(r.scene, map_label(r), r.seed)]
    return out


def _q(a: np.ndarray, q: float) -> str:
    return f"{np.percentile(a, q):.2f}" if len(a) else "-"


def _flown(store: Store) -> str:
    """How many flights the report rests on, and their seeds per map (a
    campaign stopped early resumes seed by seed)."""
    seeds: dict[str, set[int]] = defaultdict(set)
    runs = store.runs()
    for r in runs:
        seeds[map_label(r)].add(r.seed)
    return (f"{len(runs):,} flights stored; seeds " +
            "; ".join(f"{mode}: {', '.join(map(str, sorted(v)))}" for mode, v in sorted(seeds.items())) + ".")


#: each suite's report: its title and what its scenes are
INTRO = {
    "generalization": ("# Generalization: flying sites nobody tuned for",
                       "Generated by `sarpath bench --suite generalization` from its database alone. The scenes are "
                       "the suite of `sarpath/scenegen/suite.py` (generated kinds x sizes x seeds, Moving AI crops "
                       "and real OctoMap maps), none of them adjusted to any planner; a Moving AI crop is flown on "
                       "the true map as the benchmark's voxels and blind as solid cubes a laser sees "
                       "(docs/scenes.md)."),
    "heldout": ("# Held-out worlds: the headline",
                "Generated by `make bench-heldout` (`sarpath bench --suite heldout`) from its database alone. The "
                "scenes are those of `sarpath/scenegen/heldout.py`: the generalization suite's recipes at seeds "
                "it does not hold, its real maps at their own resolution, and Moving AI queries it does not hold "
                "as solid cubes on both maps. Nothing in the project was chosen by looking at them."),
}


def write_generalization_report(store: Store, out: Path, recommended: str, suite: str = "generalization") -> Path:
    all_rows = rows(store)
    peers = _peer_ratios(store)
    title, intro = INTRO[suite]
    lines = [title, "",
             intro + " Every flown segment is judged against "
             "the true obstacles by the exact checker. Distance / reference is over the runs that reached the "
             "goal, against the scene's near-optimal length (26-connected A* on the true grid, shortened); on "
             "the map built in flight, *distance / best* is against the shortest flight any planner made of the "
             "same scene and seed. *Stranded* counts failed runs that never left the start.", "",
             f"Recommended planner for an unknown site: **{recommended}**.", "", _flown(store), ""]
    # a world stored as unmade that a later campaign made (its data arrived) has runs
    flown = {r.scene for row in all_rows for r in row.runs}
    lines += _targets(all_rows, peers, recommended, HELD_OUT_TARGETS if suite == "heldout" else TARGETS,
                      [u for u in store.unmade() if u.name not in flown])
    for mode in dict.fromkeys(r.mode for r in all_rows):
        lines += [f"## {map_heading(mode)}", "",
                  "| kind | planner | flights | success | collisions | stranded | distance / reference: median, "
                  "p95, worst | distance / best | planning ms, every iteration: median, p95, max | planning ms, "
                  "fresh plans: median, p95, max |",
                  "|---|---|---:|---:|---:|---:|---|---|---|---|"]
        for row in (r for r in all_rows if r.mode == mode):
            ratios = row.ratios()
            best = np.asarray(list(peers.get((row.kind, row.planner, mode), {}).values()))
            plan, fresh = np.asarray(row.plan_s) * 1e3, np.asarray(row.fresh_s) * 1e3
            mark = "**" if row.planner == recommended else ""
            lines.append(
                f"| {row.kind} | {mark}{row.planner}{mark} | {len(row.runs)} | {100 * row.success:.0f} % | "
                f"{row.collisions} | {row.stranded} | {_q(ratios, 50)}, {_q(ratios, 95)}, {_q(ratios, 100)} | "
                f"{_q(best, 50) if mode != 'ground_truth' else '-'} | {_q(plan, 50)}, {_q(plan, 95)}, "
                f"{_q(plan, 100)} | {_q(fresh, 50)}, {_q(fresh, 95)}, {_q(fresh, 100)} |")
        lines.append("")
    lines += _failures(all_rows)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    return out


def _targets(all_rows: list[Row], peers, recommended: str, targets: dict[str, Any],
             unmade: list[UnmadeRow]) -> list[str]:
    def pooled(mode_prefix: str, planner: str) -> list[RunRow]:
        return [r for row in all_rows if row.planner == planner and row.mode.startswith(mode_prefix) for r in row.runs]

    gt = pooled("ground_truth", recommended)
    blind = pooled("sensor", recommended)
    ratios = np.asarray([r.distance_ratio for r in gt if r.success and r.distance_ratio])
    plan = np.asarray([s for row in all_rows if row.planner == recommended and row.mode == "ground_truth"
                       for s in row.plan_s]) * 1e3
    lines = ["## Targets of the recommended planner", "", "| target | measured | met |", "|---|---|---|"]

    def add(name: str, value: float, ok: bool, show: str) -> None:
        lines.append(f"| {name} | {show} | {'yes' if ok else '**no**'} |")

    if gt:
        s = sum(r.success for r in gt) / len(gt)
        add("success >= 99 % of flights (true map)", s, s >= targets["success_ground_truth"],
            f"{100 * s:.1f} % of {len(gt)}")
        c = sum(r.collisions or 0 for r in gt + blind)
        add("0 collisions", c, c == 0, str(c))
    if len(ratios):
        add(f"distance / reference: median <= {targets['ratio_median']:g}", float(np.median(ratios)),
            np.median(ratios) <= targets["ratio_median"], f"{np.median(ratios):.3f}")
        add("distance / reference: p95 <= 1.4", float(np.percentile(ratios, 95)),
            np.percentile(ratios, 95) <= targets["ratio_p95"], f"{np.percentile(ratios, 95):.3f}")
    if len(plan):
        add("planning per iteration: median <= 10 ms", float(np.median(plan)),
            np.median(plan) <= targets["plan_ms_median"], f"{np.median(plan):.2f} ms")
    if blind:
        groups = (sorted({map_label(r) for r in blind}) if targets.get("success_sensor_each_policy")
                  else ["sensor"])
        for label in groups:
            flown = [r for r in blind if map_label(r).startswith(label)]
            s = sum(r.success for r in flown) / len(flown)
            what = f"map built in flight, {label.removeprefix('sensor, ')}" if label != "sensor" else \
                "map built in flight, unknown free and occupied"
            add(f"success >= {100 * targets['success_sensor']:.0f} % ({what})", s,
                s >= targets["success_sensor"], f"{100 * s:.1f} % of {len(flown)}")
        if "fresh_ms_blind" in targets:
            fresh = np.asarray([t for row in all_rows if row.planner == recommended and row.mode.startswith("sensor")
                                for t in row.fresh_s]) * 1e3
            for (what, q), limit in zip((("median", 50), ("p95", 95), ("max", 100)), targets["fresh_ms_blind"]):
                if len(fresh):
                    value = float(np.percentile(fresh, q))
                    add(f"planning blind, fresh plans: {what} <= {limit:g} ms", value, value <= limit,
                        f"{value:.1f} ms over {len(fresh):,}")
        stranded = sum(1 for r in blind if not r.success and not r.distance_m)
        add("no stranded flights (map built in flight)", stranded, stranded == 0, str(stranded))
    deciding = _peers(all_rows)[1]
    kinds, verdicts = _verdicts(_by_kind(all_rows), recommended), _verdicts(all_rows, recommended)
    if verdicts and deciding:
        behind = sum(1 for v in verdicts if not v.ahead)
        add(f"ahead of {' and '.join(deciding)} on every kind and map: success at least theirs, distance not "
            "behind beyond the scene-level 95 % interval (the rows not ahead are below)", behind, behind == 0,
            f"{len(verdicts) - behind} of {len(verdicts)} rows")
        behind = sum(1 for v in kinds if not v.ahead)
        add("the same on every kind, its maps pooled (looser than the target)", behind, behind == 0,
            f"{len(kinds) - behind} of {len(kinds)} kinds")
    if unmade:
        made = len({r.scene for row in all_rows for r in row.runs})
        add("every world made into a scene (one that cannot be made flies no flight, below)", len(unmade), False,
            f"{made} of {made + len(unmade)}")
        lines += ["", "Worlds no scene could be made of:", "", *(f"- {u.name}: {u.reason}" for u in unmade)]
    lines += ["", *_versus_peers(all_rows, recommended), ""]
    return lines


def _peers(all_rows: list[Row]) -> tuple[list[str], list[str]]:
    """The peers in the store, and those that decide "ahead": the peers
    flown the usual way, under OMPL's time limit, as the target was filed
    (BIT* at a budget of checks is shown beside them)."""
    peers = [p for p in PEERS if any(r.planner == p for r in all_rows)]
    deciding = [p for p in peers if p != BUDGETED_BITSTAR]
    return peers, deciding


@dataclass
class Verdict:
    """One kind and map: the recommended planner's row, its cell and each
    peer's, and the deciding peers it trails, each with that peer's row and
    the paired distance ratios."""
    kind: str
    mode: str
    ours: Row
    cells: list[str]
    trailed: list[tuple[str, Row, list[float]]]

    @property
    def ahead(self) -> bool:
        return not self.trailed


def _verdicts(all_rows: list[Row], recommended: str) -> list[Verdict]:
    """Per kind and map, whether the recommended planner is ahead of the
    deciding peers, measured in the same campaign: it reaches the goal at
    least as often and, scene by scene on the flights both reached, is not
    behind in distance beyond the 95 % interval of the scenes' median ratio
    (the interval does not lie wholly above 1)."""
    peers, deciding = _peers(all_rows)
    table = {(r.kind, r.mode, r.planner): r for r in all_rows}
    out = []
    for kind, mode in sorted({(r.kind, r.mode) for r in all_rows}):
        ours = table.get((kind, mode, recommended))
        if ours is None:
            continue
        cells, trailed = [_short(ours)], []
        for p in peers:
            other = table.get((kind, mode, p))
            if other is None:
                cells.append("-")
                continue
            ratios = _paired_ratios(ours, other)
            cells.append(_short(other) + (f" ({np.median(ratios):.3f} over {_scenes(ratios)})" if ratios else ""))
            if p in deciding and (ours.success < other.success or (ratios and median_ci(ratios)[1] > 1 + 1e-9)):
                trailed.append((p, other, ratios))
        out.append(Verdict(kind, mode, ours, cells, trailed))
    return out


def _not_ahead(verdicts: list[Verdict], recommended: str) -> list[str]:
    """The rows not ahead, with how far chance can explain each."""
    rows = [(v, t) for v in verdicts for t in v.trailed]
    if not rows:
        return []
    out = [f"The rows where {recommended} is not ahead, against each deciding peer it trails: the flights each "
           "reached, the median over scenes of the paired ratio with its 95 % bootstrap interval, and on how many "
           f"of the scenes {recommended} flew further, with the exact two-sided sign test's p over scenes: below "
           "0.05, chance alone would seldom put it this far behind; above, the row's few scenes cannot tell it "
           "from level.",
           "", "| kind | map | peer | reached | paired ratio [95 % interval] | scenes flown further | sign test p |",
           "|---|---|---|---|---|---|---|"]
    for v, (peer, other, ratios) in rows:
        reached = f"{_reached(v.ours)} vs {_reached(other)}"
        m, lo, hi = median_ci(ratios)
        test = sign_test(ratios)
        interval = f"{m:.3f} [{lo:.3f}, {hi:.3f}]" if ratios else "-"
        out.append(f"| {v.kind} | {v.mode} | {peer} | {reached} | {interval} | "
                   f"{int(test.statistic)} of {len(ratios)} | {test.p:.2f} |")
    return out + [""]


def _versus_peers(all_rows: list[Row], recommended: str) -> list[str]:
    peers, deciding = _peers(all_rows)
    if not peers:
        return []
    shown_only = [p for p in peers if p not in deciding]
    out = ["Ahead of OMPL's planners, as the target was filed: per kind and map, against the peers flown "
           "under OMPL's time limit. Each cell: success, median distance / reference over the flights the "
           "planner reached, and in brackets the median over scenes of "
           f"{recommended}'s distance over the peer's (each scene's ratio the geometric mean over the flights "
           f"both reached, same seed and map; below 1: {recommended} flew less), and how many scenes that is. "
           "Ahead means at least the peer's success and a 95 % interval of that median not wholly above 1, "
           f"against {' and '.join(deciding)}" +
           (f"; {', '.join(shown_only)} is shown beside them and does not decide" if shown_only else "") + ".",
           "",
           f"| kind | map | {recommended} | " + " | ".join(peers) + " | ahead |", "|---|---|---|" + "---|" * len(peers) + "---|"]
    verdicts = _verdicts(all_rows, recommended)
    for v in verdicts:
        out.append(f"| {v.kind} | {v.mode} | " + " | ".join(v.cells) + f" | {'yes' if v.ahead else '**no**'} |")
    out += ["", *_kind_table(all_rows, recommended, deciding)]
    out += ["", *_not_ahead(verdicts, recommended), "Over every kind, per map: the flights each planner reached, and the "
            f"median over scenes of {recommended}'s distance over the peer's with its 95 % bootstrap interval "
            "(seeded), which says how far a row's few scenes can be trusted.", "",
            "| map | " + " | ".join(f"{recommended} vs {p}: reached; paired ratio [95 % interval] over scenes"
                                   for p in peers) + " |", "|---|" + "---|" * len(peers)]
    for mode in sorted({r.mode for r in all_rows}):
        mine = _pooled(all_rows, mode, recommended)
        if mine is None:
            continue
        cells = []
        for p in peers:
            other = _pooled(all_rows, mode, p)
            if other is None:
                cells.append("-")
                continue
            ratios = _paired_ratios(mine, other)
            m, lo, hi = median_ci(ratios)
            reached = f"{_reached(mine)} vs {_reached(other)}"
            cells.append(f"{reached}; {m:.3f} [{lo:.3f}, {hi:.3f}] over {_scenes(ratios)}" if ratios else reached)
        out.append(f"| {mode} | " + " | ".join(cells) + " |")
    return out


def _by_kind(all_rows: list[Row]) -> list[Row]:
    """Each kind's runs of every map as one row per planner (pairs stay
    within one map: the paired key holds it)."""
    by: dict[tuple[str, str], list[RunRow]] = defaultdict(list)
    for r in all_rows:
        by[(r.kind, r.planner)] += r.runs
    return [Row(kind, planner, "every map", runs, []) for (kind, planner), runs in sorted(by.items())]


def _kind_table(all_rows: list[Row], recommended: str, deciding: list[str]) -> list[str]:
    """Per kind, its maps pooled: the flights each reached and, against each
    deciding peer, the paired ratio with its interval and sign test."""
    out = [f"Per kind, its maps pooled (looser than the target, which is per kind and map): the true map and both "
           f"maps built in flight pooled, the flights each reached and the median over scenes of {recommended}'s "
           "distance over the peer's (each scene's ratio over its flights both reached, same seed and map) with "
           f"its 95 % bootstrap interval, on how many scenes {recommended} flew further, and the sign test's p.",
           "",
           "| kind | " + " | ".join(f"{recommended} vs {p}: reached; paired ratio [95 % interval]; scenes further; p"
                                   for p in deciding) + " | ahead |", "|---|" + "---|" * len(deciding) + "---|"]
    kinds = [r for r in _by_kind(all_rows) if r.planner in (recommended, *deciding)]
    table = {(r.kind, r.planner): r for r in kinds}
    for v in _verdicts(kinds, recommended):
        cells = []
        for p in deciding:
            other = table.get((v.kind, p))
            ratios = _paired_ratios(v.ours, other) if other is not None else []
            m, lo, hi = median_ci(ratios)
            test = sign_test(ratios)
            cells.append(f"{_reached(v.ours)} vs {_reached(other)}; {m:.3f} [{lo:.3f}, {hi:.3f}]; "
                         f"{int(test.statistic)} of {len(ratios)}; {test.p:.2g}" if ratios else "-")
        out.append(f"| {v.kind} | " + " | ".join(cells) + f" | {'yes' if v.ahead else '**no**'} |")
    return out


def _pooled(all_rows: list[Row], mode: str, planner: str) -> Row | None:
    """The runs of every kind on one map, as one row."""
    rows = [r for r in all_rows if r.mode == mode and r.planner == planner]
    return Row("all", planner, mode, [x for r in rows for x in r.runs], []) if rows else None


def _reached(row: Row) -> str:
    return f"{sum(r.success for r in row.runs)}/{len(row.runs)}"


def _paired_ratios(ours: Row, other: Row) -> list[float]:
    """One ratio per scene, the unit of a verdict (a seed of the same scene
    is not a new site): the geometric mean of `ours`' distance over
    `other`'s on the flights of that scene both reached, a flight paired
    with the one of the same seed and map."""
    def key(r: RunRow) -> tuple[str, int, str]:
        return r.scene, r.seed, map_label(r)

    reached = {key(r): r.distance_m for r in other.runs if r.success and r.distance_m}
    logs: dict[str, list[float]] = defaultdict(list)
    for r in ours.runs:
        if r.success and r.distance_m and key(r) in reached:
            logs[r.scene].append(math.log(r.distance_m / reached[key(r)]))
    return [math.exp(sum(v) / len(v)) for _, v in sorted(logs.items())]


def _scenes(ratios: list[float]) -> str:
    return f"{len(ratios)} scene" + ("s" if len(ratios) != 1 else "")


def _median(row: Row) -> float:
    r = row.ratios()
    if len(r):
        return float(np.median(r))
    d = [x.distance_m for x in row.runs if x.success]
    return float(np.median(d)) if d else math.inf


def _short(row: Row) -> str:
    m = _median(row)
    return f"{100 * row.success:.0f} %, {m:.2f}" if math.isfinite(m) else f"{100 * row.success:.0f} %"


def _failures(all_rows: list[Row]) -> list[str]:
    from sarpath.bench.report import causes

    lines = ["## Why flights failed", ""]
    for row in all_rows:
        failed = [r for r in row.runs if not r.success]
        if not failed:
            continue
        lines.append(f"- {row.kind}, {row.planner}, {row.mode}: {len(failed)} of {len(row.runs)}: "
                     f"{causes(failed, top=3)}")
    return lines + [""]
