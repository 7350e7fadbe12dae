"""Small scenes built in memory for the tests, the shared data they read, and
how the agreement tests ask each language for its answer."""

import os
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml

from sarpath.scenario import SceneError, load_scene, parse_scene

#: set (CI sets it) when the shared data must be there: a test that would skip for
#: want of it fails instead, so that a missing copy cannot pass as green
REQUIRE_DATA = bool(os.environ.get("SARPATH_REQUIRE_DATA"))


def need_data(*paths: Path) -> None:
    """Skip the test when a shared data file is missing, or fail it when
    SARPATH_REQUIRE_DATA is set."""
    missing = [p for p in paths if not Path(p).exists()]
    if not missing:
        return
    reason = f"{missing[0]} not found (set SARPATH_DATA to the shared data folder)"
    if REQUIRE_DATA:
        pytest.fail(f"{reason}, and SARPATH_REQUIRE_DATA says it must be there")
    pytest.skip(reason)


def data_marker(*paths: Path):
    """A module's `pytestmark` for tests that read shared data: a skip when
    it is missing, none when SARPATH_REQUIRE_DATA is set (they then fail)."""
    missing = [p for p in paths if not Path(p).exists()]
    return pytest.mark.skipif(bool(missing) and not REQUIRE_DATA,
                              reason=f"{missing[0] if missing else ''} not found (set SARPATH_DATA to the shared "
                                     f"data folder)")


def accepts(refusal: type[Exception], check: Callable[..., object], *args: object) -> bool:
    """Whether `check(*args)` passes rather than raising `refusal`."""
    try:
        check(*args)
    except refusal:
        return False
    return True


def wall_scene(**changes):
    """A 20 x 10 x 4 m volume cut by a wall with one gap at y in [6, 9]."""
    data = {
        "name": "wall",
        "bounds": {"min": [0, 0, 0.5], "max": [20, 10, 3.5]},
        "start": [2, 3, 2],
        "goal": [18, 3, 2],
        "obstacles": [
            {"type": "box", "center": [10, 3, 2], "size": [0.4, 6, 4]},
            {"type": "box", "center": [10, 9.5, 2], "size": [0.4, 1, 4]},
        ],
        "planners": {"prm": {"n_samples": 150, "k_neighbours": 10}},
    }
    data.update(changes)
    return parse_scene(data, label="wall")


def window_scene(**changes):
    """A reduced thesis Window: 6 x 12 x 5 m, a wall at y = 6 across the
    whole volume with one 2 x 2 m window (x 2.5-4.5, z 2.6-4.6) above the
    start-goal line, as in `window` (free for the vehicle centre: x 3-4,
    z 3.1-4.1)."""
    wall = [
        {"type": "box", "center": c, "size": s}
        for c, s in [
            ([1.25, 6, 3], [2.5, 0.3, 6]), ([5.25, 6, 3], [1.5, 0.3, 6]),
            ([3.5, 6, 1.3], [2, 0.3, 2.6]), ([3.5, 6, 5.3], [2, 0.3, 1.4]),
        ]
    ]
    data = {
        "name": "small-window",
        "bounds": {"min": [0, 0, 0.5], "max": [6, 12, 5.5]},
        "vehicle": {"radius": 0.5, "speed": 4.0},
        "start": [3, 2, 1.5],
        "goal": [3, 10, 1.5],
        "mapping": {"max_range": 10.0},
        "obstacles": wall,
        "planners": {
            "prm": {"n_samples": 50, "k_neighbours": 10},
            "gprm": {"grid_cells": [6, 8], "cell_size": 1.0, "samples_per_cell": 1, "k_neighbours": 10},
            "pprm": {"initial_samples": 50, "k_neighbours": 10, "n_paths": 2, "accept_probability": 0.5},
        },
    }
    data.update(changes)
    return parse_scene(data, label="small-window")


def caged_goal_scene():
    """The goal sits inside a closed cage: no path exists."""
    cage = [
        {"type": "box", "center": c, "size": s}
        for c, s in [
            ([15, 5, 0.75], [4, 4, 0.5]), ([15, 5, 3.25], [4, 4, 0.5]),
            ([13.25, 5, 2], [0.5, 4, 3]), ([16.75, 5, 2], [0.5, 4, 3]),
            ([15, 3.25, 2], [4, 0.5, 3]), ([15, 6.75, 2], [4, 0.5, 3]),
        ]
    ]
    return wall_scene(obstacles=cage, goal=[15, 5, 2])


def small_maze_scene(**changes):
    """A 12 x 12 x 3 m maze of full-height walls: three walls across the
    volume with their gaps at alternate ends, so the way zigzags."""
    walls = [
        {"type": "box", "center": c, "size": s}
        for c, s in [
            ([4.0, 4.0, 1.5], [0.3, 8.0, 3.0]),    # x = 4, gap at y 8-12
            ([8.0, 8.0, 1.5], [0.3, 8.0, 3.0]),    # x = 8, gap at y 0-4
        ]
    ]
    data = {
        "name": "small-maze",
        "bounds": {"min": [0, 0, 0.5], "max": [12, 12, 2.5]},
        "vehicle": {"radius": 0.4},
        "start": [1.5, 1.5, 1.5],
        "goal": [10.5, 10.5, 1.5],
        "grid": {"resolution": 0.1},
        "obstacles": walls,
    }
    data.update(changes)
    return parse_scene(data, label="small-maze")


TETRA_OBJ = """\
v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
f 1 3 2
f 1 2 4
f 1 4 3
f 2 3 4
"""


def minimal(**over):
    data = {
        "name": "t",
        "bounds": {"min": [0, 0, 0], "max": [10, 10, 5]},
        "start": [1, 1, 1],
        "goal": [9, 9, 1],
        "obstacles": [{"type": "box", "center": [5, 5, 1], "size": [1, 1, 2]}],
    }
    data.update(over)
    return data


def write(tmp_path: Path, data, name="scene.yaml") -> Path:
    p = tmp_path / name
    p.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return p


def error_of(tmp_path: Path, data, name="scene.yaml") -> str:
    """Message of the SceneError raised when loading ``data``; it starts with the path as given."""
    p = write(tmp_path, data, name)
    with pytest.raises(SceneError) as ei:
        load_scene(p)
    return str(ei.value)
