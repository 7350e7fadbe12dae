"""The thesis' scenes (window, maze, rescue) and the clustering scene (polygons)."""

from __future__ import annotations

import heapq
import inspect
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sarpath.loop import fly
from sarpath.scenario import BoxObstacle, MeshObstacle, OrientedBoxObstacle, load_scene, parse_scene
from sarpath.scenegen import voxel_connected
from sarpath.sim import GroundTruth, check_endpoints

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = REPO / "scenarios"
THESIS = ("window", "maze", "rescue")
ALL = THESIS + ("polygons",)


def distances(scene, points) -> np.ndarray:
    """Exact distance from each point to the nearest obstacle (0 inside)."""
    p = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
    return GroundTruth.of(scene).checker.segments_distance(p, p)


def fly_known(scene, planner, seed):
    """Fly on the ground-truth map (the scenes say `map: sensor`)."""
    kw = {"map_mode": "ground_truth"} if "map_mode" in inspect.signature(fly).parameters else {}
    return fly(scene, planner, seed=seed, **kw)


def only_obstacle(scene, k):
    """The scene with obstacle k alone (to measure distances to that obstacle only)."""
    return scene.replace(obstacles=[scene.obstacles[k]], faces=None, survey=None)


# ------------------------------------------------------------------ all


@pytest.mark.parametrize("name", ALL)
def test_loads_and_endpoints_clear(name):
    s = load_scene(name)
    assert s.name == name and s.vehicle.radius == 0.5 and s.grid.resolution == 0.1
    truth = GroundTruth.of(s)
    check_endpoints(truth)  # start and goal clear of the inflated obstacles
    for t in (o for o in s.obstacles if isinstance(o, MeshObstacle)):
        from sarpath.sim import is_closed_oriented

        assert is_closed_oriented(t.world_mesh()[1]), t.file


def test_generator_script_reproduces_the_files(tmp_path):
    subprocess.run([sys.executable, str(REPO / "benchmarks" / "make_builtin_scenes.py"), "--out", str(tmp_path)],
                   check=True, capture_output=True)
    made = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file())
    assert [str(p) for p in made] == sorted(
        ["maze.yaml", "polygons.yaml", "rescue.yaml", "window.yaml", "meshes/l_block.obj", "meshes/prism.obj"])
    for rel in made:
        # `sarpath reference --write` may have added a reference_length line to the files since
        keep = [line for line in (SCENARIOS / rel).read_text().splitlines() if not line.startswith("reference_length:")]
        assert (tmp_path / rel).read_text().splitlines() == keep, rel


@pytest.mark.parametrize("name", ALL)
def test_dump_roundtrip(tmp_path, name):
    s = load_scene(name)
    t = load_scene(s.dump(tmp_path / "x" / f"{name}.yaml"))
    a, b = s.model_dump(), t.model_dump()
    for d in (a, b):
        for o in d["obstacles"]:
            o.pop("file", None)
    assert a == b


THESIS_PRESETS = {
    "window": {
        "prm": {"n_samples": 50, "k_neighbours": 10},
        "gprm": {"grid_cells": [6, 8], "cell_size": 1.0, "samples_per_cell": 1, "k_neighbours": 10},
        "pprm": {"initial_samples": 50, "k_neighbours": 10, "n_paths": 2, "accept_probability": 0.5},
    },
    "maze": {
        "prm": {"n_samples": 50, "k_neighbours": 15},
        "gprm": {"grid_cells": [8, 24], "cell_size": 1.0, "samples_per_cell": 1, "k_neighbours": 15},
        "pprm": {"initial_samples": 50, "k_neighbours": 15, "n_paths": 2, "accept_probability": 0.5},
    },
    "rescue": {
        "prm": {"n_samples": 400, "k_neighbours": 15},
        "gprm": {"grid_cells": [12, 24], "cell_size": 1.0, "samples_per_cell": 1, "k_neighbours": 15},
        "pprm": {"initial_samples": 400, "k_neighbours": 15, "n_paths": 2, "accept_probability": 0.25},
    },
}


