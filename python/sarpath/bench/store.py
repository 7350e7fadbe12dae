"""The benchmark database: SQLite with a `runs` table (one row per flight),
an `iterations` table (one row per planning iteration) and a `sessions`
table (one row per `sarpath bench` invocation, for wall times), plus CSV
export of the first two."""

from __future__ import annotations

import csv
import json
import os
import sqlite3
import time
from pathlib import Path
from typing import Any, Iterable

RUN_COLUMNS = {
    "run_key": "TEXT PRIMARY KEY", "scene": "TEXT", "scene_hash": "TEXT", "planner": "TEXT",
    "config": "TEXT", "params": "TEXT", "seed": "INTEGER", "map_mode": "TEXT",
    "success": "INTEGER", "reason": "TEXT", "iterations": "INTEGER",
    "plan_mean_s": "REAL", "plan_median_s": "REAL", "plan_p95_s": "REAL", "plan_total_s": "REAL",
    "sensing_s": "REAL", "mapping_s": "REAL", "clustering_s": "REAL", "scans": "INTEGER",
    "distance_m": "REAL", "reference_m": "REAL", "distance_ratio": "REAL", "min_clearance_m": "REAL",
    "collisions": "INTEGER", "samples_mean": "REAL", "nodes_mean": "REAL", "edges_mean": "REAL",
    "wall_s": "REAL", "host": "TEXT", "sarpath_version": "TEXT", "finished_at": "TEXT",
    # the code that flew it (sarpath.bench.provenance): reports refuse a store of several
    "code_commit": "TEXT", "code_dirty": "INTEGER",
    "error_detail": "TEXT",
    # the loop options flown (profile included), simulated time, what the loop did besides planning
    "loop": "TEXT", "profile": "TEXT", "sim_time_s": "REAL", "planning_failures": "INTEGER",
    "recoveries": "INTEGER", "guarded_segments": "INTEGER", "changes": "TEXT",
    # the caps the campaign set on the loop, where it set any (JSON)
    "loop_limits": "TEXT",
}
ITERATION_COLUMNS = {
    "run_key": "TEXT REFERENCES runs(run_key) ON DELETE CASCADE", "idx": "INTEGER",
    "px": "REAL", "py": "REAL", "pz": "REAL", "planned": "INTEGER", "wx": "REAL", "wy": "REAL", "wz": "REAL",
    "planning_s": "REAL", "sensing_s": "REAL", "mapping_s": "REAL", "clustering_s": "REAL",
    "path_length": "REAL", "samples": "INTEGER", "nodes": "INTEGER", "edges": "INTEGER", "scans": "INTEGER",
    "stopped_short": "INTEGER", "reason": "TEXT", "guarded": "INTEGER", "recovered": "INTEGER",
    "sim_time_s": "REAL", "expanded": "INTEGER",
    # 1 when the planner kept its last plan instead of planning anew, 0 when it planned anew,
    # empty when it does not say
    "reused": "INTEGER",
}
#: each scene as it was flown, so the report can draw it from the database alone
SCENE_COLUMNS = {
    "scene_hash": "TEXT PRIMARY KEY", "name": "TEXT", "ref": "TEXT", "base_dir": "TEXT", "definition": "TEXT",
}
#: the worlds a suite could not make a scene of (a held-out map whose true grid closes every way
#: between any start and goal), which its report counts
UNMADE_COLUMNS = {"name": "TEXT PRIMARY KEY", "reason": "TEXT"}
SESSION_COLUMNS = {
    "id": "INTEGER PRIMARY KEY AUTOINCREMENT", "started_at": "TEXT", "wall_s": "REAL", "runs_done": "INTEGER",
    "runs_skipped": "INTEGER", "jobs": "INTEGER", "executor": "TEXT", "machine": "TEXT", "command": "TEXT",
}


def _create(table: str, columns: dict[str, str], extra: str = "") -> str:
    cols = ", ".join(f"{k} {v}" for k, v in columns.items())
    return f"CREATE TABLE IF NOT EXISTS {table} ({cols}{extra})"


class FolderLock:
    """One benchmark writes to a folder at a time: an exclusive lock on
    `FOLDER/bench.lock` (released by the system when the holder dies, even
    by SIGKILL). A second holder gets a ValueError naming the first."""

    def __init__(self, folder: str | Path):
        self.path = Path(folder) / "bench.lock"
        self.file = None

    def __enter__(self) -> "FolderLock":
        import fcntl

        if self.file is not None:
            return self
        self.path.parent.mkdir(parents=True, exist_ok=True)
        f = open(self.path, "a+")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.seek(0)
            holder = f.read().strip() or "unknown"
            f.close()
            raise ValueError(f"another sarpath bench (pid {holder}) is writing to {self.path.parent}; wait for it "
                             f"to end or use another --out") from None
        f.seek(0)
        f.truncate()
        f.write(str(os.getpid()))
        f.flush()
        self.file = f
        return self

    def __exit__(self, *exc) -> None:
        if self.file is not None:
            self.file.close()
            self.file = None


