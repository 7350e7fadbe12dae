"""The geodetic frame: a scene's `origin` (validated, and left out of the
scene's file and hash when absent), ENU <-> WGS84 through pymap3d, and the
one-line refusal of a geodetic export without an origin."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sarpath.bench.campaign import scene_hash
from sarpath.export.frames import enu_to_geodetic, geodetic_to_enu, parse_origin, require_origin
from sarpath.scenario import SceneError, load_scene
from sarpath.scenario.schema import GeoOrigin

origins = st.builds(GeoOrigin, lat=st.floats(-85, 85), lon=st.floats(-180, 180), alt=st.floats(-100, 5000))
#: the sites sarpath flies span up to a few kilometres
points = st.lists(st.tuples(st.floats(-3000, 3000), st.floats(-3000, 3000), st.floats(-100, 500)),
                  min_size=1, max_size=20)


@given(origin=origins, enu=points)
def test_geodetic_round_trip_is_within_a_millimetre(origin, enu):
    p = np.asarray(enu)
    lat, lon, alt = enu_to_geodetic(p, origin)
    assert lat.shape == lon.shape == alt.shape == (len(p),)
    back = geodetic_to_enu(lat, lon, alt, origin)
    assert back.shape == p.shape
    assert np.max(np.linalg.norm(back - p, axis=1)) < 1e-3


def test_east_north_up_are_longitude_latitude_height():
    origin = GeoOrigin(lat=41.178, lon=-8.608, alt=100.0)
    lat, lon, alt = enu_to_geodetic([[0, 0, 0], [100, 0, 0], [0, 100, 0], [0, 0, 10]], origin)
    assert (lat[0], lon[0], alt[0]) == pytest.approx((41.178, -8.608, 100.0))
    assert lon[1] > lon[0] and lat[1] == pytest.approx(lat[0], abs=1e-6)
    assert lat[2] > lat[0] and lon[2] == pytest.approx(lon[0])
    # 100 m of latitude is about 9e-4 degrees
    assert lat[2] - lat[0] == pytest.approx(100 / 111_000, rel=0.01)
    assert alt[3] == pytest.approx(110.0)


def test_an_origin_on_the_command_line():
    assert parse_origin("41.178,-8.608,100") == GeoOrigin(lat=41.178, lon=-8.608, alt=100.0)
    assert parse_origin(" -33.9 , 151.2 , 0 ").lon == 151.2
    for text, words in [("41,8", "LAT,LON,ALT"), ("a,b,c", "LAT,LON,ALT"), ("91,0,0", "lat must be between -90"),
                        ("0,181,0", "lon must be between -180"), ("0,0,nan", "alt must be a finite number")]:
        with pytest.raises(ValueError, match=words) as e:
            parse_origin(text)
        assert "\n" not in str(e.value)


def test_the_origin_given_wins_over_the_scenes_and_none_is_refused_in_one_line():
    scene = load_scene("demo")
    with pytest.raises(ValueError) as e:
        require_origin(scene)
    assert "origin" in str(e.value) and "--origin LAT,LON,ALT" in str(e.value) and "\n" not in str(e.value)
    placed = scene.replace(origin={"lat": 10, "lon": 20, "alt": 30})
    assert require_origin(placed) == GeoOrigin(lat=10, lon=20, alt=30)
    given_origin = GeoOrigin(lat=1, lon=2, alt=3)
    assert require_origin(placed, given_origin) is given_origin


@pytest.mark.parametrize("origin, message", [
    ({"lat": 90.5, "lon": 0, "alt": 0}, "origin.lat: lat must be between -90 and 90 deg, got 90.5"),
    ({"lat": 0, "lon": -180.5, "alt": 0}, "origin.lon: lon must be between -180 and 180 deg, got -180.5"),
    ({"lat": 0, "lon": 0, "alt": float("inf")}, "origin.alt: alt must be a finite number, got inf"),
    ({"lat": 0, "lon": 0}, "origin.alt: required key is missing"),
    ({"lat": 0, "lon": 0, "alt": 0, "indoors": True}, "unknown key 'indoors' at origin"),
])
def test_a_bad_origin_names_its_field_and_value(origin, message):
    with pytest.raises(SceneError, match=message):
        load_scene("demo").replace(origin=origin)


def test_a_scene_without_origin_is_written_and_hashed_as_before(tmp_path):
    scene = load_scene("demo")
    assert "origin" not in scene.to_yaml_dict()
    assert "origin" not in scene.dump(tmp_path / "demo.yaml").read_text()
    placed = scene.replace(origin={"lat": 41.178, "lon": -8.608, "alt": 100})
    assert scene_hash(placed) != scene_hash(scene)
    assert scene_hash(placed.replace(origin=None)) == scene_hash(scene)
    # `indoor` left out is inferred, and not written
    assert placed.to_yaml_dict()["origin"] == {"lat": 41.178, "lon": -8.608, "alt": 100.0}
    again = load_scene(placed.dump(tmp_path / "placed.yaml"))
    assert again.origin == placed.origin
    indoor = scene.replace(origin={"lat": 0, "lon": 0, "alt": 0, "indoor": True})
    assert load_scene(indoor.dump(tmp_path / "indoor.yaml")).origin.indoor is True
