import json

import pytest
import yaml
from typer.testing import CliRunner

from sarpath.cli import app

runner = CliRunner()


def test_run_writes_summary_json_and_figure(tmp_path):
    r = runner.invoke(app, ["run", "demo", "--planner", "prm", "--seed", "2", "--set", "n_samples=120", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    for row in ("Mean planning time (s)", "Iterations", "Samples", "Neighbours", "Distance flown (m)"):
        assert row in r.output
    result = json.loads((tmp_path / "result.json").read_text())
    assert result["success"] and result["params"]["n_samples"] == 120 and result["seed"] == 2
    png = (tmp_path / "trajectory.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_run_with_a_scene_file(tmp_path):
    from helpers import wall_scene

    path = wall_scene().dump(tmp_path / "wall.yaml")
    r = runner.invoke(app, ["run", str(path), "--seed", "1"])
    assert r.exit_code == 0, r.output
    assert "goal reached" in r.output and "Flight time (s, simulated, linear)" in r.output


def test_run_flies_the_motion_asked_for_and_refuses_an_unknown_one(tmp_path):
    from helpers import wall_scene

    path = wall_scene().dump(tmp_path / "wall.yaml")
    r = runner.invoke(app, ["run", str(path), "--seed", "1", "--motion", "stop", "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    assert "Flight time (s, simulated, stop)" in r.output
    assert json.loads((tmp_path / "o" / "result.json").read_text())["loop"]["motion"] == "stop"
    r = runner.invoke(app, ["run", str(path), "--motion", "fast"])
    assert r.exit_code == 2 and "loop.motion" in r.output and "'fast'" in r.output
    # planning again on the move: under smooth only, named where it is refused
    r = runner.invoke(app, ["run", str(path), "--seed", "1", "--map", "sensor", "--motion", "smooth",
                            "--replan-every", "0.5", "--out", str(tmp_path / "m")])
    assert r.exit_code == 0, r.output
    assert json.loads((tmp_path / "m" / "result.json").read_text())["loop"]["replan_every_s"] == 0.5
    r = runner.invoke(app, ["run", str(path), "--motion", "stop", "--replan-every", "0.5"])
    assert r.exit_code == 2 and "loop.replan_every_s" in " ".join(r.output.split()) and "smooth" in r.output


def test_run_flies_the_laser_named_as_bench_names_it(tmp_path):
    from helpers import wall_scene
    from sarpath.scenario.sensors import PRESETS

    path = wall_scene().dump(tmp_path / "wall.yaml")
    r = runner.invoke(app, ["run", str(path), "--seed", "1", "--map", "sensor", "--sensor", "spinning-hokuyo",
                            "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    flown = yaml.safe_load((tmp_path / "o" / "scene.yaml").read_text())["sensor"]
    assert flown["type"] == "hokuyo" and flown["mount"]["spin"]["rate_hz"] == PRESETS["spinning-hokuyo"]["mount"]["spin"]["rate_hz"]
    assert json.loads((tmp_path / "o" / "result.json").read_text())["scans"] > 0
    r = runner.invoke(app, ["run", str(path), "--sensor", "sonar"])
    text = " ".join(r.output.split())
    assert r.exit_code == 2 and "--sensor must be one of hokuyo, spinning-hokuyo, narrow-hokuyo, lidar3d, got 'sonar'" in text
    from sarpath.cli.common import LASERS

    assert [name.split(" (")[0] for name in LASERS.split(", ")] == list(PRESETS)  # the help names every one


def test_bad_input_exits_2_with_a_message():
    r = runner.invoke(app, ["run", "demo", "--set", "k_neighbours=0"])
    assert r.exit_code == 2 and "gprm_route.k_neighbours" in r.output
    r = runner.invoke(app, ["run", "nowhere"])
    assert r.exit_code == 2 and "unknown scene 'nowhere'" in r.output
    r = runner.invoke(app, ["run", "demo", "--planner", "no_such_planner"])
    assert r.exit_code == 2 and "unknown planner" in r.output


def test_scenes_lists_builtins():
    r = runner.invoke(app, ["scenes"])
    assert r.exit_code == 0 and "demo" in r.output and "cluttered" in r.output


def test_run_blind_writes_the_map_and_its_figure(tmp_path):
    from helpers import wall_scene

    scene = wall_scene(vehicle={"radius": 0.5, "speed": 4.0}, mapping={"max_range": 8.0})
    path = scene.dump(tmp_path / "wall.yaml")
    bt = tmp_path / "map.bt"
    r = runner.invoke(app, ["run", str(path), "--planner", "pprm", "--seed", "1", "--map", "sensor",
                            "--save-map", str(bt), "--out", str(tmp_path / "out")])
    assert r.exit_code == 0, r.output
    assert "Mapping per scan (ms)" in r.output and "sensor" in r.output
    assert bt.read_bytes().startswith(b"# Octomap OcTree binary file")
    png = (tmp_path / "out" / "map.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    result = json.loads((tmp_path / "out" / "result.json").read_text())
    assert result["map_mode"] == "sensor" and result["scans"] > 10


@pytest.mark.slow
def test_run_takes_the_unknown_space_policy_and_names_a_bad_one(tmp_path):
    from helpers import wall_scene

    scene = wall_scene(map="sensor", mapping={"max_range": 6.0}, vehicle={"speed": 2.0},
                       sensor={"type": "hokuyo", "mount": {"spin": {"rate_hz": 1}}})
    path = scene.dump(tmp_path / "wall.yaml")
    # Only where unknown space blocks does the loop fly to frontiers: the policy took effect.
    subgoals = {}
    for policy in ("free", "occupied"):
        r = runner.invoke(app, ["run", str(path), "--unknown", policy, "--out", str(tmp_path / policy)])
        assert r.exit_code == 0, r.output
        log = json.loads((tmp_path / policy / "result.json").read_text())["log"]
        subgoals[policy] = sum(bool(i.get("subgoal")) for i in log)
    assert subgoals["free"] == 0 < subgoals["occupied"]
    r = runner.invoke(app, ["run", str(path), "--unknown", "sideways"])
    assert r.exit_code == 2 and "mapping.unknown" in r.output and "sideways" in r.output


def test_save_map_needs_a_sensor_map(tmp_path):
    r = runner.invoke(app, ["run", "demo", "--save-map", str(tmp_path / "m.bt")])
    assert r.exit_code == 2 and "--save-map needs a map built in flight" in r.output


def test_run_without_a_planner_flies_the_recommended_one():
    from sarpath.planners import RECOMMENDED

    r = runner.invoke(app, ["run", "demo", "--seed", "0"])
    assert r.exit_code == 0, r.output
    assert "goal reached" in r.output and "GPRM (route)" in r.output and RECOMMENDED == "gprm_route"


def test_a_failed_write_is_one_line_naming_the_path_and_the_other_outputs_are_kept(tmp_path):
    from helpers import wall_scene

    path = wall_scene(vehicle={"speed": 4.0}, mapping={"max_range": 6.0}).dump(tmp_path / "wall.yaml")
    r = runner.invoke(app, ["run", str(path), "--map", "sensor", "--save-map", "/dev/full",
                            "--out", str(tmp_path / "out")])
    assert r.exit_code == 2, r.output
    text = " ".join(r.output.split())
    assert text.count("error:") == 1
    assert "error: could not write /dev/full: cannot write it: No space left on device (os error 28)" in text
    assert "Traceback" not in r.output
    assert all((tmp_path / "out" / f).stat().st_size > 0 for f in ("result.json", "trajectory.png", "map.png"))


def test_run_takes_the_frontier_rule_and_names_it_when_refused(tmp_path):
    r = runner.invoke(app, ["run", "demo", "--frontier", "round", "--out", str(tmp_path / "f"), "--quiet"])
    assert r.exit_code == 0, r.output
    assert json.loads((tmp_path / "f" / "result.json").read_text())["loop"]["frontier"] == "round"
    r = runner.invoke(app, ["run", "demo", "--frontier", "nearest"])
    assert r.exit_code == 2 and "loop.frontier" in " ".join(r.output.split())