@pytest.mark.parametrize("name", THESIS)
def test_thesis_presets_and_map(name):
    s = load_scene(name)
    assert s.planners == THESIS_PRESETS[name]
    for planner, preset in THESIS_PRESETS[name].items():
        assert s.preset(planner) == preset
    assert s.map.mode == "sensor" and s.map.octomap is None and s.octomap_path() is None


@pytest.mark.parametrize("name", ["window", "rescue"])
def test_travel_along_y(name):
    s = load_scene(name)
    d = np.subtract(s.goal, s.start)
    assert abs(d[1]) > 2 * abs(d[0])
    assert s.bounds.extent[1] > 2 * s.bounds.extent[0]


def test_maze_travels_along_x():
    s = load_scene("maze")
    d = np.subtract(s.goal, s.start)
    assert abs(d[0]) > 2 * abs(d[1]) and d[0] > 0
    assert s.bounds.extent[0] > 2 * s.bounds.extent[1]


@pytest.mark.parametrize("planner", ["prm", "gprm", "pprm"])
@pytest.mark.parametrize("name", THESIS)
def test_thesis_presets_fly_it(name, planner):
    """Each thesis preset reaches the goal on the ground truth (at least 9 of seeds 0-9 for every
    planner when the scenes were made; the suite flies seeds 0-2)."""
    wins = sum(fly_known(load_scene(name), planner, seed).success for seed in range(3))
    assert wins >= 2


@pytest.mark.parametrize("name", ["demo", "cluttered", *ALL])
def test_reference_length_is_stored(name):
    s = load_scene(name)
    assert s.reference_length is not None
    assert math.dist(s.start, s.goal) <= s.reference_length


# --------------------------------------------------------------- window


def test_window_wall_spans_the_volume_and_the_window_is_high():
    s = load_scene("window")
    lo, hi, r = np.array(s.bounds.min), np.array(s.bounds.max), s.vehicle.radius
    assert 35.0 <= math.dist(s.start, s.goal) <= 40.0
    # a grid over the wall plane y = 20, covering the volume grown by the radius
    xs = np.linspace(lo[0] - r, hi[0] + r, 121)
    zs = np.linspace(lo[2] - r, hi[2] + r, 81)
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    pts = np.stack([X, np.full_like(X, 20.0), Z], -1).reshape(-1, 3)
    hole = pts[distances(s, pts) > 1e-9]
    # the only opening is the window, about 2 x 2 m
    assert len(hole) > 0
    w = hole.max(0) - hole.min(0)
    assert 1.8 <= w[0] <= 2.1 and 1.8 <= w[2] <= 2.1
    assert hole[:, 2].min() > max(s.start[2], s.goal[2]) + r  # the path must climb to it
    # GPRM's grid (6 cells of 1 m along x, centred on the vehicle) contains the window when the
    # vehicle flies the start-goal line: the window is beside that line, not off at the side
    centre_x = (hole[:, 0].min() + hole[:, 0].max()) / 2
    assert s.start[0] == s.goal[0] and abs(centre_x - s.start[0]) <= 2.0
    half = s.preset("gprm")["grid_cells"][0] * s.preset("gprm")["cell_size"] / 2
    assert s.start[0] - half <= hole[:, 0].min() and hole[:, 0].max() <= s.start[0] + half
    # start and goal on opposite sides of the wall
    assert s.start[1] < 20.0 - 1 < 20.0 + 1 < s.goal[1]
    # and the window is really the way through: the straight line is blocked
    assert not GroundTruth.of(s).segments_free(np.array(s.start), np.array(s.goal))[0]


# ----------------------------------------------------------------- maze


