"""The baselines the thesis describes (ch. 2-3) as the state of the art, each
a planner of the Rust core (`crates/sarpath-core/src/planner/<name>.rs`)
on the same inflated grid and collision world as PRM, GPRM and PPRM:

* grid searches on the voxel lattice: Dijkstra, A*, Theta*, Lazy Theta*,
  D* Lite (its search kept across iterations as the map built in flight
  changes), wavefront;
* sampling: RRT, RRT*;
* classic: potential field, Voronoi roadmap, trapezoidal cell decomposition.

Every path they return is checked leg by leg with the world's
`segment_free`. Registered through the `sarpath.planners` entry point
``baselines`` (see ``pyproject.toml``); `docs/planners.md` describes each.
"""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field

from sarpath.planners.native import NativeParams


class _Baseline(NativeParams):
    kind: ClassVar[str] = "baseline"


class _GridSearch(_Baseline):
    """A search on the voxel lattice (26-connected, Moving AI model)."""

    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (("Shorten", "shorten"),)

    shorten: bool = Field(True, description="string-pull the voxel path before it is returned, so that P(2) is "
                                            "the first corner rather than the next voxel")


class DijkstraParams(_GridSearch):
    """Dijkstra's algorithm (1959) on the voxel lattice."""

    name: ClassVar[str] = "dijkstra"
    title: ClassVar[str] = "Dijkstra"
    summary: ClassVar[str] = "least-cost search of the 26-connected voxel lattice, settling nodes by distance (Dijkstra 1959)"


class AstarParams(_GridSearch):
    """A* (Hart, Nilsson, Raphael 1968) on the voxel lattice."""

    name: ClassVar[str] = "astar"
    title: ClassVar[str] = "A*"
    summary: ClassVar[str] = "A* on the 26-connected voxel lattice with the octile heuristic (Hart et al. 1968)"


class _AnyAngle(_GridSearch):
    shorten: bool = Field(False, description="string-pull the any-angle path before it is returned")


class ThetaStarParams(_AnyAngle):
    """Theta* (Nash et al. 2007): any-angle A*."""

    name: ClassVar[str] = "theta_star"
    title: ClassVar[str] = "Theta*"
    summary: ClassVar[str] = ("any-angle A*: a successor takes its parent's parent when in line of sight "
                              "(Nash et al. 2007)")


class LazyThetaStarParams(_AnyAngle):
    """Lazy Theta* (Nash, Koenig, Tovey 2010)."""

    name: ClassVar[str] = "lazy_theta_star"
    title: ClassVar[str] = "Lazy Theta*"
    summary: ClassVar[str] = ("Theta* checking line of sight once per expansion, when a node leaves the open "
                              "list (Nash, Koenig, Tovey 2010; Faria et al. 2019 on OctoMap)")


class DstarLiteParams(_GridSearch):
    """D* Lite (Koenig & Likhachev 2002)."""

    name: ClassVar[str] = "dstar_lite"
    title: ClassVar[str] = "D* Lite"
    summary: ClassVar[str] = ("backward incremental search kept across iterations: only the vertices the map's "
                              "changes reach are repaired (Koenig & Likhachev 2002)")


class WavefrontParams(_GridSearch):
    """Wavefront (thesis sec. 3.1.5)."""

    name: ClassVar[str] = "wavefront"
    title: ClassVar[str] = "Wavefront"
    summary: ClassVar[str] = ("a breadth-first wave of values from the goal to the start, then descent to the "
                              "least neighbour (thesis sec. 3.1.5)")


class PotentialFieldParams(_GridSearch):
    """Artificial potential field (Khatib 1986) as the thesis writes it (eqs. 3.1-3.3)."""

    name: ClassVar[str] = "potential_field"
    title: ClassVar[str] = "Potential field"
    summary: ClassVar[str] = ("steepest descent of attraction * dist(q, goal)^2 + repulsion / dist(q, obstacles) "
                              "on the grid's distance field; a local minimum is a failure (thesis eqs. 3.1-3.3)")
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Attraction (1/m2)", "attraction"),
        ("Repulsion (m)", "repulsion"),
        ("Max steps", "max_steps"),
        ("Shorten", "shorten"),
    )

    attraction: float = Field(1.0, gt=0, le=1e6, allow_inf_nan=False,
                              description="weight of the squared distance to the goal (eq. 3.1), per m^2")
    repulsion: float = Field(1.0, ge=0, le=1e6, allow_inf_nan=False,
                             description="weight of the inverse distance to the nearest obstacle (eq. 3.2), in m")
    max_steps: int = Field(100_000, ge=1, le=10_000_000, description="most descent steps (voxels) per iteration")


class VoronoiParams(_GridSearch):
    """Voronoi roadmap: the generalised Voronoi diagram of the grid's distance field."""

    name: ClassVar[str] = "voronoi"
    title: ClassVar[str] = "Voronoi"
    summary: ClassVar[str] = ("Dijkstra on the ridge voxels of the grid's distance field (the generalised Voronoi "
                              "diagram), start and goal joined by their fewest moves onto it (thesis sec. 3.1.4)")
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (("Min separation (voxels)", "min_separation"),
                                                          ("Shorten", "shorten"))

    min_separation: float = Field(3.0, ge=1, le=1000, allow_inf_nan=False,
                                  description="least distance, in voxels, between the nearest obstacle voxels of two "
                                              "neighbouring voxels for them to straddle the diagram")


#: registered through the `sarpath.planners` entry point `baselines`
PLANNERS = [DijkstraParams, AstarParams, ThetaStarParams, LazyThetaStarParams, DstarLiteParams, WavefrontParams,
            PotentialFieldParams, VoronoiParams]
