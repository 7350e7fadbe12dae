"""A flown run as the benchmark keeps it: its summary row, one row per
planning iteration, what the flight left in space (the curve flown and the
map built in flight), and the record that carries them from a worker to
the store.

The rows' fields are the columns of the store's `runs` and `iterations`
tables, in their order (:mod:`sarpath.bench.store` makes the tables from
them). A field a run may leave empty is optional: a failed run has no
timings, and a database written before a column was added has it empty.
Flags are 0 or 1, as SQLite stores them, and the options a run was flown
with are JSON text, as stored; the methods below parse them.
"""

from __future__ import annotations

import json
import zlib
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt


# keyword-only: the fields keep the columns' order, which mixes required and optional ones
@dataclass(frozen=True, slots=True, kw_only=True)
class RunRow:
    """One flight's summary."""

    #: the run's identity (`RunSpec.key`), which a resumed campaign skips on
    run_key: str
    #: the scene's name
    scene: str
    #: the content hash of the scene file flown (`campaign.scene_hash`)
    scene_hash: str
    #: the planner's registered name
    planner: str
    #: the planner with its overrides, e.g. `gprm[grid_cells=6x8]`
    config: str
    #: the resolved planner parameters (JSON)
    params: str
    #: the run's random seed
    seed: int
    #: the map planned on: `ground_truth` or `sensor`
    map_mode: str
    #: 1 when the flight reached the goal without touching a true obstacle, else 0
    success: int
    #: why the flight ended: the loop's reason, or the error a failed run raised
    reason: str
    #: planning iterations flown
    iterations: int | None = None
    #: planning time per iteration, mean (s)
    plan_mean_s: float | None = None
    #: planning time per iteration, median (s)
    plan_median_s: float | None = None
    #: planning time per iteration, 95th percentile (s)
    plan_p95_s: float | None = None
    #: planning time of the whole flight (s)
    plan_total_s: float | None = None
    #: ray casting of the flight's scans (s)
    sensing_s: float | None = None
    #: the scans' updates of the map and the planning grid (s)
    mapping_s: float | None = None
    #: turning the map into cluster boxes (s)
    clustering_s: float | None = None
    #: scans taken in flight
    scans: int | None = None
    #: distance flown (m)
    distance_m: float | None = None
    #: the scene's near-optimal path length (m)
    reference_m: float | None = None
    #: distance flown over the reference length
    distance_ratio: float | None = None
    #: the least gap between the vehicle's hull and an obstacle over the flight (m)
    min_clearance_m: float | None = None
    #: flown segments the exact checker finds touching a true obstacle
    collisions: int | None = None
    #: samples kept per iteration, mean
    samples_mean: float | None = None
    #: roadmap nodes per iteration, mean
    nodes_mean: float | None = None
    #: roadmap edges kept per iteration, mean
    edges_mean: float | None = None
    #: the run's wall time on its worker (s)
    wall_s: float | None = None
    #: the worker's host name
    host: str
    #: the installed sarpath's version
    sarpath_version: str
    #: when the run ended, to the microsecond (the report orders scene versions by it)
    finished_at: str
    #: the commit of the code that flew it (`provenance`): reports refuse a store of several
    code_commit: str | None = None
    #: 1 when that checkout had uncommitted changes that can change a flight
    code_dirty: int | None = None
    #: the traceback of a run that raised
    error_detail: str | None = None
    #: the loop options flown, profile included (JSON)
    loop: str | None = None
    #: the loop profile flown (`default`, `thesis`)
    profile: str | None = None
    #: simulated flight time (s)
    sim_time_s: float | None = None
    #: planning iterations that found no plan
    planning_failures: int | None = None
    #: moves out of a map that had closed in on the vehicle
    recoveries: int | None = None
    #: segments cut short where the planner's own map blocked them
    guarded_segments: int | None = None
    #: what the campaign changed in the scene: unknown-space policy, laser, grid rule (JSON)
    changes: str | None = None
    #: the caps the campaign set on the loop, where it set any (JSON)
    loop_limits: str | None = None
    #: the flight's largest speed (m/s), acceleration (m/s^2) and jerk (m/s^3); acceleration and
    #: jerk empty under `linear` motion, which starts and turns at once
    peak_speed: float | None = None
    peak_accel: float | None = None
    peak_jerk: float | None = None
    #: under a timed motion, the least time (s) any motion under the vehicle's limits takes
    #: along the path flown, stopping where the flight turned at rest (TOPP-RA, `sarpath.motion.bound`)
    time_bound_s: float | None = None

    def params_dict(self) -> dict[str, Any]:
        """The planner parameters, parsed."""
        parsed: dict[str, Any] = json.loads(self.params)
        return parsed

    def changes_dict(self) -> dict[str, Any]:
        """What the campaign changed in the scene, parsed; empty when nothing."""
        parsed: dict[str, Any] = json.loads(self.changes) if self.changes else {}
        return parsed

    def loop_dict(self) -> dict[str, Any]:
        """The loop options flown, parsed; empty for a run stored before they were."""
        parsed: dict[str, Any] = json.loads(self.loop or "{}")
        return parsed

    def limits_dict(self) -> dict[str, Any]:
        """The loop's caps the campaign set, parsed; empty when none."""
        parsed: dict[str, Any] = json.loads(self.loop_limits or "{}")
        return parsed


