"""What `sarpath run` and `sarpath export` write and send after a flight:
the exports by file extension, the flight's folder, and the MAVLink link.
Each output that fails is one plain line naming its path; the others are
still written."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from sarpath.cli.common import console, err_console

if TYPE_CHECKING:
    from sarpath.export.mission import Mission
    from sarpath.flight import FlightResult
    from sarpath.scenario import Scene


@dataclass(frozen=True)
class Export:
    what: str
    #: the `--format` of `sarpath export`
    format: str
    #: where it is described
    doc: str
    #: it places the flight on the Earth: the scene's `origin` or `--origin`
    geodetic: bool = False
    #: it holds the map built in flight and what was sensed: the flight's record
    recorded: bool = False


#: what `--export FILE` writes, by the file's extension
EXPORTS = {
    ".plan": Export("the flight as a QGroundControl mission", "plan", "docs/px4.md", geodetic=True),
    ".waypoints": Export("the mission as QGC WPL 110 text", "wpl", "docs/px4.md", geodetic=True),
    ".mcap": Export("the flight as a ROS 2 bag", "mcap", "docs/ros2.md", recorded=True),
    ".sdf": Export("the scene as a Gazebo world", "sdf", "docs/scenes.md"),
}
FORMATS = {e.format: suffix for suffix, e in EXPORTS.items()}


def check_exports(files: list[Path], scene: Scene, built_in_flight: bool) -> None:
    """Before a flight: a ValueError naming the first file that cannot be
    written from it (unknown extension, no origin, no map built in flight)."""
    from sarpath.export.frames import require_origin

    for file in files:
        export = EXPORTS.get(file.suffix)
        if export is None:
            raise ValueError(f"--export {file}: the extension must be one of {', '.join(EXPORTS)}")
        if export.recorded and not built_in_flight:
            raise ValueError(f"--export {file}: {export.what} holds a map built in flight: use --map sensor")
        if export.geodetic:
            require_origin(scene)


def write_output(path: Path, write: Callable[[Path], object]) -> bool:
    """Write one output with `write(path)`: `wrote PATH`, or one plain line
    naming the path and why it could not be written."""
    try:
        write(path)
    except (OSError, ValueError) as e:
        reason = e.strerror if isinstance(e, OSError) and e.strerror else str(e).removeprefix(f"{path}: ")
        err_console.print(f"[red]error:[/red] could not write {path}: {reason}", markup=True, highlight=False)
        return False
    console.print(f"wrote {path}")
    return True


class Flown:
    """One flight and its scene, as the exports read them."""

    def __init__(self, result: FlightResult, scene: Scene):
        self.result, self.scene = result, scene

    @cached_property
    def mission(self) -> Mission:
        """The flight as a mission, said once: how far its path was reduced,
        and that it is for simulation where the scene is indoors."""
        from sarpath.export.mission import mission_from_flight

        mission = mission_from_flight(self.result, self.scene)
        console.print(f"mission: the flown path's {mission.flown_count} points reduced to {mission.reduced_count}, "
                      f"the start and {mission.reduced_count - 1} waypoints, every leg clear of the true obstacles "
                      "(exact check)")
        if mission.note:
            console.print(f"[yellow]note:[/yellow] {mission.note}")
        return mission

    def export(self, file: Path, suffix: str | None = None) -> bool:
        """Write `file` as its extension (or `suffix`) says; whether it was written."""
        from sarpath.export.qgc import write_plan
        from sarpath.export.ros2 import write_mcap
        from sarpath.export.sdf import write_sdf
        from sarpath.export.wpl import write_wpl

        writers: dict[str, Callable[[Path], object]] = {
            ".plan": lambda p: write_plan(self.mission, self.scene, p),
            ".waypoints": lambda p: write_wpl(self.mission, p),
            ".mcap": lambda p: write_mcap(self.result, self.scene, p),
            ".sdf": lambda p: write_sdf(self.scene, p),
        }
        return write_output(file, writers[suffix or file.suffix])

    def stream(self, url: str) -> bool:
        """The flown trajectory to a vehicle on `url` as offboard setpoints,
        in real time, with a progress bar; whether it went through."""
        from rich.progress import Progress

        from sarpath.export.mavlink import MavlinkError, stream_setpoints

        if self.result.motion is None:
            err_console.print("[red]error:[/red] --mavlink: the flight has no motion to stream", markup=True)
            return False
        start, floor = self.scene.start, self.scene.bounds.min[2]
        try:
            with Progress(console=console, transient=True) as bar:
                task = bar.add_task(f"streaming setpoints to {url}", total=None)
                report = stream_setpoints(self.result.motion.samples(), url, origin_enu=(start[0], start[1], floor),
                                          progress=lambda t, total: bar.update(task, completed=t, total=total))
        except (MavlinkError, ValueError, OSError) as e:
            err_console.print(f"[red]error:[/red] --mavlink {url}: {e}", markup=True, highlight=False)
            return False
        acks = ", ".join(f"{command}: {result or 'no answer'}" for command, result in report.acks.items())
        console.print(f"streamed {report.setpoints} setpoints to {url} at {report.rate_hz:.1f} Hz over "
                      f"{report.duration_s:.1f} s, largest jitter {1e3 * report.max_jitter_s:.1f} ms; {acks}")
        return True

    def upload(self, url: str) -> bool:
        """The mission uploaded to the vehicle on `url`; whether it was taken."""
        from sarpath.export.mavlink import MavlinkError, upload_mission

        try:
            report = upload_mission(self.mission.items, url)
        except (MavlinkError, ValueError, OSError) as e:
            err_console.print(f"[red]error:[/red] --mavlink-mission {url}: {e}", markup=True, highlight=False)
            return False
        console.print(f"uploaded the mission's {report.items} items to system {report.system} on {url}")
        return True
