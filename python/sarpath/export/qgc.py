"""A mission as QGroundControl's `.plan` (JSON; QGC's "Plan File Format"):
the mission's items as `SimpleItem`s, a geofence polygon from the scene's
bounds, no rally points. An indoor scene's note rides in a top-level
`sarpath` key, which MAVSDK's importer passes over (test_export_mission)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from sarpath.export.frames import enu_to_geodetic
from sarpath.export.mission import Mission, MissionItem, file_frame
from sarpath.scenario.schema import GeoOrigin, Scene

#: MAV_AUTOPILOT_PX4, MAV_TYPE_QUADROTOR
FIRMWARE_PX4, VEHICLE_QUADROTOR = 12, 2
#: QGC's altitude mode "relative to launch (home)"
ALTITUDE_RELATIVE = 1


def _number(v: float) -> float | None:
    # QGC writes a NaN parameter (e.g. "keep the yaw") as null
    return None if math.isnan(v) else v


def _item(item: MissionItem) -> dict[str, Any]:
    params = [item.param1, item.param2, item.param3, item.param4, item.lat_e7 / 1e7, item.lon_e7 / 1e7, item.alt_m]
    return {"AMSLAltAboveTerrain": None, "Altitude": item.alt_m, "AltitudeMode": ALTITUDE_RELATIVE,
            "autoContinue": item.autocontinue, "command": item.command, "doJumpId": item.seq + 1,
            "frame": file_frame(item.frame), "params": [_number(p) for p in params], "type": "SimpleItem"}


def fence_polygon(scene: Scene, origin: GeoOrigin) -> list[list[float]]:
    """The flight volume's horizontal corners as [lat, lon], counter-clockwise
    from the south-west."""
    (x0, y0, _), (x1, y1, _) = scene.bounds.min, scene.bounds.max
    corners = np.array([[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]])
    lat, lon, _ = enu_to_geodetic(corners, origin)
    return [[float(a), float(o)] for a, o in zip(lat, lon)]


def plan_dict(mission: Mission, scene: Scene) -> dict[str, Any]:
    """The `.plan` as data."""
    plan: dict[str, Any] = {
        "fileType": "Plan", "version": 1, "groundStation": "sarpath",
        "mission": {"version": 2, "firmwareType": FIRMWARE_PX4, "vehicleType": VEHICLE_QUADROTOR,
                    "cruiseSpeed": scene.vehicle.speed, "hoverSpeed": scene.vehicle.speed,
                    "globalPlanAltitudeMode": ALTITUDE_RELATIVE,
                    "plannedHomePosition": list(mission.home), "items": [_item(i) for i in mission.items]},
        "geoFence": {"circles": [], "polygons": [{"inclusion": True, "polygon": fence_polygon(scene, mission.origin),
                                                  "version": 1}], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
    }
    if mission.indoor:
        plan["sarpath"] = {"indoor": True, "note": mission.note}
    return plan


def write_plan(mission: Mission, scene: Scene, path: str | Path) -> Path:
    """Write `mission` over `scene` as a QGroundControl `.plan`."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(plan_dict(mission, scene), indent=4, allow_nan=False) + "\n", encoding="utf-8")
    return path
