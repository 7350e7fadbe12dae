"""The thesis comparison's two set-ups on the thesis' loop (`faithful`,
`thesis loop`: docs/thesis-comparison.md) flown again with one change,
`stop_short` (stop where the map shows the rest of the segment to `P(2)`
blocked, and replan there): the same scenes, planners and seeds as `make
bench-thesis`. Prints each set-up, scene and planner's goals reached and
flights that collided; the store is kept in ``--out``.

    .venv/bin/python benchmarks/thesis_stop_short.py [--out DIR] [--jobs N]

The figures are quoted in docs/loop.md ("What the thesis' loop lacks").
"""

import argparse
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

from sarpath.bench import Store, expand, parse_grid, run_campaign
from sarpath.bench.thesis_comparison import MAIN_SEEDS, PLANNERS, SCENES, SETUPS


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, default=Path("/tmp/sarpath-thesis-stop-short"))
    ap.add_argument("--jobs", type=int, default=1)
    a = ap.parse_args()
    specs = []
    for label, items, profile, sensor in SETUPS:
        if profile != "thesis":
            continue
        specs += [replace(s, loop={**s.loop, "stop_short": True})
                  for s in expand(list(SCENES), list(PLANNERS), parse_grid(items), list(range(MAIN_SEEDS)), "sensor",
                                  profile, sensor=sensor)]
    a.out.mkdir(parents=True, exist_ok=True)
    with Store(a.out / "bench.db") as store:
        run_campaign(specs, store, jobs=a.jobs)
        by = defaultdict(list)
        for r in store.runs():
            setup = "faithful" if r.params_dict().get("obstacles") == "clusters" else "thesis loop"
            by[(setup, r.scene, r.planner)].append(r)
    print("| set-up | scene | planner | reached | collided |\n|---|---|---|---:|---:|")
    for (setup, scene, planner), rs in sorted(by.items()):
        print(f"| {setup} | {scene} | {planner} | {sum(r.success for r in rs)}/{len(rs)} | "
              f"{sum(bool(r.collisions) for r in rs)} |")


if __name__ == "__main__":
    main()