def octile_shortest(scene, z: float, res: float = 0.2) -> float:
    """Lower bound of the shortest path for a scene of full-height walls.

    Dijkstra with 8 neighbours over the cells whose centres are further than
    ``radius - res / sqrt(2)`` from every obstacle (a superset of the free
    space); any free path of length L has a cell path no longer than
    1.0824 L + 2 res (octile vs Euclidean), so the result is divided by it."""
    lo, hi = np.array(scene.bounds.min), np.array(scene.bounds.max)
    xs = np.arange(lo[0], hi[0] + 1e-9, res)
    ys = np.arange(lo[1], hi[1] + 1e-9, res)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    pts = np.stack([X, Y, np.full_like(X, z)], -1).reshape(-1, 3)
    free = (distances(scene, pts) > scene.vehicle.radius - res / math.sqrt(2)).reshape(X.shape)
    nx, ny = free.shape

    def cell(p):
        return int(round((p[0] - lo[0]) / res)), int(round((p[1] - lo[1]) / res))

    s, g = cell(scene.start), cell(scene.goal)
    dist = {s: 0.0}
    heap = [(0.0, s)]
    steps = [(dx, dy, math.hypot(dx, dy)) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if dx or dy]
    while heap:
        d, (i, j) = heapq.heappop(heap)
        if (i, j) == g:
            return max(0.0, (d * res - 2 * res) / 1.0824)
        if d > dist[(i, j)]:
            continue
        for dx, dy, w in steps:
            a, b = i + dx, j + dy
            if 0 <= a < nx and 0 <= b < ny and free[a, b]:
                nd = d + w
                if nd < dist.get((a, b), math.inf):
                    dist[(a, b)] = nd
                    heapq.heappush(heap, (nd, (a, b)))
    return math.inf


def test_maze_is_closed_at_the_top():
    s = load_scene("maze")
    top = s.bounds.max[2] + s.vehicle.radius
    corners = s.obstacle_geometry().box_corners()
    assert all(isinstance(o, BoxObstacle) for o in s.obstacles)  # built from axis-aligned boxes
    assert np.all(corners[:, :, 2].max(1) >= top) and np.all(corners[:, :, 2].min(1) <= 0.0)
    # so the walls cannot be flown over: plugging the opening of one cross wall (up to the wall
    # height only) disconnects start and goal, even at the top of the volume
    x, ya, yb = maze_cross_walls(s)[3]
    opening = (yb, 12.0) if ya < 1e-9 else (0.0, ya)
    plug = {"type": "box", "center": [x, sum(opening) / 2, 1.75], "size": [0.2, opening[1] - opening[0], 3.5]}
    blocked = s.replace(obstacles=[*s.obstacles, plug])
    assert voxel_connected(s) and not voxel_connected(blocked)
    z = s.bounds.max[2]
    top = s.replace(start=[*s.start[:2], z], goal=[*s.goal[:2], z])
    assert math.isfinite(octile_shortest(top, z))
    assert octile_shortest(top.replace(obstacles=blocked.obstacles), z) == math.inf


def maze_cross_walls(scene) -> list[tuple[float, float, float]]:
    """(x, y from, y to) of the walls across the maze (thin in x), west to east."""
    out = []
    for o in scene.obstacles:
        if o.size[0] < 1.0 and o.size[1] > 1.0:
            out.append((o.center[0], o.center[1] - o.size[1] / 2, o.center[1] + o.size[1] / 2))
    return sorted(out)


def test_maze_corridors_fit_a_two_metre_vehicle_and_the_way_is_long():
    s = load_scene("maze")
    # corridors and openings at least 2 m wide: a vehicle of 2 m diameter still gets through
    assert voxel_connected(s.replace(vehicle={"radius": 1.0}), resolution=0.25)
    straight = math.dist(s.start, s.goal)
    # a lower bound of the shortest path (conservative: octile steps divided by 1.0824) and the
    # near-optimal reference path: the way is 1.8 times the straight line (not 2: a PRM of 50
    # samples must thread every opening in one roadmap, see docs/scenes.md)
    shortest = octile_shortest(s, s.start[2])
    assert shortest >= 1.5 * straight
    assert shortest <= s.reference_length and s.reference_length >= 1.8 * straight
    # entrance and exit on the two x ends
    walls = maze_cross_walls(s)
    assert s.start[0] < walls[0][0] - 1 and s.goal[0] > walls[-1][0] + 1


