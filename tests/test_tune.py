"""`sarpath tune`: the space from the declared parameters, the space file,
the score, a study killed and resumed, a study on Dask workers, presets."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import optuna
import pytest
import yaml
from typer.testing import CliRunner

from sarpath.bench.record import RunRow
from sarpath.cli import app
from sarpath.planners import ParameterError, planner_class
from sarpath.tune.evaluate import Comparison, SceneResult
from sarpath.tune.preset import PresetError, check_target, read_preset, write_preset
from sarpath.tune.score import judge
from sarpath.tune.space import declared_space
from sarpath.tune.spacefile import SpaceError, read_space

runner = CliRunner()
#: a small space over PRM, whose flights of the demo scene on the true map take milliseconds
SPACE = {"n_samples": {"low": 20, "high": 150}, "k_neighbours": {"low": 4, "high": 15}}


def _space(tmp_path: Path, entries=None) -> Path:
    path = tmp_path / "space.yaml"
    path.write_text(yaml.safe_dump(SPACE if entries is None else entries))
    return path


def _tune(tmp_path: Path, out: str, *extra: str, trials: int = 3):
    args = ["tune", "--scenes", "demo", "--planner", "prm", "--map", "ground_truth", "--seeds-per-trial", "2",
            "--trials", str(trials), "--space", str(_space(tmp_path)), "--out", str(tmp_path / out), *extra]
    return runner.invoke(app, args)


def _study(folder: Path) -> optuna.Study:
    storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(folder / "study.journal")))
    (summary,) = optuna.get_all_study_summaries(storage)
    return optuna.load_study(study_name=summary.study_name, storage=storage)


def test_the_space_comes_from_the_declared_parameters():
    gprm = declared_space(planner_class("gprm"))
    assert "radius" not in gprm and "obstacles" not in gprm  # no finite range; a map option of every planner
    assert gprm["k_neighbours"].kind == "int" and (gprm["k_neighbours"].low, gprm["k_neighbours"].high) == (1, 1000)
    assert gprm["k_neighbours"].log  # three orders of magnitude
    cell = gprm["cell_size"]  # declared (0, 1000]: the open 0 becomes 1000 / 10^4
    assert cell.kind == "float" and cell.log and cell.low == pytest.approx(0.1) and cell.high == 1000
    assert gprm["clip_to_area"].choices == (False, True)
    assert {"12x24", "6x12", "24x48", "6x48"} <= set(gprm["grid_cells"].choices)
    pprm = declared_space(planner_class("pprm"))
    assert pprm["accept_probability"].kind == "float" and not pprm["accept_probability"].log
    assert (pprm["accept_probability"].low, pprm["accept_probability"].high) == (0, 1)
    assert pprm["particles"].choices == ("waypoints", "count")
    assert not declared_space(planner_class("gprm_route"))["corridor"].log  # 0..10: no log of 0


def test_a_space_file_narrows_the_space(tmp_path):
    cls = planner_class("gprm")
    space = read_space(_space(tmp_path, {"k_neighbours": {"low": 5, "high": 30},
                                         "cell_size": {"low": 0.5, "high": 2.0, "log": True},
                                         "grid_cells": {"choices": ["6x12", [12, 24]]},
                                         "radius": {"low": 1.0, "high": 4.0}, "clip_to_area": True}), cls)
    assert (space["k_neighbours"].low, space["k_neighbours"].high, space["k_neighbours"].log) == (5, 30, False)
    assert space["cell_size"].log and space["grid_cells"].choices == ("6x12", "12x24")
    assert space["radius"].kind == "float"  # open above, so only a file gives it a range
    assert space["clip_to_area"].kind == "fixed" and space["samples_per_cell"].kind == "int"  # the rest as declared


@pytest.mark.parametrize("entries, message", [
    ({"k_neighbors": {"low": 1, "high": 3}}, "gprm has no parameter 'k_neighbors'"),
    ({"k_neighbours": {"low": 30, "high": 5}}, "gprm.k_neighbours: empty range"),
    ({"k_neighbours": {"low": 0, "high": 5}}, "gprm.k_neighbours: range [0, 5] is outside the declared [1, 1000]"),
    ({"cell_size": {"low": 0.0, "high": 2.0}}, "outside the declared (0, 1000]"),
    ({"k_neighbours": {"low": 2.5, "high": 5}}, "must be whole numbers"),
    ({"grid_cells": {"choices": ["6x12", "0x3"]}}, "choice '0x3' is not a value it takes"),
    ({"grid_cells": {"low": 1, "high": 3}}, "a range needs a number parameter"),
    ({"clip_to_area": "sometimes"}, "'sometimes' is not a value it takes"),
])
def test_a_bad_space_file_is_one_line_naming_the_parameter(tmp_path, entries, message):
    with pytest.raises(SpaceError, match=None) as e:
        read_space(_space(tmp_path, entries), planner_class("gprm"))
    assert message in str(e.value) and "\n" not in str(e.value)


def test_bad_input_exits_2_and_writes_no_preset(tmp_path):
    preset = tmp_path / "p.yaml"
    space = _space(tmp_path, {"n_samples": {"low": 50, "high": 10}})
    r = runner.invoke(app, ["tune", "--scenes", "demo", "--planner", "prm", "--space", str(space),
                            "--out", str(tmp_path / "o"), "--write-preset", str(preset)])
    assert r.exit_code == 2 and "prm.n_samples: empty range" in r.output and not preset.exists()
    r = _tune(tmp_path, "s", "--storage", f"sqlite:///{tmp_path}/no/such/folder/study.db",
              "--write-preset", str(preset))
    text = " ".join(r.output.split())
    assert r.exit_code == 2 and text.count("error:") == 1 and "cannot open the study storage" in text
    assert "unable to open database file" in text and not preset.exists()


def _row(success: int, ratio: float | None, plan: float) -> RunRow:
    return RunRow(run_key="k", scene="s", scene_hash="h", planner="prm", config="prm", params="{}", seed=0,
                  map_mode="ground_truth", success=success, reason="", host="", sarpath_version="",
                  finished_at="", distance_ratio=ratio, distance_m=10.0, plan_mean_s=plan)


def test_the_score_is_success_then_distance_then_time():
    better_success = judge([_row(1, 3.0, 9.0), _row(1, 3.0, 9.0)]).score
    worse = judge([_row(1, 1.0, 0.0), _row(0, None, 0.0)]).score
    assert better_success < worse  # one more success outweighs any distance and time
    assert judge([_row(1, 1.1, 9.0)]).score < judge([_row(1, 1.2, 0.0)]).score
    assert judge([_row(1, 1.1, 0.001)]).score < judge([_row(1, 1.1, 0.002)]).score


def test_a_study_flies_the_planners_defaults_first(tmp_path):
    r = _tune(tmp_path, "first", trials=2)
    assert r.exit_code == 0, r.output
    defaults = planner_class("prm")()
    first = _study(tmp_path / "first").trials[0]
    assert first.params == {"n_samples": defaults.n_samples, "k_neighbours": defaults.k_neighbours}
    # so the best is never worse on the tuning flights than the defaults
    assert _study(tmp_path / "first").best_value <= first.value


def test_a_killed_study_resumes_reusing_stored_flights(tmp_path):
    out = tmp_path / "k"
    code = "import sys; from sarpath.cli import app; sys.argv[0] = 'sarpath'; app()"
    args = ["tune", "--scenes", "demo", "--planner", "prm", "--map", "ground_truth", "--seeds-per-trial", "2",
            "--trials", "200", "--space", str(_space(tmp_path)), "--out", str(out)]
    child = subprocess.Popen([sys.executable, "-c", code, *args], stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline and child.poll() is None:
        time.sleep(0.1)
        if (out / "study.journal").exists() and len(_study(out).trials) >= 3:
            break
    os.kill(child.pid, signal.SIGKILL)
    child.wait()
    killed_at = len([t for t in _study(out).trials if t.state.is_finished()
                     and t.state != optuna.trial.TrialState.FAIL])
    assert killed_at >= 2
    r = _tune(tmp_path, "k", trials=killed_at + 2)
    assert r.exit_code == 0, r.output
    study = _study(out)
    assert len(study.get_trials(states=(optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED))) \
        == killed_at + 2
    assert not study.get_trials(states=(optuna.trial.TrialState.RUNNING,))
    r = _tune(tmp_path, "k", trials=killed_at + 2)  # nothing left to do: every flight is stored
    assert r.exit_code == 0 and "flights flown 0" in r.output, r.output


def test_a_study_on_two_dask_workers_finds_the_local_best_trial(tmp_path):
    distributed = pytest.importorskip("distributed")
    assert _tune(tmp_path, "local", "--seed", "7", trials=4).exit_code == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        address = cluster.scheduler_address.replace("tcp://", "dask://")
        r = _tune(tmp_path, "dask", "--seed", "7", "--executor", address, "--jobs", "2", trials=4)
    assert r.exit_code == 0, r.output
    local, dask = _study(tmp_path / "local").best_trial, _study(tmp_path / "dask").best_trial
    assert (dask.number, dask.params) == (local.number, local.params)
    assert dask.user_attrs["success"] == local.user_attrs["success"]
    assert dask.user_attrs["distance"] == local.user_attrs["distance"]


def test_the_preset_round_trip_flies_the_best_parameters(tmp_path):
    preset = tmp_path / "prm.yaml"
    r = _tune(tmp_path, "p", "--write-preset", str(preset), trials=2)
    assert r.exit_code == 0, r.output
    report = (tmp_path / "p" / "tune.md").read_text()
    assert "## Best trial" in report and "## Held-out evaluation" in report
    assert (tmp_path / "p" / "tune_history.png").read_bytes()[:4] == b"\x89PNG"
    planner, params = read_preset(preset)
    assert planner == "prm" and set(params) == {"n_samples", "k_neighbours"}
    summary = json.loads((tmp_path / "p" / "tune.json").read_text())
    assert summary["best"]["parameters"] == {k: str(v) for k, v in params.items()}
    assert summary["evaluation"]["verdict"] in ("ahead", "level", "behind")
    assert [s["scene"] for s in summary["evaluation"]["scenes"]] == ["demo"]
    r = runner.invoke(app, ["run", "demo", "--preset", str(preset), "--map", "ground_truth",
                            "--out", str(tmp_path / "flown")])
    assert r.exit_code == 0, r.output
    flown = json.loads((tmp_path / "flown" / "result.json").read_text())["params"]
    assert {k: flown[k] for k in params} == params
    r = runner.invoke(app, ["run", "demo", "--preset", str(preset), "--map", "ground_truth", "--set",
                            "k_neighbours=3", "--out", str(tmp_path / "set")])
    assert json.loads((tmp_path / "set" / "result.json").read_text())["params"]["k_neighbours"] == 3
    r = runner.invoke(app, ["run", "demo", "--preset", str(preset), "--planner", "gprm"])
    assert r.exit_code == 2 and "a preset for prm" in " ".join(r.output.split())


def test_a_preset_is_written_whole_or_not_at_all(tmp_path, monkeypatch):
    preset = tmp_path / "p.yaml"
    preset.write_text("planner: prm\nparams: {n_samples: 40}\n")

    def broken(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(PresetError, match="No space left on device"):
        write_preset(preset, "prm", {"n_samples": "90"})
    assert read_preset(preset) == ("prm", {"n_samples": 40})  # the old preset, whole
    assert [p.name for p in tmp_path.iterdir()] == ["p.yaml"]  # no temporary file left
    monkeypatch.undo()
    with pytest.raises(ParameterError, match="prm.n_samples"):
        write_preset(tmp_path / "q.yaml", "prm", {"n_samples": "0"})
    assert not (tmp_path / "q.yaml").exists()


def test_no_preset_into_a_built_in_scene_or_suite_folder(tmp_path):
    import sarpath

    # asked of the check alone: a test of a refusal must not risk writing over a built-in scene
    for target in (Path(sarpath.__file__).parent / "scenarios" / "demo.yaml", Path(sarpath.__file__).parent / "x.yaml"):
        with pytest.raises(PresetError, match="inside the sarpath package"):
            check_target(target)
    (tmp_path / "suite.json").write_text("{}")
    with pytest.raises(PresetError, match="suite's folder"):
        write_preset(tmp_path / "p.yaml", "prm", {})


def test_a_multi_objective_study_on_an_rdb_url_reports_its_pareto_front(tmp_path):
    r = _tune(tmp_path, "m", "--multi", "--storage", f"sqlite:///{tmp_path}/study.db")
    assert r.exit_code == 0, r.output
    report = (tmp_path / "m" / "tune.md").read_text()
    assert "multi-objective" in report and "### Pareto front" in report
    assert (tmp_path / "m" / "tune_pareto.png").read_bytes()[:4] == b"\x89PNG"
    (summary,) = optuna.get_all_study_summaries(f"sqlite:///{tmp_path}/study.db")
    assert len(summary.directions) == 3 and summary.n_trials == 3


def test_a_study_leaves_matplotlibs_style_as_it_found_it(tmp_path):
    import matplotlib

    before = dict(matplotlib.rcParams)
    assert _tune(tmp_path, "style", trials=2).exit_code == 0
    assert (tmp_path / "style" / "tune_history.png").exists()
    assert dict(matplotlib.rcParams) == before  # Optuna's plots set ggplot's style for the whole process


def test_a_scene_names_a_preset_and_its_parameters_are_written_in(tmp_path):
    from sarpath.scenario import SceneError, load_scene

    write_preset(tmp_path / "prm.yaml", "prm", {"n_samples": "40", "k_neighbours": "7"})
    scene = {"name": "hop", "bounds": {"min": [0, 0, 0], "max": [6, 4, 3]}, "start": [1, 2, 1.5],
             "goal": [4.5, 2, 1.5], "planners": {"prm": {"preset": "prm.yaml", "k_neighbours": 9}}}
    (tmp_path / "hop.yaml").write_text(yaml.safe_dump(scene))
    loaded = load_scene(tmp_path / "hop.yaml")
    assert loaded.preset("prm") == {"n_samples": 40, "k_neighbours": 9}  # the scene's own keys over the file's
    # what is flown is the scene's content (and hash), not a file beside it
    again = load_scene(loaded.dump(tmp_path / "elsewhere" / "hop.yaml"))
    assert again.preset("prm") == loaded.preset("prm")
    for planners, says in (({"gprm": {"preset": "prm.yaml"}}, "prm.yaml is a preset of prm, not of gprm"),
                           ({"prm": {"preset": "none.yaml"}}, "cannot read the preset")):
        (tmp_path / "bad.yaml").write_text(yaml.safe_dump({**scene, "planners": planners}))
        with pytest.raises(SceneError, match=says):
            load_scene(tmp_path / "bad.yaml")


def _comparison(tuned, default):
    """Scenes named a, b, ... with (success, distance) each way."""
    names = "abcdefgh"
    return Comparison([SceneResult(n, 5, *t) for n, t in zip(names, tuned)],
                      [SceneResult(n, 5, *d) for n, d in zip(names, default)])


def test_the_verdict_needs_the_scene_level_interval_clear_of_no_change():
    reached = [(1.0, 1.2)] * 4
    assert _comparison([(1.0, 1.1)] * 4, reached).verdict() == "ahead"  # shorter everywhere, success equal
    assert _comparison([(1.0, 1.3)] * 4, reached).verdict() == "behind"
    assert _comparison([(1.0, 1.1), (1.0, 1.3)] * 2, reached).verdict() == "level"  # shorter on half only
    assert _comparison([(1.0, 1.3)] * 4, [(0.6, 1.2)] * 4).verdict() == "ahead"  # more success beats distance
    # shorter where both reached, but one scene lost: not ahead at a lower success
    assert _comparison([(1.0, 1.1)] * 3 + [(0.0, None)], reached).verdict() == "level"
    cmp = _comparison([(1.0, 1.1), (0.8, 1.0)], [(0.8, 1.2), (0.8, 1.25)])
    gain, low, high = cmp.success()
    assert gain == pytest.approx(0.1) and low <= gain <= high  # paired: each scene's own difference
    assert cmp.summary()["distance_ratio"]["scenes"] == 2
    assert cmp.verdict() == "level"  # two scenes, both better: too few for an interval
