"""Maps the planners plan on. For now the ground-truth map: the scene's
obstacles rasterised into the inflated voxel grid."""

from __future__ import annotations

from sarpath import _core
from sarpath.sim import GroundTruth


def ground_truth_grid(truth: GroundTruth) -> _core.VoxelGrid:
    scene = truth.scene
    # Maps from OctoMap files have 10^4 boxes: the box rasteriser marks the
    # same voxels several times faster.
    build = _core.rasterise_obstacles if scene.map.octomap is not None else _core.VoxelGrid.from_obstacles
    return build(
        truth.obstacles,
        list(scene.bounds.min),
        list(scene.bounds.max),
        scene.grid.resolution,
        scene.vehicle.radius,
    )
