"""OMPL's planners as peers of PRM, GPRM and PPRM in the receding-horizon
loop: `ompl:RRTConnect` plans on the same collision world, from the same
positions, and answers with the same :class:`PlanOutcome` as the core's.

OMPL checks states and motions through our world, one Python callback per
check (OMPL's Python bindings cost): a state is valid when
`world.points_free` says so, and a motion when `world.segments_free` says
the whole segment is free (the exact voxel walk, not OMPL's sampling at a
resolution), so OMPL's paths are exactly as valid as the core planners'.

The `ompl` package is optional (`pip install 'sarpath[ompl]'`) and imported
only when an OMPL planner is built.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from types import ModuleType
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
import numpy.typing as npt
from pydantic import Field, model_validator

from sarpath.planners.base import ParameterError, PlannerParams, PlanOutcome, PlanStats

if TYPE_CHECKING:
    from sarpath import _core
    from sarpath.scenario import Scene

    #: what the planners plan on
    _World = _core.VoxelGrid | _core.SensorMap

#: an object of OMPL's Python bindings (spaces, states, planners, paths),
#: which have no type stubs
_Ompl = Any

#: the OMPL planners offered, by their OMPL class names
OMPL_PLANNERS = ("PRM", "PRMstar", "RRTConnect", "RRTstar", "BITstar")
#: the names the planners go by in papers, accepted on the command line
_SPELLINGS = {"PRM*": "PRMstar", "RRT*": "RRTstar", "BIT*": "BITstar"}
#: planners with a maximum motion length (OMPL's `range`)
_WITH_RANGE = ("RRTConnect", "RRTstar")
#: planners that minimise path length and so need OMPL's objective
_OPTIMISING = ("PRMstar", "RRTstar", "BITstar")

_INSTALL_HINT = "OMPL planners need the ompl package: pip install 'sarpath[ompl]'"


def _ompl() -> tuple[ModuleType, ModuleType, ModuleType]:
    """The ompl modules (base, geometric, util), or a clear error."""
    try:
        from ompl import base, geometric, util
    except ImportError as e:
        raise ParameterError(f"{_INSTALL_HINT} ({e})") from None
    return base, geometric, util


class OmplParams(PlannerParams):
    """One of OMPL's geometric planners, named on the command line as
    `ompl:<planner>` (e.g. `ompl:RRTConnect`, `ompl:RRT*`); one subclass
    per planner, made by `_params_class`."""

    kind: ClassVar[str] = "peer"
    #: the OMPL class name
    ompl_planner: ClassVar[str]
    table_rows: ClassVar[tuple[tuple[str, str], ...]] = (
        ("OMPL planner", "ompl_planner"),
        ("Time per plan (s)", "time_limit"),
        ("Range (m)", "range"),
        ("First solution", "first_solution"),
        ("Simplify", "simplify"),
    )

    time_limit: float = Field(0.1, gt=0, le=60, allow_inf_nan=False,
                              description="seconds OMPL may plan per iteration")
    range: float | None = Field(None, gt=0, le=1000, allow_inf_nan=False,
                                description="longest motion of RRTConnect / RRTstar in m; none = OMPL's default")
    first_solution: bool = Field(False, description="PRMstar, RRTstar and BITstar stop at their first solution "
                                                    "instead of improving it for all of time_limit (PRM and "
                                                    "RRTConnect always stop there)")
    simplify: bool = Field(True, description="shorten the path with OMPL's PathSimplifier; false = the "
                                             "planner's raw path, whose first waypoint is wherever the tree grew")
    max_checks: int | None = Field(None, ge=1, le=100_000_000,
                                   description="also stop a plan after this many state and motion checks: with a "
                                               "time_limit out of its reach, a run is the same on any machine "
                                               "under any load; none = time_limit only")

    @model_validator(mode="after")
    def _range_applies(self) -> "OmplParams":
        if self.range is not None and self.ompl_planner not in _WITH_RANGE:
            raise ValueError(f"range applies to {' and '.join(_WITH_RANGE)} only, not {self.ompl_planner}")
        return self

    def check_fits(self, scene: Scene) -> None:
        # Fail before the flight, with the install hint, when ompl is missing.
        _ompl()

    def build(self, seed: int) -> "OmplPlanner":
        _ompl()
        return OmplPlanner(self, seed)


class OmplPlanner:
    """Plans with a fresh OMPL planner each iteration, like the core's PRM
    (the map changes between iterations; OMPL keeps no state across them)."""

    def __init__(self, params: OmplParams, seed: int):
        self.params = params
        self.seed = seed
        self.plans = 0

    def plan(self, start: list[float], goal: list[float], world: _World) -> PlanOutcome:
        started = time.perf_counter()
        # OMPL waits for a valid goal until its termination condition, doing
        # no checks: a goal in unknown space, which the loop asks for first
        # where unknown space blocks, would spin to the clock, or past a
        # budget of checks to the clock. Blocked ends fail here, at once.
        blocked = [what for what, p in (("start", start), ("goal", goal))
                   if not world.points_free(np.asarray([p], dtype=np.float64))[0]]
        if blocked:
            self.plans += 1
            return PlanOutcome.failed(f"OMPL {self.params.ompl_planner}: the {' and '.join(blocked)} "
                                      f"{'is' if len(blocked) == 1 else 'are'} blocked on the planner's map",
                                      PlanStats(total_s=time.perf_counter() - started))
        checks = _Checks(world)
        try:
            points, solve_s, graph, failure = self._solve(start, goal, checks)
        finally:
            # Should OMPL keep its SpaceInformation, which holds our checkers,
            # past the plan (BIT*'s planner data does, see _graph), no map
            # is kept with it.
            checks.world = None
        self.plans += 1
        # OMPL does not report its phases: the states and motions it checked
        # through our world stand for samples and edges, and its solve,
        # which builds and searches at once, for the roadmap.
        stats = PlanStats(samples_drawn=checks.states, samples_kept=checks.valid_states, nodes=graph[0],
                          edges_tried=checks.motions, edges_kept=checks.valid_motions, roadmap_s=solve_s,
                          total_s=time.perf_counter() - started)
        # the edges of OMPL's graph (directed)
        details = {"graph_edges": graph[1]}
        if points is None:
            budget = "" if self.params.max_checks is None else f" or {self.params.max_checks} checks"
            return PlanOutcome.failed(f"OMPL {self.params.ompl_planner}: no exact solution in "
                                      f"{self.params.time_limit:g} s{budget} ({failure})", stats, details)
        return PlanOutcome.found(points, stats, details)

    def _solve(self, start: list[float], goal: list[float],
               checks: _Checks) -> tuple[npt.NDArray[np.float64] | None, float, tuple[int, int], str]:
        """OMPL's path as an (N, 3) array or None, the solve time, the
        planner graph's (vertices, edges), and why there is no path."""
        ob, og, ou = _ompl()
        with _quiet(ou):
            # Each iteration draws from its own seed, so an iteration's plan
            # depends on the run's seed and its index only.
            ou.RNG.setSeed(_ompl_seed(self.seed, self.plans))
            space = ob.RealVectorStateSpace(3)
            assert checks.world is not None  # plan() clears it only once _solve is done
            space.setBounds(_bounds(ob, checks.world))
            si = ob.SpaceInformation(space)
            si.setStateValidityChecker(checks.state_valid)
            si.setMotionValidator(_segment_validator_class()(si, checks))
            si.setup()
            pdef = ob.ProblemDefinition(si)
            pdef.setStartAndGoalStates(_state(space, start), _state(space, goal))
            if self.params.ompl_planner in _OPTIMISING:
                objective = ob.PathLengthOptimizationObjective(si)
                if self.params.first_solution:
                    # Any path meets an infinite threshold: OMPL's own way
                    # to stop an optimising planner at its first solution.
                    objective.setCostThreshold(objective.infiniteCost())
                pdef.setOptimizationObjective(objective)
            planner = self._planner(og, si)
            planner.setProblemDefinition(pdef)
            planner.setup()
            t = time.perf_counter()
            status = planner.solve(self._termination(ob, checks))
            solve_s = time.perf_counter() - t
            graph = self._graph(ob, si, planner, checks)
            # An approximate solution ends short of the goal: a failure here.
            if not pdef.hasExactSolution():
                failure = "approximate solution only" if pdef.hasApproximateSolution() else status.asString().lower()
                return None, solve_s, graph, failure
            path = pdef.getSolutionPath()
            if self.params.simplify:
                _shorten(og.PathSimplifier(si), path)
            return np.array([[s[0], s[1], s[2]] for s in path.getStates()]), solve_s, graph, ""

    def _termination(self, ob: ModuleType, checks: _Checks) -> _Ompl:
        """`time_limit`, or whichever of it and `max_checks` comes first: a
        wall-clock limit stops OMPL wherever the machine's load lets it get
        to, a count of checks at the same place every time."""
        timed = ob.timedPlannerTerminationCondition(self.params.time_limit)
        budget = self.params.max_checks
        if budget is None:
            return timed
        spent = ob.PlannerTerminationCondition(lambda: checks.states + checks.motions >= budget)
        return ob.plannerOrTerminationCondition(timed, spent)

    def _graph(self, ob: ModuleType, si: _Ompl, planner: _Ompl, checks: _Checks) -> tuple[int, int]:
        """(vertices, edges) of the planner's graph. BIT*'s planner data
        leaks its whole graph in ompl 2.0.1 (about 1 MB a plan): for BIT*,
        its kept samples and free motions stand for them."""
        if self.params.ompl_planner == "BITstar":
            return checks.valid_states, checks.valid_motions
        data = ob.PlannerData(si)
        planner.getPlannerData(data)
        return data.numVertices(), data.numEdges()

    def _planner(self, og: ModuleType, si: _Ompl) -> _Ompl:
        planner = getattr(og, self.params.ompl_planner)(si)
        if self.params.range is not None:
            planner.setRange(self.params.range)
        return planner


