"""`sarpath bench`: campaign expansion, storage and resume, executors
(local pool and Dask give the same results), the report, CSV and the OMPL log."""

from __future__ import annotations

import csv
import math
from dataclasses import fields, replace
import sqlite3
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from sarpath.bench import Store, expand, parse_grid, parse_seeds, run_campaign
from sarpath.bench.ompl_log import RUN_PROPERTIES, write_ompl_logs
from sarpath.bench.record import IterationRow, RunRecord, RunRow
from sarpath.bench.report import write_report
from sarpath.bench.stats import summarize, t_quantile_975
from sarpath.cli import app
from sarpath.planners import ParameterError
from sarpath.scenario import load_scene

from helpers import wall_scene

runner = CliRunner()
from sarpath.sim import GroundTruth

import ompl_grammar

# The deterministic part of a run: everything but timings and host facts.
DETERMINISTIC = ("run_key", "scene", "config", "seed", "success", "reason", "iterations", "distance_m",
                 "distance_ratio", "min_clearance_m", "collisions", "samples_mean", "nodes_mean", "edges_mean")


def _specs(seeds=2, planners=("prm", "gprm"), sets=()):
    return expand(["demo"], list(planners), parse_grid(list(sets)), parse_seeds(seeds), "ground_truth")


@pytest.fixture(scope="module")
def bench_db(tmp_path_factory):
    path = tmp_path_factory.mktemp("bench") / "bench.db"
    with Store(path) as store:
        run_campaign(_specs(), store)
    return path


# ---- statistics ----------------------------------------------------------------


def test_t_quantiles_and_summary():
    assert t_quantile_975(1) == 12.706 and t_quantile_975(29) == 2.045
    assert t_quantile_975(35) == t_quantile_975(30)  # conservative between table rows
    assert t_quantile_975(10_000) == 1.96
    s = summarize([1.0, 2.0, 3.0, None, float("nan")])
    assert s.n == 3 and s.mean == 2.0 and s.median == 2.0
    assert math.isclose(s.ci95, 4.303 * 1.0 / math.sqrt(3))
    assert summarize([]).show() == "-" and summarize([5.0]).show() == "5.00"


# ---- campaign ------------------------------------------------------------------


@pytest.mark.parametrize("text, seeds", [("3", [0, 1, 2]), ("5-7", [5, 6, 7]), ("4,1,4", [1, 4])])
def test_parse_seeds(text, seeds):
    assert parse_seeds(text) == seeds


@pytest.mark.parametrize("text", ["0", "7-5", "x", "-3"])
def test_parse_seeds_rejects(text):
    with pytest.raises(ParameterError, match="seeds"):
        parse_seeds(text)


def test_grid_expands_per_planner_and_labels_configs():
    specs = _specs(seeds=2, planners=("prm", "gprm"), sets=["prm.n_samples=50,100", "k_neighbours=5"])
    configs = {s.config for s in specs}
    assert configs == {"gprm[k_neighbours=5]", "prm[n_samples=50,k_neighbours=5]",
                       "prm[n_samples=100,k_neighbours=5]"}
    assert len(specs) == 3 * 2
    assert len({s.key for s in specs}) == len(specs)
    prm50 = next(s for s in specs if s.config.startswith("prm[n_samples=50"))
    assert prm50.params["n_samples"] == 50 and prm50.params["k_neighbours"] == 5


@pytest.mark.parametrize("sets, message", [
    (["prm.bogus=1"], "prm has no parameter 'bogus'"),
    (["rrt.range=1"], "not in --planners: rrt"),
    (["bogus=1"], "none of the planners"),
    (["prm.n_samples=-4"], "n_samples"),
    (["prm.n_samples="], "empty value"),
])
def test_grid_errors_name_the_parameter(sets, message):
    with pytest.raises(ParameterError, match=message):
        _specs(sets=sets)


def test_a_parameter_at_its_default_leaves_the_run_key_alone():
    (plain,) = _specs(seeds=1, planners=("prm",))
    (explicit,) = _specs(seeds=1, planners=("prm",), sets=["prm.radius=none"])
    (changed,) = _specs(seeds=1, planners=("prm",), sets=["prm.k_neighbours=7"])
    assert plain.key == explicit.key != changed.key


