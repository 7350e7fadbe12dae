"""Running the runs: one flight per specification, on a local process pool
or on a Dask distributed cluster, gathered as run records.

A record (:class:`sarpath.bench.record.RunRecord`) is what the store keeps:
the run's summary row, one row per iteration and what the flight left in
space. Workers compute it
entirely, so the results do not depend on where a run was executed.
"""

from __future__ import annotations

import ctypes
import json
import os
import platform
import signal
import socket
import sys
import threading
import time
import traceback
from pathlib import Path
from dataclasses import replace
from datetime import datetime
from importlib.metadata import PackageNotFoundError, version
from multiprocessing import get_context
from typing import TYPE_CHECKING, Callable, Iterable, Iterator

import numpy as np

from sarpath.bench.campaign import RunSpec, apply_changes, scene_hash
from sarpath.bench.provenance import code_version
from sarpath.bench.record import FlightTrace, IterationRow, RunRecord, RunRow
from sarpath.bench.stats import summarize

if TYPE_CHECKING:
    from sarpath.flight import FlightResult, Iteration
    from sarpath.scenario import Scene
    from sarpath.sim import GroundTruth


def sarpath_version() -> str:
    try:
        return version("sarpath")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "unknown"


def run_one(spec: RunSpec) -> RunRecord:
    """Fly one run and return its record. A run that raises is recorded as
    failed with the error, so one broken run does not end a campaign."""
    from sarpath.flight import LoopLimits
    from sarpath.loop import fly
    from sarpath.planners import planner_params
    from sarpath.scenario import load_scene
    from sarpath.sim import GroundTruth

    started = time.perf_counter()
    try:
        scene = load_scene(spec.scene_ref)
        if scene_hash(scene) != spec.scene_hash:
            raise RuntimeError(f"scene {spec.scene_ref!r} on this worker differs from the one the benchmark was "
                               f"planned with (hash {scene_hash(scene)} != {spec.scene_hash})")
        params = planner_params(spec.planner, scene.preset(spec.planner), spec.overrides)
        if spec.changes:
            scene = scene.replace(**apply_changes(scene, spec.changes))
        result = fly(scene, spec.planner, params, seed=spec.seed, map_mode=spec.map_mode, loop=spec.loop or None,
                     limits=LoopLimits(**spec.limits), record=spec.rerun_dir is not None)
    except Exception as e:  # noqa: BLE001 - recorded, not swallowed: the run fails with the error
        return _failed_record(spec, f"error: {type(e).__name__}: {e}", time.perf_counter() - started,
                              traceback.format_exc())
    if spec.rerun_dir is not None:
        _write_replay(spec, result, scene)
    if result.guard_tripped:
        # Stopped by the wall clock, not by the run: no result, flown again next time.
        return RunRecord(_base_row(spec, 0, result.reason), [], no_result=True)
    truth = GroundTruth.of(scene)
    return flight_record(spec, result, truth, time.perf_counter() - started)


def _write_replay(spec: RunSpec, result: FlightResult, scene: Scene) -> None:
    """The run's Rerun recording in `spec.rerun_dir`. A recording that
    cannot be written leaves the run as flown: the command line counts the
    recordings missing at the end."""
    from sarpath.replay import write_rrd

    try:
        write_rrd(result, scene, Path(spec.rerun_dir or ".") / spec.replay_name)
    except OSError:
        pass  # counted by `sarpath bench` after the campaign, not mistaken for a failed flight


