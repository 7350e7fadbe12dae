"""Planner parameter objects and the planner factory.

Parameters are plain validated objects, one class per planner (like
scikit-learn's estimators' parameters): defaults, validation with clear
messages, and the rows the run summary shows. The planners themselves run
in the Rust core.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from sarpath import _core


class ParameterError(ValueError):
    """A planner name or parameter value that cannot be used."""


class PlannerParams(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    #: what the planners' collision checks use on a map built in flight: the
    #: inflated voxels, or the thesis' pipeline OctoMap -> clustering ->
    #: planner, where each cluster's box, inflated, is an obstacle
    obstacles: Literal["voxels", "clusters"] = "voxels"
    #: obstacles=clusters: what a cluster becomes. ``box``: its oriented
    #: box (the thesis' reading; one box per face, which closes an opening
    #: inside a face, e.g. a window in a wall); ``rectangles``: the cluster
    #: cut in its face frame into rectangles covering only its voxels
    cluster_fit: Literal["box", "rectangles"] = "box"
    #: obstacles=clusters: the voxels of clusters below min_points are
    #: dropped (thesis) or kept as obstacles, one box per voxel
    cluster_small: Literal["drop", "voxels"] = "drop"
    #: obstacles=clusters: margin (m) added to every half extent of the boxes
    cluster_pad: float = Field(0.0, ge=0, le=10, allow_inf_nan=False)

    #: name used on the command line and in scene presets
    name: ClassVar[str]
    #: thesis-style title
    title: ClassVar[str]
    #: (summary row label, field name), in the order of the thesis' tables
    table_rows: ClassVar[tuple[tuple[str, str], ...]]

    def build(self, seed: int) -> _core.Planner:
        raise NotImplementedError

    def check_fits(self, scene) -> None:
        """Raise ParameterError when the parameters cannot work in `scene`."""

    def table(self) -> list[tuple[str, str]]:
        return [(label, _show(getattr(self, f))) for label, f in self.table_rows]


def _show(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, (tuple, list)):
        return "x".join(str(x) for x in v)
    return str(v)


def _inf(v: float | None) -> float:
    return math.inf if v is None else float(v)


class PrmParams(PlannerParams):
    """PRM (thesis algorithm 4)."""

    name: ClassVar[str] = "prm"
    title: ClassVar[str] = "PRM"
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Samples", "n_samples"),
        ("Neighbours", "k_neighbours"),
        ("Radius (m)", "radius"),
        ("Area margin (m)", "area_margin"),
    )

    n_samples: int = Field(50, ge=1, le=10_000_000, description="uniform samples per iteration")
    k_neighbours: int = Field(10, ge=1, le=10_000, description="nearest neighbours tried per node")
    radius: float | None = Field(None, gt=0, allow_inf_nan=False,
                                 description="longest edge in m; none = no limit")
    area_margin: float | None = Field(None, ge=0, allow_inf_nan=False,
                                      description="growth of the start-goal box in m; none = whole volume")

    def build(self, seed: int) -> _core.Planner:
        return _core.Planner.prm(self.n_samples, self.k_neighbours, _inf(self.radius),
                                 _inf(self.area_margin), seed)


class GprmParams(PlannerParams):
    """GPRM (thesis algorithms 5-6): samples on a grid centred on the vehicle."""

    name: ClassVar[str] = "gprm"
    title: ClassVar[str] = "GPRM"
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Samples per cell", "samples_per_cell"),
        ("Neighbours", "k_neighbours"),
        ("Grid (X*Y cells)", "grid_cells"),
        ("Cell size (m)", "cell_size"),
    )

    grid_cells: tuple[int, int] = Field((12, 24), description="cells along X and Y, e.g. 12x24")
    cell_size: float = Field(1.0, gt=0, le=1000, allow_inf_nan=False, description="side of a cell in m")
    samples_per_cell: int = Field(1, ge=1, le=10_000)
    k_neighbours: int = Field(15, ge=1, le=10_000)
    radius: float | None = Field(None, gt=0, allow_inf_nan=False)
    area_margin: float | None = Field(None, ge=0, allow_inf_nan=False)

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
        if min(v) < 1 or v[0] * v[1] > 1_000_000:
            raise ValueError(f"grid_cells needs 1 to 1e6 cells with at least one along X and Y, got {v[0]}x{v[1]}")
        return v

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

    def build(self, seed: int) -> _core.Planner:
        return _core.Planner.gprm(self.grid_cells, self.cell_size, self.samples_per_cell, self.k_neighbours,
                                  _inf(self.radius), _inf(self.area_margin), seed)


class PprmParams(PlannerParams):
    """PPRM (thesis algorithm 7): PRM crossed with a particle filter."""

    name: ClassVar[str] = "pprm"
    title: ClassVar[str] = "PPRM"
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("Samples", "initial_samples"),
        ("Neighbours", "k_neighbours"),
        ("Paths", "n_paths"),
        ("Accept probability", "accept_probability"),
        ("Min particles", "min_particles"),
        ("Jitter (m)", "jitter"),
    )

    initial_samples: int = Field(50, ge=1, le=10_000_000, description="uniform particles when (re)sampling")
    k_neighbours: int = Field(10, ge=1, le=10_000)
    n_paths: int = Field(2, ge=1, le=1000, description="k shortest loopless paths (Yen)")
    accept_probability: float = Field(0.5, ge=0, le=1, allow_inf_nan=False)
    min_particles: int = Field(1, ge=0, le=10_000_000, description="resample below this many carried particles")
    jitter: float = Field(0.0, ge=0, le=100, allow_inf_nan=False, description="std of carried-particle jitter (m)")
    radius: float | None = Field(None, gt=0, allow_inf_nan=False)
    area_margin: float | None = Field(None, ge=0, allow_inf_nan=False)

    def build(self, seed: int) -> _core.Planner:
        return _core.Planner.pprm(self.initial_samples, self.k_neighbours, self.n_paths, self.accept_probability,
                                  self.min_particles, self.jitter, _inf(self.radius), _inf(self.area_margin), seed)


PLANNERS: dict[str, type[PlannerParams]] = {p.name: p for p in (PrmParams, GprmParams, PprmParams)}
#: planner names `ompl:<planner>` run OMPL's planners (sarpath.ompl_peer)
OMPL_PREFIX = "ompl:"


def _coerce(text: Any) -> Any:
    if isinstance(text, str) and text.strip().lower() in ("none", "null", "inf", ""):
        return None
    return text


def planner_params(name: str, preset: dict[str, Any] | None = None,
                   overrides: dict[str, Any] | None = None) -> PlannerParams:
    """Parameters of planner `name`: defaults, then the scene's preset, then
    the overrides (strings from `--set` are converted by the field types)."""
    values = {**(preset or {}), **{k: _coerce(v) for k, v in (overrides or {}).items()}}
    cls = PLANNERS.get(name)
    if name.startswith(OMPL_PREFIX):
        from sarpath.ompl_peer import OmplParams, ompl_planner

        # The OMPL planner is part of the name, e.g. `ompl:RRTConnect`.
        if "planner" in values:
            raise ParameterError(f"{name}: the OMPL planner is chosen by the name {OMPL_PREFIX}<planner>, "
                                 f"not by a parameter, got planner={values['planner']!r}")
        cls, values = OmplParams, {**values, "planner": ompl_planner(name[len(OMPL_PREFIX):])}
    if cls is None:
        from sarpath.ompl_peer import OMPL_PLANNERS

        raise ParameterError(f"unknown planner {name!r}; known planners: {', '.join(sorted(PLANNERS))}, "
                             f"and OMPL's as {OMPL_PREFIX}<planner>: {', '.join(OMPL_PLANNERS)}")
    try:
        return cls(**values)
    except ValidationError as e:
        lines = []
        for err in e.errors():
            field = ".".join(str(x) for x in err["loc"]) or "?"
            if err["type"] == "extra_forbidden":
                known = ", ".join(cls.model_fields)
                lines.append(f"{name}: unknown parameter {field!r} (known: {known})")
            else:
                lines.append(f"{name}.{field}: {err['msg'].lower()}, got {err.get('input')!r}")
        raise ParameterError("\n".join(lines)) from None


def parse_assignments(items: list[str]) -> dict[str, str]:
    """`["k_neighbours=15", "n_samples=400"]` -> a dict; a clear error otherwise."""
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ParameterError(f"--set expects key=value, got {item!r}")
        out[key.strip()] = value.strip()
    return out


def check_seed(seed: int) -> int:
    if not (0 <= seed < 2**64):
        raise ParameterError(f"seed must be an integer in [0, 2^64), got {seed}")
    return seed
