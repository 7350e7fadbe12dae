"""`sarpath bench --suite thesis` (`make bench-thesis`): the thesis'
comparison like for like, with every difference stated and its
conclusions tested across seeds.

Three set-ups of the thesis' scenes and planners, on the map built in
flight:

* **faithful**: the thesis' loop (`--profile thesis`: fly to `P(2)`, no
  turn, flown iterations counted), the thesis' rigid level Hokuyo, and its
  pipeline OctoMap -> clustering (algorithms 2-3, voxels in OctoMap's leaf
  order) -> cluster boxes -> planner;
* **thesis loop**: the thesis' loop on sarpath's set-up (the Hokuyo on a
  spinning mount, planning on the inflated voxels);
* **sarpath**: sarpath's loop (stop short, turn after a failure, recovery).

Beside them, parameter sweeps (the thesis' sec. 6.3.1 and its conclusion
that every method is sensitive to its parameters) on the true map.
"""

from __future__ import annotations

import math
import os
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from sarpath.bench.campaign import RunSpec, expand, parse_grid
from sarpath.bench.execute import machine
from sarpath.bench.record import RunRow
from sarpath.bench.significance import bootstrap_ci, kruskal_wallis, mann_whitney
from sarpath.bench.store import Store
from sarpath.bench.thesis import thesis_result

SCENES = ("window", "maze", "rescue")
PLANNERS = ("prm", "gprm", "pprm")
MAIN_SEEDS = 10
SWEEP_SEEDS = 10
#: (label, --set items, loop profile, laser): what each set-up flies
SETUPS: tuple[tuple[str, list[str], str, str | None], ...] = (
    ("faithful", ["obstacles=clusters", "cluster_fit=box", "cluster_order=leaf"], "thesis", "hokuyo"),
    ("thesis loop", [], "thesis", None),
    ("sarpath", [], "default", None),
)
#: parameter sweeps on the true map: planner, parameter, values
SWEEPS: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("gprm", "cell_size", ("0.5", "1", "2")),
    ("gprm", "grid_cells", ("6x8", "8x24", "12x24")),
    ("prm", "n_samples", ("25", "50", "100", "200", "400")),
    ("prm", "k_neighbours", ("5", "10", "15")),
    ("pprm", "accept_probability", ("0.25", "0.5", "0.75")),
    ("pprm", "n_paths", ("2", "3", "5")),
)
SIGNIFICANCE = 0.05


def thesis_specs(seeds: list[int] | None = None) -> list[RunSpec]:
    main = seeds if seeds is not None else list(range(MAIN_SEEDS))
    sweep = seeds if seeds is not None else list(range(SWEEP_SEEDS))
    specs: list[RunSpec] = []
    for _, items, profile, sensor in SETUPS:
        specs += expand(list(SCENES), list(PLANNERS), parse_grid(items), main, "sensor", profile, sensor=sensor)
    for planner, key, values in SWEEPS:
        specs += expand(list(SCENES), [planner], parse_grid([f"{key}={','.join(values)}"]), sweep, "ground_truth",
                        "thesis")
    # a run in two lists (a sweep's default value) is flown once
    return list({s.key: s for s in specs}.values())


# ---- which run is which --------------------------------------------------------------


def _setup_of(run: RunRow) -> str | None:
    if run.map_mode != "sensor":
        return None
    params = run.params_dict()
    changes = run.changes_dict()
    if params.get("obstacles") == "clusters" and "sensor" in changes and run.profile == "thesis":
        return "faithful"
    if params.get("obstacles") == "voxels" and not changes:
        return {"thesis": "thesis loop", "default": "sarpath"}.get(run.profile)
    return None


#: the figures of a run the comparison sets side by side (a name ending in `_s` is seconds)
Measure = Literal["plan_mean_s", "plan_total_s", "iterations", "distance_m"]


@dataclass
class Runs:
    """The runs of one planner in one scene under one set-up."""

    runs: list[RunRow]

    def values(self, key: Measure, reached: bool = True) -> np.ndarray:
        picked = (getattr(r, key) for r in self.runs if r.success or not reached)
        return np.asarray([v for v in picked if v is not None], dtype=np.float64)

    @property
    def success(self) -> str:
        n = sum(r.success for r in self.runs)
        return f"{n}/{len(self.runs)}"


