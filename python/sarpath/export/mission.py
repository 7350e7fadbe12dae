"""A flight as a mission an autopilot flies: its items as MAVLink's mission
protocol carries them (`MISSION_ITEM_INT`), shared by the QGroundControl
`.plan`, the `QGC WPL 110` text and the upload over MAVLink."""

from __future__ import annotations

from dataclasses import dataclass

#: MAVLink's commands a sarpath mission uses (MAV_CMD)
NAV_WAYPOINT, NAV_LAND, NAV_TAKEOFF = 16, 21, 22
#: MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: latitude and longitude in degrees x 1e7, altitude in metres above home
FRAME_GLOBAL_RELATIVE_ALT_INT = 6


@dataclass(frozen=True)
class MissionItem:
    """One item of a mission, with the fields of MAVLink's `MISSION_ITEM_INT`."""

    seq: int
    command: int
    #: degrees x 1e7
    lat_e7: int
    lon_e7: int
    #: metres above home (the frame's altitude)
    alt_m: float
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    #: yaw (deg), NaN to keep the autopilot's own
    param4: float = float("nan")
    frame: int = FRAME_GLOBAL_RELATIVE_ALT_INT
    autocontinue: bool = True
