"""Planners by name: the registry `run`, `bench` and `sarpath planners` use.

Planners are found through the entry-point group ``sarpath.planners``: each
entry names a list of :class:`~sarpath.planners.base.PlannerParams`
subclasses. sarpath's own planners (the thesis' three, the native
baselines, OMPL's peers) are registered that way in its ``pyproject.toml``,
and so is a planner in any other installed package::

    # pyproject.toml of my_planners
    [project.entry-points."sarpath.planners"]
    mine = "my_planners:PLANNERS"

Within a session, :func:`register` adds one directly (a notebook, a test).
"""

from __future__ import annotations

import warnings
from importlib.metadata import entry_points
from typing import Any

from pydantic import ValidationError

from sarpath.planners.base import KINDS, ParameterError, PlannerParams

GROUP = "sarpath.planners"

#: The planner for a site nobody tuned for, and the default of `sarpath run`:
#: GPRM's cells laid along a coarse route to the goal on the current map.
#: It keeps the thesis' GPRM (a grid of cells, a roadmap, Dijkstra, fly to
#: P(2)) but the grid follows the way to the goal instead of sitting around
#: the vehicle, so mazes, rooms and storeys do not trap it, and its
#: shortcut path stays close to the shortest (docs/generalization.md has
#: the measurements).
RECOMMENDED = "gprm_route"

_registered: dict[str, type[PlannerParams]] = {}
_aliases: dict[str, str] = {}
_loaded = False


def register(cls: type[PlannerParams], aliases: tuple[str, ...] = ()) -> type[PlannerParams]:
    """Add the planner of parameter class `cls` under `cls.name` (and its
    `aliases`); usable as a class decorator."""
    if not (isinstance(cls, type) and issubclass(cls, PlannerParams)):
        raise TypeError(f"a planner is registered by its PlannerParams subclass, got {cls!r}")
    name = getattr(cls, "name", None)
    if not isinstance(name, str) or not name:
        raise TypeError(f"{cls.__name__} has no planner name (class variable `name`)")
    if cls.kind not in KINDS:
        raise TypeError(f"{cls.__name__}.kind must be one of {', '.join(KINDS)}, got {cls.kind!r}")
    if name in _registered and _registered[name] is not cls:
        raise ValueError(f"planner {name!r} is registered twice: {_registered[name].__module__} and {cls.__module__}")
    _registered[name] = cls
    for a in aliases:
        _aliases[a] = name
    return cls


def _load_entry_points() -> None:
    global _loaded
    if _loaded:
        return
    _loaded = True
    for ep in entry_points(group=GROUP):
        try:
            found = ep.load()
        except Exception as e:  # noqa: BLE001 - a broken plug-in must not hide the others
            warnings.warn(f"planner plug-in {ep.name!r} ({ep.value}) could not be loaded: {e}", stacklevel=2)
            continue
        for item in found() if callable(found) and not isinstance(found, type) else found:
            if isinstance(item, tuple):
                register(*item)
            else:
                register(item)


def planners() -> dict[str, type[PlannerParams]]:
    """Every registered planner by name: the thesis' first, then baselines,
    variants, peers and the rest, each in registration order."""
    _load_entry_points()
    order = sorted(enumerate(_registered.items()), key=lambda x: (KINDS.index(x[1][1].kind), x[0]))
    return {name: cls for _, (name, cls) in order}


def planner_class(name: str) -> type[PlannerParams]:
    """The parameter class of planner `name`, or a clear error listing the known ones."""
    known = planners()
    cls = known.get(_aliases.get(name, name))
    if cls is None:
        raise ParameterError(f"unknown planner {name!r}; known planners: {', '.join(known)}")
    return cls


def _coerce(text: Any) -> Any:
    if isinstance(text, str) and text.strip().lower() in ("none", "null", ""):
        return None
    return text


def planner_params(name: str, preset: dict[str, Any] | None = None,
                   overrides: dict[str, Any] | None = None) -> PlannerParams:
    """Parameters of planner `name`: defaults, then the scene's preset, then
    the overrides (strings from `--set` are converted by the field types)."""
    cls = planner_class(name)
    values = {**(preset or {}), **{k: _coerce(v) for k, v in (overrides or {}).items()}}
    try:
        return cls(**values)
    except ValidationError as e:
        lines = []
        for err in e.errors():
            field = ".".join(str(x) for x in err["loc"]) or "?"
            if err["type"] == "extra_forbidden":
                lines.append(f"{cls.name}: unknown parameter {field!r} (known: {', '.join(cls.model_fields)})")
            elif field == "?" and err["type"] == "value_error":
                # a check joining parameters, whose message names them
                lines.append(f"{cls.name}.{err['msg'].removeprefix('Value error, ')}")
            else:
                lines.append(f"{cls.name}.{field}: {err['msg'].lower()}, got {err.get('input')!r}")
        raise ParameterError("\n".join(lines)) from None


def parse_assignments(items: list[str], flag: str = "--set") -> dict[str, str]:
    """`["k_neighbours=15", "n_samples=400"]` -> a dict; a clear error naming
    the command line's ``flag`` otherwise."""
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ParameterError(f"{flag} expects key=value, got {item!r}")
        out[key.strip()] = value.strip()
    return out