def _main(store: Store) -> dict[tuple[str, str, str], Runs]:
    out: dict[tuple[str, str, str], Runs] = defaultdict(lambda: Runs([]))
    for r in store.runs():
        setup = _setup_of(r)
        if setup is not None and r.scene in SCENES:
            out[(setup, r.scene, r.planner)].runs.append(r)
    return out


def _mean_ci(a: np.ndarray, scale: float = 1.0) -> str:
    from sarpath.bench.stats import summarize

    return summarize(a * scale).show() if len(a) else "-"


# ---- the report -----------------------------------------------------------------------


def _differences(store: Store) -> list[str]:
    sessions = store.sessions()
    where = sessions[-1].machine if sessions else machine()
    return [
        "## How this compares to the thesis", "",
        "| | thesis (sec. 4, 6.2) | sarpath |",
        "|---|---|---|",
        "| simulator, sensors | MORSE (Blender), Hokuyo fixed to the frame, IMU + GPS over ROS | embedded: the "
        "scene's exact geometry ray cast (BVH), range and pose noise; *faithful*: the rigid level Hokuyo; the "
        "other set-ups: the Hokuyo on a mount spinning once a second about the forward axis (a level laser cannot "
        "see Rescue's beam, lintel and mezzanine: docs/scenes.md) |",
        "| scenes | Window, Maze, Rescue in MORSE (fig. 6.3) | rebuilt from the thesis' figures and text as boxes "
        "and meshes; the Maze was adjusted until the thesis' presets pass it (docs/scenes.md) |",
        "| obstacles the planners see | OctoMap -> clusters (alg. 2-3) -> cluster boxes | *faithful*: the same "
        "pipeline (voxels in OctoMap's leaf order, one oriented box per cluster); the others: OctoMap's occupied "
        "voxels inflated by the vehicle radius |",
        "| loop | plan, fly to P(2), replan (sec. 6.1.1) | *faithful* and *thesis loop*: the same (`--profile "
        "thesis`); *sarpath*: also stops short where the map blocks the rest of a segment, turns 90 degrees after "
        "a failed plan, recovers when the map closes in (docs/loop.md). In every set-up the segment to P(2) is "
        "checked on the planner's own map before it is flown, as GPRM's goal edge is checked only in its grid |",
        "| iterations | the iterations that flew | *faithful*, *thesis loop*: the same; *sarpath*: every "
        "planning iteration, failed ones too |",
        "| runs | one per configuration | several seeds each: mean ± 95 % confidence interval, and tests across "
        "seeds |",
        f"| machine, language | Matlab on an Intel i7-4700HQ, 8 GB | Rust core and Python, {where}: times are not "
        "comparable in absolute terms, only between planners of one campaign |",
        "| random numbers | Matlab's | one ChaCha8 stream per consumer of each run's seed (docs/loop.md) |",
        "",
    ]