@dataclass(frozen=True, slots=True, kw_only=True)
class IterationRow:
    """One planning iteration of a flight."""

    #: the flight's `RunRow.run_key`
    run_key: str
    #: the iteration's place in the flight, from 0
    idx: int
    #: where the vehicle planned from, x (m)
    px: float
    #: where the vehicle planned from, y (m)
    py: float
    #: where the vehicle planned from, z (m)
    pz: float
    #: 1 when the planner found a plan, else 0
    planned: int
    #: where the vehicle flew to, x (m); empty when it stayed (a failed plan)
    wx: float | None = None
    #: where the vehicle flew to, y (m)
    wy: float | None = None
    #: where the vehicle flew to, z (m)
    wz: float | None = None
    #: the planner's time (s)
    planning_s: float
    #: ray casting of the iteration's scans (s)
    sensing_s: float
    #: the scans' updates of the map and the planning grid (s)
    mapping_s: float
    #: turning the map into cluster boxes (s)
    clustering_s: float
    #: length of the path planned (m)
    path_length: float | None = None
    #: samples the planner kept
    samples: int
    #: roadmap nodes
    nodes: int
    #: roadmap edges kept
    edges: int
    #: scans taken
    scans: int
    #: 1 when the vehicle stopped before `P(2)` because the map showed it blocked
    stopped_short: int
    #: why the planner found no plan, or the recovery's cause; empty after a plan
    reason: str | None = None
    #: 1 when the segment to `P(2)` was cut where the planner's own map blocks it
    guarded: int | None = None
    #: 1 when it was no plan but a move out of a map that had closed in
    recovered: int | None = None
    #: simulated time at the end of the iteration (s)
    sim_time_s: float | None = None
    #: voxels a grid search expanded
    expanded: int | None = None
    #: 1 when the planner kept its last plan instead of planning anew, 0 when it planned anew,
    #: empty when it does not say
    reused: int | None = None


@dataclass(frozen=True, slots=True, kw_only=True)
class FlightTrace:
    """What one flight left in space, for drawing it in 3D: the curve flown
    and the occupied cells of the map built in flight. Bytes, not rows: a
    blind flight's map is tens of thousands of cells."""

    #: the flight's `RunRow.run_key`
    run_key: str
    #: the points flown through, curves as chords: float32 little-endian, x y z per point
    path: bytes
    #: the map's voxel size (m); empty when the flight planned on the true obstacles
    map_resolution: float | None = None
    #: the map's occupied voxels as lattice indices (centre = (index + 0.5) * resolution):
    #: int32 little-endian, every i, then every j, then every k, zlib-compressed (a run of
    #: equal high bytes per axis: about 0.5 byte a cell)
    map_cells: bytes | None = None

    @classmethod
    def of(cls, run_key: str, path: npt.ArrayLike, lattice: npt.ArrayLike | None = None,
           resolution: float | None = None) -> "FlightTrace":
        points = np.asarray(path, dtype="<f4").reshape(-1, 3)
        if lattice is None:
            return cls(run_key=run_key, path=points.tobytes())
        cells = np.asarray(lattice, dtype="<i4").reshape(-1, 3)
        return cls(run_key=run_key, path=points.tobytes(), map_resolution=resolution,
                   map_cells=zlib.compress(np.ascontiguousarray(cells.T).tobytes(), 6))

    def points(self) -> npt.NDArray[np.float32]:
        """The curve flown, (N, 3)."""
        return np.frombuffer(self.path, dtype="<f4").reshape(-1, 3)

    def occupied(self) -> npt.NDArray[np.int32]:
        """The map's occupied voxels as lattice indices, (N, 3); none without a map."""
        if self.map_cells is None:
            return np.zeros((0, 3), dtype=np.int32)
        return np.frombuffer(zlib.decompress(self.map_cells), dtype="<i4").reshape(3, -1).T


@dataclass(frozen=True, slots=True)
class RunRecord:
    """What a worker returns for one run: the summary, its iterations and
    what it left in space (none for a run that raised)."""

    run: RunRow
    iterations: list[IterationRow]
    #: the wall-clock guard stopped it: not stored, flown again next time
    no_result: bool = False
    flight: FlightTrace | None = None
