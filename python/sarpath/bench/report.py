"""The benchmark report, regenerated from the database alone: per scene a
table laid out like the thesis' tables 6.3-6.5 (mean and 95 % confidence
interval across seeds, success rate, the thesis' values beside ours) and
the figures of 6.13-6.21: flown paths overlaid on the scene, planning time
per iteration, and box plots across seeds."""

from __future__ import annotations

import math
import os
import re
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from sarpath.bench.campaign import apply_changes
from sarpath.bench.record import RunRow
from sarpath.bench.stats import summarize
from sarpath.bench.store import Store
from sarpath.bench.thesis import ThesisRun, thesis_result
from sarpath.scenario.sensors import PRESETS as SENSOR_PRESETS

_THESIS_ORDER = ("prm", "gprm", "pprm")
_SCENE_ORDER = ("window", "maze", "rescue")
_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive",
            "tab:cyan", "tab:red", "tab:gray")


@dataclass
class Group:
    """The runs of one configuration in one scene."""

    scene: str
    scene_hash: str
    map_mode: str
    config: str
    planner: str
    params: dict[str, Any]
    runs: list[RunRow]

    @property
    def successes(self) -> list[RunRow]:
        return [r for r in self.runs if r.success]

    @property
    def is_default(self) -> bool:
        """The planner with its scene preset only, as the thesis ran it."""
        return self.config == self.planner


def scene_groups(store: Store) -> dict[tuple[str, str, str], list[Group]]:
    """The runs by (scene, scene version, map mode), then by configuration.
    When a scene's file changed between campaigns, only its newest version
    (the one flown last) is reported: the older runs answer another question."""
    newest: dict[tuple[str, str], tuple[str, str]] = {}
    for r in store.runs():
        k = (r.scene, map_label(r))
        stamp = (r.finished_at or "", r.scene_hash)
        newest[k] = max(newest.get(k, stamp), stamp)
    by: dict[tuple[str, str, str], dict[str, Group]] = {}
    for r in store.runs():
        if newest[(r.scene, map_label(r))][1] != r.scene_hash:
            continue
        scene_key = (r.scene, r.scene_hash, map_label(r))
        configs = by.setdefault(scene_key, {})
        if r.config not in configs:
            configs[r.config] = Group(r.scene, r.scene_hash, map_label(r), r.config, r.planner, r.params_dict(), [])
        configs[r.config].runs.append(r)

    def order(g: Group) -> tuple:
        rank = _THESIS_ORDER.index(g.planner) if g.planner in _THESIS_ORDER else len(_THESIS_ORDER)
        return (rank, g.planner, not g.is_default, g.config)

    def scene_order(key: tuple[str, str, str]) -> tuple:
        return (_SCENE_ORDER.index(key[0]) if key[0] in _SCENE_ORDER else len(_SCENE_ORDER), key)

    return {k: sorted(by[k].values(), key=order) for k in sorted(by, key=scene_order)}


def map_label(run: RunRow) -> str:
    """How a run was flown: the map (`ground_truth`, `sensor`), what the
    campaign changed in the scene (`unknown occupied`, the laser) and the
    loop profile, the motion and the frontier rule when they are not the
    default."""
    parts = [run.map_mode]
    changes = run.changes_dict()
    if "unknown" in changes.get("mapping", {}):
        parts.append(f"unknown {changes['mapping']['unknown']}")
    if "sensor" in changes:
        sensor = changes["sensor"]
        named = next((name for name, spec in SENSOR_PRESETS.items() if spec == sensor), None)
        parts.append(named or (("spinning " if "spin" in str(sensor.get("mount", "")) else "rigid ") + sensor["type"]))
    if "clearance" in changes.get("grid", {}):
        parts.append(f"{changes['grid']['clearance']} clearance")
    if run.profile not in (None, "default"):
        parts.append(f"{run.profile} profile")
    motion = run.loop_dict().get("motion", "linear")
    if motion != "linear":
        parts.append(f"{motion} motion")
    frontier = run.loop_dict().get("frontier", "straight")
    if frontier != "straight":
        parts.append(f"{frontier} frontier")
    return ", ".join(parts)


def map_heading(label: str) -> str:
    """A `map_label` as a heading says it: "sensor map, smooth motion"."""
    first, _, rest = label.partition(", ")
    return f"{first} map" + (f", {rest}" if rest else "")


def _trajectory(store: Store, run_key: str) -> np.ndarray:
    its = store.iterations(run_key)
    if not its:
        return np.zeros((0, 3))
    points = [(its[0].px, its[0].py, its[0].pz)]
    points += [(i.wx, i.wy, i.wz) for i in its if i.planned]
    return np.asarray(points, dtype=np.float64)


