"""The native planners' parameters are declared once, in the core
(`crates/sarpath-core/src/planner/params.rs`); the Python classes, `--set`
and `sarpath planners` are built from that declaration. These tests hold
the two languages to one answer: same defaults, same limits, same refusals."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sarpath import _core
from sarpath.planners import ParameterError, planner_params, planners
from sarpath.planners.native import native_planners

from helpers import accepts

SCHEMAS = {e["name"]: e for e in json.loads(_core.Planner.schemas())}
DECLARED = [(name, p) for name, e in SCHEMAS.items() for p in e["params"]]


def core_accepts(name: str, params: dict) -> bool:
    return accepts(ValueError, _core.Planner.check, name, json.dumps(params, allow_nan=False))


def python_accepts(name: str, params: dict) -> bool:
    return accepts(ParameterError, planner_params, name, None, params)


def test_every_core_planner_is_registered_once_with_its_declaration():
    known = planners()
    assert [c.name for c in native_planners()] == _core.Planner.names()
    for name, entry in SCHEMAS.items():
        cls = known[name]
        assert (cls.title, cls.kind, cls.summary) == (entry["title"], entry["kind"], entry["summary"])
        own = set(cls.model_fields) - set(cls.__mro__[1].model_fields)
        assert own == {p["name"] for p in entry["params"]}, name
        defaults = cls()
        for p in entry["params"]:
            default = tuple(p["default"]) if p["type"] == "cells" else p["default"]
            assert getattr(defaults, p["name"]) == default, f"{name}.{p['name']}"
            assert cls.model_fields[p["name"]].description == p["about"] and p["about"]
        assert {f for _, f in cls.table_rows} <= own, name


def _values(p: dict) -> st.SearchStrategy:
    """Values of a parameter's own type, crowded at and around its limits."""
    if p["type"] == "count":
        lo, hi = p["min"], p["max"]
        edges = st.sampled_from([lo - 1, lo, lo + 1, hi - 1, hi, hi + 1, True, float(lo)])
        return st.one_of(edges, st.integers(lo - 10, min(hi + 10, 10**7)))
    if p["type"] == "real":
        lo, hi = p["min"], p["max"]
        near = [lo, math.nextafter(lo, -math.inf), math.nextafter(lo, math.inf), lo - 1.0]
        if hi is not None:
            near += [hi, math.nextafter(hi, math.inf), hi * 2 + 1]
        finite = st.floats(lo - 10, (hi if hi is not None else 1e6) + 10, allow_nan=False)
        return st.one_of(st.sampled_from(near), finite, st.none())
    if p["type"] == "flag":
        return st.booleans()
    if p["type"] == "choice":
        return st.sampled_from([*p["options"], "neither"])
    if p["type"] == "cells":
        return st.tuples(st.integers(-1, 400), st.integers(-1, 400))
    raise AssertionError(f"no strategy for {p['type']}")


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(DECLARED).flatmap(lambda d: st.tuples(st.just(d), _values(d[1]))))
def test_python_and_the_core_accept_and_refuse_the_same_values(case):
    (name, p), value = case
    params = {p["name"]: list(value) if isinstance(value, tuple) else value}
    assert python_accepts(name, params) == core_accepts(name, params), (name, params)


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_every_default_builds_and_the_limits_are_the_core_s(name):
    cls = planners()[name]
    assert core_accepts(name, cls().planner_fields())
    cls().build(0)
    for p in SCHEMAS[name]["params"]:
        if p["type"] == "count":
            assert python_accepts(name, {p["name"]: p["max"]}) == core_accepts(name, {p["name"]: p["max"]})
            assert not python_accepts(name, {p["name"]: p["max"] + 1})


def test_a_check_joining_parameters_is_the_core_s_and_names_both():
    with pytest.raises(ParameterError, match=r"prm_grow\.max_samples: must be at least n_samples 50, got 10"):
        planner_params("prm_grow", None, {"max_samples": "10"})
    with pytest.raises(ParameterError, match=r"prm\.n_samples: with k_neighbours 1000 that is 100000000 edges"):
        planner_params("prm", None, {"n_samples": "100000", "k_neighbours": "1000"})
