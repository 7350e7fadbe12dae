"""A flight as a mission an autopilot flies: its items as MAVLink's mission
protocol carries them (`MISSION_ITEM_INT`), shared by the QGroundControl
`.plan`, the `QGC WPL 110` text and the upload over MAVLink."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sarpath.export.frames import enu_to_geodetic, require_origin
from sarpath.flight import FlightResult
from sarpath.scenario.schema import GeoOrigin, Scene
from sarpath.sim import GroundTruth

_F64 = npt.NDArray[np.float64]
_I64 = npt.NDArray[np.int64]

#: MAVLink's commands a sarpath mission uses (MAV_CMD)
NAV_WAYPOINT, NAV_LAND, NAV_TAKEOFF = 16, 21, 22
#: MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: latitude and longitude in degrees x 1e7, altitude in metres above home
FRAME_GLOBAL_RELATIVE_ALT_INT = 6
#: MAV_FRAME_GLOBAL_RELATIVE_ALT: the same in the files (.plan, WPL), which hold degrees
FRAME_GLOBAL_RELATIVE_ALT = 3

INDOOR_NOTE = "for simulation only: this scene is indoors, where GPS does not work"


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


def file_frame(frame: int) -> int:
    """The frame a mission file writes for an item's `frame`: the twin in
    degrees of a frame in degrees x 1e7."""
    return FRAME_GLOBAL_RELATIVE_ALT if frame == FRAME_GLOBAL_RELATIVE_ALT_INT else frame


def reduce_path(points: npt.ArrayLike, truth: GroundTruth) -> _I64:
    """The indices of the fewest points of `points` (N, 3), found greedily,
    whose straight legs `truth` clears: from each kept point, the farthest
    later point it reaches free. The first and the last are kept.

    A leg of the path itself that is not free is refused (ValueError): a
    mission must not fly where the flight did not."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(p) == 0:
        raise ValueError("the flown path is empty: there is no mission to make of it")
    kept = [0]
    while kept[-1] < len(p) - 1:
        i = kept[-1]
        # one call per kept point, over every later point
        free = np.asarray(truth.segments_free(np.repeat(p[i:i + 1], len(p) - i - 1, axis=0), p[i + 1:]), bool)
        if not free[0]:
            raise ValueError(f"the flown path's leg {i} -> {i + 1}, {p[i].tolist()} -> {p[i + 1].tolist()}, "
                             "is not free on the true scene: no mission is made of a flight that hit something")
        kept.append(i + 1 + int(np.flatnonzero(free)[-1]))
    return np.asarray(kept, dtype=np.int64)


def is_indoor(scene: Scene, origin: GeoOrigin | None = None, truth: GroundTruth | None = None) -> bool:
    """What the origin's `indoor` says (`origin`, else the scene's), else
    whether something stands over the start (the vertical from the start
    to the flight volume's top is not free): a roof, under which GPS does
    not reach."""
    geo = origin if origin is not None else scene.origin
    if geo is not None and geo.indoor is not None:
        return geo.indoor
    truth = truth if truth is not None else GroundTruth.of(scene)
    start = np.asarray([scene.start], dtype=np.float64)
    top = start.copy()
    top[0, 2] = scene.bounds.max[2]
    return not bool(truth.segments_free(start, top)[0])


def _check_legs(points: _F64, truth: GroundTruth) -> None:
    """Refuse (ValueError) a mission whose legs beyond the reduced path's,
    the takeoff's climb and the moves onto and off the path, `truth` does
    not clear."""
    free = np.asarray(truth.segments_free(points[:-1], points[1:]), bool)
    if free.all():
        return
    k = int(np.flatnonzero(~free)[0])
    name = ("the takeoff's climb" if k == 0 else "the move over the goal, to land" if k == len(free) - 1
            else "the leg from the takeoff to the first waypoint" if k == 1 else f"leg {k}")
    raise ValueError(f"{name}, {np.round(points[k], 3).tolist()} -> {np.round(points[k + 1], 3).tolist()}, "
                     "is not free on the true scene (a lower takeoff_alt, or a flight that reached the goal)")