def _config_rows(g: Group) -> list[tuple[str, str]]:
    from sarpath.planners import ParameterError, planner_params

    try:
        return planner_params(g.planner, g.params).table()
    except ParameterError:
        return []


def _cell(values, scale: float = 1.0) -> str:
    return summarize(values).show(scale)


def short_reason(reason: str) -> str:
    """The reason without its coordinates and numbers, so equal causes count together."""
    text = re.sub(r"\[[^\]]*\]", "…", reason or "?")
    return re.sub(r"-?\d+(\.\d+)?", "N", text)


def causes(failed: list[RunRow], top: int | None = None) -> str:
    """The failed runs' causes (`short_reason`), most frequent first, as
    "cause (count); ...", the `top` ones when given."""
    counts = Counter(short_reason(r.reason) for r in failed)
    return "; ".join(f"{cause} ({n})" for cause, n in counts.most_common(top))


def _setup(scene, mode: str) -> str:
    """One line on how the scene was flown: the laser and the map."""
    if not mode.startswith("sensor"):
        return f"Map: the true obstacles ({mode}); vehicle radius {scene.vehicle.radius:g} m."
    sensor = scene.sensor.root
    spin = getattr(sensor.mount, "spin", None)
    laser = sensor.type + (f" on a mount spinning {spin.rate_hz:g} turn/s about {list(spin.axis)}" if spin else
                           " (rigid mount)")
    beams = min(sensor.max_range, scene.mapping.max_range or math.inf)
    return (f"Laser: {laser}, {sensor.rate_hz:g} Hz; beams mapped up to {beams:g} m; "
            f"vehicle radius {scene.vehicle.radius:g} m, speed {scene.vehicle.speed:g} m/s.")


@dataclass
class _Column:
    title: str
    group: Group
    #: set for the thesis' column beside the group's
    thesis: ThesisRun | None = None


def _table(groups: list[Group], scene: str) -> list[str]:
    columns: list[_Column] = []
    for g in groups:
        columns.append(_Column(g.config, g))
        t = thesis_result(scene, g.planner) if g.is_default else None
        if t is not None:
            columns.append(_Column(f"{g.planner} (thesis)", g, t))
    configs = {g.config: dict(_config_rows(g)) for g in groups}
    config_labels = list(dict.fromkeys(label for g in groups for label in configs[g.config]))

    def row(label: str, ours, thesis=None) -> str:
        cells = [ours(c.group) if c.thesis is None else (thesis(c.thesis, c.group) if thesis else "")
                 for c in columns]
        return "| " + label + " | " + " | ".join(v if v is not None else "-" for v in cells) + " |"

    def runs(value: Callable[[RunRow], float | None], reached: bool = False, scale: float = 1.0):
        return lambda g: _cell([value(r) for r in (g.successes if reached else g.runs)], scale)

    lines = ["| | " + " | ".join(f"**{c.title}**" for c in columns) + " |",
             "|---|" + "---:|" * len(columns)]
    lines.append(row("Success", lambda g: f"{len(g.successes)}/{len(g.runs)} "
                                          f"({100 * len(g.successes) / len(g.runs):.0f} %)", lambda t, g: "1 run"))
    lines.append(row("Mean planning time per iteration (ms)", runs(lambda r: r.plan_mean_s, scale=1e3),
                     lambda t, g: f"{1e3 * t.mean_planning_s:.1f}"))
    lines.append(row("Total planning time (s)", runs(lambda r: r.plan_total_s), lambda t, g: f"{t.total_planning_s:g}"))
    lines.append(row("Iterations (reached)", runs(lambda r: r.iterations, reached=True), lambda t, g: str(t.iterations)))
    for label in config_labels:
        if all(configs[g.config].get(label) in (None, "-") for g in groups):
            continue  # a setting no configuration uses (e.g. no edge radius anywhere)
        lines.append(row(label, lambda g, lab=label: configs[g.config].get(lab, ""),
                         lambda t, g, lab=label: t.config.get(lab, "") if lab in configs[g.config] else ""))
    lines.append(row("Distance flown (m, reached)", runs(lambda r: r.distance_m, reached=True),
                     lambda t, g: f"{t.distance_m:g}"))
    lines.append(row("Distance / reference (reached)", runs(lambda r: r.distance_ratio, reached=True)))
    if any(r.time_bound_s for g in groups for r in g.runs):
        lines.append(row("Flight time (s, simulated, reached)", runs(lambda r: r.sim_time_s, reached=True)))
        lines.append(row("Flight time / time-optimal bound (reached)",
                         runs(lambda r: r.sim_time_s / r.time_bound_s if r.time_bound_s else None, reached=True)))
    lines.append(row("Samples kept per iteration", runs(lambda r: r.samples_mean)))
    nodes, edges = runs(lambda r: r.nodes_mean), runs(lambda r: r.edges_mean)
    lines.append(row("Roadmap nodes / edges", lambda g: f"{nodes(g)} / {edges(g)}"))
    if any(r.scans for g in groups for r in g.runs):
        lines.append(row("Scans per run", runs(lambda r: r.scans)))
        lines.append(row("Sensing + mapping per scan (ms)", lambda g: _cell(
            [(r.sensing_s + r.mapping_s) / r.scans for r in g.runs if r.scans], 1e3)))
    lines.append(row("Min clearance (m, lowest over runs)", lambda g: _min([r.min_clearance_m for r in g.runs])))
    lines.append(row("Collisions (exact check)", lambda g: str(sum(r.collisions or 0 for r in g.runs))))
    lines.append(row("Wall time per run (s)", runs(lambda r: r.wall_s)))
    return lines


