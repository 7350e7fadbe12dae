"""The search space of a planner: one dimension per declared parameter,
read from its pydantic class (the native planners' classes are built from
the Rust core's declarations, so a range is declared once), and how a
trial draws a value of each.

Counts become int distributions, reals float ones (log-scaled where the
range is positive and spans more than two orders of magnitude), flags and
choices categorical ones; GPRM's `grid_cells` is a choice among sizes
around its default. A parameter without a finite range (a radius that may
be unlimited) is left at its default unless a space file gives one.
"""

from __future__ import annotations

import math
import types
from dataclasses import dataclass
from typing import Any, Literal, Union, get_args, get_origin

import annotated_types as at
import optuna
from pydantic.fields import FieldInfo

from sarpath.planners import ParameterError, PlannerParams, planner_params

#: a range whose high / low is above this is searched on a log scale
LOG_SPAN = 100.0
#: an open lower bound of 0 (`gt=0`) becomes high / OPEN_ZERO, so the range can be log-scaled
OPEN_ZERO = 1e4
#: the sizes of a cells parameter: its default's components, each halved, kept or doubled
CELL_FACTORS = (0.5, 1.0, 2.0)


@dataclass(frozen=True)
class Bounds:
    """A declared range; None is no limit on that side."""

    low: float | None
    high: float | None
    low_open: bool = False
    high_open: bool = False

    def holds(self, value: float) -> bool:
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            return False
        return not (self.high is not None and (value > self.high or (self.high_open and value == self.high)))

    def show(self) -> str:
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        return f"{'(' if self.low_open else '['}{lo}, {hi}{')' if self.high_open else ']'}"


@dataclass(frozen=True)
class Dimension:
    """How one parameter is searched: a number range, a choice, or one fixed value."""

    name: str
    kind: Literal["int", "float", "choice", "fixed"]
    low: float = 0.0
    high: float = 0.0
    log: bool = False
    #: the choices as a trial records them (text for sizes such as `12x24`)
    choices: tuple[Any, ...] = ()
    value: Any = None

    def suggest(self, trial: optuna.Trial) -> Any:
        if self.kind == "int":
            return trial.suggest_int(self.name, int(self.low), int(self.high), log=self.log)
        if self.kind == "float":
            return trial.suggest_float(self.name, self.low, self.high, log=self.log)
        if self.kind == "choice":
            return trial.suggest_categorical(self.name, self.choices)
        return self.value

    def show(self) -> str:
        if self.kind in ("int", "float"):
            return f"{self.kind} {self.low:g} .. {self.high:g}" + (" (log)" if self.log else "")
        if self.kind == "choice":
            return "one of " + ", ".join(as_text(c) for c in self.choices)
        return f"fixed at {as_text(self.value)}"


Space = dict[str, Dimension]


def as_text(value: Any) -> str:
    """A value as `--set` takes it (and a config label shows it): no commas or brackets."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (tuple, list)):
        return "x".join(str(v) for v in value)
    if value is None:
        return "none"
    return repr(value) if isinstance(value, float) else str(value)


def declared_bounds(info: FieldInfo) -> Bounds:
    low = high = None
    low_open = high_open = False
    for m in info.metadata:
        if isinstance(m, at.Ge):
            low = float(m.ge)  # type: ignore[arg-type]
        elif isinstance(m, at.Gt):
            low, low_open = float(m.gt), True  # type: ignore[arg-type]
        elif isinstance(m, at.Le):
            high = float(m.le)  # type: ignore[arg-type]
        elif isinstance(m, at.Lt):
            high, high_open = float(m.lt), True  # type: ignore[arg-type]
    return Bounds(low, high, low_open, high_open)


def base_type(info: FieldInfo) -> tuple[Any, bool]:
    """The field's type without `| None`, and whether None is allowed."""
    hint = info.annotation
    if get_origin(hint) in (Union, types.UnionType):
        args = [a for a in get_args(hint) if a is not type(None)]
        return (args[0] if len(args) == 1 else hint), len(args) < len(get_args(hint))
    return hint, False


def _number(name: str, kind: Literal["int", "float"], b: Bounds) -> Dimension | None:
    if b.low is None or b.high is None:
        return None
    low, high = b.low, b.high
    if b.low_open:
        low = (high / OPEN_ZERO if low == 0 and high > 0 else math.nextafter(low, math.inf)) if kind == "float" \
            else math.floor(low) + 1
    if b.high_open:
        high = math.nextafter(high, -math.inf) if kind == "float" else math.ceil(high) - 1
    return Dimension(name, kind, low, high, log=low > 0 and high / low > LOG_SPAN)


def _cells(cls: type[PlannerParams], name: str, default: tuple[int, int]) -> Dimension:
    sizes = []
    for fx in CELL_FACTORS:
        for fy in CELL_FACTORS:
            size = f"{max(1, round(default[0] * fx))}x{max(1, round(default[1] * fy))}"
            if size not in sizes and accepts(cls, name, size):
                sizes.append(size)
    return Dimension(name, "choice", choices=tuple(sizes))


def accepts(cls: type[PlannerParams], name: str, value: Any) -> bool:
    try:
        planner_params(cls.name, overrides={name: as_text(value)})
    except ParameterError:
        return False
    return True


def dimension(cls: type[PlannerParams], name: str) -> Dimension | None:
    """The declared dimension of one parameter, or None when it has no finite range."""
    info = cls.model_fields[name]
    hint, _ = base_type(info)
    if hint is bool:
        return Dimension(name, "choice", choices=(False, True))
    if get_origin(hint) is Literal:
        return Dimension(name, "choice", choices=get_args(hint))
    if get_origin(hint) is tuple and isinstance(info.default, tuple):
        return _cells(cls, name, info.default)
    if hint in (int, float):
        return _number(name, "int" if hint is int else "float", declared_bounds(info))
    return None


def declared_space(cls: type[PlannerParams]) -> Space:
    """Every own parameter of the planner with a finite range (not the map
    options every planner shares)."""
    own = [f for f in cls.model_fields if f not in PlannerParams.model_fields]
    return {name: d for name in own if (d := dimension(cls, name)) is not None}


def default_values(cls: type[PlannerParams], space: Space) -> dict[str, Any]:
    """The planner's declared defaults as a trial draws them, where the
    space holds them: a study's first trial, so that its best is never
    worse on the tuning flights than the defaults."""
    values = {}
    for name, d in space.items():
        default = cls.model_fields[name].default
        drawn = as_text(default) if isinstance(default, tuple) else default
        if (d.kind == "choice" and drawn in d.choices) or \
                (d.kind in ("int", "float") and d.low <= default <= d.high):
            values[name] = drawn
    return values


def overrides(params: dict[str, Any]) -> dict[str, str]:
    """A trial's values as the bench's `--set` overrides."""
    return {k: as_text(v) for k, v in params.items()}
