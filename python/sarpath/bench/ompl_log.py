"""The benchmark in OMPL's log format (as `ompl::tools::Benchmark` writes
it), so OMPL's `ompl_benchmark_statistics.py` turns it into a database
that Planner Arena opens.

OMPL logs one experiment (one problem) per file; here a scene is an
experiment, each planner configuration a planner, each seed a run. A run's
`time` is the flight's total planning time, `solved` whether it reached the
goal, `solution length` the distance flown.
"""

from __future__ import annotations

import math
import os
import re
import time
from pathlib import Path
from typing import Any, Callable

from sarpath.bench.execute import machine
from sarpath.bench.record import RunRow
from sarpath.bench.report import Group, scene_groups
from sarpath.bench.store import Store

#: (OMPL property name with its type, its value in a run)
RUN_PROPERTIES: list[tuple[str, Callable[[RunRow], float | None]]] = [
    ("time REAL", lambda r: r.plan_total_s),
    ("solved BOOLEAN", lambda r: r.success),
    ("solution length REAL", lambda r: r.distance_m if r.success else None),
    ("graph states INTEGER", lambda r: None if r.nodes_mean is None else round(r.nodes_mean)),
    ("graph motions INTEGER", lambda r: None if r.edges_mean is None else round(r.edges_mean)),
    ("iterations INTEGER", lambda r: r.iterations),
    ("mean iteration time REAL", lambda r: r.plan_mean_s),
    ("median iteration time REAL", lambda r: r.plan_median_s),
    ("p95 iteration time REAL", lambda r: r.plan_p95_s),
    ("sensing time REAL", lambda r: r.sensing_s),
    ("mapping time REAL", lambda r: r.mapping_s),
    ("clustering time REAL", lambda r: r.clustering_s),
    ("distance ratio REAL", lambda r: r.distance_ratio),
    ("solution clearance REAL", lambda r: r.min_clearance_m),
    ("collisions INTEGER", lambda r: r.collisions),
    ("seed INTEGER", lambda r: r.seed),
    ("wall time REAL", lambda r: r.wall_s),
]


def planner_name(g: Group) -> str:
    """OMPL's planner names have no spaces; OMPL peers keep OMPL's own
    `geometric_` prefix (Planner Arena strips it), ours are `sarpath_`."""
    if g.planner.startswith("ompl:"):
        base = "geometric_" + g.planner.split(":", 1)[1]
        extra = g.config[len(g.planner):]
    else:
        base, extra = "sarpath_" + g.planner, g.config[len(g.planner):]
    return base + re.sub(r"[^A-Za-z0-9]+", "_", extra).rstrip("_")


def _value(v: Any) -> str:
    """One datum: numbers as OMPL prints them, missing as empty."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    return str(v)


def _setting(v: Any) -> str:
    """A planner setting as one token without whitespace."""
    if isinstance(v, (list, tuple)):
        return "x".join(_setting(x) for x in v)
    if v is None:
        return "none"
    return re.sub(r"\s+", "_", str(v))


def _experiment(store: Store, key: tuple[str, str, str], groups: list[Group]) -> str:
    scene_name, digest, mode = key
    scene = store.scene(digest)
    runs = [r for g in groups for r in g.runs]
    seeds = sorted({r.seed for r in runs})
    sessions = store.sessions()
    from sarpath.flight import LoopLimits

    out = [f"sarpath version {runs[0].sarpath_version}", f"Experiment {scene_name}"]
    props = {"seeds INTEGER": len(seeds), "vehicle_radius REAL": scene.vehicle.radius,
             "goal_tolerance REAL": scene.goal_tolerance}
    if scene.reference_length is not None:
        props["reference_length REAL"] = scene.reference_length
    out.append(f"{len(props)} experiment properties")
    out += [f"{k} = {_value(v)}" for k, v in props.items()]
    started = sessions[0].started_at if sessions else time.strftime("%Y-%m-%dT%H:%M:%S")
    out += [f"Running on {runs[0].host}", f"Starting at {started}"]
    setup = [f"scene {scene_name} (version {digest})", f"map {mode}",
             f"bounds {list(scene.bounds.min)} {list(scene.bounds.max)}",
             f"start {list(scene.start)} goal {list(scene.goal)}",
             f"seeds {seeds[0]}-{seeds[-1]}" if seeds else "seeds none",
             "each run is one receding-horizon flight; time = total planning time of the flight"]
    out += ["<<<|", *setup, "|>>>", "<<<|", machine(), "|>>>"]
    out += [f"{seeds[0] if seeds else 0} is the random seed",
            f"{LoopLimits().wall_guard_s:g} seconds per run",
            f"{_memory_mb():g} MB per run",
            f"{max(len(g.runs) for g in groups)} runs per planner",
            f"{sum(r.wall_s or 0.0 for r in runs):g} seconds spent to collect the data",
            "0 enum types",
            f"{len(groups)} planners"]
    for g in groups:
        settings = {k: v for k, v in sorted(g.params.items())}
        out.append(planner_name(g))
        out.append(f"{len(settings)} common properties")
        out += [f"{k} = {_setting(v)}" for k, v in settings.items()]
        out.append(f"{len(RUN_PROPERTIES)} properties for each run")
        out += [name for name, _ in RUN_PROPERTIES]
        out.append(f"{len(g.runs)} runs")
        for r in sorted(g.runs, key=lambda r: r.seed):
            values = [value(r) for _, value in RUN_PROPERTIES]
            out.append("".join(f"{_value(v)}; " for v in values))
        out.append(".")
    return "\n".join(out) + "\n"


def _memory_mb() -> float:
    """No per-run memory limit is set: the machine's memory is the limit."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**20
    except (ValueError, OSError, AttributeError):  # pragma: no cover
        return 0.0


def write_ompl_logs(store: Store, path: str | Path) -> list[Path]:
    """One OMPL log per (scene, map) experiment: `path` itself when there
    is one, else `<stem>.<scene>[.<map>]<suffix>` beside it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    experiments = scene_groups(store)
    written = []
    names = [k[0] for k in experiments]
    for key, groups in experiments.items():
        if len(experiments) == 1:
            target = path
        else:
            tag = key[0] if names.count(key[0]) == 1 else f"{key[0]}.{key[2]}"
            target = path.with_name(f"{path.stem}.{tag}{path.suffix or '.log'}")
        target.write_text(_experiment(store, key, groups))
        written.append(target)
    return written


__all__ = ["RUN_PROPERTIES", "planner_name", "write_ompl_logs"]