def _min(values) -> str:
    v = [x for x in values if x is not None]
    return f"{min(v):.3f}" if v else "-"


def _failures(groups: list[Group]) -> list[str]:
    lines = []
    for g in groups:
        failed = [r for r in g.runs if not r.success]
        if failed:
            seeds = ", ".join(str(r.seed) for r in failed)
            lines.append(f"- **{g.config}** failed {len(failed)} of {len(g.runs)} (seeds {seeds}): {causes(failed)}")
    return lines


def _path_layers(store: Store, groups: list[Group], colours: dict[str, str]) -> list:
    """The flown paths: every reached flight faint, the lowest seed's bold,
    the failed ones dotted to an X where they ended."""
    from sarpath.viz import PathLayer

    layers = []
    for g in groups:
        reached = sorted(g.successes, key=lambda r: r.seed)
        faint = tuple(_trajectory(store, r.run_key) for r in reached[1:])
        if faint:
            layers.append(PathLayer(faint, "", colours[g.config], "-", 0.6, None, 0.25))
    for g in groups:
        reached = sorted(g.successes, key=lambda r: r.seed)
        if reached:
            layers.append(PathLayer((_trajectory(store, reached[0].run_key),), f"{g.config} (seed {reached[0].seed})",
                                    colours[g.config], "-", 1.6, "o"))
    for g in groups:
        failed = sorted((r for r in g.runs if not r.success), key=lambda r: r.seed)
        if failed:
            layers.append(PathLayer(tuple(_trajectory(store, r.run_key) for r in failed), _failed_label(g.config, failed),
                                    colours[g.config], ":", 1.2, None, 0.9, end="X"))
    return layers


def _failed_label(config: str, failed: list[RunRow]) -> str:
    seeds = [str(r.seed) for r in failed]
    named = ", ".join(seeds) if len(seeds) <= 6 else ", ".join(seeds[:5]) + ", ..."
    return f"{config}: {len(failed)} failed (seed{'s' if len(seeds) > 1 else ''} {named})"


