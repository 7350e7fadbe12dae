"""`sarpath run --rerun`, its live line, and `sarpath view`, through the
command line as a user runs them."""

from __future__ import annotations

import os
import pty
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from sarpath.cli import app
from sarpath.cli.view import RRD_MAGIC

runner = CliRunner()
SARPATH = str(Path(sys.executable).parent / "sarpath")


def test_run_writes_a_rerun_recording_rerun_can_verify(tmp_path):
    path = tmp_path / "replay" / "window.rrd"
    r = runner.invoke(app, ["run", "window", "--map", "sensor", "--rerun", str(path)])
    assert r.exit_code == 0, r.output
    assert "wrote" in r.output and path.name in r.output
    assert path.read_bytes()[:4] == RRD_MAGIC
    verify = subprocess.run([str(Path(sys.executable).parent / "rerun"), "rrd", "verify", str(path)],
                            capture_output=True, text=True, env={**os.environ, "RERUN_ANALYTICS": "0"})
    assert verify.returncode == 0, verify.stderr


def test_run_refuses_a_recording_it_could_not_write_before_it_flies(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    r = runner.invoke(app, ["run", "window", "--map", "sensor", "--rerun", str(blocker / "x.rrd")])
    assert r.exit_code == 2 and "cannot write to" in r.output and str(blocker) in r.output
    assert "Iterations" not in r.output  # refused before the flight


def _in_a_terminal(args: list[str]) -> str:
    """What `sarpath ARGS` shows on a terminal (a pseudo-terminal here)."""
    leader, follower = pty.openpty()
    env = {**os.environ, "TERM": "xterm", "COLUMNS": "220"}
    process = subprocess.Popen([SARPATH, *args], stdout=follower, stderr=follower, env=env)
    os.close(follower)
    out = b""
    while True:
        try:
            chunk = os.read(leader, 65536)
        except OSError:  # the terminal closed with the process
            break
        if not chunk:
            break
        out += chunk
    process.wait(timeout=120)
    os.close(leader)
    return out.decode(errors="replace")


@pytest.mark.slow
def test_a_blind_run_shows_a_live_line_on_a_terminal_only():
    args = ["run", "demo", "--map", "sensor"]
    live = _in_a_terminal(args)
    assert "goal reached" in live
    for part in ("iteration ", " m to the goal", " scans", " s simulated", " s wall"):
        assert part in live, live[-2000:]
    assert "m to the goal" not in _in_a_terminal([*args, "--quiet"])
    piped = subprocess.run([SARPATH, *args], capture_output=True, text=True)
    assert piped.returncode == 0 and "m to the goal" not in piped.stdout + piped.stderr


def test_view_refuses_what_it_cannot_open_in_plain_words(tmp_path):
    r = runner.invoke(app, ["view", str(tmp_path / "none.rrd")])
    assert r.exit_code == 2 and "cannot read" in r.output
    other = tmp_path / "notes.rrd"
    other.write_text("not a recording")
    r = runner.invoke(app, ["view", str(other)])
    # the console wraps the line where the temporary path's length puts it
    assert r.exit_code == 2 and "is not a Rerun recording" in " ".join(r.output.split())


def test_view_without_a_display_points_to_the_web_viewer(tmp_path, monkeypatch):
    path = tmp_path / "flight.rrd"
    path.write_bytes(RRD_MAGIC + b"\0" * 8)
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"):
        monkeypatch.delenv(name, raising=False)
    r = runner.invoke(app, ["view", str(path)])
    assert r.exit_code == 2 and "--web" in r.output


def test_bench_writes_a_recording_per_run_flown_and_keeps_the_runs_keys(tmp_path):
    from dataclasses import replace

    from sarpath.bench import expand

    replays = tmp_path / "replays"
    args = ["bench", "--scenes", "window", "--planners", "prm,astar", "--seeds", "2", "--map", "sensor",
            "--out", str(tmp_path / "b")]
    r = runner.invoke(app, [*args, "--rerun-dir", str(replays)])
    assert r.exit_code == 0, r.output
    files = sorted(replays.glob("*.rrd"))
    assert len(files) == 4 and all(f.read_bytes()[:4] == RRD_MAGIC for f in files)
    assert any(f.name.startswith("window-prm-sensor-seed1-") for f in files)
    # the recordings are no part of a run's identity: the same runs, stored, are not flown again
    r = runner.invoke(app, [*args, "--rerun-dir", str(replays)])
    assert r.exit_code == 0 and "4 already stored, 0 to fly" in r.output
    spec = expand(["window"], ["prm"], [], [0], "sensor")[0]
    assert replace(spec, rerun_dir=str(replays)).key == spec.key


def test_run_exports_by_extension_and_refuses_what_it_cannot_write(tmp_path):
    from rosbags.highlevel import AnyReader

    bag, world = tmp_path / "out" / "window.mcap", tmp_path / "out" / "window.sdf"
    r = runner.invoke(app, ["run", "window", "--map", "sensor", "--export", str(bag), "--export", str(world)])
    assert r.exit_code == 0, r.output
    with AnyReader([bag]) as reader:
        assert {"/odom", "/points", "/plan", "/map"} <= {c.topic for c in reader.connections}
    assert world.read_text().lstrip().startswith("<?xml") and "<world" in world.read_text()
    r = runner.invoke(app, ["run", "window", "--export", str(tmp_path / "w.kml")])
    assert r.exit_code == 2 and ".plan" in r.output and ".mcap" in r.output
    r = runner.invoke(app, ["run", "window", "--map", "ground_truth", "--export", str(tmp_path / "g.mcap")])
    assert r.exit_code == 2 and "--map sensor" in r.output and "Iterations" not in r.output
