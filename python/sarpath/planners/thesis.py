"""The thesis' planners (ch. 6), exactly as it defines them; the Rust core
runs them (`crates/sarpath-core/src/planner/{prm,gprm,pprm}.rs`)."""

from __future__ import annotations

from typing import Any, ClassVar, Literal

from pydantic import Field, field_validator, model_validator

from sarpath.planners.base import ParameterError
from sarpath.planners.native import NativeParams


#: the most edges a roadmap may try per iteration (samples x neighbours):
#: beyond it one iteration takes minutes
MAX_ROADMAP_EDGES = 2_000_000


def roadmap_fits(samples: int, k: int, what: str) -> None:
    if samples * k > MAX_ROADMAP_EDGES:
        raise ValueError(f"{what} x k_neighbours {k} = {samples * k:,} edges to try per iteration, over the "
                         f"limit of {MAX_ROADMAP_EDGES:,}")


class _Thesis(NativeParams):
    kind: ClassVar[str] = "thesis"


class PrmParams(_Thesis):
    """PRM (thesis algorithm 4)."""

    name: ClassVar[str] = "prm"
    title: ClassVar[str] = "PRM"
    summary: ClassVar[str] = ("uniform samples in the start-goal area, those in obstacles deleted, k nearest "
                              "neighbours, Dijkstra (thesis alg. 4)")
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Samples", "n_samples"),
        ("Neighbours", "k_neighbours"),
        ("Radius (m)", "radius"),
        ("Area margin (m)", "area_margin"),
    )

    n_samples: int = Field(50, ge=1, le=100_000, description="uniform samples per iteration")
    k_neighbours: int = Field(10, ge=1, le=1000, description="nearest neighbours tried per node")
    radius: float | None = Field(None, gt=0, allow_inf_nan=False,
                                 description="longest edge in m; none = no limit")
    area_margin: float | None = Field(None, ge=0, allow_inf_nan=False,
                                      description="growth of the start-goal box in m; none = whole volume")

    @model_validator(mode="after")
    def _fits(self) -> "PrmParams":
        roadmap_fits(self.n_samples, self.k_neighbours, f"n_samples {self.n_samples}")
        return self


class GprmParams(_Thesis):
    """GPRM (thesis algorithms 5-6): samples on a grid centred on the vehicle."""

    name: ClassVar[str] = "gprm"
    title: ClassVar[str] = "GPRM"
    summary: ClassVar[str] = ("samples per cell of an n x m grid centred on the vehicle, obstacles counted "
                              "inside the grid only (thesis alg. 5-6)")
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Samples per cell", "samples_per_cell"),
        ("Neighbours", "k_neighbours"),
        ("Grid (X*Y cells)", "grid_cells"),
        ("Cell size (m)", "cell_size"),
    )

    grid_cells: tuple[int, int] = Field((12, 24), description="cells along X and Y, e.g. 12x24")
    cell_size: float = Field(1.0, gt=0, le=1000, allow_inf_nan=False, description="side of a cell in m")
    samples_per_cell: int = Field(1, ge=1, le=1000, description="samples drawn in each cell")
    k_neighbours: int = Field(15, ge=1, le=1000, description="nearest neighbours tried per node")
    radius: float | None = Field(None, gt=0, allow_inf_nan=False, description="longest edge in m; none = no limit")
    area_margin: float | None = Field(None, ge=0, allow_inf_nan=False,
                                      description="growth of the start-goal box in m; none = whole volume")
    clip_to_area: bool = Field(False, description="keep the grid inside the flight area eA (shifted into it, "
                                                  "clipped where wider); the thesis' reading centres it on the "
                                                  "vehicle whatever the area")

    @field_validator("grid_cells", mode="before")
    @classmethod
    def _parse_cells(cls, v: Any) -> Any:
        if isinstance(v, str):
            parts = v.lower().replace("*", "x").split("x")
            if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
                raise ValueError(f"grid_cells must look like 12x24, got {v!r}")
            return tuple(int(p) for p in parts)
        return v

    @field_validator("grid_cells")
    @classmethod
    def _positive_cells(cls, v: tuple[int, int]) -> tuple[int, int]:
        if min(v) < 1 or v[0] * v[1] > 100_000:
            raise ValueError(f"grid_cells needs 1 to 1e5 cells with at least one along X and Y, got {v[0]}x{v[1]}")
        return v

    @model_validator(mode="after")
    def _fits(self) -> "GprmParams":
        n, m = self.grid_cells
        roadmap_fits(n * m * self.samples_per_cell, self.k_neighbours,
                     f"{n}x{m} cells x samples_per_cell {self.samples_per_cell}")
        return self

    def check_fits(self, scene) -> None:
        n, m = self.grid_cells
        width = min(n, m) * self.cell_size
        if width < 2 * scene.vehicle.radius:
            raise ParameterError(
                f"gprm.grid_cells {n}x{m} of {self.cell_size:g} m is {width:g} m across, narrower than "
                f"the vehicle ({2 * scene.vehicle.radius:g} m): the grid does not fit the vehicle")
        ext = scene.bounds.extent
        if n * self.cell_size > 10 * ext[0] or m * self.cell_size > 10 * ext[1]:
            raise ParameterError(
                f"gprm.grid_cells {n}x{m} of {self.cell_size:g} m spans {n * self.cell_size:g} x "
                f"{m * self.cell_size:g} m, over ten times the flight volume ({ext[0]:g} x {ext[1]:g} m)")


class PprmParams(_Thesis):
    """PPRM (thesis algorithm 7): PRM crossed with a particle filter."""

    name: ClassVar[str] = "pprm"
    title: ClassVar[str] = "PPRM"
    summary: ClassVar[str] = ("PRM whose n shortest paths are weighted (eq. 6.1) and whose accepted waypoints "
                              "are the next iteration's particles (thesis alg. 7)")
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Samples", "initial_samples"),
        ("Neighbours", "k_neighbours"),
        ("Paths", "n_paths"),
        ("Accept probability", "accept_probability"),
        ("Min particles", "min_particles"),
        ("Jitter (m)", "jitter"),
    )

    initial_samples: int = Field(50, ge=1, le=100_000, description="uniform particles when (re)sampling")
    k_neighbours: int = Field(10, ge=1, le=1000, description="nearest neighbours tried per node")
    n_paths: int = Field(2, ge=1, le=100, description="k shortest loopless paths (Yen)")
    accept_probability: float = Field(0.5, ge=0, le=1, allow_inf_nan=False,
                                      description="paths weighted above it pass their waypoints on")
    min_particles: int = Field(1, ge=0, le=100_000, description="resample below this many carried particles")
    jitter: float = Field(0.0, ge=0, le=100, allow_inf_nan=False, description="std of carried-particle jitter (m)")
    particles: Literal["waypoints", "count"] = Field(
        "waypoints", description="what accepted paths hand on: their waypoints (the text and fig. 6.2) or their "
                                 "count nS_P, drawn anew (algorithm 7 as written)")
    radius: float | None = Field(None, gt=0, allow_inf_nan=False, description="longest edge in m; none = no limit")
    area_margin: float | None = Field(None, ge=0, allow_inf_nan=False,
                                      description="growth of the start-goal box in m; none = whole volume")

    @model_validator(mode="after")
    def _fits(self) -> "PprmParams":
        roadmap_fits(self.initial_samples, self.k_neighbours, f"initial_samples {self.initial_samples}")
        return self


PLANNERS = [PrmParams, GprmParams, PprmParams]
