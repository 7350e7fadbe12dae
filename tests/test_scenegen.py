"""Tests for sarpath.scenegen and `sarpath scene new`."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from sarpath.cli import app
from sarpath.scenario import SceneError, load_scene
from sarpath.reference import check_solvable
from sarpath.scenegen import DEFAULT_SIZES, KINDS, generate, parse_size, voxel_connected
from sarpath.sim import GroundTruth, check_endpoints

runner = CliRunner()
#: sizes the tests draw each kind at: the defaults, small for the newer kinds
SIZES = {**DEFAULT_SIZES, "maze": (10.0, 10.0, 3.0), "building": (12.0, 14.0, 5.0), "cave": (12.0, 16.0, 4.0)}
BEFORE_THE_MOVE = Path(__file__).parent / "data" / "scenegen"


def _without_entries(text: str, keys: tuple[str, ...]) -> str:
    """The YAML text without the top-level entries ``keys`` (a key's line
    and the indented lines under it)."""
    pattern = rf"^(?:{'|'.join(keys)}):.*\n(?:[ -].*\n)*"
    return re.sub(pattern, "", text, flags=re.MULTILINE)


@pytest.mark.parametrize("name,kind,seed,size", [
    ("forest-0", "forest", 0, None), ("rubble-1", "rubble", 1, None), ("rooms-2", "rooms", 2, None),
    ("forest-3-30x20x5", "forest", 3, (30, 20, 5)), ("rooms-1-12x12x3", "rooms", 1, (12, 12, 3)),
])
def test_same_files_as_before_the_move(tmp_path, name, kind, seed, size):
    """The files the single-module generator wrote (tests/data/scenegen)
    come again, byte for byte, but for the laser, the mapping and the
    reference length, which the package adds on purpose."""
    added = ("sensor", "mapping", "reference_length")
    now = generate(kind, seed, size).dump(tmp_path / f"{name}.yaml").read_text()
    before = (BEFORE_THE_MOVE / f"{name}.yaml").read_text()
    assert _without_entries(now, added) == _without_entries(before, added)
    assert "\nobstacles:\n- {type:" in now and "\nplanners:\n" in _without_entries(now, added)


@pytest.mark.parametrize("kind", KINDS)
def test_same_seed_same_file(tmp_path, kind):
    a = generate(kind, 5, SIZES[kind]).dump(tmp_path / "a.yaml").read_bytes()
    b = generate(kind, 5, SIZES[kind]).dump(tmp_path / "b.yaml").read_bytes()
    c = generate(kind, 6, SIZES[kind]).dump(tmp_path / "c.yaml").read_bytes()
    assert a == b and a != c


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", [0, 1])
def test_solvable_and_well_formed(kind, seed):
    s = generate(kind, seed, SIZES[kind])
    assert s.name == f"{kind}-{seed}" and f"seed {seed}" in s.description
    X, Y, Z = SIZES[kind]
    assert s.bounds.min == (0.0, 0.0, 0.5) and s.bounds.max == (X, Y, Z - 0.5)
    assert len(s.obstacles) >= 10 and s.vehicle.radius == 0.5
    # start and goal at opposite ends of the long side, in free space
    assert s.start[1] < 0.2 * Y and s.goal[1] > 0.8 * Y
    check_endpoints(GroundTruth.of(s))
    assert voxel_connected(s)
    check_solvable(s)
    assert s.preset("prm")["n_samples"] >= 300
    assert s.sensor.params.mount.spin is not None and s.mapping.max_range == 6.0 and s.reference_length > 0


def test_kinds_look_like_their_names():
    forest = generate("forest", 2)
    upright = [o for o in forest.obstacles if o.size[2] > forest.bounds.max[2]]
    lying = [o for o in forest.obstacles if o.size[0] > 2.5 and o.size[2] < 1.0]
    assert len(upright) >= 20 and len(lying) >= 1
    rubble = generate("rubble", 2)
    assert all(o.type == "oriented_box" for o in rubble.obstacles)
    assert max(o.center[2] for o in rubble.obstacles) < rubble.bounds.max[2]
    rooms = generate("rooms", 2)
    walls = [o for o in rooms.obstacles if o.type == "box"]
    assert len(walls) >= 8 and all(o.size[2] > rooms.bounds.max[2] + 0.5 for o in walls)


def test_size_and_direction():
    s = generate("forest", 1, size=(40, 20, 6))
    assert s.bounds.max == (40.0, 20.0, 5.5)
    assert s.start[0] < 5 and s.goal[0] > 35 and math.isclose(s.start[1], 10.0)
    s = generate("rooms", 1, size=(12, 12, 3))
    assert s.bounds.max == (12.0, 12.0, 2.5) and s.start[2] <= 1.5


def test_retries_from_the_same_stream_then_gives_up():
    calls = []

    def fail_twice(scene):
        calls.append(scene)
        if len(calls) <= 2:
            raise SceneError("not yet")

    s = generate("rubble", 4, checker=fail_twice)
    assert len(calls) == 3 and s.replace(reference_length=None).model_dump() == calls[2].model_dump()
    assert calls[0].model_dump() != calls[2].model_dump() and s.reference_length > 0
    # deterministic: the same seed gives the same third draw
    calls.clear()
    assert generate("rubble", 4, checker=fail_twice).model_dump() == s.model_dump()
    with pytest.raises(SceneError, match="could not generate a solvable rooms scene from seed 3 in 4 tries"):
        generate("rooms", 3, max_tries=4, checker=lambda sc: (_ for _ in ()).throw(SceneError("no")))


def test_fallback_check_catches_a_closed_goal():
    s = generate("forest", 0)
    g = np.asarray(s.goal)
    cage = [{"type": "box", "center": (g + d * 1.5).tolist(), "size": [3.2 if d[0] == 0 else 0.2,
                                                                        3.2 if d[1] == 0 else 0.2,
                                                                        3.2 if d[2] == 0 else 0.2]}
            for d in np.vstack([np.eye(3), -np.eye(3)])]
    closed = s.replace(obstacles=[*s.obstacles, *cage])
    assert not voxel_connected(closed)
    with pytest.raises(SceneError, match="unsolvable"):
        check_solvable(closed)
    check_solvable(s)


def test_bad_arguments():
    with pytest.raises(ValueError, match="unknown scene kind 'lava'"):
        generate("lava", 0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="non-negative integer"):
        generate("forest", -1)
    with pytest.raises(ValueError, match="at least 8 x 8 x 2.5 m"):
        generate("forest", 0, size=(4, 40, 6))
    assert parse_size("40x20x6") == (40.0, 20.0, 6.0) and parse_size("12.5X30x4") == (12.5, 30.0, 4.0)
    for bad in ("40x20", "axbxc", "0x10x5", "10x10x-1"):
        with pytest.raises(ValueError, match="XxYxZ|X x Y x Z"):
            parse_size(bad)


def test_cli_scene_new(tmp_path):
    out = tmp_path / "sub" / "forest.yaml"
    r = runner.invoke(app, ["scene", "new", "--kind", "forest", "--seed", "3", "--size", "30x20x5", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "wrote" in r.output and "forest-3" in r.output
    s = load_scene(out)
    assert s.bounds.max == (30.0, 20.0, 4.5)
    assert out.read_bytes() == generate("forest", 3, (30, 20, 5)).dump(tmp_path / "x.yaml").read_bytes()
    r = runner.invoke(app, ["scene", "new", "--kind", "rooms", "-o", str(tmp_path / "r.yaml")])
    assert r.exit_code == 0 and load_scene(tmp_path / "r.yaml").name == "rooms-0"


def test_cli_scene_new_errors(tmp_path):
    r = runner.invoke(app, ["scene", "new", "--kind", "lava", "-o", str(tmp_path / "x.yaml")])
    assert r.exit_code == 2 and "unknown scene kind" in r.output
    r = runner.invoke(app, ["scene", "new", "--kind", "forest", "--size", "3x4", "-o", str(tmp_path / "x.yaml")])
    assert r.exit_code == 2 and "size" in r.output
    assert not (tmp_path / "x.yaml").exists()


def test_generated_scene_flies():
    from sarpath.loop import fly

    assert fly(generate("rooms", 1), "prm", seed=0).success



def test_every_generated_scene_can_be_flown_blind_and_knows_its_reference(tmp_path):
    """The thesis scenes' spinning Hokuyo with 6 m beams, not the rigid level
    one; the reference length computed once and written in the file."""
    path = generate("rubble", 0, (10, 10, 3)).dump(tmp_path / "r.yaml")
    s = load_scene(path)
    laser = s.sensor.params
    assert laser.type == "hokuyo" and laser.mount.spin is not None
    assert laser.mount.spin.rate_hz == 1.0 and laser.mount.spin.axis == (1.0, 0.0, 0.0)
    assert s.mapping.max_range == 6.0
    from sarpath.reference import reference_path

    assert s.reference_length == pytest.approx(reference_path(s).length, abs=0.005)


def test_kinds_without_options_say_so(tmp_path):
    with pytest.raises(ValueError, match="kind forest takes no options, got 'corridor'"):
        generate("forest", 0, options={"corridor": 2})
    r = runner.invoke(app, ["scene", "new", "--kind", "rooms", "--option", "doors", "-o", str(tmp_path / "x.yaml")])
    assert r.exit_code == 2 and "--option expects key=value, got 'doors'" in r.output


def test_scene_options_can_be_spelt_as_run_spells_parameters(tmp_path):
    # `sarpath run` takes --set key=value; a user typing it on `scene new` gets the option set.
    files = {}
    for flag in ("--option", "--set"):
        files[flag] = tmp_path / f"maze{flag}.yaml"
        r = runner.invoke(app, ["scene", "new", "--kind", "maze", "--seed", "4", "--size", "10x10x2.5", flag,
                                "cells=3x3", "-o", str(files[flag])])
        assert r.exit_code == 0, r.output
    assert "cells=3x3" in files["--set"].read_text()
    assert files["--set"].read_text() == files["--option"].read_text()


# ---- the newer kinds ------------------------------------------------------------


@pytest.mark.parametrize("kind,seed,size,options", [
    ("maze", 2, (12, 9, 2.5), {"corridor": 1.4}),
    ("maze", 3, (9, 9, 6), {"levels": 2, "cells": "3x3"}),
    ("building", 2, (14, 12, 7.5), {"storeys": 3, "collapsed": 2}),
    ("cave", 2, (16, 12, 5), {"voxel": 0.4, "branches": 1}),
])
def test_newer_kinds_at_other_sizes_and_options(kind, seed, size, options):
    s = generate(kind, seed, size, options=options)
    assert s.bounds.max == (size[0], size[1], size[2] - 0.5)
    assert all(f"{k}={v}" in s.description for k, v in options.items())
    check_solvable(s)
    straight = float(np.linalg.norm(np.subtract(s.goal, s.start)))
    assert straight > 0.5 * max(size[:2]) and s.reference_length > straight


def test_maze_is_perfect_and_its_levels_are_joined_by_shafts():
    s = generate("maze", 4, (8, 8, 6), options={"cells": "4x4", "levels": 2, "wall": 0.25, "corridor": 1.5})
    walls = [o for o in s.obstacles if o.size[2] < 4 or o.center[2] > 3]  # not the outer walls
    inner = [o for o in walls if 0 < o.center[0] < 8 and 0 < o.center[1] < 8 and o.size[2] > 1]
    # a perfect maze of 4 x 4 cells has 24 inner edges and 15 passages on each level
    assert len(inner) == 2 * (24 - 15)
    slabs = [o for o in s.obstacles if o.size[2] == 0.25]
    assert slabs and all(o.center[2] == 3.0 for o in slabs)
    # less one shaft (the file's 0.01 m rounding leaves slits of millimetres between the pieces)
    assert sum(o.size[0] * o.size[1] for o in slabs) == pytest.approx(64 - 1.75 ** 2, abs=0.2)
    assert s.start == (1.0, 1.0, 1.44) and s.goal[:2] == (7.0, 7.0) and s.goal[2] > 3.0
    from sarpath.reference import reference_path

    assert reference_path(s).path[:, 2].max() > 3.0


def test_building_has_storeys_stairs_and_collapsed_slabs():
    s = generate("building", 1, (14, 16, 7), options={"collapsed": 2})
    slabs = [o for o in s.obstacles if o.type == "box" and o.size[2] == 0.25]
    assert slabs and {o.center[2] for o in slabs} == {3.5}
    tilted = [o for o in s.obstacles if o.type == "oriented_box" and abs(o.rpy[1]) > 20]
    assert len(tilted) >= 2  # the stair flight and the collapsed parts
    assert s.start[2] < 3.5 < s.goal[2]


def test_cave_is_rock_boxes_around_a_tunnel():
    s = generate("cave", 1, (12, 16, 4), options={"radius": 1.6, "voxel": 0.25})
    assert all(o.type == "box" for o in s.obstacles) and 50 < len(s.obstacles) <= 20_000
    rock = sum(float(np.prod(o.size)) for o in s.obstacles)
    assert 0.6 * 12 * 16 * 4 < rock < 0.97 * 12 * 16 * 4


@pytest.mark.parametrize("kind,size,options,message", [
    ("maze", None, {"corridor": 1.2},
     "maze option corridor 1.2 m is narrower than the vehicle can fly: at least 1.27 m"),
    ("maze", (10, 10, 3), {"cells": "8x8"}, "maze option cells 8x8 leaves corridors 1.05 m wide"),
    ("maze", (10, 10, 2.5), {"levels": 2}, "maze option levels 2 leaves 1.05 m between the slabs"),
    ("maze", None, {"cells": "8by8"}, "maze option cells must be auto or two cell counts"),
    ("maze", None, {"corridor": "wide"}, "maze option corridor must be a number of metres, got 'wide'"),
    ("maze", None, {"levels": "0"}, "maze option levels must be from 1 to 8, got '0'"),
    ("maze", None, {"corridors": 2},
     "unknown option 'corridors' for kind maze (its options: cells, corridor, levels, wall)"),
    ("building", None, {"storeys": 3}, "building option storeys 3 makes storeys 2.33 m high"),
    ("building", None, {"collapsed": 1.5}, "building option collapsed must be a whole number, got 1.5"),
    ("cave", None, {"radius": 1.0}, "cave option radius 1 m leaves the tunnel 0.43 m wide"),
    ("cave", None, {"radius": 10}, "cave option radius 10 m does not fit a site 24 m wide"),
    ("cave", None, {"voxel": 0.1}, "cave option voxel must be from 0.2 to 1 m, got 0.1"),
])
def test_options_are_checked(kind, size, options, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        generate(kind, 0, size, options=options)


def test_cli_scene_new_with_options(tmp_path):
    out = tmp_path / "maze.yaml"
    r = runner.invoke(app, ["scene", "new", "--kind", "maze", "--seed", "1", "--size", "10x10x3",
                            "--option", "corridor=1.5", "--option", "cells=4x4", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "reference length" in r.output
    assert "cells=4x4 corridor=1.5 levels=1 wall=0.2" in load_scene(out).description
    r = runner.invoke(app, ["scene", "new", "--kind", "maze", "--option", "corridor=0.9",
                            "-o", str(tmp_path / "x.yaml")])
    assert r.exit_code == 2 and "maze option corridor 0.9 m is narrower than the vehicle" in " ".join(r.output.split())
    r = runner.invoke(app, ["scene", "new", "--kind", "cave", "--option", "size=3", "-o", str(tmp_path / "x.yaml")])
    assert r.exit_code == 2 and "its options: radius, branches, voxel" in " ".join(r.output.split())
    assert not (tmp_path / "x.yaml").exists()


def test_cli_scene_kinds_lists_every_kind_and_option():
    r = runner.invoke(app, ["scene", "kinds"])
    text = " ".join(r.output.split())
    assert r.exit_code == 0 and all(k in text for k in KINDS)
    assert "corridor = 2" in text and "storeys = 2" in text and "voxel = 0.5" in text


def test_a_site_past_the_size_limit_is_refused_before_any_work():
    with pytest.raises(ValueError, match=re.escape("size 1000 x 1000 x 6 m is 6,000,000 m^3, over the limit of "
                                                   "50,000 m^3 for a generated site (5e+07 planning voxels of 0.1 m)")):
        generate("forest", 0, (1000, 1000, 6))
    r = runner.invoke(app, ["scene", "new", "--kind", "forest", "--size", "1000x1000x6", "-o", "/tmp/never.yaml"])
    assert r.exit_code == 2 and "over the limit of 50,000 m^3" in " ".join(r.output.split())