def test_unknown_scene_and_map_mode():
    with pytest.raises(Exception, match="unknown scene"):
        expand(["no-such-scene"], ["prm"], [], [0])
    with pytest.raises(ParameterError, match="--map"):
        expand(["demo"], ["prm"], [], [0], "lidar")


def test_a_scene_whose_octomap_file_is_missing_stops_the_bench_before_any_flight(tmp_path, monkeypatch):
    monkeypatch.setenv("SARPATH_DATA", str(tmp_path / "nowhere"))
    scene = load_scene("demo")
    site = tmp_path / "site.yaml"
    scene.replace(map={**scene.map.model_dump(), "octomap": "data:maps/gone.bt"}).dump(site)
    r = CliRunner().invoke(app, ["bench", "--scenes", str(site), "--planners", "prm", "--seeds", "1",
                                 "--out", str(tmp_path / "out")])
    assert r.exit_code == 2, r.output
    said = " ".join(r.output.split())
    assert "map.octomap: OctoMap file not found" in said and "SARPATH_DATA" in said
    assert not (tmp_path / "out" / "bench.db").exists()


def test_a_changed_scene_file_is_flown_again_and_reported_alone(tmp_path):
    scene = load_scene("demo")
    a = tmp_path / "a.yaml"
    scene.dump(a)
    first = expand([str(a)], ["gprm"], [], [0], "ground_truth")
    scene.replace(goal=[17.0, 6.0, 1.5]).dump(a)
    second = expand([str(a)], ["gprm"], [], [0], "ground_truth")
    assert first[0].key != second[0].key
    with Store(tmp_path / "b.db") as store:
        scene.dump(a)
        run_campaign(first, store)
        scene.replace(goal=[17.0, 6.0, 1.5]).dump(a)
        assert run_campaign(second, store).done == 1
        text = write_report(store, tmp_path / "r.md").read_text()
    assert "1 runs of older versions of these scene files are left out" in text
    assert f"scene version {second[0].scene_hash[:8]}" in text
    assert first[0].scene_hash[:8] not in text


# ---- store, resume -------------------------------------------------------------


def test_stored_runs_are_complete_and_consistent(bench_db):
    scene = load_scene("demo")
    truth = GroundTruth.of(scene)
    with Store(bench_db) as store:
        runs = store.runs()
        assert len(runs) == 4
        for r in runs:
            assert r.success == 1 and r.collisions == 0 and r.map_mode == "ground_truth"
            its = store.iterations(r.run_key)
            assert len(its) == r.iterations > 0
            times = [i.planning_s for i in its]
            assert math.isclose(r.plan_total_s, sum(times), rel_tol=1e-9)
            assert math.isclose(r.plan_median_s, float(np.median(times)), rel_tol=1e-9)
            assert r.plan_p95_s >= r.plan_median_s > 0
            # the stored waypoints are the flown path: its length is the distance,
            # it ends at the goal and the exact checker finds it free
            path = np.array([[its[0].px, its[0].py, its[0].pz]]
                            + [[i.wx, i.wy, i.wz] for i in its if i.planned])
            assert math.isclose(np.linalg.norm(np.diff(path, axis=0), axis=1).sum(), r.distance_m, rel_tol=1e-9)
            assert np.linalg.norm(path[-1] - scene.goal) <= scene.goal_tolerance
            assert truth.segments_free(path[:-1], path[1:]).all()
            assert math.isclose(r.distance_ratio, r.distance_m / scene.reference_length)


def test_resume_skips_stored_runs(bench_db):
    with Store(bench_db) as store:
        again = run_campaign(_specs(), store)
        assert (again.done, again.skipped) == (0, 4)
        more = run_campaign(_specs(seeds=3), store)
        assert (more.done, more.skipped) == (2, 4)
        assert len(store.runs()) == 6
        assert [s.runs_done for s in store.sessions()] == [4, 0, 2]


