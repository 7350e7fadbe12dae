"""The flight recorder: what one flight sensed, planned and changed in its
map, stamped with simulated time, so that a replay or an export can show
the flight after it ended. The replay (:mod:`sarpath.replay`) and the
exports read a :class:`FlightRecord`, never the loop's internals.

It is off unless asked for (``sarpath.fly(..., record=True)``): off, the
loop holds no recorder and the map keeps no journal of its changes. On, it
keeps every scan's returns, the cells whose occupancy each scan flipped
(the map's own journal, in the core), and every plan with the roadmap of
planners that make one (the core returns it on request); each iteration's
outcome (`P(2)`, a failed plan's reason, recoveries, guard cuts) comes from
the loop's log, and the poses from the flight's timeline.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Iterator, Protocol, Sequence, runtime_checkable

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from sarpath import _core
    from sarpath.timeline import Timeline

_F64 = npt.NDArray[np.float64]
_I64 = npt.NDArray[np.int64]

#: the rate of the poses a record keeps (Hz): the replay's frame rate
POSE_HZ = 20.0


@runtime_checkable
class ShowsRoadmap(Protocol):
    """A planner that can hand each plan's roadmap to the recorder."""

    def keep_roadmap(self, on: bool) -> None: ...

    def take_roadmap(self) -> tuple[_F64, _I64] | None: ...


class Logged(Protocol):
    """What the recorder reads of an iteration of the loop's log (`sarpath.loop.Iteration`)."""

    position: list[float]
    planned: bool
    waypoint: list[float] | None
    reason: str | None
    recovered: bool
    guarded: bool
    stopped_short: bool
    fell_back: bool
    subgoal: bool
    sim_time_s: float


@dataclass(frozen=True)
class ScanRecord:
    #: simulated time of the scan (s)
    t: float
    #: where the vehicle took it, as it estimated its pose (the map's frame)
    origin: _F64
    #: (N, 3) float32: the beams' returns, in the map's frame
    hits: npt.NDArray[np.float32]


@dataclass(frozen=True)
class MapChange:
    """The cells one scan flipped: lattice indices (cell `i` spans
    `[i, i + 1) * resolution`), and whether each became occupied (else free)."""

    t: float
    cells: _I64
    occupied: npt.NDArray[np.bool_]


@dataclass(frozen=True)
class Step:
    """One iteration of the loop, as it ended."""

    #: when it planned (or, for a recovery, decided to move out) (s)
    t: float
    position: _F64
    #: "planned", "failed" or "recovery"
    kind: str
    #: the plan from the vehicle (to the goal, or a frontier), when one was found
    path: _F64 | None
    #: `P(2)`, or where the move to it ended (guard cut, stopped short)
    waypoint: _F64 | None
    #: why the plan failed, or what the recovery was
    reason: str | None
    guarded: bool = False
    stopped_short: bool = False
    fell_back: bool = False
    subgoal: bool = False
    #: the planner's roadmap: nodes (N, 3) and edges (M, 2) as node indices
    roadmap: tuple[_F64, _I64] | None = None


#: a cell's lattice index packed in one int64, 21 bits an axis (offset to be
#: positive), its brick of 2^BRICK_BITS cells a side in the high bits
_AXIS_BITS, _OFFSET = 21, 1 << 20
BRICK_BITS = 4


def pack_cells(cells: _I64) -> _I64:
    """Cells (N, 3) as one int64 key each: the brick's index in the high
    bits (`key >> 3 * BRICK_BITS`), the cell within it in the low ones."""
    c = cells.astype(np.int64) + _OFFSET
    brick, inner = c >> BRICK_BITS, c & ((1 << BRICK_BITS) - 1)
    shift = _AXIS_BITS - BRICK_BITS
    high = (brick[:, 2] << (2 * shift)) | (brick[:, 1] << shift) | brick[:, 0]
    low = (inner[:, 2] << (2 * BRICK_BITS)) | (inner[:, 1] << BRICK_BITS) | inner[:, 0]
    packed: _I64 = (high << (3 * BRICK_BITS)) | low
    return packed


def unpack_cells(keys: _I64) -> _I64:
    shift = _AXIS_BITS - BRICK_BITS
    mask, brick_mask = (1 << BRICK_BITS) - 1, (1 << shift) - 1
    high, low = keys >> (3 * BRICK_BITS), keys & ((1 << (3 * BRICK_BITS)) - 1)
    axes = [((high >> (a * shift)) & brick_mask) << BRICK_BITS | ((low >> (a * BRICK_BITS)) & mask) for a in range(3)]
    cells: _I64 = np.column_stack(axes) - _OFFSET
    return cells


