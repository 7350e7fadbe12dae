"""The flight recorder (`fly(record=True)`) and the Rerun replay made from
it: recording changes nothing of the flight, the record holds what the
flight sensed, planned and changed, and the `.rrd` read back with Rerun's
own reader holds it too."""

from __future__ import annotations

import os
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sarpath.loop import fly
from sarpath.recorder import FlightRecord
from sarpath.replay import TIMELINE, write_rrd
from sarpath.scenario import load_scene

# Rerun's tools ask no one anything in tests
os.environ.setdefault("RERUN_ANALYTICS", "0")


@pytest.fixture(scope="module")
def blind_prm():
    """PRM (whose roadmap the core hands over) flying the window scene blind."""
    scene = load_scene("window")
    return scene, fly(scene, planner="prm", map_mode="sensor", seed=0, record=True)


def _comparable(result) -> dict:
    d = result.to_dict()
    for timing in ("total_time_s", "planning_times_s", "mean_planning_time_s", "total_planning_time_s",
                   "sensing_time_s", "mapping_time_s", "clustering_time_s"):
        d.pop(timing)
    for it in d["log"]:
        for timing in ("planning_time_s", "sensing_s", "mapping_s", "clustering_s", "stats", "details"):
            it.pop(timing)
    return d


def test_recording_changes_nothing_of_the_flight(blind_prm):
    scene, recorded = blind_prm
    plain = fly(scene, planner="prm", map_mode="sensor", seed=0)
    assert plain.record is None
    assert _comparable(plain) == _comparable(recorded)


def test_the_map_changes_replay_to_the_map_built_in_flight(blind_prm):
    _, result = blind_prm
    record = result.record
    assert record.changes and all(a.t <= b.t for a, b in zip(record.changes, record.changes[1:]))
    replayed = set(map(tuple, record.occupied_at(np.inf).tolist()))
    built = set(map(tuple, result.mapper.grid.occupied_lattice().tolist()))
    assert built and built <= replayed
    # the map's occupied cells outside the flight volume are the rest
    lo = np.floor(np.asarray(load_scene("window").bounds.min) / record.resolution)
    hi = np.ceil(np.asarray(load_scene("window").bounds.max) / record.resolution)
    inside = {c for c in replayed if all(lo[a] <= c[a] < hi[a] for a in range(3))}
    assert inside == built
    # halfway through, the map held fewer cells than at the end
    assert len(record.occupied_at(result.sim_time_s / 2)) < len(replayed)


def test_every_scan_is_kept_at_its_time_and_place(blind_prm):
    _, result = blind_prm
    record = result.record
    assert len(record.scans) == result.scans
    t = np.array([s.t for s in record.scans])
    assert t[0] >= 0 and np.all(np.diff(t) >= -1e-12) and t[-1] <= result.sim_time_s + 1e-9
    poses = record.poses
    where = np.column_stack([np.interp(t, poses["t"], poses["position"][:, a]) for a in range(3)])
    origins = np.array([s.origin for s in record.scans])
    # the origin is the estimated pose: the true one plus the scene's pose noise
    assert np.percentile(np.linalg.norm(origins - where, axis=1), 95) < 0.1
    assert all(s.hits.dtype == np.float32 and s.hits.shape[1] == 3 for s in record.scans)


def test_each_iteration_keeps_its_plan_roadmap_and_outcome(blind_prm):
    _, result = blind_prm
    steps = result.record.steps
    assert len(steps) == len(result.log)
    for step, it in zip(steps, result.log):
        assert step.kind == ("recovery" if it.recovered else "planned" if it.planned else "failed")
        assert np.allclose(step.position, it.position)
        if step.kind == "planned":
            assert np.allclose(step.path[0], step.position)
            assert np.allclose(step.waypoint, it.waypoint)
            if not (it.guarded or it.stopped_short):
                assert np.allclose(step.path[1], step.waypoint)
            nodes, edges = step.roadmap
            # PRM's roadmap: start and goal first, then the samples it kept
            assert np.allclose(nodes[0], step.position) and len(nodes) == it.stats.nodes
            assert len(edges) == it.stats.edges_kept and edges.min() >= 0 and edges.max() < len(nodes)
        if step.kind == "failed":
            assert step.path is None and step.reason == it.reason
    assert [s.t for s in steps] == sorted(s.t for s in steps)


def test_a_planner_without_a_roadmap_is_recorded_without_one():
    result = fly("window", planner="astar", map_mode="ground_truth", seed=0, record=True)
    assert result.success and result.record.steps
    assert all(s.roadmap is None for s in result.record.steps)
    assert not result.record.scans and not result.record.changes  # the true map: nothing sensed
    assert result.record.map_bt is None


