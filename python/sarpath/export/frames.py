"""The frames sarpath's outputs are written in (docs/frames.md).

A scene is ENU: x east, y north, z up, in metres; a yaw is measured from
east (+x), counter-clockwise, as ROS' REP-103 has it. MAVLink's local frame
(`MAV_FRAME_LOCAL_NED`) is NED: x north, y east, z down, and a yaw is
measured from north, clockwise."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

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
