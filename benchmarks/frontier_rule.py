"""The frontier rule (`loop.frontier`) from a bench store flown with
`sarpath bench ... --unknown occupied --frontier straight,round`: per rule,
goals reached, collisions and planning; over the scenes both rules reached,
the median of each scene's distance ratio round / straight (seeds'
geometric mean) with its bootstrap interval, and per kind.

    .venv/bin/python benchmarks/frontier_rule.py OUT/bench.db
"""

from __future__ import annotations

import argparse
import json
import sqlite3
from pathlib import Path

import numpy as np

from sarpath.bench.significance import median_ci


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("store", type=Path, help="the campaign's bench.db")
    summarise(stored(ap.parse_args().store))


def stored(db: Path) -> list[dict]:
    """The store's runs, each with its frontier rule."""
    with sqlite3.connect(db) as c:
        got = c.execute("select scene, loop, seed, success, collisions, distance_m, plan_median_s, code_commit, "
                        "code_dirty from runs").fetchall()
    print("flown at", ", ".join(sorted({f"{r[7][:7]}{' (dirty)' if r[8] else ''}" for r in got})))
    return [{"scene": r[0], "rule": json.loads(r[1]).get("frontier", "straight"), "seed": r[2], "success": bool(r[3]),
             "collided": r[4] > 0, "distance": r[5], "plan_median": 1e3 * r[6]} for r in got]


def summarise(rows: list[dict]) -> None:
    print()
    for rule in dict.fromkeys(r["rule"] for r in rows):
        mine = [r for r in rows if r["rule"] == rule]
        print(f"{rule:8s}: {sum(r['success'] for r in mine)} of {len(mine)} reached, "
              f"{sum(r['collided'] for r in mine)} collided, "
              f"planning median of medians {np.median([r['plan_median'] for r in mine]):.1f} ms")
    ratios: dict[str, float] = {}
    flown: dict[str, tuple[float, float]] = {}
    for scene in dict.fromkeys(r["scene"] for r in rows):
        pairs = [(a, b) for a in rows for b in rows if a["scene"] == b["scene"] == scene and a["seed"] == b["seed"]
                 and a["rule"] == "straight" and b["rule"] == "round" and a["success"] and b["success"]]
        if pairs:
            ratios[scene] = float(np.exp(np.mean([np.log(b["distance"] / a["distance"]) for a, b in pairs])))
            flown[scene] = (sum(a["distance"] for a, _ in pairs), sum(b["distance"] for _, b in pairs))
    if not ratios:
        return
    mid, lo, hi = median_ci(np.asarray(list(ratios.values())))
    print(f"distance round / straight over {len(ratios)} scenes both reached: median {mid:.3f} [{lo:.3f}, {hi:.3f}], "
          f"shorter on {sum(r < 1 for r in ratios.values())}, longer on {sum(r > 1 for r in ratios.values())}")
    print("\n| kind | scenes | distance flown, straight (m, sum) | round | median of the scenes' ratios | shorter |")
    print("|---|---:|---:|---:|---:|---:|")
    for kind in dict.fromkeys(s.split("-")[0] for s in ratios):
        mine = [s for s in ratios if s.split("-")[0] == kind]
        r = np.array([ratios[s] for s in mine])
        print(f"| {kind} | {len(mine)} | {sum(flown[s][0] for s in mine):,.0f} | {sum(flown[s][1] for s in mine):,.0f} "
              f"| {np.median(r):.3f} | {(r < 1).sum()} of {len(mine)} |")


if __name__ == "__main__":
    main()