def test_a_record_saves_and_loads_as_it_was(blind_prm, tmp_path):
    record = blind_prm[1].record
    again = FlightRecord.load(record.save(tmp_path / "flight.npz"))
    assert again.resolution == record.resolution
    assert all(np.array_equal(again.poses[k], record.poses[k]) for k in record.poses)
    assert len(again.scans) == len(record.scans)
    assert all(np.array_equal(a.hits, b.hits) and a.t == b.t for a, b in zip(again.scans, record.scans))
    assert np.array_equal(again.occupied_at(np.inf), record.occupied_at(np.inf))
    for a, b in zip(again.steps, record.steps):
        assert (a.kind, a.reason, a.t) == (b.kind, b.reason, b.t)
        assert (a.path is None) == (b.path is None) and (a.path is None or np.array_equal(a.path, b.path))
        assert (a.roadmap is None) == (b.roadmap is None)
    # the map as the flight left it, OctoMap's own file
    assert again.map_bt == record.map_bt == blind_prm[1].mapper.to_bt()
    assert record.map_bt.startswith(b"# Octomap OcTree binary file")


def _read_rrd(path: Path) -> tuple[dict[str, int], dict[str, list[float]]]:
    """Rows per entity, and each entity's simulated times (s), as Rerun's
    own reader finds them."""
    from rerun.chunk import RrdReader

    rows: dict[str, int] = defaultdict(int)
    times: dict[str, list[float]] = defaultdict(list)
    for chunk in RrdReader(path).store().stream():
        rows[chunk.entity_path] += chunk.num_rows
        if not chunk.is_static and TIMELINE in chunk.timeline_names:
            column = chunk.to_record_batch().column(TIMELINE).cast("int64")
            times[chunk.entity_path] += (column.to_numpy() / 1e9).tolist()
    return rows, times


def test_the_replay_holds_the_flight_as_rerun_reads_it(blind_prm, tmp_path):
    scene, result = blind_prm
    path = write_rrd(result, scene, tmp_path / "flight.rrd")
    verify = subprocess.run([str(Path(sys.executable).parent / "rerun"), "rrd", "verify", str(path)],
                            capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr
    rows, times = _read_rrd(path)
    record = result.record
    assert rows["/world/scene/boxes"] == 1 and rows["/world/scene/goal"] == 1
    assert rows["/world/scan"] == len(record.scans) + 1  # its look, then each scan
    assert rows["/world/vehicle"] == len(record.poses["t"]) + 1  # its look, then each pose
    assert np.isclose(max(times["/world/vehicle"]), result.sim_time_s, atol=1e-6)
    assert np.allclose(sorted(times["/world/scan"]), [s.t for s in record.scans], atol=1e-6)
    with_roadmap = sum(s.roadmap is not None for s in record.steps)
    assert rows["/world/plan"] == len(record.steps) and rows["/world/roadmap/edges"] == with_roadmap
    assert any(e.startswith("/world/map/") for e in rows)
    assert rows["/events"] >= 1 + sum(s.kind != "planned" for s in record.steps)


def test_a_flight_without_a_record_is_refused_plainly(tmp_path):
    scene = load_scene("window")
    result = fly(scene, planner="astar", map_mode="ground_truth", seed=0)
    with pytest.raises(ValueError, match="record=True"):
        write_rrd(result, scene, tmp_path / "x.rrd")


@given(st.lists(st.tuples(*[st.integers(-(1 << 19), (1 << 19) - 1)] * 3), min_size=1, max_size=50))
def test_packed_cells_unpack_to_themselves_and_name_their_brick(cells):
    from sarpath.recorder import BRICK_BITS, pack_cells, unpack_cells

    c = np.array(cells, dtype=np.int64)
    keys = pack_cells(c)
    assert np.array_equal(unpack_cells(keys), c)
    assert np.array_equal(keys >> (3 * BRICK_BITS), pack_cells((c >> BRICK_BITS) << BRICK_BITS) >> (3 * BRICK_BITS))


def test_the_map_periods_replay_to_the_same_map(blind_prm):
    from sarpath.recorder import unpack_cells

    record = blind_prm[1].record
    held: set = set()
    periods = list(record.map_periods(1.0))
    assert [p.index for p in periods] == sorted({p.index for p in periods})
    for period in periods:
        cells = map(tuple, unpack_cells(period.keys).tolist())
        for cell, occupied in zip(cells, period.occupied.tolist()):
            (held.add if occupied else held.discard)(cell)
    assert held == set(map(tuple, record.occupied_at(np.inf).tolist()))