class _Checks:
    """State and motion checks on the world, counted."""

    def __init__(self, world: _World):
        #: None once the plan is over (see OmplPlanner.plan)
        self.world: _World | None = world
        self.states = self.valid_states = self.motions = self.valid_motions = 0

    def state_valid(self, s: _Ompl) -> bool:
        assert self.world is not None  # OMPL checks during the plan only
        ok = bool(self.world.points_free(np.array([[s[0], s[1], s[2]]]))[0])
        self.states += 1
        self.valid_states += ok
        return ok

    def motion_valid(self, a: _Ompl, b: _Ompl) -> bool:
        assert self.world is not None  # OMPL checks during the plan only
        ok = bool(self.world.segments_free(np.array([[a[0], a[1], a[2]]]), np.array([[b[0], b[1], b[2]]]))[0])
        self.motions += 1
        self.valid_motions += ok
        return ok


@functools.cache
def _segment_validator_class() -> type:
    """OMPL's MotionValidator subclassed, made once ompl is imported."""
    ob, _, _ = _ompl()

    # ob.MotionValidator: a class of OMPL's bindings (no stubs), reached through a variable
    class SegmentValidator(ob.MotionValidator):  # type: ignore[misc,name-defined]
        """A motion is valid when the world's exact walk finds the segment free."""

        def __init__(self, si: _Ompl, checks: _Checks):
            super().__init__(si)
            self.checks = checks

        def checkMotion(self, a: _Ompl, b: _Ompl) -> bool:
            return self.checks.motion_valid(a, b)

    return SegmentValidator