def _figures(store: Store, groups: list[Group], scene_key: tuple[str, str, str], folder: Path) -> list[Path]:
    from matplotlib.figure import Figure

    from sarpath.viz import plot_paths

    scene_name, digest, mode = scene_key
    stem = f"{scene_name}_{re.sub(r'[^a-z0-9]+', '-', mode)}"
    folder.mkdir(parents=True, exist_ok=True)
    scene = store.scene(digest)
    colours = {g.config: _COLOURS[i % len(_COLOURS)] for i, g in enumerate(groups)}

    paths = plot_paths(scene, _path_layers(store, groups, colours), folder / f"{stem}_paths.png",
                       title=f"{scene_name}: flown paths (bold: lowest seed; faint: the other reached seeds; "
                             f"dotted to an X: failed)")

    # 2. planning time per iteration of one seed, with its mean (thesis figs. 6.14, 6.17, 6.20)
    seeds = set.intersection(*({r.seed for r in g.runs} for g in groups))
    seed = min(seeds) if seeds else None
    fig = Figure(figsize=(9.0, 4.2), layout="constrained")
    ax = fig.add_subplot()
    for g in groups:
        run = next((r for r in g.runs if r.seed == seed), None)
        if run is None:
            continue
        t = np.array([i.planning_s for i in store.iterations(run.run_key)], dtype=np.float64) * 1e3
        if len(t):
            ax.plot(np.arange(1, len(t) + 1), t, "-o", ms=2.5, lw=1.0, color=colours[g.config],
                    label=f"{g.config} (mean {t.mean():.3g} ms)")
            ax.axhline(t.mean(), color=colours[g.config], ls="--", lw=0.9)
    ax.set_yscale("log")
    ax.set_xlabel("iteration")
    ax.set_ylabel("planning time (ms)")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=8)
    ax.set_title(f"{scene_name}: planning time per iteration, seed {seed} (dashed: mean)", fontsize=10)
    per_iteration = folder / f"{stem}_planning_time.png"
    fig.savefig(per_iteration, dpi=110)

    # 3. box plots across seeds, the thesis' single run marked
    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    axes = fig.subplots(1, 2)
    labels = [g.config for g in groups]
    data = [[r.plan_mean_s * 1e3 for r in g.runs if r.plan_mean_s is not None] for g in groups]
    dist = [[r.distance_m for r in g.successes] for g in groups]
    for ax, values, ylabel, field in ((axes[0], data, "mean planning time per iteration (ms)", "mean"),
                                      (axes[1], dist, "distance flown, reached runs (m)", "distance")):
        ax.boxplot([v if v else [np.nan] for v in values], tick_labels=labels)
        marked = []
        for k, g in enumerate(groups, start=1):
            t = thesis_result(scene_name, g.planner) if g.is_default else None
            if t is not None:
                y = 1e3 * t.mean_planning_s if field == "mean" else t.distance_m
                ax.plot([k], [y], "x", color="tab:red", ms=9, mew=2, label="thesis (1 run)" if k == 1 else None)
                marked.append(y)
        ax.set_ylabel(ylabel)
        ax.tick_params(axis="x", labelrotation=20, labelsize=8)
        ax.grid(True, axis="y", lw=0.3, alpha=0.5)
        flat = [x for v in values for x in v if x > 0] + marked
        if field == "mean" and flat and max(flat) > 20 * min(flat):
            ax.set_yscale("log")
    if any(thesis_result(scene_name, g.planner) for g in groups):
        axes[0].legend(fontsize=8, loc="best")
    fig.suptitle(f"{scene_name}: across seeds ({map_heading(mode)})", fontsize=10)
    boxes = folder / f"{stem}_boxplots.png"
    fig.savefig(boxes, dpi=110)
    return [paths, per_iteration, boxes]


def write_report(store: Store, out: str | Path, figures: str | Path | None = None) -> Path:
    """Write the markdown report `out` (figures in `figures`, default
    `<out folder>/figures`) from the database; return its path."""
    out = Path(out)
    figures = Path(figures) if figures is not None else out.parent / "figures"
    out.parent.mkdir(parents=True, exist_ok=True)
    groups = by_scene = scene_groups(store)
    runs = [r for gs in groups.values() for g in gs for r in g.runs]
    superseded = len(store.runs()) - len(runs)
    sessions = store.sessions()
    wall = sum(s.wall_s or 0.0 for s in sessions)
    lines = ["# Benchmark report", "",
             f"Generated by `sarpath report` from `{store.path.name}` alone: {len(runs)} runs "
             f"({sum(r.success for r in runs)} reached the goal), sarpath "
             f"{runs[0].sarpath_version if runs else '?'}"
             + (f"; {superseded} runs of older versions of these scene files are left out." if superseded else ".")
             , ""]
    if sessions:
        last = sessions[-1]
        lines += [f"- Wall time: **{wall / 60:.1f} min** over {len(sessions)} session(s) "
                  f"({sum(s.runs_done for s in sessions)} runs flown, the rest resumed from the database); "
                  f"the last with `--jobs {last.jobs}` on the `{last.executor}` executor.",
                  f"- Machine: {last.machine}.",
                  f"- Command: `{_command(last.command)}`."]
    lines += [
        "- Each cell is the mean across seeds ± the half-width of its 95 % confidence interval (Student t);"
        " iterations and distances are over the runs that reached the goal. Planning time is the planner's own"
        " time per iteration; sensing (ray casting) and mapping (the scan's update of the map, by OctoMap's rule, and of the planning grid)"
        " are separate rows.",
        "- Every flown segment is judged by the exact checker against the true obstacles; a run that touches one"
        " is a failure (row *Collisions*).",
        "- The vehicle's motion is `linear` (the thesis' ideal: the cruise speed at once, instant turns; the"
        " default profile's) unless a section says otherwise (`stop`: rest to rest under the vehicle's limits;"
        " `smooth`: not stopping at each P(2), under the same limits; docs/loop.md).",
        "- The thesis' columns are its single run per configuration (tables 6.3-6.5: Matlab on an Intel"
        " i7-4700HQ, MORSE simulator), not comparable in absolute time.", ""]
    for key, groups in groups.items():
        scene, digest, mode = key
        n_seeds = len({r.seed for g in groups for r in g.runs})
        changes = groups[0].runs[0].changes_dict()
        flown = store.scene(digest)
        if changes:
            flown = flown.replace(**apply_changes(flown, changes))
        lines += [f"## {scene} ({map_heading(mode)}, {n_seeds} seeds, scene version {digest[:8]})", "",
                  _setup(flown, mode), ""]
        lines += _table(groups, scene)
        lines.append("")
        failures = _failures(groups)
        if failures:
            lines += ["Failures:", "", *failures, ""]
        for fig in _figures(store, groups, key, figures):
            rel = os.path.relpath(fig, out.parent)
            lines += [f"![{fig.stem}]({rel})", ""]
    lines += _motions(by_scene)
    out.write_text("\n".join(lines))
    return out


