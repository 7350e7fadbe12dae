"""Reference paths (A* + shortening on the ground-truth grid), solvability
and the `sarpath reference` command."""

import numpy as np
import pytest
from typer.testing import CliRunner

from helpers import caged_goal_scene, wall_scene
from sarpath import _core
from sarpath.cli import app
from sarpath.mapping import ground_truth_grid
from sarpath.reference import check_solvable, reference_path, write_reference_length
from sarpath.scenario import SceneError, load_scene
from sarpath.sim import GroundTruth

runner = CliRunner()


@pytest.mark.parametrize("name", ["demo", "cluttered"])
def test_reference_path_is_exact_free_and_not_longer_than_astar(name):
    scene = load_scene(name)
    truth = GroundTruth.of(scene)
    ref = reference_path(scene, truth)
    p = ref.path
    assert p.shape[1] == 3 and len(p) >= 2
    np.testing.assert_allclose(p[0], scene.start)
    np.testing.assert_allclose(p[-1], scene.goal)
    assert truth.segments_free(p[:-1], p[1:]).all()
    assert ref.length == pytest.approx(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
    assert ref.length <= ref.astar_length + 1e-9
    assert ref.length >= np.linalg.norm(np.subtract(scene.goal, scene.start)) - 1e-9
    assert ref.seconds > 0 and ref.expanded > 0


def test_shortening_helps_where_the_grid_path_zigzags():
    scene = wall_scene()
    ref = reference_path(scene)
    # Through the gap at y 6..9: the A* path bends at voxel corners, the
    # shortened one is at most a few legs and strictly shorter.
    assert len(ref.path) <= 6
    assert ref.length < ref.astar_length
    assert GroundTruth.of(scene).segments_free(ref.path[:-1], ref.path[1:]).all()


def test_check_solvable_raises_on_a_caged_goal_naming_the_scene():
    scene = caged_goal_scene()
    with pytest.raises(SceneError) as e:
        check_solvable(scene)
    msg = str(e.value)
    assert "scene 'wall' is unsolvable" in msg
    assert "start [2, 3, 2]" in msg and "goal [15, 5, 2]" in msg and "radius 0.5 m" in msg
    with pytest.raises(SceneError, match="unsolvable"):
        reference_path(scene)


@pytest.mark.parametrize("name", ["demo", "cluttered"])
def test_check_solvable_passes(name):
    check_solvable(load_scene(name))


def _dijkstra_26(occupied: np.ndarray, s: tuple, g: tuple) -> float:
    """The least 26-connected cost in voxels (1, sqrt 2, sqrt 3 a move)
    between free voxels `s` and `g`, by a plain Dijkstra written here."""
    import heapq

    moves = [(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1) if (dx, dy, dz) != (0, 0, 0)]
    best = {s: 0.0}
    todo = [(0.0, s)]
    while todo:
        d, v = heapq.heappop(todo)
        if v == g:
            return d
        if d > best[v]:
            continue
        for m in moves:
            n = (v[0] + m[0], v[1] + m[1], v[2] + m[2])
            if all(0 <= n[a] < occupied.shape[a] for a in range(3)) and not occupied[n]:
                nd = d + (m[0] ** 2 + m[1] ** 2 + m[2] ** 2) ** 0.5
                if nd < best.get(n, np.inf):
                    best[n] = nd
                    heapq.heappush(todo, (nd, n))
    return np.inf


def test_astar_on_a_grid_finds_the_least_26_connected_cost():
    scene = wall_scene(grid={"resolution": 0.25})
    grid = ground_truth_grid(GroundTruth.of(scene))
    out = _core.grid_plan(grid, list(scene.start), list(scene.goal))
    assert out["ok"]
    res, origin = grid.resolution, np.asarray(grid.origin)
    sv = tuple(np.floor((np.asarray(scene.start) - origin) / res).astype(int).tolist())
    gv = tuple(np.floor((np.asarray(scene.goal) - origin) / res).astype(int).tolist())
    least = _dijkstra_26(grid.occupancy().astype(bool).transpose(2, 1, 0), sv, gv)  # [z, y, x] -> [x, y, z]
    assert np.isfinite(least) and least > np.linalg.norm(np.subtract(gv, sv)) + 1  # the wall makes it turn
    assert out["astar_cost"] == pytest.approx(least * res, rel=1e-9)
    assert grid.segments_free(out["path"][:-1], out["path"][1:]).all()
    with pytest.raises(ValueError, match="outside the grid"):
        _core.grid_plan(grid, [-5.0, 0.0, 0.0], list(scene.goal))


SCENE_TEXT = """\
# a comment that must survive
name: wall
bounds: {min: [0, 0, 0.5], max: [20, 10, 3.5]}
start: [2, 3, 2]
goal: [18, 3, 2]   # east
goal_tolerance: 0.5
obstacles:
  - {type: box, center: [10, 3, 2], size: [0.4, 6, 4]}   # the wall
  - {type: box, center: [10, 9.5, 2], size: [0.4, 1, 4]}
"""


def test_cli_reference_prints_writes_and_plots(tmp_path):
    path = tmp_path / "wall.yaml"
    path.write_text(SCENE_TEXT)
    r = runner.invoke(app, ["reference", str(path), "--write", "--out", str(tmp_path / "fig")])
    assert r.exit_code == 0, r.output
    assert "reference length" in r.output and "A*" in r.output
    text = path.read_text()
    assert "# a comment that must survive" in text and "# the wall" in text
    scene = load_scene(path)
    ref = reference_path(scene)
    assert scene.reference_length == pytest.approx(round(ref.length, 2))
    assert (tmp_path / "fig" / "reference.png").read_bytes()[:4] == b"\x89PNG"
    # Writing again replaces the line instead of adding one.
    write_reference_length(path, 12.345)
    assert path.read_text().count("reference_length") == 1
    assert load_scene(path).reference_length == pytest.approx(12.35)


def test_cli_reference_on_an_unsolvable_scene_exits_2(tmp_path):
    path = caged_goal_scene().dump(tmp_path / "caged.yaml")
    r = runner.invoke(app, ["reference", str(path)])
    assert r.exit_code == 2
    assert "unsolvable" in r.output