def _shorten(simplifier: _Ompl, path: _Ompl) -> None:
    """OMPL's `PathSimplifier.simplify` without its clock and its B-spline
    smoothing: the same shortcut steps, a fixed number of rounds (so the
    result does not depend on the machine's speed), and no spline, which
    would put a waypoint every 1 % of the length where the loop flies to
    the first waypoint."""
    simplifier.reduceVertices(path)
    simplifier.collapseCloseVertices(path)
    for _ in range(5):
        if not simplifier.reduceVertices(path):
            break
    for _ in range(5):
        if not simplifier.partialShortcutPath(path):
            break


def _bounds(ob: ModuleType, world: _World) -> _Ompl:
    """The world's grid box: the flight volume rounded out to whole voxels.
    States outside the flight volume itself are invalid by `points_free`."""
    lo = np.asarray(world.origin, dtype=np.float64)
    hi = lo + np.asarray(world.dims, dtype=np.float64) * world.resolution
    bounds = ob.RealVectorBounds(3)
    for i in range(3):
        bounds.setLow(i, float(lo[i]))
        bounds.setHigh(i, float(hi[i]))
    return bounds


def _state(space: _Ompl, p: Sequence[float]) -> _Ompl:
    s = space.allocState()
    for i in range(3):
        s[i] = float(p[i])
    return s


def _ompl_seed(seed: int, iteration: int) -> int:
    """A non-zero 32-bit seed for OMPL (it ignores 0) from the run's seed
    and the iteration."""
    return int(np.random.SeedSequence([seed, iteration]).generate_state(1)[0]) or 1


@contextmanager
def _quiet(ou: ModuleType) -> Iterator[None]:
    """OMPL logs at debug level by default, and reports reseeding its
    generator as an error: keep it silent while we plan."""
    previous = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        yield
    finally:
        ou.setLogLevel(previous)


def _params_class(planner: str) -> type[OmplParams]:
    doc = {"PRM": "Kavraki et al.'s PRM, OMPL's implementation",
           "PRMstar": "asymptotically optimal PRM* (Karaman & Frazzoli), OMPL's implementation",
           "RRTConnect": "bidirectional RRT (Kuffner & LaValle), OMPL's implementation",
           "RRTstar": "asymptotically optimal RRT* (Karaman & Frazzoli), OMPL's implementation",
           "BITstar": "Batch Informed Trees (Gammell et al.), OMPL's implementation"}[planner]
    return type(f"Ompl{planner}Params", (OmplParams,), {
        "__module__": __name__, "__doc__": f"OMPL's {planner}.", "name": f"ompl:{planner}",
        "title": f"OMPL {planner}", "summary": doc, "ompl_planner": planner,
        "__annotations__": {"name": ClassVar[str], "title": ClassVar[str], "summary": ClassVar[str],
                            "ompl_planner": ClassVar[str]}})


#: registered through the `sarpath.planners` entry point; `ompl:RRT*` is `ompl:RRTstar`
PLANNERS = [(_params_class(p), tuple(f"ompl:{k}" for k, v in _SPELLINGS.items() if v == p)) for p in OMPL_PLANNERS]