def _motions(groups: dict[tuple[str, str, str], list[Group]]) -> list[str]:
    """Where a configuration was flown under several motions: per scene,
    each motion's runs reached, colliding and median flight time, and the
    ratios of the median times to `stop`'s and of `smooth`'s to its
    time-optimal bound; then the median of those ratios over the scenes
    (the scene, not the seed, is the unit)."""
    from sarpath.bench.campaign import MOTIONS

    by: dict[tuple[str, str, str], dict[str, Group]] = {}
    for (scene, _, label), gs in groups.items():
        for g in gs:
            motion = g.runs[0].loop_dict().get("motion", "linear")
            by.setdefault((scene, label.replace(f", {motion} motion", ""), g.config), {})[motion] = g
    compared = {k: m for k, m in by.items() if len(m) > 1}
    if not compared:
        return []
    motions = [m for m in MOTIONS if any(m in flown for flown in compared.values())]

    def median_time(g: Group | None) -> float | None:
        times = [r.sim_time_s for r in g.successes if r.sim_time_s is not None] if g else []
        return float(np.median(times)) if times else None

    def over_bound(g: Group | None) -> float | None:
        ratios = [r.sim_time_s / r.time_bound_s for r in g.successes if r.sim_time_s and r.time_bound_s] if g else []
        return float(np.median(ratios)) if ratios else None

    lines = ["## Motions compared", "",
             "Per scene, the runs that reached the goal, those that touched an obstacle, and the median flight "
             "time (simulated, runs that reached); *smooth / stop* is the ratio of the medians, *smooth / bound* "
             "the median over runs of the flight time over the least time any motion under the vehicle's limits "
             "takes along the path flown (TOPP-RA, jerk left out).", "",
             "| scene | configuration | map | " + " | ".join(motions) + " | smooth / stop | smooth / bound |",
             "|---|---|---|" + "---|" * len(motions) + "---:|---:|"]
    to_stop, to_bound = [], []
    for (scene, label, config), flown in compared.items():
        cells = []
        for m in motions:
            g = flown.get(m)
            t = median_time(g)
            cells.append("" if g is None else f"{len(g.successes)}/{len(g.runs)}, "
                         f"{sum(r.collisions or 0 for r in g.runs)} coll., " + (f"{t:.1f} s" if t else "-"))
        smooth, stop = median_time(flown.get("smooth")), median_time(flown.get("stop"))
        ratio = smooth / stop if smooth and stop else None
        bound = over_bound(flown.get("smooth"))
        to_stop += [ratio] if ratio else []
        to_bound += [bound] if bound else []
        lines.append(f"| {scene} | {config} | {label} | " + " | ".join(cells) + " | "
                     + (f"{ratio:.3f}" if ratio else "-") + " | " + (f"{bound:.3f}" if bound else "-") + " |")
    lines.append("")
    if to_stop or to_bound:
        lines += [f"Median over the {len(to_stop)} scene rows: smooth / stop "
                  + (f"**{np.median(to_stop):.3f}**" if to_stop else "-")
                  + f"; over {len(to_bound)}: smooth / bound "
                  + (f"**{np.median(to_bound):.3f}**" if to_bound else "-") + ".", ""]
    return lines


def _command(text: str) -> str:
    parts = text.split()
    if parts and parts[0].endswith("sarpath"):
        parts[0] = "sarpath"
    return " ".join(parts)