@dataclass(frozen=True)
class MapPeriod:
    """The map's changes over one period of simulated time: each cell they
    touched once (packed keys, `pack_cells`), with its state at the end."""

    #: the period's number (its start over its length)
    index: int
    #: the time of its last change (s)
    last_t: float
    keys: _I64
    occupied: npt.NDArray[np.bool_]


@dataclass
class FlightRecord:
    #: the map's cell size (m)
    resolution: float
    #: the vehicle in time, every 1 / POSE_HZ s: `t`, `position`, `velocity`, `acceleration`, `yaw_deg`
    poses: dict[str, _F64] = field(default_factory=dict)
    scans: list[ScanRecord] = field(default_factory=list)
    changes: list[MapChange] = field(default_factory=list)
    steps: list[Step] = field(default_factory=list)
    #: the map as the flight left it, as an OctoMap `.bt` file's bytes (None on a known map)
    map_bt: bytes | None = None

    def occupied_at(self, t: float) -> _I64:
        """The cells (lattice indices, (N, 3)) the map held occupied at
        simulated time `t`, replayed from the changes (each cell's last
        change up to `t` wins); cells occupied before the flight (a map read
        from a file) are not in it."""
        upto = [c for c in self.changes if c.t <= t]
        if not upto:
            return np.zeros((0, 3), dtype=np.int64)
        keys = pack_cells(np.concatenate([c.cells for c in upto]))[::-1]
        occupied = np.concatenate([c.occupied for c in upto])[::-1]
        held, last = np.unique(keys, return_index=True)  # of the reversed changes: each cell's last one
        return unpack_cells(held[occupied[last]])

    def map_periods(self, period_s: float) -> Iterator[MapPeriod]:
        """The map's changes gathered by periods of `period_s` s, in order,
        a cell's last change in a period winning; periods without a change
        are left out."""
        if not self.changes:
            return
        times = np.array([c.t for c in self.changes])
        sizes = [len(c.cells) for c in self.changes]
        keys = pack_cells(np.concatenate([c.cells for c in self.changes]))
        occupied = np.concatenate([c.occupied for c in self.changes])
        period_of = np.repeat(np.floor(times / period_s).astype(np.int64), sizes)
        time_of = np.repeat(times, sizes)
        # the changes come in time order: each period is one slice of them
        for part in np.split(np.arange(len(keys)), np.flatnonzero(np.diff(period_of)) + 1):
            k, last = np.unique(keys[part][::-1], return_index=True)  # of the reversed slice: each cell's last change
            yield MapPeriod(int(period_of[part[0]]), float(time_of[part[-1]]), k, occupied[part][::-1][last])

    def save(self, path: str | Path) -> Path:
        """Write the record as one compressed `.npz` (numpy's format)."""
        path = Path(path)
        arrays: dict[str, Any] = {"resolution": np.float64(self.resolution)}
        arrays.update({f"pose_{k}": v for k, v in self.poses.items()})
        arrays["scan_t"] = np.array([s.t for s in self.scans])
        arrays["scan_origin"] = np.array([s.origin for s in self.scans]).reshape(-1, 3)
        arrays["scan_sizes"] = np.array([len(s.hits) for s in self.scans], dtype=np.int64)
        arrays["scan_hits"] = _stack([s.hits for s in self.scans], np.float32, 3)
        arrays["change_t"] = np.array([c.t for c in self.changes])
        arrays["change_sizes"] = np.array([len(c.cells) for c in self.changes], dtype=np.int64)
        arrays["change_cells"] = _stack([c.cells for c in self.changes], np.int64, 3)
        arrays["change_occupied"] = _stack([c.occupied for c in self.changes], np.bool_)
        arrays["steps"] = np.array(_steps_json(self.steps))
        if self.map_bt is not None:
            arrays["map_bt"] = np.frombuffer(self.map_bt, dtype=np.uint8)
        for i, s in enumerate(self.steps):
            if s.path is not None:
                arrays[f"step{i}_path"] = s.path
            if s.roadmap is not None:
                arrays[f"step{i}_nodes"], arrays[f"step{i}_edges"] = s.roadmap
        with path.open("wb") as f:
            np.savez_compressed(f, **arrays)
        return path

    @staticmethod
    def load(path: str | Path) -> FlightRecord:
        import json

        with np.load(Path(path)) as z:
            record = FlightRecord(float(z["resolution"]))
            record.map_bt = z["map_bt"].tobytes() if "map_bt" in z.files else None
            record.poses = {k[len("pose_"):]: z[k] for k in z.files if k.startswith("pose_")}
            hits = np.split(z["scan_hits"], np.cumsum(z["scan_sizes"])[:-1]) if len(z["scan_sizes"]) else []
            record.scans = [ScanRecord(float(t), o, h) for t, o, h in zip(z["scan_t"], z["scan_origin"], hits)]
            bounds = np.cumsum(z["change_sizes"])[:-1]
            if len(z["change_sizes"]):
                cells, occupied = np.split(z["change_cells"], bounds), np.split(z["change_occupied"], bounds)
                record.changes = [MapChange(float(t), c, o) for t, c, o in zip(z["change_t"], cells, occupied)]
            for i, s in enumerate(json.loads(str(z["steps"]))):
                roadmap = (z[f"step{i}_nodes"], z[f"step{i}_edges"]) if f"step{i}_nodes" in z.files else None
                path_ = z[f"step{i}_path"] if f"step{i}_path" in z.files else None
                record.steps.append(Step(t=s["t"], position=np.asarray(s["position"]), kind=s["kind"], path=path_,
                                         waypoint=None if s["waypoint"] is None else np.asarray(s["waypoint"]),
                                         reason=s["reason"], guarded=s["guarded"], stopped_short=s["stopped_short"],
                                         fell_back=s["fell_back"], subgoal=s["subgoal"], roadmap=roadmap))
        return record


