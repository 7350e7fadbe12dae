"""A sensor that can never show the room the vehicle's body needs: with
unknown space occupied, said before the flight and in its reason; with
unknown space free, what the flight risks, said before it."""

from typer.testing import CliRunner

from helpers import wall_scene
from sarpath.cli import app
from sarpath.loop import LoopLimits, fly
from sarpath.scenario.advice import narrow_view, unseen_body, unseen_reach

RIGID = {"type": "hokuyo"}
SPINNING = {"type": "hokuyo", "mount": {"rpy": [90, 0, 0], "spin": {"axis": [0, 0, 1], "rate_hz": 1}}}


def blind(sensor, unknown="occupied"):
    return wall_scene(sensor=sensor, map={"mode": "sensor"}, mapping={"unknown": unknown})


def test_only_a_rigid_2d_laser_with_unknown_space_occupied_is_warned_of():
    said = unseen_body(blind(RIGID))
    assert said is not None and "rigid 2D laser" in said and "sensor.mount.spin" in said and "--unknown free" in said
    assert unseen_body(blind(RIGID), map_mode="ground_truth") is None
    assert unseen_body(blind(RIGID, unknown="free")) is None
    assert unseen_body(blind(SPINNING)) is None
    assert unseen_body(blind({"type": "lidar3d"})) is None
    # a body within one cell's layer or two: the plane can cover it
    assert unseen_body(blind(RIGID).replace(vehicle={"radius": 0.05})) is None


def test_a_rigid_2d_laser_with_unknown_space_free_is_warned_of_what_its_body_reaches_unseen():
    said = unseen_reach(blind(RIGID, unknown="free"))
    assert said is not None and "ceiling" in said and "sensor.mount.spin" in said and "--sensor lidar3d" in said
    assert unseen_reach(blind(RIGID)) is None  # kept out of unknown space: unseen_body says what that costs
    assert unseen_reach(blind(RIGID, unknown="free"), map_mode="ground_truth") is None
    assert unseen_reach(blind(SPINNING, unknown="free")) is None
    assert unseen_reach(blind({"type": "lidar3d"}, unknown="free")) is None
    assert unseen_reach(blind(RIGID, unknown="free").replace(vehicle={"radius": 0.05})) is None


def test_a_narrow_laser_with_unknown_space_free_is_warned_of_what_it_leaves_unseen():
    narrow = {**SPINNING, "fov_deg": 60, "max_range": 4}
    said = narrow_view(blind(narrow, unknown="free"))
    assert said is not None and "60 deg" in said and "sensor.fov_deg" in said and "--unknown occupied" in said
    assert narrow_view(blind(narrow)) is None  # kept out of unknown space
    assert narrow_view(blind(narrow, unknown="free"), map_mode="ground_truth") is None
    assert narrow_view(blind(SPINNING, unknown="free")) is None  # the Hokuyo's 270 deg
    assert narrow_view(blind({**SPINNING, "fov_deg": 180}, unknown="free")) is None
    assert narrow_view(blind({"type": "lidar3d"}, unknown="free")) is None


def test_a_flight_that_never_left_the_start_says_why():
    result = fly(blind(RIGID), "gprm_route", limits=LoopLimits(max_consecutive_failures=3))
    assert not result.success
    assert "never left the start" in result.reason and "rigid 2D laser" in result.reason
    assert max(abs(p - q) for p, q in zip(result.trajectory[-1], result.trajectory[0])) < 0.5


def test_run_warns_before_it_flies(tmp_path):
    path = blind(RIGID).dump(tmp_path / "rigid.yaml")
    r = CliRunner().invoke(app, ["run", str(path), "--quiet"])
    assert r.exit_code == 1, r.output
    assert "warning:" in r.output and "will not leave the start" in r.output
    assert "FAILED" in r.output
    free = CliRunner().invoke(app, ["run", str(path), "--quiet", "--unknown", "free"])
    assert "warning:" in free.output and "ceiling" in free.output and "will not leave the start" not in free.output
    spinning = CliRunner().invoke(app, ["run", str(path), "--quiet", "--unknown", "free", "--sensor", "spinning-hokuyo"])
    assert spinning.exit_code == 0, spinning.output
    assert "warning:" not in spinning.output
