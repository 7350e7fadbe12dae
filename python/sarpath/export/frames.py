"""The frames sarpath's outputs are written in (docs/frames.md).

A scene is ENU: x east, y north, z up, in metres; a yaw is measured from
east (+x), counter-clockwise, as ROS' REP-103 has it. MAVLink's local frame
(`MAV_FRAME_LOCAL_NED`) is NED: x north, y east, z down, and a yaw is
measured from north, clockwise. A scene with an `origin` (WGS84 degrees
and ellipsoid height) places its ENU frame on the Earth, tangent there."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
import pymap3d

if TYPE_CHECKING:
    from sarpath.scenario.schema import GeoOrigin, Scene

_F64 = npt.NDArray[np.float64]


def enu_to_ned(v: npt.ArrayLike) -> _F64:
    """Points or vectors (..., 3) from ENU to NED: the axes swap and z turns
    over. The map is its own inverse."""
    a = np.asarray(v, dtype=np.float64)
    out: _F64 = np.stack([a[..., 1], a[..., 0], -a[..., 2]], axis=-1)
    return out


ned_to_enu = enu_to_ned


def enu_yaw_to_ned(yaw_deg: npt.ArrayLike) -> _F64:
    """A yaw from east counter-clockwise (deg) as one from north clockwise,
    in (-180, 180]. The map is its own inverse."""
    ned = 90.0 - np.asarray(yaw_deg, dtype=np.float64)
    out: _F64 = -((-ned + 180.0) % 360.0 - 180.0)
    return out


ned_yaw_to_enu = enu_yaw_to_ned


def enu_to_geodetic(points_enu: npt.ArrayLike, origin: "GeoOrigin") -> tuple[_F64, _F64, _F64]:
    """Points (..., 3) of the scene's ENU frame as WGS84 latitude, longitude
    (deg) and ellipsoid height (m), each of shape (...)."""
    p = np.asarray(points_enu, dtype=np.float64)
    lat, lon, alt = pymap3d.enu2geodetic(p[..., 0], p[..., 1], p[..., 2], origin.lat, origin.lon, origin.alt)
    return np.asarray(lat, np.float64), np.asarray(lon, np.float64), np.asarray(alt, np.float64)


def geodetic_to_enu(lat: npt.ArrayLike, lon: npt.ArrayLike, alt: npt.ArrayLike, origin: "GeoOrigin") -> _F64:
    """WGS84 latitude, longitude (deg) and ellipsoid height (m) as points
    (..., 3) of the scene's ENU frame."""
    e, n, u = pymap3d.geodetic2enu(np.asarray(lat, np.float64), np.asarray(lon, np.float64),
                                   np.asarray(alt, np.float64), origin.lat, origin.lon, origin.alt)
    out: _F64 = np.stack(np.broadcast_arrays(e, n, u), axis=-1).astype(np.float64)
    return out


def parse_origin(text: str) -> "GeoOrigin":
    """`LAT,LON,ALT` (degrees, degrees, metres), as `--origin` takes it; a
    ValueError of one line naming the bad part."""
    from pydantic import ValidationError

    from sarpath.scenario.schema import GeoOrigin

    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 3:
        raise ValueError(f"origin must be LAT,LON,ALT (three numbers, e.g. 41.178,-8.608,100), got {text!r}")
    try:
        return GeoOrigin(lat=values[0], lon=values[1], alt=values[2])
    except ValidationError as e:
        raise ValueError(f"origin {text!r}: {e.errors()[0]['msg']}") from None


def require_origin(scene: "Scene", origin: "GeoOrigin | None" = None) -> "GeoOrigin":
    """The origin a geodetic export uses: `origin` when given (the command
    line's `--origin`), else the scene's; a ValueError of one line when
    there is neither."""
    found = origin if origin is not None else scene.origin
    if found is None:
        raise ValueError(f"scene {scene.name!r} has no geodetic origin: add `origin: {{lat, lon, alt}}` "
                         "to the scene or pass --origin LAT,LON,ALT")
    return found
