"""A flight as a mission (`sarpath.export.mission`), written as a
QGroundControl `.plan` and as `QGC WPL 110` text, and read back by readers
sarpath did not write: MAVSDK's `import_qgroundcontrol_mission` (its
in-process C core; the importer needs a connected system, so a second
MAVSDK instance plays the autopilot over a local UDP port) and pymavlink's
`mavwp`."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from pymavlink import mavwp

from mavlink_ends import free_port
from sarpath.export.mission import (INDOOR_NOTE, NAV_LAND, NAV_TAKEOFF, NAV_WAYPOINT, is_indoor,
                                    mission_from_flight, reduce_path)
from sarpath.export.qgc import write_plan
from sarpath.export.wpl import write_wpl
from sarpath.loop import fly
from sarpath.scenario import load_scene
from sarpath.sim import GroundTruth

ORIGIN = {"lat": 41.178, "lon": -8.608, "alt": 100.0}


@pytest.fixture(scope="module")
def flown():
    """The demo scene placed on the Earth, flown blind: 56 points."""
    scene = load_scene("demo").replace(origin=ORIGIN)
    return scene, fly(scene, map_mode="sensor", seed=0)


@pytest.fixture(scope="module")
def mission(flown):
    scene, result = flown
    return mission_from_flight(result, scene)


@pytest.fixture(scope="module")
def truth(flown):
    return GroundTruth.of(flown[0])


@pytest.fixture(scope="module")
def roofed():
    """The demo scene with a slab over its start."""
    scene = load_scene("demo")
    roof = {"type": "box", "center": [scene.start[0], scene.start[1], 4.8], "size": [2.0, 2.0, 0.2]}
    return scene.replace(origin=ORIGIN, obstacles=[*scene.obstacles, roof])


@pytest.fixture(scope="module")
def mission_raw():
    """MAVSDK's mission_raw plugin on a ground station connected to a
    second MAVSDK acting as the autopilot."""
    import mavsdk
    from mavsdk.plugins.mission_raw import MissionRaw

    port = free_port()
    config = mavsdk.Configuration.create_with_component_type
    with mavsdk.Mavsdk(config(mavsdk.ComponentType.AUTOPILOT)) as autopilot, \
            mavsdk.Mavsdk(config(mavsdk.ComponentType.GROUND_STATION)) as station:
        autopilot.add_any_connection(f"udpout://127.0.0.1:{port}")
        station.add_any_connection(f"udpin://127.0.0.1:{port}")
        system = station.first_autopilot(10.0)
        assert system is not None, "the MAVSDK autopilot did not show up"
        yield MissionRaw(system)


def _legs(scene, mission) -> tuple[np.ndarray, np.ndarray]:
    """The legs the mission flies: the takeoff climb, the waypoints, the move over the goal."""
    p = np.vstack([scene.start, mission.items_enu])
    return p[:-1], p[1:]


# ---- the reduction ------------------------------------------------------------


@st.composite
def paths_on_the_flight(draw, trajectory):
    """A path along the flown one: its points, and points drawn on its legs
    (each leg of it lies on a free leg, so is free)."""
    out = [trajectory[0]]
    for a, b in zip(trajectory[:-1], trajectory[1:]):
        for f in sorted(draw(st.lists(st.floats(0.01, 0.99), max_size=3))):
            out.append(a + f * (b - a))
        out.append(b)
    return np.asarray(out)


@given(data=st.data())
def test_the_reduced_path_keeps_the_ends_and_clears_every_leg(flown, truth, data):
    path = data.draw(paths_on_the_flight(flown[1].trajectory))
    kept = reduce_path(path, truth)
    assert kept[0] == 0 and kept[-1] == len(path) - 1
    assert len(kept) <= len(path)
    assert np.all(np.diff(kept) > 0)  # a subsequence of the input
    assert np.all(truth.segments_free(path[kept[:-1]], path[kept[1:]]))


@given(walk=st.lists(st.tuples(st.floats(1, 19), st.floats(1, 11), st.floats(0.6, 4.4)), min_size=1, max_size=30))
def test_in_an_empty_volume_any_path_is_one_leg(walk):
    scene = load_scene("demo").replace(obstacles=[])
    kept = reduce_path(np.asarray(walk), GroundTruth.of(scene))
    assert kept.tolist() == ([0] if len(walk) == 1 else [0, len(walk) - 1])


def test_a_path_through_a_wall_is_refused(flown, truth):
    scene = flown[0]
    through = np.array([scene.start, [scene.goal[0], scene.start[1], scene.start[2]]])
    assert not truth.segments_free(through[:1], through[1:])[0]
    with pytest.raises(ValueError, match="is not free on the true scene"):
        reduce_path(through, truth)


# ---- the mission ----------------------------------------------------------------


def test_the_mission_takes_off_flies_the_reduced_path_and_lands_at_the_goal(flown, mission, truth):
    scene, result = flown
    assert mission.flown_count == len(result.trajectory) and mission.reduced_count <= mission.flown_count
    assert mission.reduced_count < mission.flown_count  # a blind flight has points to spare
    commands = [i.command for i in mission.items]
    assert commands == [NAV_TAKEOFF] + [NAV_WAYPOINT] * (mission.reduced_count - 1) + [NAV_LAND]
    assert [i.seq for i in mission.items] == list(range(len(mission.items)))
    # above home: the start is at 0, so an item's altitude is its z over the start's (to curvature, a few um here)
    alts = np.array([i.alt_m for i in mission.items])
    z = mission.items_enu[:, 2] - scene.start[2]
    assert alts[:-1] == pytest.approx(z[:-1], abs=1e-4) and alts[-1] == 0.0
    assert alts[0] == pytest.approx(alts[1])  # the takeoff climbs to the first waypoint's altitude
    np.testing.assert_allclose(mission.items_enu[0, :2], scene.start[:2])
    np.testing.assert_allclose(mission.items_enu[-1, :2], scene.goal[:2])
    np.testing.assert_allclose(mission.waypoints_enu[[0, -1]], result.trajectory[[0, -1]])
    assert np.all(truth.segments_free(*_legs(scene, mission)))
    assert not mission.indoor and mission.note == ""
    assert mission.home[:2] == pytest.approx((ORIGIN["lat"], ORIGIN["lon"]), abs=1e-3)


def test_a_takeoff_altitude_given_is_kept(flown):
    scene, result = flown
    mission = mission_from_flight(result, scene, takeoff_alt=2.5)
    assert mission.items[0].alt_m == 2.5 and mission.items_enu[0, 2] == pytest.approx(scene.start[2] + 2.5)


def test_without_an_origin_every_geodetic_export_fails_in_one_line_naming_origin(flown):
    scene, result = flown
    with pytest.raises(ValueError) as e:
        mission_from_flight(result, scene.replace(origin=None))
    assert "no geodetic origin" in str(e.value) and "origin: {lat, lon, alt}" in str(e.value)
    assert "\n" not in str(e.value)
    # an origin given stands in for the scene's
    placed = mission_from_flight(result, scene.replace(origin=None), load_scene("demo").replace(origin=ORIGIN).origin)
    assert placed.items == mission_from_flight(result, scene).items


def test_a_roof_over_the_start_makes_the_scene_indoors(flown, roofed):
    assert not is_indoor(flown[0])
    assert is_indoor(roofed)
    declared = roofed.replace(origin={**ORIGIN, "indoor": False})
    assert not is_indoor(declared)
    assert is_indoor(flown[0].replace(origin={**ORIGIN, "indoor": True}))


# ---- the .plan ------------------------------------------------------------------


def test_the_plan_has_qgcs_keys_and_values(flown, mission, tmp_path):
    scene, _ = flown
    text = write_plan(mission, scene, tmp_path / "m.plan").read_text()
    plan = json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} is not JSON"))
    assert (plan["fileType"], plan["version"], plan["groundStation"]) == ("Plan", 1, "sarpath")
    m = plan["mission"]
    assert (m["version"], m["firmwareType"], m["vehicleType"]) == (2, 12, 2)
    assert m["cruiseSpeed"] == m["hoverSpeed"] == scene.vehicle.speed
    assert m["plannedHomePosition"] == list(mission.home)
    assert [i["doJumpId"] for i in m["items"]] == list(range(1, len(mission.items) + 1))
    for item, ours in zip(m["items"], mission.items):
        assert item["type"] == "SimpleItem" and item["frame"] == 3 and item["AltitudeMode"] == 1
        assert item["autoContinue"] is True and item["AMSLAltAboveTerrain"] is None
        assert item["command"] == ours.command and item["Altitude"] == ours.alt_m
        assert len(item["params"]) == 7 and item["params"][3] is None  # the yaw left to the autopilot
        assert item["params"][4:] == [ours.lat_e7 / 1e7, ours.lon_e7 / 1e7, ours.alt_m]
    fence = plan["geoFence"]
    assert fence["version"] == 2 and fence["circles"] == []
    (polygon,) = fence["polygons"]
    assert polygon["inclusion"] is True and polygon["version"] == 1 and len(polygon["polygon"]) == 4
    lats, lons = np.array(polygon["polygon"]).T
    home_lat, home_lon, _ = mission.home
    assert lats.min() < home_lat < lats.max() and lons.min() < home_lon < lons.max()
    assert plan["rallyPoints"] == {"points": [], "version": 2}
    assert "sarpath" not in plan


def _check_imported(imported, mission):
    items = imported.mission_items
    assert [i.seq for i in items] == list(range(len(mission.items)))
    assert [i.command for i in items] == [i.command for i in mission.items]
    for got, ours in zip(items, mission.items):
        assert got.frame == 3 and got.autocontinue == 1
        # degrees x 1e7 both: within 1e-7 deg
        assert abs(got.x - ours.lat_e7) <= 1 and abs(got.y - ours.lon_e7) <= 1
        assert got.z == pytest.approx(ours.alt_m, abs=1e-5)  # a float32
        assert math.isnan(got.param4)


def test_mavsdk_imports_the_plan(flown, mission, mission_raw, tmp_path):
    path = write_plan(mission, flown[0], tmp_path / "m.plan")
    imported = mission_raw.import_qgroundcontrol_mission(str(path))
    _check_imported(imported, mission)
    assert len(imported.geofence_items) == 4 and len(imported.rally_items) == 0


def test_an_indoor_plan_says_so_and_mavsdk_still_imports_it(flown, roofed, mission_raw, tmp_path):
    indoor = mission_from_flight(flown[1], roofed)
    assert indoor.indoor and indoor.note == INDOOR_NOTE
    path = write_plan(indoor, roofed, tmp_path / "indoor.plan")
    assert json.loads(path.read_text())["sarpath"] == {"indoor": True, "note": INDOOR_NOTE}
    _check_imported(mission_raw.import_qgroundcontrol_mission(str(path)), indoor)


# ---- the WPL --------------------------------------------------------------------


def _load_wpl(path) -> list:
    loader = mavwp.MAVWPLoader()
    loader.load(str(path))
    return loader.wpoints


def test_pymavlink_reads_the_wpl_home_first(mission, tmp_path):
    path = write_wpl(mission, tmp_path / "m.waypoints")
    assert path.read_text().splitlines()[0] == "QGC WPL 110"
    home, *items = _load_wpl(path)
    assert (home.seq, home.current, home.frame, home.command) == (0, 1, 0, NAV_WAYPOINT)
    assert (home.x, home.y, home.z) == pytest.approx(mission.home, abs=1e-6)
    assert [w.seq for w in items] == list(range(1, len(mission.items) + 1))
    assert [w.command for w in items] == [i.command for i in mission.items]
    for got, ours in zip(items, mission.items):
        assert got.frame == 3 and got.current == 0 and got.autocontinue == 1
        assert abs(got.x * 1e7 - ours.lat_e7) <= 1 and abs(got.y * 1e7 - ours.lon_e7) <= 1
        assert got.z == pytest.approx(ours.alt_m, abs=1e-6)
        assert math.isnan(got.param4)


def test_an_indoor_wpl_says_so_in_a_comment(flown, roofed, tmp_path):
    indoor = mission_from_flight(flown[1], roofed)
    path = write_wpl(indoor, tmp_path / "indoor.waypoints")
    assert path.read_text().splitlines()[1] == f"# {INDOOR_NOTE}"
    home, *items = _load_wpl(path)
    assert home.comment.strip() == INDOOR_NOTE and len(items) == len(indoor.items)


def test_a_mission_whose_takeoff_or_landing_would_hit_is_refused(flown, roofed):
    scene, result = flown
    with pytest.raises(ValueError, match="the takeoff's climb, .* is not free on the true scene"):
        mission_from_flight(result, roofed, takeoff_alt=3.0)  # into the roof
    short = dataclasses.replace(result, trajectory=result.trajectory[:2])  # a flight stopped behind the wall
    with pytest.raises(ValueError, match="the move over the goal, to land"):
        mission_from_flight(short, scene)


def test_a_flight_that_did_not_reach_the_goal_is_refused_first_with_its_reason(flown):
    scene, result = flown
    failed = dataclasses.replace(result, success=False, reason="no path found in 50 consecutive iterations")
    with pytest.raises(ValueError, match=r"the flight did not reach the goal \(no path found in 50 consecutive"):
        mission_from_flight(failed, scene)
