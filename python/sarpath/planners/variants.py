"""Planners beyond the thesis, next to the faithful ones: each the thesis'
idea with one weakness addressed, run by the Rust core
(`crates/sarpath-core/src/planner/{prm_grow,prm_star,gprm_route,pprm_carry}.rs`,
where each idea is explained). Their growth limits are counts of samples, so
a run stays reproducible from its seed on any machine."""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field, model_validator

from sarpath.planners.native import NativeParams
from sarpath.planners.thesis import roadmap_fits


class _Variant(NativeParams):
    kind: ClassVar[str] = "variant"

    shortcut: bool = Field(True, description="shortcut the path found on the planner's map")
    tighten: bool = Field(True, description="then pull it taut: bends slide to the corners they turn around")


class PrmGrowParams(_Variant):
    name: ClassVar[str] = "prm_grow"
    title: ClassVar[str] = "PRM (grow)"
    summary: ClassVar[str] = ("PRM that keeps drawing until it holds n_samples valid states and doubles them "
                              "until a path is found, then shortcuts it")
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Valid samples (first)", "n_samples"), ("Samples at most", "max_samples"), ("Neighbours", "k_neighbours"))

    n_samples: int = Field(50, ge=1, le=100_000, description="valid states of the first roadmap")
    max_samples: int = Field(1600, ge=1, le=100_000, description="valid states at most (growth by doubling)")
    k_neighbours: int = Field(10, ge=1, le=1000, description="nearest neighbours tried per node")
    radius: float | None = Field(None, gt=0, allow_inf_nan=False, description="longest edge in m; none = no limit")
    area_margin: float | None = Field(None, ge=0, allow_inf_nan=False,
                                      description="growth of the start-goal box in m; none = whole volume")

    @model_validator(mode="after")
    def _fits(self) -> "PrmGrowParams":
        if self.max_samples < self.n_samples:
            raise ValueError(f"max_samples {self.max_samples} is below n_samples {self.n_samples}")
        roadmap_fits(self.max_samples, self.k_neighbours, f"max_samples {self.max_samples}")
        return self


class PrmStarParams(_Variant):
    name: ClassVar[str] = "prm_star"
    title: ClassVar[str] = "Lazy PRM*"
    summary: ClassVar[str] = ("PRM* neighbour rule k = e(1+1/d) ln n (Karaman & Frazzoli 2011) with lazy edge "
                              "checks (Bohlin & Kavraki 2000), growing, shortcut")
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Valid samples (first)", "n_samples"), ("Samples at most", "max_samples"), ("k factor", "k_factor"))

    n_samples: int = Field(100, ge=1, le=100_000, description="valid states of the first roadmap")
    max_samples: int = Field(3200, ge=1, le=100_000, description="valid states at most (growth by doubling)")
    k_factor: float = Field(1.0, gt=0, le=10, allow_inf_nan=False, description="multiplies PRM*'s e (1 + 1/d)")
    radius: float | None = Field(None, gt=0, allow_inf_nan=False, description="longest edge in m; none = no limit")
    area_margin: float | None = Field(None, ge=0, allow_inf_nan=False,
                                      description="growth of the start-goal box in m; none = whole volume")

    @model_validator(mode="after")
    def _fits(self) -> "PrmStarParams":
        if self.max_samples < self.n_samples:
            raise ValueError(f"max_samples {self.max_samples} is below n_samples {self.n_samples}")
        return self