def _tables(main: dict[tuple[str, str, str], Runs]) -> list[str]:
    lines = ["## The thesis' tables 6.3-6.5 beside ours", "",
             "Mean ± 95 % confidence interval across seeds, distance and iterations over the runs that reached "
             "the goal; the thesis' single run in its own column.", ""]
    setups = [s for s, *_ in SETUPS]
    for scene in SCENES:
        lines += [f"### {scene}", "",
                  "| planner | value | thesis | " + " | ".join(setups) + " |",
                  "|---|---|---:|" + "---:|" * len(setups)]
        for planner in PLANNERS:
            t = thesis_result(scene, planner)
            rows = [
                ("reached", lambda r: r.success, lambda t: "1 run"),
                ("mean planning time (ms)", lambda r: _mean_ci(r.values("plan_mean_s", reached=False), 1e3),
                 lambda t: f"{1e3 * t.mean_planning_s:.1f}"),
                ("iterations", lambda r: _mean_ci(r.values("iterations")), lambda t: str(t.iterations)),
                ("distance flown (m)", lambda r: _mean_ci(r.values("distance_m")), lambda t: f"{t.distance_m:g}"),
            ]
            for label, ours, theirs in rows:
                cells = [ours(main[(s, scene, planner)]) if main[(s, scene, planner)].runs else "-" for s in setups]
                lines.append(f"| {planner.upper()} | {label} | {theirs(t) if t else '-'} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


@dataclass
class Claim:
    text: str
    scene: str
    evidence: str
    holds: bool | None


def _compare(a: Runs, b: Runs, key: Measure, reached: bool) -> tuple[float, float, float, float]:
    """Median difference a - b, its 95 % bootstrap interval's ends, and the Mann-Whitney p."""
    x, y = a.values(key, reached), b.values(key, reached)
    d, lo, hi = bootstrap_ci(x, y)
    return d, lo, hi, mann_whitney(x, y).p


def _lower(main, setup: str, scene: str, planner: str, others: tuple[str, ...], key: Measure, reached: bool,
           what: str, text: str) -> Claim:
    # times are stored in seconds and read in milliseconds
    scale, unit = (1e3, " ms") if key.endswith("_s") else (1.0, " m")
    parts, holds = [], True
    for other in others:
        a, b = main[(setup, scene, planner)], main[(setup, scene, other)]
        if not a.runs or not b.runs:
            return Claim(text, scene, "no runs", None)
        d, lo, hi, p = _compare(a, b, key, reached)
        if math.isnan(d):
            return Claim(text, scene, f"no {what} to compare", None)
        parts.append(f"{planner.upper()} - {other.upper()}: median {scale * d:+.3g}{unit} [{scale * lo:+.3g}, "
                     f"{scale * hi:+.3g}], p = {p:.3g}")
        holds &= bool(hi < 0 and p < SIGNIFICANCE)
    return Claim(text, scene, "; ".join(parts), holds)


def _dispersion(main, setup: str, scene: str) -> Claim:
    text = "GPRM's distances are the least dispersed"
    a = main[(setup, scene, "gprm")].values("distance_m")
    parts, holds = [], True
    for other in ("prm", "pprm"):
        b = main[(setup, scene, other)].values("distance_m")
        if len(a) < 3 or len(b) < 3:
            return Claim(text, scene, "too few reached runs", None)
        d, lo, hi = bootstrap_ci(a, b, stat=lambda v: float(np.std(v, ddof=1)))
        parts.append(f"std GPRM - {other.upper()}: {d:+.3g} m [{lo:+.3g}, {hi:+.3g}]")
        holds &= bool(hi < 0)
    return Claim(text, scene, "; ".join(parts), holds)


def claims(store: Store, setup: str = "thesis loop") -> list[Claim]:
    """The thesis' conclusions (sec. 7 of the digest), each tested across
    seeds on `setup`: a difference holds when its 95 % bootstrap interval
    excludes 0 in the claimed direction and Mann-Whitney's p < 0.05."""
    main = _main(store)
    out = []
    for scene in SCENES:
        out.append(_lower(main, setup, scene, "gprm", ("prm", "pprm"), "distance_m", True, "distances",
                          "GPRM flies the shortest paths"))
        out.append(_dispersion(main, setup, scene))
        out.append(_lower(main, setup, scene, "gprm", ("prm",), "distance_m", True, "distances",
                          "GPRM flies less than PRM"))
        out.append(_lower(main, setup, scene, "pprm", ("prm",), "distance_m", True, "distances",
                          "PPRM flies less than PRM"))
    for scene in ("window", "maze"):
        out.append(_lower(main, setup, scene, "pprm", ("prm", "gprm"), "plan_mean_s", False, "times",
                          "PPRM is the fastest (mean planning time per iteration) in the simple scenes"))
    out.append(_lower(main, setup, "rescue", "gprm", ("prm", "pprm"), "plan_mean_s", False, "times",
                      "GPRM is the fastest in Rescue"))
    return out


def _shown(v: Any) -> str:
    """A parameter value as the sweeps write it (`6x8`, `0.5`, `25`)."""
    if isinstance(v, (list, tuple)):
        return "x".join(str(x) for x in v)
    return f"{v:g}" if isinstance(v, float) else str(v)


def _sweep_runs(store: Store) -> dict[tuple[str, str, str], dict[str, list[RunRow]]]:
    """Runs of each sweep (planner, parameter, scene) by the parameter's
    value. A run belongs to a sweep when the planner's other swept
    parameters are at the scene's preset (the preset run is in every sweep
    of its planner: it is one flight)."""
    from sarpath.planners import planner_params

    swept = defaultdict(list)
    for planner, key, values in SWEEPS:
        swept[planner].append((key, values))
    presets: dict[tuple[str, str], dict[str, str]] = {}
    by: dict[tuple[str, str, str], dict[str, list[RunRow]]] = defaultdict(lambda: defaultdict(list))
    for r in store.runs():
        if r.map_mode != "ground_truth" or r.profile != "thesis" or r.planner not in swept:
            continue
        if (r.scene_hash, r.planner) not in presets:
            preset = planner_params(r.planner, store.scene(r.scene_hash).preset(r.planner)).model_dump()
            presets[(r.scene_hash, r.planner)] = {k: _shown(preset[k]) for k, _ in swept[r.planner]}
        preset = presets[(r.scene_hash, r.planner)]
        params = {k: _shown(v) for k, v in r.params_dict().items()}
        for key, values in swept[r.planner]:
            others_at_preset = all(params[k] == preset[k] for k, _ in swept[r.planner] if k != key)
            if others_at_preset and params[key] in values:
                by[(r.planner, key, r.scene)][params[key]].append(r)
    return by


def _sweeps(store: Store, figures: Path, out_dir: Path) -> list[str]:
    by = _sweep_runs(store)
    lines = ["## Sensitivity to the parameters (true map, thesis loop)", "",
             "Kruskal-Wallis across the values of one parameter, the others at the scene's preset (p by "
             "permutation); *sensitive* when the distance or the iterations differ at p < 0.05.", "",
             "| planner | parameter | scene | values: reached, median distance (m), median iterations, median "
             "planning ms | distance: H, p | iterations: H, p | sensitive |", "|---|---|---|---|---|---|---|"]
    plots = []
    for (planner, key, scene), groups in sorted(by.items()):
        order = [v for _, k, vals in SWEEPS if k == key for v in vals if v in groups]
        cells = []
        for v in order:
            rs = Runs(groups[v])
            cells.append(f"{v}: {rs.success}, {_median(rs.values('distance_m'), '.1f')}, "
                         f"{_median(rs.values('iterations'), '.0f')}, "
                         f"{_median(1e3 * rs.values('plan_mean_s', False), '.2f')}")
        dist = kruskal_wallis([Runs(groups[v]).values("distance_m") for v in order])
        its = kruskal_wallis([Runs(groups[v]).values("iterations") for v in order])
        sensitive = (dist.p < SIGNIFICANCE) or (its.p < SIGNIFICANCE)
        lines.append(f"| {planner.upper()} | {key} | {scene} | {'; '.join(cells)} | {dist.statistic:.2f}, "
                     f"{dist.p:.3f} | {its.statistic:.2f}, {its.p:.3f} | {'yes' if sensitive else 'no'} |")
        plots.append((planner, key, scene, order, groups))
    lines.append("")
    if plots:
        fig_path = _sweep_figure(plots, figures)
        lines += [f"![parameter sweeps]({os.path.relpath(fig_path, out_dir)})", ""]
    lines += _cell_size_claim(by)
    return lines


def _median(v: np.ndarray, spec: str) -> str:
    """The median as `spec` writes it, `-` when no run gives a value."""
    return format(float(np.median(v)), spec) if len(v) else "-"


def _cell_size_claim(by) -> list[str]:
    """Sec. 6.3.1: a bigger GPRM cell means fewer iterations and less time."""
    lines = ["Sec. 6.3.1 (a bigger GPRM cell, fewer iterations and less total planning time):", ""]
    for scene in SCENES:
        groups = by.get(("gprm", "cell_size", scene))
        if not groups or "0.5" not in groups or "2" not in groups:
            continue
        small, big = Runs(groups["0.5"]), Runs(groups["2"])
        if not len(small.values("iterations")) or not len(big.values("iterations")):
            lines.append(f"- {scene}: no run reached the goal with "
                         f"{'0.5 m' if not len(small.values('iterations')) else '2 m'} cells, so their iterations "
                         f"cannot be compared: n/a")
            continue
        d_it, lo_it, hi_it, p_it = _compare(big, small, "iterations", True)
        d_t, lo_t, hi_t, p_t = _compare(big, small, "plan_total_s", False)
        holds = hi_it < 0 and p_it < SIGNIFICANCE and hi_t < 0 and p_t < SIGNIFICANCE
        lines.append(f"- {scene}: iterations 2 m - 0.5 m cells {d_it:+.3g} [{lo_it:+.3g}, {hi_it:+.3g}] (p = "
                     f"{p_it:.3g}); total planning time {1e3 * d_t:+.3g} ms [{1e3 * lo_t:+.3g}, {1e3 * hi_t:+.3g}] "
                     f"(p = {p_t:.3g}): **{'holds' if holds else 'does not hold'}**")
    return lines + [""]


def _sweep_figure(plots, figures: Path) -> Path:
    from matplotlib.figure import Figure

    figures.mkdir(parents=True, exist_ok=True)
    keys = sorted({(p, k) for p, k, *_ in plots})
    fig = Figure(figsize=(11.0, 2.6 * len(keys)), layout="constrained")
    axes = fig.subplots(len(keys), 2, squeeze=False)
    for row, (planner, key) in enumerate(keys):
        for scene_plot in (x for x in plots if (x[0], x[1]) == (planner, key)):
            _, _, scene, order, groups = scene_plot
            dist = [np.median(Runs(groups[v]).values("distance_m")) if len(Runs(groups[v]).values("distance_m"))
                    else np.nan for v in order]
            its = [np.median(Runs(groups[v]).values("iterations")) if len(Runs(groups[v]).values("iterations"))
                   else np.nan for v in order]
            axes[row][0].plot(order, dist, "-o", label=scene)
            axes[row][1].plot(order, its, "-o", label=scene)
        axes[row][0].set_ylabel(f"{planner.upper()}\nmedian distance (m)")
        axes[row][1].set_ylabel("median iterations")
        for ax in axes[row]:
            ax.set_xlabel(key)
            ax.grid(True, lw=0.3, alpha=0.5)
        axes[row][0].legend(fontsize=8)
    path = figures / "thesis_sweeps.png"
    fig.savefig(path, dpi=110)
    return path


def _failures(main: dict[tuple[str, str, str], Runs]) -> list[str]:
    """Each set-up's failed flights by cause: the loop's reason with its
    numbers taken out, so that equal causes count together."""
    from sarpath.bench.report import causes

    lines = ["## Why flights failed", "",
             "Per set-up, scene and planner, the failed flights and their causes (the loop's reason, numbers "
             "left out), most frequent first; a collision is a segment the exact checker found touching a true "
             "obstacle.", "", "| set-up | scene | planner | failed | causes |", "|---|---|---|---:|---|"]
    order = [name for name, *_ in SETUPS]
    for (setup, scene, planner), runs in sorted(main.items(), key=lambda kv: (order.index(kv[0][0]), *kv[0][1:])):
        failed = [r for r in runs.runs if not r.success]
        if not failed:
            continue
        lines.append(f"| {setup} | {scene} | {planner} | {len(failed)} of {len(runs.runs)} | {causes(failed)} |")
    return lines + [""]


def write_thesis_comparison(store: Store, out: Path, figures: Path | None = None) -> Path:
    out = Path(out)
    figures = Path(figures) if figures is not None else out.parent / "figures"
    main = _main(store)
    lines = ["# The thesis' comparison, like for like", "",
             "Generated by `make bench-thesis` (`sarpath bench --suite thesis`) from its database alone. Three "
             "set-ups fly the thesis' scenes with its planners and presets on the map built in flight: "
             "**faithful** (the thesis' loop, rigid level Hokuyo, OctoMap -> clusters -> boxes), **thesis loop** "
             "(the thesis' loop on sarpath's spinning Hokuyo and inflated voxels) and **sarpath** (sarpath's "
             "loop). Every flown segment is judged against the true obstacles.", ""]
    lines += _differences(store)
    lines += _tables(main)
    lines += _failures(main)
    lines += ["## The thesis' conclusions, tested", "",
              f"On the two set-ups with the thesis' planners on voxels: the thesis' loop, and sarpath's (which "
              f"stops short of what it sees on the way, so more of its flights reach the goal). A claim **holds** "
              f"when the difference's 95 % bootstrap interval excludes zero in the claimed direction and "
              f"Mann-Whitney's two-sided p < {SIGNIFICANCE}; *n/a* when there is nothing to compare (e.g. no run "
              f"reached the goal). Distances are over the runs that reached the goal, times over all runs.", ""]
    for setup in ("thesis loop", "sarpath"):
        lines += [f"### {setup}", "", "| claim | scene | evidence (medians across seeds, a - b) | holds |",
                  "|---|---|---|---|"]
        for c in claims(store, setup):
            verdict = "n/a" if c.holds is None else ("**holds**" if c.holds else "does not hold")
            lines.append(f"| {c.text} | {c.scene} | {c.evidence} | {verdict} |")
        lines.append("")
    lines += _sweeps(store, figures, out.parent)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    return out
