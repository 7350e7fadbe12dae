"""Success rates of planning on clusters (issue 6): flies scenes in sensor
mode with each planner over seeds, one JSON line per flight.

    .venv/bin/python benchmarks/sweep_clusters.py --scenes window maze rescue \
        --planners prm gprm pprm --seeds 0-9 --set obstacles=clusters --jobs 2 --out out/sweep.jsonl

Prints a success table (scene x planner) at the end; ``--summary FILE``
prints the table of an existing file without flying.
"""

from __future__ import annotations

import argparse
import json
import os
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

os.environ.setdefault("RAYON_NUM_THREADS", "1")


def _seeds(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out.extend(range(int(lo), int(hi or lo) + 1))
    return out


def _value(v: str):
    for cast in (int, float):
        try:
            return cast(v)
        except ValueError:
            pass
    return {"true": True, "false": False}.get(v.lower(), v)


def _fly(job: tuple[str, str, int, dict]) -> dict:
    from sarpath import fly

    scene, planner, seed, params = job
    r = fly(scene, planner, params=dict(params), seed=seed, map_mode="sensor")
    clustering = [i.clustering_s for i in r.log]
    return {
        "scene": scene, "planner": planner, "seed": seed, "params": params,
        "success": r.success, "reason": r.reason, "iterations": r.iterations,
        "distance_m": round(r.distance_m, 3), "total_time_s": round(r.total_time_s, 2),
        "mean_planning_s": r.mean_planning_time_s,
        "mean_clustering_s": sum(clustering) / len(clustering) if clustering else 0.0,
        "max_clustering_s": max(clustering, default=0.0),
    }


def summary(rows: list[dict]) -> str:
    table: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in rows:
        table[(r["scene"], r["planner"])].append(r)
    lines = [f"{'scene':<8} {'planner':<6} {'ok':>6}  {'mean clustering ms':>18}  failures"]
    for (scene, planner), rs in sorted(table.items()):
        ok = sum(r["success"] for r in rs)
        clust = 1e3 * sum(r["mean_clustering_s"] for r in rs) / len(rs)
        fails = "; ".join(f"s{r['seed']}: {r['reason'][:60]}" for r in sorted(rs, key=lambda r: r["seed"])
                          if not r["success"])
        lines.append(f"{scene:<8} {planner:<6} {ok:>2}/{len(rs):<3}  {clust:18.2f}  {fails}")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", nargs="+", default=["window"])
    ap.add_argument("--planners", nargs="+", default=["prm", "gprm", "pprm"])
    ap.add_argument("--seeds", default="0-9", help="e.g. 0-9 or 0,3,5")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="planner parameter, e.g. obstacles=clusters")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--summary", type=Path, help="only print the table of this file")
    a = ap.parse_args()
    if a.summary:
        print(summary([json.loads(line) for line in a.summary.read_text().splitlines() if line.strip()]))
        return
    params = {}
    for kv in a.set:
        k, sep, v = kv.partition("=")
        if not sep:
            ap.error(f"--set needs KEY=VALUE, got {kv!r}")
        params[k] = _value(v)
    jobs = [(s, p, seed, params) for s in a.scenes for p in a.planners for seed in _seeds(a.seeds)]
    rows = []
    out = a.out.open("a") if a.out else None
    with ProcessPoolExecutor(max_workers=a.jobs) as pool:
        for row in pool.map(_fly, jobs):
            rows.append(row)
            line = json.dumps(row)
            print(line, flush=True)
            if out:
                out.write(line + "\n")
                out.flush()
    print(summary(rows))


if __name__ == "__main__":
    main()
