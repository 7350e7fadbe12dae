"""`sarpath view`: a flight's Rerun recording in Rerun's own viewer."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import typer

from sarpath.cli.common import fail

#: how every Rerun recording file starts (its stream header)
RRD_MAGIC = b"RRF2"


def viewer() -> Path:
    """Rerun's viewer, as the pinned `rerun-sdk` installs it beside this Python."""
    beside = Path(sys.executable).parent / "rerun"
    found = beside if beside.is_file() else shutil.which("rerun")
    if found is None:
        raise FileNotFoundError("Rerun's viewer is not installed: pip install rerun-sdk==0.41.0")
    return Path(found)


def view(
    file: Path = typer.Argument(..., help="a recording written by `sarpath run --rerun FILE` or "
                                          "`sarpath bench --rerun-dir DIR`"),
    web: bool = typer.Option(False, "--web", help="Rerun's web viewer, in the browser, instead of the native one"),
) -> None:
    """Open a flight's Rerun recording (.rrd): scrub the flight in 3D on its
    timeline of simulated time."""
    try:
        with file.open("rb") as f:
            head = f.read(len(RRD_MAGIC))
    except OSError as e:
        fail(f"cannot read {file}: {e.strerror or e}")
    if head != RRD_MAGIC:
        fail(f"{file} is not a Rerun recording (.rrd): write one with `sarpath run SCENE --rerun {file}`")
    if not web and not any(os.environ.get(v) for v in ("DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET")):
        fail("no display for Rerun's native viewer here (DISPLAY is not set): use --web for its web viewer")
    try:
        command = [str(viewer()), str(file), *(["--web-viewer"] if web else [])]
    except FileNotFoundError as e:
        fail(e)
    raise typer.Exit(subprocess.call(command))
