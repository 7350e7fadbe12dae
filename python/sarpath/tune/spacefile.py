"""The space file: a small YAML mapping that narrows the declared space,
one entry per parameter::

    k_neighbours: {low: 5, high: 30}
    cell_size: {low: 0.5, high: 2.0, log: true}
    grid_cells: {choices: [6x12, 12x24, 24x48]}
    clip_to_area: false        # a fixed value

Whatever it names must be a parameter of the planner and lie inside its
declared range; a mistake is one line naming the parameter.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sarpath.planners import ParameterError, PlannerParams
from sarpath.tune.space import Dimension, Space, accepts, as_text, base_type, declared_bounds, declared_space
from sarpath.tune.yamlfile import read_yaml

#: the keys of a range entry
RANGE_KEYS = {"low", "high", "log"}


class SpaceError(ParameterError):
    """A space file that cannot be used: one line naming the parameter."""


def read_space(path: Path, cls: type[PlannerParams]) -> Space:
    """The declared space of `cls`, narrowed by the file at `path`."""
    data = read_yaml(path, "space file", SpaceError)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise SpaceError(f"space file {path}: expected a mapping of parameter names, got {type(data).__name__}")
    return narrow(declared_space(cls), data, cls, str(path))


def narrow(space: Space, entries: dict[str, Any], cls: type[PlannerParams], where: str = "space") -> Space:
    out = dict(space)
    for name, entry in entries.items():
        if name not in cls.model_fields:
            raise SpaceError(f"{where}: {cls.name} has no parameter {name!r} (known: {', '.join(cls.model_fields)})")
        out[name] = _entry(cls, str(name), entry, f"{where}: {cls.name}.{name}")
    return out


def _entry(cls: type[PlannerParams], name: str, entry: Any, label: str) -> Dimension:
    if isinstance(entry, dict) and "choices" in entry:
        return _choices(cls, name, entry, label)
    if isinstance(entry, dict) and set(entry) & RANGE_KEYS:
        return _range(cls, name, entry, label)
    if isinstance(entry, dict):
        raise SpaceError(f"{label}: expected {{low, high, log}}, {{choices: [...]}} or a value, got keys "
                         f"{', '.join(map(str, entry))}")
    if not accepts(cls, name, entry):
        raise SpaceError(f"{label}: {entry!r} is not a value it takes")
    return Dimension(name, "fixed", value=entry)


def _choices(cls: type[PlannerParams], name: str, entry: dict[str, Any], label: str) -> Dimension:
    extra = set(entry) - {"choices"}
    choices = entry["choices"]
    if extra:
        raise SpaceError(f"{label}: choices take no other keys, got {', '.join(sorted(map(str, extra)))}")
    if not isinstance(choices, list) or not choices:
        raise SpaceError(f"{label}: choices must be a non-empty list, got {choices!r}")
    for c in choices:
        if not accepts(cls, name, c):
            raise SpaceError(f"{label}: choice {c!r} is not a value it takes")
    # sizes such as 12x24 are searched as text: Optuna's choices are plain values
    plain = tuple(as_text(c) if isinstance(c, (list, tuple)) else c for c in choices)
    return Dimension(name, "choice", choices=tuple(dict.fromkeys(plain)))


def _range(cls: type[PlannerParams], name: str, entry: dict[str, Any], label: str) -> Dimension:
    info = cls.model_fields[name]
    hint, _ = base_type(info)
    if hint not in (int, float):
        raise SpaceError(f"{label}: a range needs a number parameter; give choices or a value instead")
    extra = set(entry) - RANGE_KEYS
    if extra or not {"low", "high"} <= set(entry):
        raise SpaceError(f"{label}: a range is {{low, high}} with an optional log, got keys "
                         f"{', '.join(map(str, entry))}")
    low, high, log = entry["low"], entry["high"], entry.get("log", False)
    numbers = (int,) if hint is int else (int, float)
    if not all(isinstance(v, numbers) and not isinstance(v, bool) for v in (low, high)) or not isinstance(log, bool):
        raise SpaceError(f"{label}: low and high must be {'whole ' if hint is int else ''}numbers and log true or "
                         f"false, got {entry!r}")
    if low > high:
        raise SpaceError(f"{label}: empty range, low {low} is above high {high}")
    declared = declared_bounds(info)
    if not (declared.holds(low) and declared.holds(high)):
        raise SpaceError(f"{label}: range [{low}, {high}] is outside the declared {declared.show()}")
    if log and low <= 0:
        raise SpaceError(f"{label}: a log range needs low above 0, got {low}")
    return Dimension(name, "int" if hint is int else "float", float(low), float(high), log)
