"""The benchmark database: SQLite with a `runs` table (one row per flight),
an `iterations` table (one row per planning iteration), a `flights` table
(what each flight left in space: the curve flown and the map built in
flight, absent from stores written before it) and a `sessions` table (one
row per `sarpath bench` invocation, for wall times), plus CSV export of the
first two. The tables of rows are made from the rows'
dataclasses (:mod:`sarpath.bench.record`, and the sessions' and unmade
worlds' here): a field is a column."""

from __future__ import annotations

import csv
import json
import os
import sqlite3
import time
from dataclasses import dataclass, fields
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, Iterable, get_args, get_type_hints

from sarpath.bench.record import FlightTrace, IterationRow, RunRecord, RunRow

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

    from sarpath.scenario import Scene


@dataclass(frozen=True, slots=True, kw_only=True)
class SessionRow:
    """One `sarpath bench` invocation."""

    #: the session's number, in the order they ran
    id: int
    #: when it started (local time, to the second)
    started_at: str
    #: its wall time (s)
    wall_s: float
    #: runs it flew and stored
    runs_done: int
    #: runs of its campaign already stored, so not flown
    runs_skipped: int
    #: runs flown in parallel
    jobs: int
    #: where they were flown: `local` or `dask://HOST:PORT`
    executor: str
    #: the machine it ran on, in one line (`execute.machine`)
    machine: str
    #: the command line
    command: str


@dataclass(frozen=True, slots=True, kw_only=True)
class UnmadeRow:
    """A world a suite could not make a scene of (a held-out map whose true
    grid closes every way between any start and goal), which its report counts."""

    #: the world's name in the suite
    name: str
    #: why no scene could be made of it
    reason: str


#: SQLite's type of each type of a row's field (an optional field's is its type's)
_SQL_TYPES: dict[type, str] = {str: "TEXT", int: "INTEGER", float: "REAL", bytes: "BLOB"}


def table_columns(row: type[DataclassInstance]) -> dict[str, str]:
    """The columns of a row's table: its fields, in their order, with their SQLite types."""
    hints = get_type_hints(row)
    out = {}
    for f in fields(row):
        hint = hints[f.name]
        (kind,) = [t for t in get_args(hint) or (hint,) if t is not type(None)]
        out[f.name] = _SQL_TYPES[kind]
    return out


#: the tables' columns: the rows' fields, with the keys that tie the tables together
RUN_COLUMNS = {**table_columns(RunRow), "run_key": "TEXT PRIMARY KEY"}
ITERATION_COLUMNS = {**table_columns(IterationRow), "run_key": "TEXT REFERENCES runs(run_key) ON DELETE CASCADE"}
FLIGHT_COLUMNS = {**table_columns(FlightTrace), "run_key": "TEXT PRIMARY KEY REFERENCES runs(run_key) ON DELETE CASCADE"}
SESSION_COLUMNS = {**table_columns(SessionRow), "id": "INTEGER PRIMARY KEY AUTOINCREMENT"}
UNMADE_COLUMNS = {**table_columns(UnmadeRow), "name": "TEXT PRIMARY KEY"}
#: each scene as it was flown, so the report can draw it from the database alone
SCENE_COLUMNS = {
    "scene_hash": "TEXT PRIMARY KEY", "name": "TEXT", "ref": "TEXT", "base_dir": "TEXT", "definition": "TEXT",
}


def _create(table: str, columns: dict[str, str], extra: str = "") -> str:
    cols = ", ".join(f"{k} {v}" for k, v in columns.items())
    return f"CREATE TABLE IF NOT EXISTS {table} ({cols}{extra})"


def _insert(table: str, columns: dict[str, str]) -> str:
    return f"INSERT INTO {table} ({', '.join(columns)}) VALUES ({', '.join('?' * len(columns))})"


def _values(row: DataclassInstance) -> tuple[Any, ...]:
    return tuple(getattr(row, f.name) for f in fields(row))


class FolderLock:
    """One benchmark writes to a folder at a time: an exclusive lock on
    `FOLDER/bench.lock` (released by the system when the holder dies, even
    by SIGKILL). A second holder gets a ValueError naming the first."""

    def __init__(self, folder: str | Path):
        self.path = Path(folder) / "bench.lock"
        self.file: IO[str] | None = None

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

    def __exit__(self, *exc: object) -> None:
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
            self.db.execute(_create("flights", FLIGHT_COLUMNS))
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

    def __exit__(self, *exc: object) -> None:
        self.close()

    def done_keys(self) -> set[str]:
        return {r[0] for r in self.db.execute("SELECT run_key FROM runs")}

    def add(self, record: RunRecord) -> None:
        """Store one run with its iterations and its trace, atomically (a run is all there or absent)."""
        with self.db:
            self.db.execute("DELETE FROM runs WHERE run_key = ?", (record.run.run_key,))
            self.db.execute(_insert("runs", RUN_COLUMNS), _values(record.run))
            self.db.executemany(_insert("iterations", ITERATION_COLUMNS), [_values(it) for it in record.iterations])
            if record.flight is not None:
                self.db.execute(_insert("flights", FLIGHT_COLUMNS), _values(record.flight))

    def add_scene(self, digest: str, scene: Scene, ref: str) -> None:
        with self.db:
            self.db.execute("INSERT OR REPLACE INTO scenes VALUES (?, ?, ?, ?, ?)",
                            (digest, scene.name, ref, str(scene.base_dir), scene.model_dump_json()))

    def scene(self, digest: str) -> Scene:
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

    def runs(self, where: str = "", args: Iterable[Any] = ()) -> list[RunRow]:
        q = f"SELECT {', '.join(RUN_COLUMNS)} FROM runs" + (f" WHERE {where}" if where else "") + \
            " ORDER BY scene, config, seed"
        return [RunRow(**dict(r)) for r in self.db.execute(q, tuple(args))]

    def iterations(self, run_key: str) -> list[IterationRow]:
        q = f"SELECT {', '.join(ITERATION_COLUMNS)} FROM iterations WHERE run_key = ? ORDER BY idx"
        return [IterationRow(**dict(r)) for r in self.db.execute(q, (run_key,))]

    def flight(self, run_key: str) -> FlightTrace | None:
        """What the run left in space; none for a run that raised, or one stored before flights were."""
        q = f"SELECT {', '.join(FLIGHT_COLUMNS)} FROM flights WHERE run_key = ?"
        row = self.db.execute(q, (run_key,)).fetchone()
        return FlightTrace(**dict(row)) if row is not None else None

    def add_unmade(self, name: str, reason: str) -> None:
        with self.db:
            self.db.execute("INSERT OR REPLACE INTO unmade VALUES (?, ?)", (name, reason))

    def unmade(self) -> list[UnmadeRow]:
        q = f"SELECT {', '.join(UNMADE_COLUMNS)} FROM unmade ORDER BY name"
        return [UnmadeRow(**dict(r)) for r in self.db.execute(q)]

    def sessions(self) -> list[SessionRow]:
        q = f"SELECT {', '.join(SESSION_COLUMNS)} FROM sessions ORDER BY id"
        return [SessionRow(**dict(r)) for r in self.db.execute(q)]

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
