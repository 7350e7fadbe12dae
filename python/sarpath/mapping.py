"""Maps the planners plan on: the scene's obstacles rasterised into the
inflated voxel grid (ground truth), or the map built in flight from the
simulated laser with OctoMap's update rule."""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from sarpath import _core
from sarpath.clustering import cluster, cluster_boxes, cluster_rectangles
from sarpath.perception import Scan, Scanner
from sarpath.scenario import Scene
from sarpath.scenario.sensors import sensor_params
from sarpath.sim import GroundTruth


def ground_truth_grid(truth: GroundTruth) -> _core.VoxelGrid:
    scene = truth.scene
    return _core.VoxelGrid.from_obstacles(
        truth.obstacles,
        list(scene.bounds.min),
        list(scene.bounds.max),
        scene.grid.resolution,
        scene.vehicle.radius,
        clearance=scene.grid.clearance,
    )


#: standard deviations a return's error is bounded by (`return_bound`)
RETURN_SIGMAS = 3.0


def return_bound(scene: Scene) -> tuple[float, float, float]:
    """How far a return may lie from the surface it hit, as the map's exact
    clearance takes it: metres along its beam (three standard deviations
    of the range noise), and metres plus metres per metre of range in any
    direction (three of the pose's position error, its length over three
    axes, and of its attitude error)."""
    s = sensor_params(scene.sensor)
    any_way = RETURN_SIGMAS * math.sqrt(3.0) * s.pose_noise.position
    return RETURN_SIGMAS * s.noise, any_way, RETURN_SIGMAS * math.radians(s.pose_noise.attitude_deg)