def test_a_run_that_raises_is_recorded_as_failed(tmp_path, monkeypatch):
    import sarpath.loop

    def broken(*args, **kwargs):
        raise RuntimeError("simulated fault")

    monkeypatch.setattr(sarpath.loop, "fly", broken)
    with Store(tmp_path / "b.db") as store:
        result = run_campaign(_specs(seeds=1, planners=("prm",)), store)
        assert (result.done, result.failed) == (1, 1)
        (run,) = store.runs()
        assert run.success == 0 and "simulated fault" in run.reason


def test_a_stored_run_reads_back_as_it_was_recorded(tmp_path):
    from sarpath.bench.execute import run_one

    flown = run_one(_specs(seeds=1, planners=("prm",))[0])
    failed = RunRecord(replace(flown.run, run_key="failed", seed=flown.run.seed + 1, success=0,
                               reason="error: RuntimeError: x", iterations=0, plan_mean_s=None, distance_m=None,
                               error_detail="Traceback ..."), [])
    assert flown.iterations and not flown.no_result
    with Store(tmp_path / "b.db") as store:
        for record in (flown, failed):
            store.add(record)
        assert store.runs() == [flown.run, failed.run]
        assert store.iterations(flown.run.run_key) == flown.iterations
        assert store.iterations("failed") == []


def test_the_tables_columns_are_the_rows_fields_in_order(tmp_path):
    with Store(tmp_path / "b.db") as store:
        for table, row in (("runs", RunRow), ("iterations", IterationRow)):
            columns = [c[1] for c in store.db.execute(f"PRAGMA table_info({table})")]
            assert columns == [f.name for f in fields(row)]
        runs_csv, its_csv = store.export_csv(tmp_path)
    assert next(csv.reader(runs_csv.open())) == [f.name for f in fields(RunRow)]
    assert next(csv.reader(its_csv.open())) == [f.name for f in fields(IterationRow)]


#: the runs' columns of the first stores (bench.store adds the others to such a store, empty)
FIRST_COLUMNS = ("run_key", "scene", "scene_hash", "planner", "config", "params", "seed", "map_mode", "success",
                 "reason", "host", "sarpath_version", "finished_at")


def test_a_store_written_before_a_column_existed_gets_it_empty(bench_db, tmp_path):
    from sarpath.bench.store import RUN_COLUMNS

    old = tmp_path / "old.db"
    with sqlite3.connect(bench_db) as db, sqlite3.connect(old) as into:
        into.execute(f"CREATE TABLE runs ({', '.join(f'{c} {RUN_COLUMNS[c]}' for c in FIRST_COLUMNS)})")
        into.executemany(f"INSERT INTO runs VALUES ({', '.join('?' * len(FIRST_COLUMNS))})",
                         db.execute(f"SELECT {', '.join(FIRST_COLUMNS)} FROM runs"))
    with Store(bench_db) as store, Store(old) as resumed:
        empty = {f.name: None for f in fields(RunRow) if f.name not in FIRST_COLUMNS}
        assert [c[1] for c in resumed.db.execute("PRAGMA table_info(runs)")] == [*FIRST_COLUMNS, *empty]
        assert resumed.runs() == [replace(r, **empty) for r in store.runs()]


def test_csv_export(bench_db, tmp_path):
    with Store(bench_db) as store:
        runs_csv, its_csv = store.export_csv(tmp_path)
        n_iterations = store.db.execute("SELECT COUNT(*) FROM iterations").fetchone()[0]
        rows = list(csv.DictReader(runs_csv.open()))
        assert len(rows) == len(store.runs())
        assert {"scene", "planner", "seed", "success", "plan_p95_s", "distance_ratio"} <= set(rows[0])
    assert sum(1 for _ in csv.reader(its_csv.open())) == n_iterations + 1


# ---- executors -----------------------------------------------------------------


def _deterministic(path):
    with Store(path) as store:
        return sorted(tuple(getattr(r, k) for k in DETERMINISTIC) for r in store.runs())


def test_local_pool_matches_a_single_process(tmp_path, bench_db):
    with Store(tmp_path / "pool.db") as store:
        run_campaign(_specs(), store, "local", jobs=2)
    expected = [row for row in _deterministic(bench_db) if row[3] in (0, 1)]
    assert _deterministic(tmp_path / "pool.db") == expected