@dataclass(frozen=True, eq=False)
class Mission:
    """A flight as a mission: a takeoff over the start, the flown path's
    reduced waypoints, a landing at the goal. Altitudes are above home, the
    start: an item at the start's height has altitude 0."""

    #: where the scene lies on the Earth, as the mission was made with it
    origin: GeoOrigin
    #: the start: WPL's item 0, the .plan's `plannedHomePosition` (deg, deg, m of the origin's height)
    home: tuple[float, float, float]
    items: tuple[MissionItem, ...]
    #: each item's position in the scene (the landing's at the last waypoint's height, before it descends)
    items_enu: _F64
    #: the reduced path, the start first (ENU)
    waypoints_enu: _F64
    #: how many points the flown path had
    flown_count: int
    indoor: bool
    #: one line for the CLI and the files; empty outdoors
    note: str

    @property
    def reduced_count(self) -> int:
        return len(self.waypoints_enu)


def mission_from_flight(result: FlightResult, scene: Scene, origin: GeoOrigin | None = None, *,
                        takeoff_alt: float | None = None) -> Mission:
    """The mission that flies `result`'s path over `scene`: a takeoff over
    the start to the first waypoint's altitude (or `takeoff_alt`, metres
    above home), the path reduced by :func:`reduce_path` on the true scene,
    and a landing at the goal. `origin` (else the scene's) places it on the
    Earth; without one, a ValueError naming `origin`. A flight that did not
    reach the goal is refused (ValueError, with its reason)."""
    geo = require_origin(scene, origin)
    if not result.success:
        raise ValueError(f"the flight did not reach the goal ({result.reason}): a mission lands at the goal, so none "
                         "is made of a flight that did not get there")
    truth = GroundTruth.of(scene)
    flown = np.asarray(result.trajectory, dtype=np.float64).reshape(-1, 3)
    path = flown[reduce_path(flown, truth)]
    start = np.asarray(scene.start, dtype=np.float64)
    # the first waypoint after the start (a flight that never left has only the start)
    first = path[min(1, len(path) - 1)]
    climb = first[2] - start[2] if takeoff_alt is None else float(takeoff_alt)
    takeoff = np.array([start[0], start[1], start[2] + climb])
    land = np.array([scene.goal[0], scene.goal[1], path[-1, 2]])
    enu = np.vstack([takeoff, path[1:], land])
    _check_legs(np.vstack([start, enu]), truth)
    lat, lon, height = enu_to_geodetic(enu, geo)
    home_lat, home_lon, home_alt = (float(v) for v in enu_to_geodetic(start, geo))
    # above home as the autopilot measures it, along the Earth's normal (a
    # scene's z parts from it with the curvature, 8 cm a kilometre out)
    alts = height - home_alt
    # the takeoff's climb is vertical, so its altitude is the climb, or the first waypoint's to the digit
    alts[0] = alts[1] if takeoff_alt is None and len(path) > 1 else climb
    alts[-1] = 0.0  # a landing ends on the ground whatever its altitude; QGC writes 0
    commands = [NAV_TAKEOFF] + [NAV_WAYPOINT] * (len(path) - 1) + [NAV_LAND]
    items = tuple(MissionItem(seq=k, command=c, lat_e7=int(round(la * 1e7)), lon_e7=int(round(lo * 1e7)),
                              alt_m=float(a))
                  for k, (c, la, lo, a) in enumerate(zip(commands, lat, lon, alts)))
    indoor = is_indoor(scene, origin, truth)
    return Mission(origin=geo, home=(home_lat, home_lon, home_alt), items=items, items_enu=enu, waypoints_enu=path,
                   flown_count=len(flown), indoor=indoor, note=INDOOR_NOTE if indoor else "")