def flight_record(spec: RunSpec, result: FlightResult, truth: GroundTruth, wall_s: float) -> RunRecord:
    collisions = _colliding_moves(result, truth)
    times = np.asarray(result.planning_times_s, dtype=np.float64)
    plan = summarize(times)
    stats = [it.stats for it in result.log]
    peaks = result.motion.peaks() if result.motion is not None else None
    run = replace(
        _base_row(spec, int(result.success and collisions == 0), result.reason),
        iterations=result.iterations,
        plan_mean_s=plan.mean if plan.n else None,
        plan_median_s=plan.median if plan.n else None,
        plan_p95_s=plan.p95 if plan.n else None,
        plan_total_s=float(times.sum()),
        sensing_s=result.sensing_time_s,
        mapping_s=result.mapping_time_s,
        clustering_s=result.clustering_time_s,
        scans=result.scans,
        distance_m=result.distance_m,
        reference_m=result.reference_length_m,
        distance_ratio=result.distance_ratio,
        min_clearance_m=result.min_clearance_m if np.isfinite(result.min_clearance_m) else None,
        collisions=collisions,
        samples_mean=_mean(s.samples_kept for s in stats),
        nodes_mean=_mean(s.nodes for s in stats),
        edges_mean=_mean(s.edges_kept for s in stats),
        wall_s=wall_s,
        sim_time_s=result.sim_time_s,
        planning_failures=result.planning_failures,
        recoveries=result.recoveries,
        guarded_segments=result.guarded_segments,
        peak_speed=peaks.speed if peaks else None,
        peak_accel=peaks.accel if peaks else None,
        peak_jerk=peaks.jerk if peaks else None,
        time_bound_s=_time_bound(result, truth),
    )
    return RunRecord(run, [_iteration_row(spec.key, i, it) for i, it in enumerate(result.log)],
                     flight=_trace(spec.key, result))


def _trace(run_key: str, result: FlightResult) -> FlightTrace:
    """The curve flown (a timed motion's, not only the waypoints) and, blind,
    the map built in flight."""
    path = result.motion.path(result.trajectory[0])[0] if result.motion is not None else result.trajectory
    if result.mapper is None:
        return FlightTrace.of(run_key, path)
    return FlightTrace.of(run_key, path, result.mapper.grid.occupied_lattice(), result.mapper.resolution)


def _colliding_moves(result: FlightResult, truth: GroundTruth) -> int:
    """The moves (straight segments, curves, braking) that touch a true
    obstacle, judged again by the exact checker along each: the loop stops
    at the first collision, this counts every one. A curve is judged by its
    chords, the radius inflated by how far they stray from it."""
    if result.motion is None:
        traj = np.asarray(result.trajectory, dtype=np.float64).reshape(-1, 3)
        return int((~truth.segments_free(traj[:-1], traj[1:])).sum()) if len(traj) > 1 else 0
    radius, hits = truth.scene.vehicle.radius, 0
    for piece in result.motion.moves():
        path, chord = piece.path()
        a, b = path[:-1], path[1:]
        hit = ~truth.segments_free(a, b)
        if chord > 0:
            hit |= truth.segments_distance(a, b) <= radius + chord
        hits += bool(hit.any())
    return hits


def _time_bound(result: FlightResult, truth: GroundTruth) -> float | None:
    """Under a timed motion, the least time any motion under the vehicle's
    limits takes along the path flown (`sarpath.motion.bound`, TOPP-RA)."""
    if result.motion is None or result.loop.get("motion", "linear") == "linear":
        return None
    from sarpath.motion import Limits
    from sarpath.motion.bound import flight_bound_s

    return flight_bound_s(result.motion.moves(), Limits.cruise(truth.scene.vehicle))


def _iteration_row(run_key: str, idx: int, it: Iteration) -> IterationRow:
    wx, wy, wz = it.waypoint if it.waypoint is not None else (None, None, None)
    return IterationRow(
        run_key=run_key, idx=idx,
        px=it.position[0], py=it.position[1], pz=it.position[2],
        planned=int(it.planned), wx=wx, wy=wy, wz=wz,
        planning_s=it.planning_time_s, sensing_s=it.sensing_s, mapping_s=it.mapping_s,
        clustering_s=it.clustering_s, path_length=it.path_length,
        samples=it.stats.samples_kept, nodes=it.stats.nodes,
        edges=it.stats.edges_kept, scans=it.scans,
        stopped_short=int(it.stopped_short), reason=it.reason, guarded=int(it.guarded),
        recovered=int(it.recovered), sim_time_s=it.sim_time_s, expanded=it.stats.expanded,
        reused=int(it.details["reused"]) if it.details and "reused" in it.details else None,
    )


def _mean(values: Iterable[int | float | None]) -> float | None:
    v = [x for x in values if x is not None]
    return float(np.mean(v)) if v else None