def test_maze_cross_walls_span_the_width_with_one_opening_at_alternate_ends():
    s = load_scene("maze")
    walls = maze_cross_walls(s)
    assert 7 <= len(walls) <= 9
    # the side walls: their inner faces at y = 0 and y = W, the width W about 12 m
    sides = sorted((o for o in s.obstacles if o.size[0] > 30.0), key=lambda o: o.center[1])
    assert len(sides) == 2
    y0 = sides[0].center[1] + sides[0].size[1] / 2
    y1 = sides[1].center[1] - sides[1].size[1] / 2
    assert y0 == pytest.approx(0.0) and 11.0 <= y1 - y0 <= 12.5
    # GPRM's 24 cells along y, centred anywhere in the volume, cover the whole width
    half_y = s.preset("gprm")["grid_cells"][1] * s.preset("gprm")["cell_size"] / 2
    assert s.bounds.max[1] - half_y <= y0 and s.bounds.min[1] + half_y >= y1
    south_open = []
    for x, ya, yb in walls:
        # each cross wall is closed but for one opening at one end, 2.5-3.5 m wide
        at_south = ya > y0 + 1e-9
        assert at_south != (yb < y1 - 1e-9)
        gap = ya - y0 if at_south else y1 - yb
        assert 2.5 <= gap <= 3.5
        south_open.append(at_south)
    assert all(a != b for a, b in zip(south_open, south_open[1:]))  # alternate ends
    xs = np.array([w[0] for w in walls])
    # spaced so that GPRM's 8 m along x (4 m ahead) shows the next wall a metre or two past an opening
    half_x = s.preset("gprm")["grid_cells"][0] * s.preset("gprm")["cell_size"] / 2
    assert np.all(np.diff(xs) >= 3.5) and np.all(np.diff(xs) <= half_x + 1.5)
    assert 25.0 <= xs[-1] - xs[0] <= 40.0


# --------------------------------------------------------------- rescue


def test_rescue_contents():
    s = load_scene("rescue")
    kinds = [type(o) for o in s.obstacles]
    assert kinds.count(OrientedBoxObstacle) >= 5 and MeshObstacle in kinds
    assert 30.0 <= math.dist(s.start, s.goal) <= 40.0
    tilted = [o for o in s.obstacles if isinstance(o, OrientedBoxObstacle) and (o.rpy[0] or o.rpy[1])]
    assert len(tilted) >= 3  # slabs and beams at angles, not only yawed boxes


def test_rescue_doorway_is_1_6_m_and_the_only_way_on():
    s = load_scene("rescue")
    xs = np.linspace(s.bounds.min[0], s.bounds.max[0], 1301)
    line = np.c_[xs, np.full_like(xs, 12.0), np.full_like(xs, 1.5)]
    free = xs[distances(s, line) > 1e-9]
    assert free.max() - free.min() == pytest.approx(1.6, abs=0.03)
    # the wall at y = 12 is closed elsewhere: blocking the doorway disconnects the building
    centre = (free.max() + free.min()) / 2
    plug = {"type": "box", "center": [centre, 12.0, 1.6], "size": [1.8, 0.4, 3.4]}
    assert not voxel_connected(s.replace(obstacles=[*s.obstacles, plug]))
    # GPRM's 12 x 24 grid centred on the start contains the doorway (and the way to it)
    half = s.preset("gprm")["grid_cells"][0] * s.preset("gprm")["cell_size"] / 2
    assert s.start[0] - half <= free.min() and free.max() <= s.start[0] + half
    # and the doorway is off the straight line from start to goal
    t = (12.0 - s.start[1]) / (s.goal[1] - s.start[1])
    x_line = s.start[0] + t * (s.goal[0] - s.start[0])
    assert abs(x_line - centre) > 2.0


def test_rescue_has_two_levels_and_no_passage_under_1_5_m():
    s = load_scene("rescue")
    # the mezzanine: free below and above the slab at z 2.8-3.1
    assert np.all(distances(s, [[3.5, 21.0, 1.8], [3.5, 21.0, 4.5]]) > s.vehicle.radius + 0.3)
    assert distances(s, [[3.5, 21.0, 2.95]])[0] == 0.0
    # a vehicle of 1.3 m diameter still gets to the victim (0.1 m voxels inflate it by 0.09 m more):
    # on that route the 0.5 m vehicle has at least 0.15 m to spare on each side
    assert voxel_connected(s.replace(vehicle={"radius": 0.65}), resolution=0.1)
    assert voxel_connected(s)


