"""A strict reader of OMPL's benchmark log format, written from the EBNF in
OMPL's documentation ("The benchmark logfile format", doc/markdown/benchmark.md),
independent of sarpath's writer: every line must be what the grammar says
comes next, or it raises."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

_TYPES = ("BOOLEAN", "INTEGER", "REAL")
_NUM = r"[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?"


class GrammarError(ValueError):
    pass


@dataclass
class PlannerData:
    name: str
    common: dict[str, str]
    properties: list[tuple[str, str]]
    runs: list[list[float | None]]


@dataclass
class Log:
    library: str | None
    version: str | None
    experiment: str
    experiment_properties: dict[str, tuple[str, str]]
    hostname: str
    date: str
    setup: str
    cpuinfo: str | None
    random_seed: int
    time_limit: float
    memory_limit: float
    runs_per_planner: int | None
    total_time: float
    enums: list[list[str]] = field(default_factory=list)
    planners: list[PlannerData] = field(default_factory=list)


class _Lines:
    def __init__(self, text: str):
        if not text.endswith("\n"):
            raise GrammarError("every line, the last included, must end with EOL")
        self.lines = text[:-1].split("\n")
        self.i = 0

    def peek(self) -> str | None:
        return self.lines[self.i] if self.i < len(self.lines) else None

    def next(self, what: str) -> str:
        line = self.peek()
        if line is None:
            raise GrammarError(f"end of file where {what} was expected")
        self.i += 1
        return line

    def match(self, pattern: str, what: str) -> re.Match:
        line = self.next(what)
        m = re.fullmatch(pattern, line)
        if m is None:
            raise GrammarError(f"line {self.i}: expected {what}, got {line!r}")
        return m


def _int_line(lines: _Lines, suffix: str, what: str) -> int:
    return int(lines.match(r"(\d+)" + re.escape(suffix), what).group(1))


def _multiline(lines: _Lines, what: str) -> str:
    lines.match(re.escape("<<<|"), f"{what} opening <<<|")
    body = []
    while (line := lines.next(f"{what} closing |>>>")) != "|>>>":
        body.append(line)
    if not body:
        raise GrammarError(f"{what}: a multi-line string has at least one string")
    return "\n".join(body)


def _datum(text: str) -> float | None:
    if text == "":
        return None
    if text in ("inf", "nan"):
        return float(text)
    if re.fullmatch(_NUM, text) is None:
        raise GrammarError(f"datum {text!r} is not a number, inf, nan or empty")
    return float(text)


def parse(text: str) -> Log:
    lines = _Lines(text)
    library = version = None
    m = re.fullmatch(r"(\S+) version (\S+)", lines.peek() or "")
    if m:
        lines.next("version")
        library, version = m.group(1), m.group(2)
    experiment = lines.match(r"Experiment (\S+)", "experiment").group(1)
    exp_props: dict[str, tuple[str, str]] = {}
    if re.fullmatch(r"\d+ experiment properties", lines.peek() or ""):
        n = _int_line(lines, " experiment properties", "experiment property count")
        for _ in range(n):
            pm = lines.match(r"(\S+) (" + "|".join(_TYPES) + r") ?= ?(" + _NUM + ")", "experiment property")
            exp_props[pm.group(1)] = (pm.group(2), pm.group(3))
    hostname = lines.match(r"Running on (\S+)", "hostname").group(1)
    date = lines.match(r"Starting at (.+)", "date").group(1)
    setup = _multiline(lines, "setup")
    cpuinfo = _multiline(lines, "cpuinfo") if lines.peek() == "<<<|" else None
    seed = _int_line(lines, " is the random seed", "random seed")
    time_limit = float(lines.match(r"(" + _NUM + ") seconds per run", "time limit").group(1))
    memory_limit = float(lines.match(r"(" + _NUM + ") MB per run", "memory limit").group(1))
    runs_per_planner = None
    if re.fullmatch(r"\d+ runs per planner", lines.peek() or ""):
        runs_per_planner = _int_line(lines, " runs per planner", "runs per planner")
    total = float(lines.match(r"(" + _NUM + ") seconds spent to collect the data", "total time").group(1))
    log = Log(library, version, experiment, exp_props, hostname, date, setup, cpuinfo, seed, time_limit,
              memory_limit, runs_per_planner, total)
    if re.fullmatch(r"\d+ enum types?", lines.peek() or ""):
        n = int(lines.match(r"(\d+) enum types?", "enum count").group(1))
        for _ in range(n):
            log.enums.append(lines.match(r"[^|\s]+(\|[^|]+)+", "enum").group(0).split("|"))
    n_planners = _int_line(lines, " planners", "planner count")
    if n_planners < 1:
        raise GrammarError("planners_data holds at least one planner")
    for _ in range(n_planners):
        name = lines.match(r"(\S+)", "planner name").group(1)
        n_common = _int_line(lines, " common properties", "common property count")
        common = {}
        for _ in range(n_common):
            cm = lines.match(r"(.+) = (\S+)", "planner property")
            common[cm.group(1)] = cm.group(2)
        n_props = _int_line(lines, " properties for each run", "run property count")
        if n_props < 1:
            raise GrammarError("run_properties holds at least one property")
        props = []
        for _ in range(n_props):
            pm = lines.match(r"(.+) (" + "|".join(_TYPES) + ")", "run property")
            props.append((pm.group(1), pm.group(2)))
        n_runs = _int_line(lines, " runs", "run count")
        runs = []
        for _ in range(n_runs):
            line = lines.next("run measurement")
            if not line.endswith("; "):
                raise GrammarError(f"line {lines.i}: a run measurement is data followed by '; ', got {line!r}")
            data = [_datum(x) for x in line[:-2].split("; ")]
            if len(data) != n_props:
                raise GrammarError(f"line {lines.i}: {len(data)} values for {n_props} properties")
            runs.append(data)
        lines.match(r"\.", "the planner's closing '.'")
        log.planners.append(PlannerData(name, common, props, runs))
    if lines.peek() is not None:
        raise GrammarError(f"line {lines.i + 1}: text after the last planner: {lines.peek()!r}")
    return log