class GprmRouteParams(_Variant):
    name: ClassVar[str] = "gprm_route"
    title: ClassVar[str] = "GPRM (route)"
    summary: ClassVar[str] = ("GPRM's cells laid along a coarse A* route to the goal on the current map instead "
                              "of around the vehicle only; edges checked in full, shortcut")
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Cell size (m)", "cell_size"), ("Samples per cell", "samples_per_cell"), ("Corridor (cells)", "corridor"),
        ("Neighbours", "k_neighbours"), ("Coarse map (m)", "coarse"))

    cell_size: float = Field(1.0, gt=0, le=100, allow_inf_nan=False, description="side of a cell in m (sizeG)")
    samples_per_cell: int = Field(1, ge=1, le=100, description="valid samples drawn in each cell")
    max_per_cell: int = Field(8, ge=1, le=100, description="samples per cell at most (doubling while no path)")
    corridor: int = Field(1, ge=0, le=10, description="cells on each side of the route, in 3D")
    k_neighbours: int = Field(15, ge=1, le=1000, description="nearest neighbours tried per node")
    coarse: float = Field(0.5, gt=0, le=10, allow_inf_nan=False,
                          description="voxel of the coarse map the route is found on (m; at most the vehicle "
                                      "radius keeps every wall closed; refined when the route's roadmap fails)")
    reuse: bool = Field(True, description="keep the last plan while the map is unchanged and the vehicle flew to "
                                          "its P(2)")
    keep: bool = Field(False, description="keep the rest of the last plan on a changed map too, while every leg of "
                                          "it is still free there (a plan checked, not made, at most iterations "
                                          "of a flight that maps as it goes)")
    hold: bool = Field(False, description="when a plan anew fails at the first coarse size, fly on along the rest "
                                          "of the last plan while its legs are free, whatever its goal, instead of "
                                          "refining the coarse map (refinement only with nothing to fly)")
    unseen_cost: float = Field(1.0, ge=1, le=1000, allow_inf_nan=False,
                               description="cost factor of a coarse move into space no scan has reached, on a map "
                                           "built in flight that takes unknown space as free (1: route by length)")
    seal: float = Field(1.5, ge=0, le=10, allow_inf_nan=False,
                        description="unseen openings up to this wide (m, between the obstacles) are planned "
                                    "shut, unless that closes every way; for a vehicle small against the map's "
                                    "voxels flown blind with unknown space free (0: off)")

    @model_validator(mode="after")
    def _fits(self) -> "GprmRouteParams":
        if self.max_per_cell < self.samples_per_cell:
            raise ValueError(f"max_per_cell {self.max_per_cell} is below samples_per_cell {self.samples_per_cell}")
        return self


class PprmCarryParams(_Variant):
    name: ClassVar[str] = "pprm_carry"
    title: ClassVar[str] = "PPRM (carry)"
    summary: ClassVar[str] = ("PPRM resampling as a particle filter: the next particles drawn along the accepted "
                              "paths by weight, roughened, with a uniform share; uniform particles doubled while "
                              "they find no path; shortcut")
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Samples", "initial_samples"), ("Samples at most", "max_particles"), ("Carried", "carried"),
        ("Paths", "n_paths"),
        ("Accept probability", "accept_probability"), ("Spread (m)", "spread"), ("Explore", "explore"))

    initial_samples: int = Field(100, ge=1, le=100_000, description="uniform particles when (re)sampling")
    max_particles: int = Field(1600, ge=1, le=100_000, description="uniform particles at most when they find no "
                               "path (growth by doubling)")
    carried: int = Field(100, ge=1, le=100_000, description="particles handed to the next iteration")
    k_neighbours: int = Field(10, ge=1, le=1000, description="nearest neighbours tried per node")
    n_paths: int = Field(3, ge=1, le=100, description="k shortest loopless paths (Yen)")
    accept_probability: float = Field(0.3, ge=0, le=1, allow_inf_nan=False,
                                      description="paths weighted above it (and the best) carry particles")
    spread: float = Field(0.5, ge=0, le=100, allow_inf_nan=False, description="std of the roughening (m)")
    explore: float = Field(0.2, ge=0, le=1, allow_inf_nan=False, description="share of uniform carried particles")
    radius: float | None = Field(None, gt=0, allow_inf_nan=False, description="longest edge in m; none = no limit")
    area_margin: float | None = Field(None, ge=0, allow_inf_nan=False,
                                      description="growth of the start-goal box in m; none = whole volume")

    @model_validator(mode="after")
    def _fits(self) -> "PprmCarryParams":
        if self.max_particles < self.initial_samples:
            raise ValueError(f"max_particles {self.max_particles} is below initial_samples {self.initial_samples}")
        roadmap_fits(max(self.max_particles, self.carried), self.k_neighbours,
                     f"{max(self.max_particles, self.carried)} particles")
        return self


PLANNERS = [PrmGrowParams, PrmStarParams, GprmRouteParams, PprmCarryParams]