def _base_row(spec: RunSpec, success: int, reason: str) -> RunRow:
    commit, dirty = code_version()
    return RunRow(
        run_key=spec.key, scene=spec.scene, scene_hash=spec.scene_hash, planner=spec.planner,
        config=spec.config, params=json.dumps(spec.params, sort_keys=True), seed=spec.seed,
        map_mode=spec.map_mode, success=success, reason=reason, host=socket.gethostname(),
        sarpath_version=sarpath_version(),
        code_commit=commit, code_dirty=int(dirty),
        loop=json.dumps(spec.loop, sort_keys=True), profile=spec.loop.get("profile"),
        changes=json.dumps(spec.changes, sort_keys=True) if spec.changes else None,
        loop_limits=json.dumps(spec.limits, sort_keys=True) if spec.limits else None,
        # microseconds: the report orders runs by it (newest scene version wins)
        finished_at=datetime.now().isoformat(timespec="microseconds"),
    )


def _failed_record(spec: RunSpec, reason: str, wall_s: float, detail: str) -> RunRecord:
    run = replace(_base_row(spec, 0, reason), iterations=0, collisions=0, wall_s=wall_s, error_detail=detail)
    return RunRecord(run, [])


# ---- executors ----------------------------------------------------------------


def _single_threaded_worker() -> None:
    # Runs share the machine: one ray-casting thread each keeps timings comparable
    # whatever the number of jobs (set before the Rust pool starts).
    os.environ.setdefault("RAYON_NUM_THREADS", "1")


def _local_worker() -> None:
    """A pool worker: single-threaded, leaves Ctrl-C to the parent (which
    stops the pool), and ends with its parent however the parent ends (a
    SIGKILL gives the parent no chance to stop it)."""
    _single_threaded_worker()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    # Elsewhere, and for a parent gone before prctl took effect: watch it.
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


_PR_SET_PDEATHSIG = 1


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(1)


def local_runs(specs: list[RunSpec], jobs: int) -> Iterator[RunRecord]:
    """Run `specs` on `jobs` local processes (in this process when jobs == 1),
    yielding records as they finish. Closing the iterator early (an
    interrupt) terminates the workers."""
    if jobs == 1:
        for spec in specs:
            yield run_one(spec)
        return
    # spawn, not fork: the parent may already hold Rust thread pools
    pool = get_context("spawn").Pool(processes=jobs, initializer=_local_worker)
    try:
        yield from pool.imap_unordered(run_one, specs)
        pool.close()
    finally:
        pool.terminate()
        pool.join()


def dask_runs(specs: list[RunSpec], address: str) -> Iterator[RunRecord]:
    """Run `specs` on the Dask distributed scheduler at `address`
    (`tcp://host:port`); the workers need sarpath installed."""
    try:
        from distributed import Client, as_completed as dask_completed
    except ImportError:
        raise RuntimeError("the dask executor needs the dask extra: pip install 'sarpath[dask]'") from None
    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError) as e:
        raise RuntimeError(f"no Dask scheduler answers at {address}: {e}") from None
    with client:
        client.run(_single_threaded_worker)
        futures = client.map(run_one, specs, pure=False)
        try:
            for f in dask_completed(futures):
                yield f.result()
        finally:
            client.cancel(futures)


def executor(name: str, jobs: int) -> Callable[[list[RunSpec]], Iterator[RunRecord]]:
    """`local` (a process pool of `jobs`) or `dask://HOST:PORT`."""
    if jobs < 1:
        raise ValueError(f"--jobs must be at least 1, got {jobs}")
    if name == "local":
        return lambda specs: local_runs(specs, jobs)
    if name.startswith("dask://"):
        host, _, port = name[len("dask://"):].rpartition(":")
        if not host or not port.isdigit() or not 0 < int(port) < 65536:
            raise ValueError(f"--executor must be 'local' or 'dask://HOST:PORT', got {name!r}")
        try:
            socket.getaddrinfo(host, int(port))
        except OSError:
            raise ValueError(f"--executor {name}: unknown host {host!r}") from None
        address = f"tcp://{host}:{port}"
        return lambda specs: dask_runs(specs, address)
    raise ValueError(f"--executor must be 'local' or 'dask://HOST:PORT', got {name!r}")


def machine() -> str:
    """One line naming this machine, for the report."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{socket.gethostname()}: {cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"
