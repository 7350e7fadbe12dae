"""Reference paths: how long the flight from start to goal needs to be.

:func:`reference_path` searches the ground-truth inflated voxel grid (the
one the planners see with a perfect map, :func:`sarpath.mapping.ground_truth_grid`)
with a 26-connected A* (no corner cutting) and shortens the result by
string pulling (every shortcut is ``segment_free`` in the grid). The grid is
conservative, so the path is collision free by the exact checker; its
length is what a scene's ``reference_length`` stores, and a flown distance
divided by it is a planner's distance ratio.

:func:`check_solvable` raises :class:`~sarpath.scenario.SceneError` when the
goal cannot be reached at all (a flood fill on the same grid).
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sarpath import _core
from sarpath.mapping import ground_truth_grid
from sarpath.scenario import Scene, SceneError
from sarpath.sim import GroundTruth, check_endpoints


@dataclass(frozen=True)
class ReferencePath:
    #: (N, 3) from the start to the goal, shortened
    path: np.ndarray
    #: length of ``path`` (m)
    length: float
    #: length of the 26-connected A* path (start, voxel centres, goal) it was shortened from
    astar_length: float
    #: wall time: grid, search and shortening (s)
    seconds: float
    #: A* nodes expanded
    expanded: int = 0


def _label(scene: Scene) -> str:
    return scene.source.name if scene.source is not None else scene.name


def _fmt(p) -> str:
    return "[" + ", ".join(f"{float(v):g}" for v in p) + "]"


def _world(scene: Scene, truth: GroundTruth | None, grid: _core.VoxelGrid | None):
    truth = truth if truth is not None else GroundTruth.of(scene)
    grid = grid if grid is not None else ground_truth_grid(truth)
    check_endpoints(truth, grid)
    return truth, grid


def _unsolvable(scene: Scene) -> SceneError:
    return SceneError(
        f"scene {scene.name!r} is unsolvable: no collision-free path from start {_fmt(scene.start)} "
        f"to goal {_fmt(scene.goal)} for a vehicle of radius {scene.vehicle.radius:g} m "
        f"(searched the inflated {scene.grid.resolution:g} m voxel grid, 26-connected)",
        file=_label(scene),
    )


def check_solvable(scene: Scene, truth: GroundTruth | None = None, grid: _core.VoxelGrid | None = None) -> None:
    """Raise :class:`SceneError` unless the goal can be reached from the start.

    Start and goal must be clear (:func:`sarpath.sim.check_endpoints`) and
    their voxels joined in the inflated ground-truth grid. The grid is
    conservative, so a passage narrower than about one voxel beyond the
    vehicle's diameter counts as closed.
    """
    truth, grid = _world(scene, truth, grid)
    if not _core.grid_connected(grid, list(scene.start), list(scene.goal)):
        raise _unsolvable(scene)


def reference_path(scene: Scene, truth: GroundTruth | None = None, grid: _core.VoxelGrid | None = None) -> ReferencePath:
    """Shortest grid path from start to goal, shortened (see the module docs).
    Raises :class:`SceneError` when the scene is unsolvable."""
    t0 = time.perf_counter()
    truth, grid = _world(scene, truth, grid)
    out = _core.grid_plan(grid, list(scene.start), list(scene.goal))
    if not out["ok"]:
        raise _unsolvable(scene)
    return ReferencePath(
        path=np.asarray(out["path"]),
        length=float(out["length"]),
        astar_length=float(out["astar_length"]),
        seconds=time.perf_counter() - t0,
        expanded=int(out["expanded"]),
    )


_REFERENCE_LINE = re.compile(r"^reference_length\s*:.*$", re.MULTILINE)
_ANCHOR_LINE = re.compile(r"^(goal_tolerance|goal)\s*:.*$", re.MULTILINE)


def write_reference_length(path: str | Path, length: float) -> Path:
    """Store ``reference_length`` (rounded to 0.01 m) in the scene file at
    ``path`` by a minimal text edit that keeps comments and layout: an
    existing top-level ``reference_length:`` line is replaced, else one is
    inserted after ``goal_tolerance:`` (or ``goal:``, or at the end). The
    file is re-loaded to check the result; on any problem it is left as it
    was and :class:`SceneError` is raised."""
    from sarpath.scenario import load_scene

    path = Path(path)
    old = path.read_text(encoding="utf-8")
    line = f"reference_length: {round(float(length), 2):.2f}   # m, by `sarpath reference --write`"
    if _REFERENCE_LINE.search(old):
        new = _REFERENCE_LINE.sub(line, old, count=1)
    else:
        anchors = list(_ANCHOR_LINE.finditer(old))
        tol = [m for m in anchors if m.group(1) == "goal_tolerance"]
        m = (tol or anchors or [None])[0]
        if m is None:
            new = old + ("" if old.endswith("\n") else "\n") + line + "\n"
        else:
            new = old[: m.end()] + "\n" + line + old[m.end():]
    path.write_text(new, encoding="utf-8")
    try:
        scene = load_scene(path)
        if scene.reference_length is None or abs(scene.reference_length - round(float(length), 2)) > 1e-9:
            raise SceneError(f"reference_length did not read back as {round(float(length), 2)}", file=path.name)
    except Exception:
        path.write_text(old, encoding="utf-8")
        raise
    return path