class Store:
    """One benchmark database file. Safe to reopen: tables are created once."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.db = sqlite3.connect(self.path)
        self.db.row_factory = sqlite3.Row
        self.db.execute("PRAGMA foreign_keys = ON")
        with self.db:
            self.db.execute(_create("runs", RUN_COLUMNS))
            self.db.execute(_create("iterations", ITERATION_COLUMNS, ", PRIMARY KEY (run_key, idx)"))
            self.db.execute(_create("sessions", SESSION_COLUMNS))
            self.db.execute(_create("scenes", SCENE_COLUMNS))
            self.db.execute(_create("unmade", UNMADE_COLUMNS))
            # a database written before a column was added gets it, empty
            for table, columns in (("runs", RUN_COLUMNS), ("iterations", ITERATION_COLUMNS)):
                have = {r[1] for r in self.db.execute(f"PRAGMA table_info({table})")}
                for name, kind in columns.items():
                    if name not in have:
                        self.db.execute(f"ALTER TABLE {table} ADD COLUMN {name} {kind.split()[0]}")

    def close(self) -> None:
        self.db.close()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def done_keys(self) -> set[str]:
        return {r[0] for r in self.db.execute("SELECT run_key FROM runs")}

    def add(self, record: dict[str, Any]) -> None:
        """Store one run with its iterations, atomically (a run is all there or absent)."""
        run = {k: record["run"].get(k) for k in RUN_COLUMNS}
        with self.db:
            self.db.execute("DELETE FROM runs WHERE run_key = ?", (run["run_key"],))
            self.db.execute(f"INSERT INTO runs ({', '.join(run)}) VALUES ({', '.join('?' * len(run))})",
                            tuple(run.values()))
            rows = [tuple(it.get(k) for k in ITERATION_COLUMNS) for it in record["iterations"]]
            self.db.executemany(f"INSERT INTO iterations ({', '.join(ITERATION_COLUMNS)}) "
                                f"VALUES ({', '.join('?' * len(ITERATION_COLUMNS))})", rows)

    def add_scene(self, digest: str, scene, ref: str) -> None:
        with self.db:
            self.db.execute("INSERT OR REPLACE INTO scenes VALUES (?, ?, ?, ?, ?)",
                            (digest, scene.name, ref, str(scene.base_dir), scene.model_dump_json()))

    def scene(self, digest: str):
        """The scene flown under `digest`, rebuilt from its stored definition."""
        from sarpath.scenario import parse_scene

        row = self.db.execute("SELECT * FROM scenes WHERE scene_hash = ?", (digest,)).fetchone()
        if row is None:
            raise KeyError(f"scene {digest} is not in {self.path}")
        return parse_scene(json.loads(row["definition"]), base_dir=row["base_dir"], label=row["ref"])

    def add_session(self, started: float, runs_done: int, runs_skipped: int, jobs: int, executor: str,
                    machine: str, command: str) -> None:
        with self.db:
            self.db.execute("INSERT INTO sessions (started_at, wall_s, runs_done, runs_skipped, jobs, executor, "
                            "machine, command) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                            (time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(started)), time.time() - started,
                             runs_done, runs_skipped, jobs, executor, machine, command))

    def runs(self, where: str = "", args: Iterable[Any] = ()) -> list[dict[str, Any]]:
        q = "SELECT * FROM runs" + (f" WHERE {where}" if where else "") + " ORDER BY scene, config, seed"
        return [dict(r) for r in self.db.execute(q, tuple(args))]

    def iterations(self, run_key: str) -> list[dict[str, Any]]:
        return [dict(r) for r in self.db.execute("SELECT * FROM iterations WHERE run_key = ? ORDER BY idx",
                                                 (run_key,))]

    def add_unmade(self, name: str, reason: str) -> None:
        with self.db:
            self.db.execute("INSERT OR REPLACE INTO unmade VALUES (?, ?)", (name, reason))

    def unmade(self) -> list[dict[str, Any]]:
        return [dict(r) for r in self.db.execute("SELECT * FROM unmade ORDER BY name")]

    def sessions(self) -> list[dict[str, Any]]:
        return [dict(r) for r in self.db.execute("SELECT * FROM sessions ORDER BY id")]

    def export_csv(self, folder: str | Path) -> list[Path]:
        """`runs.csv` and `iterations.csv` in `folder`."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        written = []
        for table, columns in (("runs", RUN_COLUMNS), ("iterations", ITERATION_COLUMNS)):
            path = folder / f"{table}.csv"
            order = "scene, config, seed" if table == "runs" else "run_key, idx"
            with path.open("w", newline="") as f:
                w = csv.writer(f)
                w.writerow(columns)
                w.writerows(self.db.execute(f"SELECT {', '.join(columns)} FROM {table} ORDER BY {order}"))
            written.append(path)
        return written
