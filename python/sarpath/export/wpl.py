"""A mission as `QGC WPL 110` text, the plain format QGroundControl,
Mission Planner and pymavlink's `mavwp` read: item 0 is home (global frame,
its height), then the mission's items, each a `MISSION_ITEM` of pymavlink's
MAVLink 2 `common` dialect, in the columns `mavwp.MAVWPLoader.save` writes.

The lines are formatted here rather than by `save`, whose `%f` rounds a
coordinate to 1e-6 degrees (11 cm): the items hold 1e-7 degrees, and a
doorway leaves a few centimetres of clearance. An indoor scene's note is a
`#` comment line first, which `mavwp` reads as the home item's comment."""

from __future__ import annotations

from pathlib import Path

from pymavlink.dialects.v20 import common as mavlink2

from sarpath.export.mission import Mission, NAV_WAYPOINT, file_frame

HEADER = "QGC WPL 110"


def _messages(mission: Mission) -> list[mavlink2.MAVLink_mission_item_message]:
    lat, lon, alt = mission.home
    home = mavlink2.MAVLink_mission_item_message(0, 0, 0, mavlink2.MAV_FRAME_GLOBAL, NAV_WAYPOINT, 1, 1,
                                                 0.0, 0.0, 0.0, 0.0, lat, lon, alt)
    return [home] + [
        mavlink2.MAVLink_mission_item_message(0, 0, i.seq + 1, file_frame(i.frame), i.command, 0,
                                              int(i.autocontinue), i.param1, i.param2, i.param3, i.param4,
                                              i.lat_e7 / 1e7, i.lon_e7 / 1e7, i.alt_m)
        for i in mission.items]


def _line(m: mavlink2.MAVLink_mission_item_message) -> str:
    numbers = [m.param1, m.param2, m.param3, m.param4]
    fields = [str(m.seq), str(m.current), str(m.frame), str(m.command), *(f"{p:.8g}" for p in numbers),
              f"{m.x:.10f}", f"{m.y:.10f}", f"{m.z:.6f}", str(m.autocontinue)]
    return "\t".join(fields)


def wpl_text(mission: Mission) -> str:
    """The mission as `QGC WPL 110` text."""
    lines = [HEADER] + ([f"# {mission.note}"] if mission.note else []) + [_line(m) for m in _messages(mission)]
    return "\n".join(lines) + "\n"


def write_wpl(mission: Mission, path: str | Path) -> Path:
    """Write `mission` as a `QGC WPL 110` file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(wpl_text(mission), encoding="utf-8")
    return path
