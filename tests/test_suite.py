"""The generalization suite: a fixed list of at least 40 scenes from
recipes, materialised into a folder once (sarpath.scenegen.suite)."""

import json

import pytest
from typer.testing import CliRunner

from sarpath.cli import app
from sarpath.scenario import data_root, load_scene
from sarpath.scenegen.kinds import REGISTRY
from sarpath.scenegen.suite import MANIFEST, SUITE, Generated, MovingAICrop, OctoMapSite, materialise, recipe

runner = CliRunner()


def test_the_suite_lists_at_least_40_distinct_scenes_of_every_source():
    names = [e.name for e in SUITE]
    assert len(SUITE) >= 40 and len(set(names)) == len(names)
    assert len({json.dumps({k: v for k, v in recipe(e).items() if k != "name"}, sort_keys=True) for e in SUITE}) \
        == len(SUITE)
    generated = [e for e in SUITE if isinstance(e, Generated)]
    assert {e.kind for e in generated} == set(REGISTRY)
    mazes = [e for e in generated if e.kind == "maze"]
    for levels in (1, 2):
        widths = {e.options["corridor"] for e in mazes if e.options.get("levels", 1) == levels}
        assert len(widths) >= 2, f"mazes on {levels} level(s) in two corridor widths"
    assert len({e.map for e in SUITE if isinstance(e, MovingAICrop)}) >= 2
    assert len({e.map for e in SUITE if isinstance(e, OctoMapSite)}) >= 2
    for e in generated:
        X, Y, Z = e.size
        assert X <= 40 and Y <= 40 and Z <= 12, e.name
        REGISTRY[e.kind].read_options(e.options, e.size)  # the options fit the size


def test_materialise_writes_once_then_keeps(tmp_path):
    names = ["building-small-s0", "movingai-simple-q11"]
    if not (data_root() / "movingai-3d" / "Simple.3dmap").is_file():
        names = names[:1]
    first = materialise(tmp_path, names)
    assert [m.status for m in first] == ["written"] * len(names)
    for m in first:
        s = load_scene(m.path)
        assert s.name == m.name and s.reference_length > 0
    assert set(json.loads((tmp_path / MANIFEST).read_text())) == set(names)
    stamp = first[0].path.stat().st_mtime_ns
    assert [m.status for m in materialise(tmp_path, names)] == ["kept"] * len(names)
    # made again from the same recipe: the same bytes, the file left alone
    assert materialise(tmp_path, names[:1], force=True)[0].status == "unchanged"
    assert first[0].path.stat().st_mtime_ns == stamp
    first[0].path.write_text(first[0].path.read_text() + "# edited by hand\n")
    assert materialise(tmp_path, names[:1])[0].status == "written"
    assert not list(tmp_path.glob(".*.new"))


def test_cli_lists_and_names_unknown_scenes(tmp_path):
    r = runner.invoke(app, ["scene", "suite"])
    assert r.exit_code == 0 and f"{len(SUITE)} scenes" in r.output
    r = runner.invoke(app, ["scene", "suite", "--only", "maze-9", "-o", str(tmp_path)])
    assert r.exit_code == 2 and "no scene 'maze-9' in the suite" in r.output
    r = runner.invoke(app, ["scene", "suite", "--only", "building-small-s0", "-o", str(tmp_path)])
    assert r.exit_code == 0 and "1 written" in r.output, r.output