def test_dask_cluster_matches_the_local_pool(tmp_path, bench_db):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        address = cluster.scheduler_address.replace("tcp://", "dask://")
        with Store(tmp_path / "dask.db") as store:
            result = run_campaign(_specs(), store, address, jobs=2)
            assert result.done == 4
            assert {r.host for r in store.runs()}  # gathered into the same database
    expected = [row for row in _deterministic(bench_db) if row[3] in (0, 1)]
    assert _deterministic(tmp_path / "dask.db") == expected


def test_bad_executor_is_a_clear_error(tmp_path):
    with Store(tmp_path / "x.db") as store, pytest.raises(ValueError, match="dask://HOST:PORT"):
        run_campaign(_specs(seeds=1), store, "slurm")


# ---- report and OMPL log -------------------------------------------------------


def test_report_from_the_database_alone(bench_db, tmp_path):
    out = write_report(Store(bench_db), tmp_path / "report.md")
    text = out.read_text()
    assert "## demo (ground_truth map" in text
    assert "| Success | 3/3 (100 %) | 3/3 (100 %) |" in text
    assert "Collisions (exact check) | 0 | 0 |" in text
    for fig in ("demo_ground-truth_paths.png", "demo_ground-truth_planning_time.png",
                "demo_ground-truth_boxplots.png"):
        assert (tmp_path / "figures" / fig).stat().st_size > 10_000
        assert f"(figures/{fig})" in text
    # same database, same report
    assert write_report(Store(bench_db), tmp_path / "again.md").read_text() == text


def test_report_puts_the_thesis_values_beside_ours(tmp_path):
    # the thesis' scene names with a stored fake run each: only the table matters here
    from sarpath.bench.execute import flight_record
    from sarpath.loop import fly

    specs = expand(["window"], ["gprm"], [], [0], "ground_truth")
    result = fly("window", "gprm", seed=0, map_mode="ground_truth")
    with Store(tmp_path / "w.db") as store:
        store.add_scene(specs[0].scene_hash, load_scene("window"), "window")
        store.add(flight_record(specs[0], result, GroundTruth.of(load_scene("window")), 1.0))
        text = write_report(store, tmp_path / "r.md").read_text()
    header = next(line for line in text.splitlines() if line.startswith("| | "))
    assert header == "| | **gprm** | **gprm (thesis)** |"
    assert "| Mean planning time per iteration (ms) |" in text and "| 84.6 |" in text
    assert "| 51.74 |" in text  # distance flown in the thesis' Window run
    assert "6x8" in text


def test_ompl_log_follows_the_documented_grammar(bench_db, tmp_path):
    (path,) = write_ompl_logs(Store(bench_db), tmp_path / "bench.log")
    log = ompl_grammar.parse(path.read_text())
    assert log.library == "sarpath" and log.experiment == "demo"
    assert [p.name for p in log.planners] == ["sarpath_prm", "sarpath_gprm"]
    with Store(bench_db) as store:
        runs = {(r.planner, r.seed): r for r in store.runs()}
    names = [n for n, _ in RUN_PROPERTIES]
    for planner in log.planners:
        assert planner.properties[:3] == [("time", "REAL"), ("solved", "BOOLEAN"), ("solution length", "REAL")]
        assert ("graph states", "INTEGER") in planner.properties
        assert len(planner.runs) == 3 == log.runs_per_planner
        for values in planner.runs:
            seed = int(values[names.index("seed INTEGER")])
            stored = runs[(planner.name.removeprefix("sarpath_"), seed)]
            assert values[0] == pytest.approx(stored.plan_total_s)
            assert values[1] == stored.success
            assert values[2] == pytest.approx(stored.distance_m)
        assert planner.common["k_neighbours"].isdigit()


