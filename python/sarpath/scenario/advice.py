"""What a scene asks of its sensor that the sensor cannot give, in plain
words: said before a flight (`sarpath run`) and in the reason a failed
flight gives.

With unknown space occupied a voxel is free to the planner only when the
scans have shown every cell within the vehicle's radius free. A rigid 2D
laser sees one plane of cells, never the room above and below it that the
vehicle's body needs, so the vehicle cannot leave the start: the audit's
rigid level Hokuyo flew 0.0 km that way (docs/reliability.md). With
unknown space free the same laser lets the vehicle fly, but the planner
takes what the plane never sees, above and below it, as free: a rigid level
Hokuyo flying fr_079 blind climbed into a ceiling 0.3 m over its centre.
A laser of a narrow field of view leaves the sides unseen in the same way:
a spinning Hokuyo of 60 deg and 4 m flying a generated rooms site (seed 77)
blind with unknown space free hit a wall it had not seen (-0.026 m).
"""

from __future__ import annotations

from sarpath.scenario.schema import Scene


def builds_map(scene: Scene, map_mode: str | None = None) -> bool:
    """Whether the flight builds its map from its scans (not the true map)."""
    return (map_mode or scene.map.mode) == "sensor"


def blind_policy(scene: Scene, map_mode: str | None = None) -> bool:
    """Whether the flight builds its map with unknown space occupied."""
    # OctoMapSettings: its fields are made at run time from the core's declaration
    unknown = scene.mapping.unknown  # type: ignore[attr-defined]
    return builds_map(scene, map_mode) and unknown == "occupied"


def _planar_layers(scene: Scene, map_mode: str | None) -> float | None:
    """The cell layers the vehicle's body spans when a flight builds its map
    with a rigid 2D laser, which sees one of them; None when the sensor is
    not one, or the body lies within a cell or two that the plane covers."""
    # the sensors' parameter models are made at run time from the core's declaration
    sensor = scene.sensor.params  # type: ignore[attr-defined]
    if not builds_map(scene, map_mode) or sensor.type != "hokuyo" or sensor.mount.spin is not None:
        return None
    layers = 2 * scene.vehicle.radius / scene.grid.resolution
    return layers if layers >= 2 else None


def unseen_body(scene: Scene, map_mode: str | None = None) -> str | None:
    """Why the vehicle cannot leave the start, when the scene's sensor can
    never show the room its body needs free; None when it can."""
    layers = _planar_layers(scene, map_mode)
    if layers is None or not blind_policy(scene, map_mode):
        return None
    return (f"with unknown space occupied, a voxel is free only once every cell within the vehicle's radius "
            f"({scene.vehicle.radius:g} m) has been seen free, and a rigid 2D laser sees one plane of "
            f"{scene.grid.resolution:g} m cells, never the {layers:.0f} layers the body spans: the vehicle will "
            "not leave the start. Give the laser's mount a spin (sensor.mount.spin) or use --sensor lidar3d; "
            "--unknown free flies, but takes the space the plane never sees as free")


def unseen_reach(scene: Scene, map_mode: str | None = None) -> str | None:
    """What a flight risks when its rigid 2D laser never sees the space its
    body reaches into and unknown space counts as free; None when it sees it
    or unknown space is kept out of."""
    layers = _planar_layers(scene, map_mode)
    if layers is None or blind_policy(scene, map_mode):
        return None
    return (f"with unknown space free, the planner takes what a rigid 2D laser's one plane never sees as free, "
            f"and the vehicle's body ({scene.vehicle.radius:g} m radius, {layers:.0f} layers of "
            f"{scene.grid.resolution:g} m cells) reaches above and below that plane: a ceiling, lintel, beam or "
            "floor no beam has reached can be hit, more so where the vehicle climbs or sinks. Give the laser's "
            "mount a spin (sensor.mount.spin) or use --sensor lidar3d")


#: a 2D laser seeing less of the circle around it than this leaves the sides unseen
NARROW_FOV_DEG = 180.0


def narrow_view(scene: Scene, map_mode: str | None = None) -> str | None:
    """What a flight risks when its 2D laser sees less than half the circle
    around it and unknown space counts as free; None otherwise."""
    sensor = scene.sensor.params  # type: ignore[attr-defined]
    if not builds_map(scene, map_mode) or blind_policy(scene, map_mode) or sensor.type != "hokuyo" or \
            sensor.fov_deg >= NARROW_FOV_DEG:
        return None
    return (f"with unknown space free and a laser that sees {sensor.fov_deg:g} deg of the circle around it, the "
            "planner routes through space beside and behind the vehicle that no beam has reached: an obstacle "
            "there can be hit where the path turns into it. Widen sensor.fov_deg or keep unknown space out "
            "(--unknown occupied)")


def never_left(scene: Scene, map_mode: str | None = None) -> str:
    """Said after a failed flight's reason when the vehicle never left the
    start with unknown space occupied."""
    why = ("which a rigid 2D laser's one plane never does (spin its mount, use a 3D lidar, or leave unknown space "
           "free)" if unseen_body(scene, map_mode) else "and they never showed that room around it")
    return ("the vehicle never left the start: with unknown space occupied, the scans must show every cell within "
            f"its radius ({scene.vehicle.radius:g} m) free, {why}")
