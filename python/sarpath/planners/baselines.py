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


class _Tree(_Baseline):
    """A tree grown from the vehicle by random samples: `max_samples` decides when a plan stops (a flight is
    reproducible from its seed), `budget_ms` only guards against a slow world."""

    step_size: float = Field(1.0, gt=0, le=100, allow_inf_nan=False, description="longest extension of the tree, in m")
    goal_bias: float = Field(0.05, ge=0, le=1, allow_inf_nan=False, description="probability of sampling the goal")
    budget_ms: float = Field(1000.0, gt=0, le=600_000, allow_inf_nan=False,
                             description="wall-time guard per plan, in ms (the sample count decides first)")
    shorten: bool = Field(True, description="string-pull the tree's path before it is returned")


class RrtParams(_Tree):
    """RRT (LaValle 1998) with goal bias."""

    name: ClassVar[str] = "rrt"
    title: ClassVar[str] = "RRT"
    summary: ClassVar[str] = ("a tree extended by steps towards random samples (goal-biased) from its nearest "
                              "node until it sees the goal (LaValle 1998)")
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Step (m)", "step_size"), ("Goal bias", "goal_bias"), ("Max samples", "max_samples"), ("Shorten", "shorten"))

    max_samples: int = Field(5000, ge=1, le=1_000_000, description="samples drawn per plan at most")


class RrtStarParams(_Tree):
    """RRT* (Karaman & Frazzoli 2011), our own; OMPL's is `ompl:RRTstar`."""

    name: ClassVar[str] = "rrt_star"
    title: ClassVar[str] = "RRT*"
    summary: ClassVar[str] = ("RRT whose new nodes connect along the cheapest near node and rewire their "
                              "neighbours, radius gamma (log n / n)^(1/3) (Karaman & Frazzoli 2011)")
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Step (m)", "step_size"), ("Goal bias", "goal_bias"), ("Gamma factor", "gamma_factor"),
        ("Max samples", "max_samples"), ("Shorten", "shorten"))

    gamma_factor: float = Field(1.1, ge=1, le=100, allow_inf_nan=False,
                                description="gamma / gamma*, the paper's rewiring constant over its lower bound "
                                            "(2 (1 + 1/d))^(1/d) (mu(X_free) / zeta_d)^(1/d)")
    max_samples: int = Field(3000, ge=1, le=1_000_000, description="iterations per plan")


class TrapezoidalParams(_Baseline):
    """Trapezoidal cell decomposition in the slice at the vehicle's altitude (thesis sec. 3.1.3)."""

    name: ClassVar[str] = "trapezoidal"
    title: ClassVar[str] = "Trapezoidal"
    summary: ClassVar[str] = ("cells of the horizontal slice at the vehicle's altitude swept along x, BFS over their "
                              "adjacency, path through cell and boundary midpoints (thesis sec. 3.1.3)")
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (("Shorten", "shorten"),)

    shorten: bool = Field(False, description="string-pull the path through the midpoints before it is returned")


#: registered through the `sarpath.planners` entry point `baselines`
PLANNERS = [DijkstraParams, AstarParams, ThetaStarParams, LazyThetaStarParams, DstarLiteParams, WavefrontParams,
            RrtParams, RrtStarParams, PotentialFieldParams, VoronoiParams, TrapezoidalParams]
