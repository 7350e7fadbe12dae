"""The simulator's ground truth: the true obstacles of a scene, the exact
checker that judges every executed segment, and the scene checks that need
real geometry (start or goal inside an inflated obstacle)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sarpath import _core
from sarpath.scenario import ObstacleGeometry, Scene, SceneError


def is_closed_oriented(triangles: np.ndarray) -> bool:
    """True when every directed edge appears once and its reverse once: the
    mesh is closed and consistently oriented, so it has an inside."""
    t = np.asarray(triangles, dtype=np.int64)
    if len(t) == 0:
        return False
    edges = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    directed = np.unique(edges, axis=0)
    if len(directed) != len(edges):
        return False
    reversed_ = np.unique(edges[:, ::-1], axis=0)
    return bool(np.array_equal(directed, reversed_))


def core_obstacles(geometry: ObstacleGeometry) -> _core.Obstacles:
    triangles = [np.ascontiguousarray(t, dtype=np.uint32) for t in geometry.mesh_triangles]
    return _core.Obstacles(
        geometry.box_centers,
        geometry.box_half_extents,
        geometry.box_rotations,
        [np.ascontiguousarray(v, dtype=np.float64) for v in geometry.mesh_vertices],
        triangles,
        [is_closed_oriented(t) for t in triangles],
    )


# ---- scenes over OctoMap files (map.octomap) --------------------------------


def scene_geometry(scene: Scene) -> ObstacleGeometry:
    """The scene's obstacles plus, when ``map.octomap`` names a file, its
    occupied leaves as axis-aligned boxes (see :mod:`sarpath.octomap_scene`;
    unknown space counts as free). Their ``box_obstacle_index`` is -1."""
    geometry = scene.obstacle_geometry()
    path = scene.octomap_path()
    if path is None:
        return geometry
    from sarpath.octomap_scene import load_octomap_boxes

    try:
        boxes = load_octomap_boxes(path)
    except ValueError as e:  # the file is there but not an OctoMap the loader can read
        label = scene.source.name if scene.source is not None else scene.name
        raise SceneError(f"map.octomap: {e}", file=label) from None
    n = len(boxes.mins)
    return ObstacleGeometry(
        box_centers=np.concatenate([geometry.box_centers, boxes.centers]),
        box_half_extents=np.concatenate([geometry.box_half_extents, boxes.half_extents]),
        box_rotations=np.concatenate([geometry.box_rotations, np.broadcast_to(np.eye(3), (n, 3, 3))]),
        mesh_vertices=geometry.mesh_vertices,
        mesh_triangles=geometry.mesh_triangles,
        box_obstacle_index=np.concatenate([geometry.box_obstacle_index, np.full(n, -1, dtype=np.int64)]),
        mesh_obstacle_index=geometry.mesh_obstacle_index,
    )


@dataclass(frozen=True)
class GroundTruth:
    """What the world really is. Planners never see it; the loop uses it to
    validate every executed segment."""

    scene: Scene
    obstacles: _core.Obstacles
    checker: _core.ExactChecker

    @classmethod
    def of(cls, scene: Scene) -> "GroundTruth":
        obstacles = core_obstacles(scene_geometry(scene))
        checker = _core.ExactChecker(
            obstacles, list(scene.bounds.min), list(scene.bounds.max), scene.vehicle.radius
        )
        return cls(scene, obstacles, checker)

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return self.checker.segments_free(_rows(a), _rows(b))

    def segments_distance(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return self.checker.segments_distance(_rows(a), _rows(b))

    def point_distance(self, p) -> float:
        p = _rows(p)
        return float(self.checker.segments_distance(p, p)[0])


def _nearest_obstacle(scene: Scene, p: np.ndarray, distance: float) -> str:
    """Which obstacle is `distance` from `p`, named as the scene file names
    it (for an error message: its geometry is read again)."""
    g = scene_geometry(scene)
    if g.n_boxes:
        local = np.einsum("kji,kj->ki", g.box_rotations, p - g.box_centers)
        gaps = np.linalg.norm(np.maximum(np.abs(local) - g.box_half_extents, 0.0), axis=1)
        k = int(np.argmin(gaps))
        if gaps[k] <= distance + 1e-6:
            i = int(g.box_obstacle_index[k])
            return f"obstacles[{i}]" if i >= 0 else \
                f"the map's occupied voxel at {np.round(g.box_centers[k], 3).tolist()}"
    meshes = [int(i) for i in g.mesh_obstacle_index]
    if len(meshes) == 1:
        return f"obstacles[{meshes[0]}] (a mesh)"
    # several meshes: the one at that distance, each measured on its own
    none = np.zeros((0, 3))
    for i, v, t in zip(meshes, g.mesh_vertices, g.mesh_triangles):
        one = core_obstacles(ObstacleGeometry(none, none, np.zeros((0, 3, 3)), [v], [t]))
        checker = _core.ExactChecker(one, list(scene.bounds.min), list(scene.bounds.max), 0.0)
        if checker.segments_distance(_rows(p), _rows(p))[0] <= distance + 1e-6:
            return f"obstacles[{i}] (a mesh)"
    return "a mesh obstacle"


def _nearest_face(scene: Scene, p: np.ndarray) -> tuple[str, float] | None:
    """The face of the flight volume nearest `p`, as the scene file names
    it (`bounds.max[2]`), and its distance."""
    lo, hi = np.asarray(scene.bounds.min, dtype=float), np.asarray(scene.bounds.max, dtype=float)
    gaps = np.concatenate([p - lo, hi - p])
    k = int(np.argmin(gaps))
    return f"bounds.{'min' if k < 3 else 'max'}[{k % 3}]", float(gaps[k])


def _rows(a) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(-1, 3))


def check_endpoints(truth: GroundTruth, grid: _core.VoxelGrid | None = None) -> None:
    """Start and goal must be clear of every obstacle by the vehicle radius
    (exact check) and free in the planners' grid."""
    scene = truth.scene
    r = scene.vehicle.radius
    label = scene.source.name if scene.source is not None else scene.name
    for name in ("start", "goal"):
        p = np.asarray(getattr(scene, name), dtype=np.float64)
        d = truth.point_distance(p)
        if d <= r:
            raise SceneError(
                f"{label}: {name} {p.tolist()} is inside {_nearest_obstacle(scene, p, d)} inflated by the vehicle "
                f"radius {r} m (it is {d:.3f} m from it)"
            )
        if grid is not None and not grid.points_free(p.reshape(1, 3))[0]:
            edge = _nearest_face(scene, p)
            if edge is not None and edge[1] <= r + grid.resolution:
                field, gap = edge
                raise SceneError(
                    f"{label}: {name} {p.tolist()} is {gap:.3f} m from the flight volume's edge ({field}), within "
                    f"the vehicle radius {r} m and one voxel ({grid.resolution} m), where the planners' grid ends; "
                    f"move it inward or widen {field.split('[')[0]}"
                )
            raise SceneError(
                f"{label}: {name} {p.tolist()} is {d:.3f} m from {_nearest_obstacle(scene, p, d)}, within one "
                f"voxel ({grid.resolution} m) of it inflated by the vehicle radius {r} m as the planners see it; "
                "move it further away or use a finer grid.resolution"
            )