# ------------------------------------------------------------- polygons


def test_polygons_faces_lie_on_their_obstacles():
    s = load_scene("polygons")
    assert s.faces and 4 <= len(s.obstacles) <= 6
    types = [o.type for o in s.obstacles]
    assert "oriented_box" in types and types.count("mesh") == 2 and types.count("box") == 2
    for f in s.faces:
        one = only_obstacle(s, f.obstacle)
        truth = GroundTruth.of(one)
        v = np.asarray(f.vertices)
        edges = truth.checker.segments_distance(np.ascontiguousarray(v), np.ascontiguousarray(np.roll(v, -1, 0)))
        assert np.all(edges < 1e-5)  # face vertices are written with 6 decimals
        n = f.normal()
        e = v[1] - v[0]
        c = (v[0] + v[1]) / 2 + 0.1 * np.cross(n, e) / np.linalg.norm(e)  # inside the face (on its left)
        d = distances(one, [c, c + 0.05 * n])
        assert d[0] < 1e-5 and d[1] == pytest.approx(0.05, abs=1e-5)
        # the normal points outwards: a tiny vehicle is free just outside, not just inside (the solid)
        tiny = GroundTruth.of(one.replace(vehicle={"radius": 0.001},
                                          bounds={"min": [-5, -5, -5], "max": [25, 25, 10]}))
        out_in = np.array([c + 0.05 * n, c - 0.05 * n])
        assert tiny.segments_free(out_in, out_in).tolist() == [True, False]


def face_area(v: np.ndarray) -> float:
    n = np.zeros(3)
    for a, b in zip(v, np.roll(v, -1, 0)):
        n += np.cross(a, b)
    return 0.5 * float(np.linalg.norm(n))


def test_polygons_faces_cover_every_surface_but_the_floor():
    s = load_scene("polygons")
    geo = s.obstacle_geometry()
    for k, o in enumerate(s.obstacles):
        faces = [np.asarray(f.vertices) for f in s.faces if f.obstacle == k]
        if isinstance(o, MeshObstacle):
            v, t = o.world_mesh()
            tri = v[t.astype(int)]
            cr = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
            on_floor = np.all(np.abs(tri[:, :, 2]) < 1e-9, axis=1)
            expected = 0.5 * np.linalg.norm(cr[~on_floor], axis=1).sum()
            assert len(faces) == {"meshes/prism.obj": 4, "meshes/l_block.obj": 7}[o.file]
        else:
            sx, sy, sz = o.size
            expected = 2 * (sx * sy + sx * sz + sy * sz) - sx * sy
            assert len(faces) == 5
        assert sum(face_area(f) for f in faces) == pytest.approx(expected, rel=1e-5)
    assert len(s.faces) == 2 * 5 + 5 + 4 + 7 and geo.n_meshes == 2


def test_polygons_survey_is_a_free_flight_at_laser_height():
    s = load_scene("polygons")
    sv = np.asarray(s.survey)
    assert len(sv) >= 4 and np.allclose(sv[:, 2], sv[0, 2])
    truth = GroundTruth.of(s)
    assert np.all(truth.segments_free(sv[:-1], sv[1:]))
    assert truth.segments_distance(sv[:-1], sv[1:]).min() > s.vehicle.radius + 0.5
    # the laser height cuts every obstacle
    tops = s.obstacle_geometry().box_corners()[:, :, 2].max(1)
    assert np.all(tops > sv[0, 2]) and all(v[:, 2].max() > sv[0, 2] for v in s.obstacle_geometry().mesh_vertices)


def test_face_and_survey_validation_messages():
    data = load_scene("polygons").to_yaml_dict()
    data["faces"] = [{"obstacle": 9, "vertices": [[0, 0, 0], [1, 0, 0], [1, 1, 0]]}]
    with pytest.raises(ValueError, match=r"faces\[0\]\.obstacle: obstacle index 9 is out of range"):
        parse_scene(data, base_dir=SCENARIOS)
