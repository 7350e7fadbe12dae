"""The planner seam keeps the thesis planners' flights exactly as they were
before it: trajectories and roadmap statistics equal to the stored ones
(`tests/data/make_thesis_flights.py` wrote them)."""

import json
from pathlib import Path

import numpy as np
import pytest

import sarpath
from sarpath.loop import LoopLimits

STORED = json.loads((Path(__file__).parent / "data" / "thesis_flights.json").read_text())


@pytest.mark.parametrize("run", [r for r in STORED if r["map_mode"] == "ground_truth"],
                         ids=lambda r: f"{r['scene']}-{r['planner']}-{r['seed']}")
def test_thesis_flights_are_bit_identical(run):
    r = sarpath.fly(run["scene"], planner=run["planner"], seed=run["seed"], map_mode=run["map_mode"],
                    limits=LoopLimits(max_iterations=60))
    assert r.success == run["success"] and r.iterations == run["iterations"]
    assert np.array_equal(r.trajectory, np.asarray(run["trajectory"]))
    got = [[it.stats.samples_kept, it.stats.nodes, it.stats.edges_tried, it.stats.edges_kept] for it in r.log]
    assert got == run["stats"]