def test_ompl_statistics_script_reads_our_log(bench_db, tmp_path):
    pytest.importorskip("ompl")
    (path,) = write_ompl_logs(Store(bench_db), tmp_path / "bench.log")
    db = tmp_path / "ompl.db"
    subprocess.run([sys.executable, "-m", "ompl.ompl_benchmark_statistics", str(path), "-d", str(db)],
                   check=True, capture_output=True)
    con = sqlite3.connect(db)
    assert [n for (n,) in con.execute("SELECT name FROM plannerConfigs ORDER BY id")] == ["sarpath_prm", "sarpath_gprm"]
    assert con.execute("SELECT COUNT(*), SUM(solved) FROM runs").fetchone() == (6, 6)
    assert con.execute("SELECT name FROM experiments").fetchone() == ("demo",)


def test_one_log_per_scene(tmp_path):
    with Store(tmp_path / "two.db") as store:
        run_campaign(expand(["demo", "cluttered"], ["gprm"], [], [0], "ground_truth"), store)
        paths = write_ompl_logs(store, tmp_path / "b.log")
    assert sorted(p.name for p in paths) == ["b.cluttered.log", "b.demo.log"]
    for p in paths:
        ompl_grammar.parse(p.read_text())


# ---- command line --------------------------------------------------------------


def test_cli_bench_report_and_errors(tmp_path):
    runner = CliRunner()
    args = ["bench", "--scenes", "demo", "--planners", "prm", "--seeds", "2", "--map", "ground_truth",
            "--out", str(tmp_path), "--ompl-log", str(tmp_path / "b.log")]
    first = runner.invoke(app, args)
    assert first.exit_code == 0, first.output
    assert "2 runs: 0 already stored, 2 to fly" in first.output
    for name in ("bench.db", "runs.csv", "iterations.csv", "report.md", "b.log"):
        assert (tmp_path / name).is_file()
    again = runner.invoke(app, args)
    assert "2 runs: 2 already stored, 0 to fly" in again.output
    (tmp_path / "report.md").unlink()
    assert runner.invoke(app, ["report", str(tmp_path)]).exit_code == 0
    assert (tmp_path / "report.md").is_file()

    bad = runner.invoke(app, ["bench", "--scenes", "demo", "--seeds", "many", "--out", str(tmp_path)])
    assert bad.exit_code == 2 and "--seeds expects" in bad.output
    bad = runner.invoke(app, ["bench", "--scenes", "demo", "--planners", "prm", "--set", "prm.k_neighbours=0",
                              "--out", str(tmp_path)])
    assert bad.exit_code == 2 and "k_neighbours" in bad.output
    # A planner's own overrides: the comma inside the brackets does not split the list.
    bad = runner.invoke(app, ["bench", "--scenes", "demo", "--planners", "gprm,prm[k_neighbours=5,radius=-1]",
                              "--out", str(tmp_path)])
    assert bad.exit_code == 2 and "prm.radius" in bad.output and "expected planner" not in bad.output
    bad = runner.invoke(app, ["bench", "--scenes", "demo", "--jobs", "0", "--out", str(tmp_path)])
    assert bad.exit_code == 2 and "--jobs must be at least 1" in bad.output
    missing = runner.invoke(app, ["report", str(tmp_path / "nowhere")])
    assert missing.exit_code == 2 and "no benchmark database" in missing.output


