"""What every planner shares, whatever it is written in: its parameter
object, the plan it returns (the core's class) and the protocol the loop calls.

Parameters are plain validated objects, one class per planner (like
scikit-learn's estimators' parameters): defaults, validation with clear
messages, and the rows the run summary shows. A parameter class names its
planner and builds it; see :mod:`sarpath.planners.registry` for how
planners are found by name.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar, Literal, Protocol

from pydantic import BaseModel, ConfigDict, Field

from sarpath import _core

if TYPE_CHECKING:
    from sarpath.scenario import Scene


class ParameterError(ValueError):
    """A planner name or parameter value that cannot be used."""


#: what a planner is, for `sarpath planners` and the reports
KINDS = ("thesis", "baseline", "variant", "peer", "user")


#: Work of one planning iteration (counts and phase times), and one plan:
#: the path from the current position to the goal (`path[1]` is the thesis'
#: `P(2)`, where the vehicle flies next) or why there is none. Both are the
#: core's classes, so a plan is one type whoever made it:
#: `PlanOutcome.found(path, stats, details)`, `PlanOutcome.failed(reason, ...)`.
PlanStats = _core.PlanStats
PlanOutcome = _core.PlanOutcome


class Planner(Protocol):
    """A stateful planner, one per flight. `world` answers `points_free`
    and `segments_free` for (N, 3) arrays and has `origin`, `dims` and
    `resolution` (a `sarpath._core.VoxelGrid` or `SensorMap`)."""

    def plan(self, start: list[float], goal: list[float],
             world: _core.VoxelGrid | _core.SensorMap) -> PlanOutcome: ...


class PlannerParams(BaseModel):
    """The parameters of one planner. A subclass sets the class variables
    below, declares its parameters as fields, and implements `build`."""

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
    #: obstacles=clusters: the order the occupied voxels are clustered in:
    #: scan-line order of their keys, or OctoMap's leaf order (the order
    #: the thesis most likely received them in)
    cluster_order: Literal["scanline", "leaf"] = "scanline"

    #: name used on the command line and in scene presets
    name: ClassVar[str]
    #: thesis-style title
    title: ClassVar[str]
    #: one of KINDS
    kind: ClassVar[str] = "user"
    #: one line: the idea, and where it comes from
    summary: ClassVar[str] = ""
    #: (summary row label, field name), in the order of the thesis' tables
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = ()

    def build(self, seed: int) -> Planner:
        raise NotImplementedError(f"{type(self).__name__} does not say how to build its planner")

    def check_fits(self, scene: Scene) -> None:
        """Raise ParameterError when the parameters cannot work in `scene`."""

    def planner_fields(self) -> dict[str, Any]:
        """This planner's own parameters (not the map options every planner has)."""
        own = set(type(self).model_fields) - set(PlannerParams.model_fields)
        return self.model_dump(include=own)

    def table(self) -> list[tuple[str, str]]:
        return [(label, _show(getattr(self, f))) for label, f in self.table_rows]


def _show(v: object) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, (tuple, list)):
        return "x".join(str(x) for x in v)
    return str(v)
