"""`sarpath run` out to the flight stack, as a user types it: the geodetic
exports with `--origin`, a flight's folder and `sarpath export`, and the
MAVLink link to vehicle ends that share no code with sarpath (MAVSDK's
mission server, a scripted endpoint on pymavlink's parser). Each file is
read back by a reader nobody here wrote."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from mavsdk.plugins.mission_raw_server import MissionRawServerResult
from pymavlink import mavwp
from pymavlink.dialects.v20 import common as mavlink
from rosbags.highlevel import AnyReader
from typer.testing import CliRunner

from mavlink_ends import Vehicle, answer_commands, mission_server
from sarpath.cli import app

runner = CliRunner()
ORIGIN = "41.178,-8.608,100"


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """Rescue flown blind with every export, and its folder."""
    out = tmp_path_factory.mktemp("rescue")
    files = [out / f for f in ("mission.plan", "mission.waypoints", "flight.mcap", "world.sdf")]
    r = runner.invoke(app, ["run", "rescue", "--map", "sensor", "--origin", ORIGIN, "--out", str(out),
                            *[a for f in files for a in ("--export", str(f))]])
    assert r.exit_code == 0, r.output
    return out, r.output


def test_run_writes_every_export_and_says_how_the_mission_was_reduced(folder):
    out, output = folder
    plan = json.loads((out / "mission.plan").read_text())
    items = plan["mission"]["items"]
    flown = len(json.loads((out / "result.json").read_text())["trajectory"])
    # a takeoff, the waypoints, a landing
    assert f"mission: the flown path's {flown} points reduced to {len(items) - 1}, the start and {len(items) - 2} " \
           "waypoints" in output.replace("\n", " ")
    assert len(items) - 2 <= 30  # the target: Rescue's blind flight in at most 30 waypoints
    lat, lon, _ = plan["mission"]["plannedHomePosition"]
    assert abs(lat - 41.178) < 0.01 and abs(lon + 8.608) < 0.01
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(out / "mission.waypoints")) == len(items) + 1  # home first
    assert [loader.wp(k).command for k in range(1, loader.count())] == [i["command"] for i in items]
    with AnyReader([out / "flight.mcap"]) as reader:
        assert {"/map", "/plan", "/tf"} <= {c.topic for c in reader.connections}
    # the scene as flown keeps the origin given on the command line
    assert yaml.safe_load((out / "scene.yaml").read_text())["origin"] == {"lat": 41.178, "lon": -8.608, "alt": 100.0}


@pytest.mark.parametrize("fmt, name", [("plan", "mission.plan"), ("wpl", "mission.waypoints"),
                                       ("mcap", "flight.mcap")])
def test_export_from_the_folder_writes_the_same_file(folder, tmp_path, fmt, name):
    out, _ = folder
    again = tmp_path / f"again.{fmt}"
    r = runner.invoke(app, ["export", str(out), "--format", fmt, "-o", str(again)])
    assert r.exit_code == 0, r.output
    assert again.read_bytes() == (out / name).read_bytes()


def test_geodetic_exports_without_an_origin_are_refused_before_the_flight(tmp_path):
    for args in (["--export", str(tmp_path / "m.plan")], ["--export", str(tmp_path / "m.waypoints")],
                 ["--mavlink-mission", "udpout:127.0.0.1:9"]):
        r = runner.invoke(app, ["run", "demo", *args])
        assert r.exit_code == 2 and "origin" in r.output and "Iterations" not in r.output, r.output
    r = runner.invoke(app, ["run", "demo", "--origin", "41.1,-8.6", "--export", str(tmp_path / "m.plan")])
    assert r.exit_code == 2 and "LAT,LON,ALT" in r.output


def test_export_refuses_what_its_folder_cannot_give(tmp_path):
    truth = tmp_path / "truth"
    assert runner.invoke(app, ["run", "demo", "--map", "ground_truth", "--out", str(truth)]).exit_code == 0
    r = runner.invoke(app, ["export", str(truth), "-o", str(tmp_path / "b.mcap")])
    assert r.exit_code == 2 and "record" in r.output
    r = runner.invoke(app, ["export", str(truth), "-o", str(tmp_path / "m.plan")])
    assert r.exit_code == 2 and "origin" in r.output
    r = runner.invoke(app, ["export", str(truth), "--origin", ORIGIN, "-o", str(tmp_path / "m.plan")])
    assert r.exit_code == 0 and (tmp_path / "m.plan").exists(), r.output
    r = runner.invoke(app, ["export", str(tmp_path), "-o", str(tmp_path / "m.plan")])
    assert r.exit_code == 2 and "result.json" in r.output
    r = runner.invoke(app, ["export", str(truth), "--format", "kml", "-o", str(tmp_path / "m.kml")])
    assert r.exit_code == 2 and "plan, wpl, mcap, sdf" in r.output


def test_run_uploads_its_mission_to_mavsdks_mission_server(folder):
    out, _ = folder
    with mission_server() as (url, incoming, arrived):
        r = runner.invoke(app, ["run", "rescue", "--map", "sensor", "--origin", ORIGIN, "--mavlink-mission", url])
        assert r.exit_code == 0, r.output
        assert arrived.wait(5.0)
    result, plan = incoming[0]
    assert result == MissionRawServerResult.SUCCESS
    # the same flight (same scene, planner, seed) as the .plan's
    items = json.loads((out / "mission.plan").read_text())["mission"]["items"]
    assert [i.command for i in plan.mission_items] == [i["command"] for i in items]
    assert np.allclose([[i.x / 1e7, i.y / 1e7] for i in plan.mission_items], [i["params"][4:6] for i in items],
                       atol=1e-7)


SHORT = {"name": "hop", "bounds": {"min": [0, 0, 0], "max": [6, 4, 3]}, "start": [1, 2, 1.5],
         "goal": [2.5, 2, 1.5], "vehicle": {"speed": 1.0}}


def test_run_streams_its_flight_as_offboard_setpoints(tmp_path):
    scene = tmp_path / "hop.yaml"
    scene.write_text(yaml.safe_dump(SHORT))
    with Vehicle(answer_commands(mavlink.MAV_RESULT_ACCEPTED)) as v:
        r = runner.invoke(app, ["run", str(scene), "--map", "ground_truth", "--mavlink", v.url])
    assert r.exit_code == 0, r.output
    assert "streamed" in r.output and "MAV_CMD_DO_SET_MODE: MAV_RESULT_ACCEPTED" in r.output
    setpoints = v.of("SET_POSITION_TARGET_LOCAL_NED")
    # sent about the point under the start on the floor, where the vehicle arms: NED, z the height up
    north, east, down = (np.array([getattr(m, k) for m in setpoints]) for k in ("x", "y", "z"))
    assert np.allclose(down[0], -1.5) and np.allclose([north[0], east[0]], 0.0)
    assert np.isclose(east[-1], 1.5, atol=0.05) and np.isclose(down[-1], -1.5, atol=0.05)
    assert [m.command for m in v.of("COMMAND_LONG")] == [mavlink.MAV_CMD_COMPONENT_ARM_DISARM,
                                                          mavlink.MAV_CMD_DO_SET_MODE]
    r = runner.invoke(app, ["run", str(scene), "--map", "ground_truth", "--mavlink", "serial:/dev/ttyX"])
    assert r.exit_code == 2 and "--mavlink serial:/dev/ttyX" in r.output


def test_an_indoor_mission_says_it_is_for_simulation_in_its_file_and_on_the_command_line(tmp_path):
    scene = tmp_path / "hall.yaml"
    scene.write_text(yaml.safe_dump({**SHORT, "origin": {"lat": 41.178, "lon": -8.608, "alt": 100, "indoor": True}}))
    plan = tmp_path / "hall.plan"
    r = runner.invoke(app, ["run", str(scene), "--map", "ground_truth", "--export", str(plan)])
    assert r.exit_code == 0, r.output
    assert "for simulation only" in r.output.replace("\n", " ")
    assert "for simulation only" in json.loads(plan.read_text())["sarpath"]["note"]