def _stack(parts: list[Any], dtype: type, width: int | None = None) -> Any:
    shape = (0, width) if width else (0,)
    return np.concatenate(parts).astype(dtype) if parts else np.zeros(shape, dtype=dtype)


def _steps_json(steps: list[Step]) -> str:
    import json

    return json.dumps([{"t": s.t, "position": s.position.tolist(), "kind": s.kind,
                        "waypoint": None if s.waypoint is None else s.waypoint.tolist(), "reason": s.reason,
                        "guarded": s.guarded, "stopped_short": s.stopped_short, "fell_back": s.fell_back,
                        "subgoal": s.subgoal} for s in steps])


class Recorder:
    """Collects one flight's record as it flies; `now` reads the loop's
    simulated time."""

    def __init__(self, resolution: float, now: Callable[[], float]):
        self.now = now
        self.record = FlightRecord(resolution)
        #: the plans in the order the loop made them: (time, path, roadmap)
        self._plans: list[tuple[float, _F64 | None, tuple[_F64, _I64] | None]] = []

    def watch(self, planner: object) -> None:
        """Ask `planner` for its roadmaps, where it has them."""
        if isinstance(planner, ShowsRoadmap):
            planner.keep_roadmap(True)

    def scan(self, after_s: float, origin: _F64, hits: _F64, grid: _core.SensorMap) -> None:
        """A scan taken `after_s` s after the loop's present, and the cells
        it flipped in `grid` (whose journal the loop keeps)."""
        t = self.now() + after_s
        self.record.scans.append(ScanRecord(t, np.asarray(origin, dtype=np.float64), hits.astype(np.float32)))
        cells, occupied = grid.take_changes()
        if len(cells):
            self.record.changes.append(MapChange(t, cells, occupied))

    def planned(self, path: _F64 | None, planner: object) -> None:
        roadmap = planner.take_roadmap() if isinstance(planner, ShowsRoadmap) else None
        self._plans.append((self.now(), path, roadmap))

    def finish(self, log: Sequence[Logged], timeline: Timeline, map_bt: bytes | None) -> FlightRecord:
        """The record, each iteration of `log` joined to the plan it made
        (every iteration but a recovery made one, in order), with the map
        as the flight left it (`.bt` bytes)."""
        plans = iter(self._plans)
        for it in log:
            t, path, roadmap = (it.sim_time_s, None, None) if it.recovered else next(plans)
            kind = "recovery" if it.recovered else "planned" if it.planned else "failed"
            self.record.steps.append(Step(
                t=t, position=np.asarray(it.position), kind=kind, path=path,
                waypoint=None if it.waypoint is None else np.asarray(it.waypoint, dtype=np.float64),
                reason=it.reason, guarded=it.guarded, stopped_short=it.stopped_short, fell_back=it.fell_back,
                subgoal=it.subgoal, roadmap=roadmap))
        self.record.poses = timeline.samples(POSE_HZ)
        self.record.map_bt = map_bt
        return self.record