def test_report_of_sensor_runs_without_a_mapping_range(tmp_path):
    """`mapping.max_range: null` (the default) maps the sensor's whole range."""
    scene = wall_scene(vehicle={"speed": 4.0}).dump(tmp_path / "wall.yaml")
    assert load_scene(scene).mapping.max_range is None
    r = CliRunner().invoke(app, ["bench", "--scenes", str(scene), "--planners", "prm", "--seeds", "1", "--map",
                                 "sensor", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    text = (tmp_path / "report.md").read_text()
    assert "beams mapped up to 30 m" in text


# ---- provenance ------------------------------------------------------------------


def test_every_run_stores_the_commit_that_flew_it(bench_db):
    from sarpath.bench.provenance import code_version

    def git(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(["git", *args], capture_output=True, text=True, cwd=Path(__file__).parent)

    commit, dirty = code_version()
    # the commit is HEAD's last one that touched the code: it changed a file
    # under python/, crates/, ... and none has changed between it and HEAD
    assert len(commit) == 40 and git("merge-base", "--is-ancestor", commit, "HEAD").returncode == 0
    paths = ["crates", "python", "scenarios", "Cargo.toml", "Cargo.lock", "pyproject.toml"]
    assert git("show", "--format=", "--name-only", commit, "--", *[f":/{p}" for p in paths]).stdout.strip()
    assert git("diff", "--quiet", commit, "HEAD", "--", *[f":/{p}" for p in paths]).returncode == 0
    assert dirty == (git("diff", "--quiet", "HEAD", "--", *[f":/{p}" for p in paths]).returncode != 0)
    with Store(bench_db) as store:
        assert {(r.code_commit, r.code_dirty) for r in store.runs()} == {(commit, int(dirty))}


def test_a_report_names_its_commit_and_refuses_a_store_of_several_unless_told(bench_db, tmp_path):
    import shutil

    db = tmp_path / "bench.db"
    shutil.copy(bench_db, db)
    r = runner.invoke(app, ["report", str(db), "--out", str(tmp_path / "one.md")])
    assert r.exit_code == 0, r.output
    commit = Store(db).runs()[0].code_commit
    assert f"Every run flown at commit {commit[:12]}" in (tmp_path / "one.md").read_text()
    with Store(db) as store:
        store.db.execute("UPDATE runs SET code_commit = 'f00dfeed' || substr(code_commit, 9), code_dirty = 1 WHERE seed = 0")
        store.db.commit()
    r = runner.invoke(app, ["report", str(db), "--out", str(tmp_path / "mixed.md")])
    text = " ".join(r.output.split())
    assert r.exit_code == 2 and "no report: the store holds runs of 2 code versions" in text
    assert "2 at commit f00dfeed" in text and "--allow-mixed" in text and not (tmp_path / "mixed.md").exists()
    r = runner.invoke(app, ["report", str(db), "--out", str(tmp_path / "mixed.md"), "--allow-mixed"])
    assert r.exit_code == 0, r.output
    stamp = (tmp_path / "mixed.md").read_text().splitlines()[2]
    assert stamp.startswith("**Mixed code versions (`--allow-mixed`)**: ") and "2 at commit f00dfeed" in stamp


def test_a_campaign_resumed_at_another_commit_says_so_before_flying(bench_db, tmp_path):
    import shutil

    shutil.copy(bench_db, tmp_path / "bench.db")
    with Store(tmp_path / "bench.db") as store:
        store.db.execute("UPDATE runs SET code_commit = 'f00dfeed' || substr(code_commit, 9), code_dirty = 0")
        store.db.commit()
        stored = len(store.runs())
    r = runner.invoke(app, ["bench", "--scenes", "demo", "--planners", "prm", "--seeds", "9-9", "--map", "ground_truth",
                            "--out", str(tmp_path)])
    text = " ".join(r.output.split())
    assert "warning: runs stored here were flown at commit f00dfeed" in text
    assert text.index("warning:") < text.index("flew ")
    assert r.exit_code == 2 and "no report: the store holds runs of 2 code versions" in text
    assert len(Store(tmp_path / "bench.db").runs()) == stored + 1


def test_a_checkout_is_dirty_only_where_a_change_can_change_a_flight(tmp_path):
    from sarpath.bench.provenance import version_of

    def git(*args):
        subprocess.run(["git", "-C", str(tmp_path), *args], check=True, capture_output=True)

    git("init", "-q")
    for f in ("python/sarpath/loop.py", "docs/benchmark.md"):
        (tmp_path / f).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / f).write_text("a\n")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "one")
    code, dirty = version_of(tmp_path / "python")
    assert dirty is False
    (tmp_path / "docs" / "benchmark.md").write_text("a report a campaign rewrote\n")
    assert version_of(tmp_path / "python") == (code, False)
    # a commit of the report leaves the code, and the store, one version
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qam", "report")
    assert version_of(tmp_path / "python") == (code, False)
    (tmp_path / "python" / "sarpath" / "loop.py").write_text("b\n")
    assert version_of(tmp_path / "python")[1] is True