class FlightMap:
    """The map built in flight: a sparse occupancy map with OctoMap's update
    rule and, kept in step with it in the same pass, the planners' inflated
    grid (`_core.SensorMap`, in the Rust core). With `mapping.backend:
    octomap` the real OctoMap tree takes every scan too (the reference the
    native map equals, tested leaf by leaf)."""

    def __init__(self, scene: Scene):
        m = scene.mapping
        self.max_range = m.max_range
        self.resolution = scene.grid.resolution
        self.backend = m.backend
        self.grid = _core.SensorMap(list(scene.bounds.min), list(scene.bounds.max), self.resolution,
                                    scene.vehicle.radius, m.model_dump_json(), clearance=scene.grid.clearance,
                                    return_bound=return_bound(scene))
        self._octomap = _OctoMapTree(scene) if m.backend == "octomap" else None
        self.scans = 0

    @property
    def tree(self):
        """The OctoMap tree (backend `octomap`), inner nodes up to date."""
        if self._octomap is None:
            raise ValueError("the native map keeps no OctoMap tree: use mapping: {backend: octomap}")
        return self._octomap.tree

    def insert(self, scan: Scan) -> dict:
        """Insert one scan, from the core as it is: beams with no return are
        pushed past the sensor's range so that they clear free space without
        marking their end, as OctoMap's `maxrange` does
        (`_core.Scan.map_points`)."""
        max_range = scan.max_range if self.max_range is None else min(scan.max_range, self.max_range)
        tree_done = None
        if self._octomap is not None:
            tree_done = self._octomap.insert(scan.core.map_points(), np.asarray(scan.origin), max_range)
        update = self.grid.insert_scan(scan.core, max_range)
        if tree_done is not None:
            tree_done.result()
        self.scans += 1
        return update

    def seen_free_around(self, p) -> int:
        """Mark the unknown cells within the inflation's reach of `p`'s voxel
        as seen free, in both backends (`SensorMap.seen_free_around`; OctoMap
        takes the same free updates). Returns how many were marked."""
        cells = self.grid.seen_free_around([float(c) for c in p])
        if self._octomap is not None and len(cells):
            self._octomap.update_free((cells + 0.5) * self.resolution)
        return len(cells)

    def save(self, path: str | Path) -> Path:
        """Write the map in OctoMap's binary format (octovis, octomap_server)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if self._octomap is not None:
            # OctoMap says a failed write in its return value and on stderr only
            if not self.tree.writeBinary(str(path).encode()):
                raise OSError(f"{path}: OctoMap could not open it for writing")
        else:
            self.grid.write_bt(str(path))
        return path

    def to_bt(self) -> bytes:
        """The map as the bytes of an OctoMap `.bt` file (`save`'s)."""
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            return self.save(Path(tmp) / "map.bt").read_bytes()

    def occupied_centres(self) -> np.ndarray:
        """Centres of the occupied map voxels inside the flight volume."""
        return (self.grid.occupied_lattice() + 0.5) * self.resolution


# ---- the scene's survey flight, the map its clustering is scored on -------------


class _OctoMapTree:
    """The real OctoMap tree beside the native map (backend `octomap`)."""

    def __init__(self, scene: Scene):
        import octomap

        m = scene.mapping
        tree = octomap.OcTree(scene.grid.resolution)
        tree.setProbHit(m.prob_hit)
        tree.setProbMiss(m.prob_miss)
        tree.setClampingThresMin(m.clamp_min)
        tree.setClampingThresMax(m.clamp_max)
        tree.setOccupancyThres(m.occupancy_threshold)
        self._tree = tree
        # Scans are inserted with lazy_eval (leaves only, as OctoMap allows
        # for batches); the inner nodes are brought up to date when the tree
        # is read.
        self._inner_stale = False
        # OctoMap's insert holds the GIL, the native map's releases it: on a
        # second thread, OctoMap overlaps the native update.
        self._thread = ThreadPoolExecutor(max_workers=1, thread_name_prefix="octomap-insert")

    @property
    def tree(self):
        if self._inner_stale:
            self._tree.updateInnerOccupancy()
            self._inner_stale = False
        return self._tree

    def update_free(self, centres: np.ndarray) -> None:
        self._inner_stale = True
        self._tree.updateNodes(np.ascontiguousarray(centres), False, lazy_eval=True)

    def insert(self, points: np.ndarray, origin: np.ndarray, max_range: float):
        self._inner_stale = True
        return self._thread.submit(self._tree.insertPointCloud, points, origin, maxrange=max_range, lazy_eval=True)


def survey_map(scene, step: float = 0.25, seed: int = 0) -> np.ndarray:
    """Occupied voxel centres after flying ``scene.survey`` with the scene's
    laser (Hokuyo by default), heading along the path, one scan every
    ``step`` metres, every scan into the map (:class:`FlightMap`)."""
    if not scene.survey:
        raise ValueError(f"scene {scene.name!r} has no survey path")
    truth = GroundTruth.of(scene)
    sensor = getattr(scene, "sensor", None)
    scanner = Scanner(truth, sensor, seed=seed)
    mapper = FlightMap(scene)
    way = np.asarray(scene.survey, dtype=np.float64)
    for a, b in zip(way[:-1], way[1:]):
        seg = b - a
        length = float(np.linalg.norm(seg))
        yaw = float(np.degrees(np.arctan2(seg[1], seg[0])))
        for s in np.arange(0.0, length, step):
            mapper.insert(scanner.scan(a + seg * (s / length), yaw))
    return mapper.occupied_centres()


def cluster_grid(scene: Scene, occupied: np.ndarray, fit: str = "box", small: str = "drop",
                 pad: float = 0.0, order: str = "scanline") -> _core.VoxelGrid:
    """The thesis' pipeline: occupied voxel centres -> clusters (one per
    obstacle face, chapter 5) -> obstacles inflated by the vehicle radius,
    rasterised into a planning grid. ``fit="box"``: each cluster's oriented
    box (the thesis' reading); ``"rectangles"``: each cluster cut into the
    rectangles of its face frame that cover its voxels. ``small="voxels"``
    keeps the voxels of the clusters dropped by ``min_points`` as obstacles.
    ``pad`` (m) grows every box; ``order`` is the order the voxels are
    clustered in (``scanline`` or OctoMap's ``leaf`` order)."""
    res = scene.grid.resolution
    cl = cluster(occupied, method="thesis", order=order)
    if fit == "box":
        centers, half_extents, rotations = cluster_boxes(cl)
        # A face's box is flat; give it the thickness of a voxel.
        half_extents = np.maximum(half_extents, res / 2)
    elif fit == "rectangles":
        centers, half_extents, rotations = cluster_rectangles(occupied, cl, res, _BRIDGE, _SLACK)
    else:
        raise ValueError(f"fit must be box or rectangles, got {fit!r}")
    if small == "voxels":
        dropped = occupied[cl.labels < 0]
        centers = np.concatenate([centers, dropped])
        half_extents = np.concatenate([half_extents, np.full_like(dropped, res / 2)])
        rotations = np.concatenate([rotations, np.broadcast_to(np.eye(3), (len(dropped), 3, 3))])
    elif small != "drop":
        raise ValueError(f"small must be drop or voxels, got {small!r}")
    half_extents, rotations = _axis_aligned(half_extents + pad, rotations)
    obstacles = _core.Obstacles(np.ascontiguousarray(centers), np.ascontiguousarray(half_extents),
                                np.ascontiguousarray(rotations), [], [], [])
    return _core.VoxelGrid.from_obstacles(obstacles, list(scene.bounds.min), list(scene.bounds.max),
                                          res, scene.vehicle.radius, clearance=scene.grid.clearance)


def _axis_aligned(half_extents: np.ndarray, rotations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Boxes whose axes are world axes (a face frame of a wall along x or y)
    rewritten with the identity rotation, so that they are axis-aligned
    boxes to the rasteriser."""
    a = np.abs(rotations)
    aligned = np.all(np.abs(a - np.round(a)) <= 1e-9, axis=(1, 2))
    half = np.where(aligned[:, None], np.einsum("kij,kj->ki", a, half_extents), half_extents)
    rot = np.where(aligned[:, None, None], np.eye(3), rotations)
    return half, rot


#: rectangles of a face: a run bridges a one-voxel hole (no vehicle passes
#: it); consecutive rows share a rectangle only when their ends match, as
#: letting them differ by a voxel grows the rectangles into openings (on
#: window, mapped with the spinning laser, it narrows the window by a voxel)
_BRIDGE = 1
_SLACK = 0
