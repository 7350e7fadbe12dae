"""The sensors' parameters and the mapping options are declared once, in
the core (`crates/sarpath-core/src/sensors/params.rs`, `map/options.rs`);
the scene file's models are built from those declarations. These tests hold
the two languages to one answer: same fields, same defaults, same limits,
same refusals, nested blocks (`mount.spin`) included."""

from __future__ import annotations

import json
import math

from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import BaseModel, ValidationError

from sarpath import _core
from sarpath.scenario import OctoMapSettings
from sarpath.scenario.sensors import SENSOR_TYPES, SensorSpec

from helpers import accepts

SCHEMAS = json.loads(_core.Sensor.schemas())
MAPPING = json.loads(_core.SensorMap.options())


def _leaves(params: list[dict], path: tuple[str, ...] = ()) -> list[tuple[tuple[str, ...], dict]]:
    out = []
    for p in params:
        here = (*path, p["name"])
        out += _leaves(p["params"], here) if p["type"] == "group" else [(here, p)]
    return out


DECLARED = [(kind, path, p) for kind, params in SCHEMAS.items() for path, p in _leaves(params)]


def _nested(path: tuple[str, ...], value) -> dict:
    out = value
    for name in reversed(path):
        out = {name: out}
    return out


def core_accepts(kind: str, params: dict) -> bool:
    return accepts(ValueError, _core.Sensor.check, kind, json.dumps(params, allow_nan=False))


def python_accepts(kind: str, params: dict) -> bool:
    return accepts(ValidationError, SensorSpec.model_validate, {"type": kind, **params})


def test_the_models_have_the_declared_fields_defaults_and_descriptions():
    assert set(SENSOR_TYPES) == set(SCHEMAS)

    def compare(model: type[BaseModel], params: list[dict], default: BaseModel | None, where: str):
        assert set(model.model_fields) - {"type"} == {p["name"] for p in params}, where
        for p in params:
            field = model.model_fields[p["name"]]
            if p["type"] == "group":
                block = field.annotation if isinstance(field.annotation, type) else None
                inner = block or next(a for a in field.annotation.__args__ if a is not type(None))
                value = getattr(default, p["name"]) if default is not None else None
                compare(inner, p["params"], value, f"{where}.{p['name']}")
                continue
            assert p["about"], f"{where}.{p['name']}"
            if p["type"] != "choice":
                assert field.description == p["about"], f"{where}.{p['name']}"
            if p["required"]:
                assert field.is_required(), f"{where}.{p['name']}"
            elif default is not None:
                expect = tuple(p["default"]) if p["type"] == "vector" else p["default"]
                assert getattr(default, p["name"]) == expect, f"{where}.{p['name']}"

    for kind, cls in SENSOR_TYPES.items():
        compare(cls, SCHEMAS[kind], cls(), kind)
    compare(OctoMapSettings, MAPPING, OctoMapSettings(), "mapping")


def _values(p: dict) -> st.SearchStrategy:
    """Values of a parameter's own type, crowded at and around its limits."""
    if p["type"] == "count":
        lo, hi = p["min"], p["max"]
        return st.one_of(st.sampled_from([lo - 1, lo, lo + 1, hi - 1, hi, hi + 1, 2.5, 3.0, True]),
                         st.integers(lo - 10, min(hi + 10, 10**7)))
    if p["type"] == "real":
        lo, hi = p["min"], p["max"]
        hi = 1e6 if hi is None else hi  # serde writes infinity as null
        near = [lo, math.nextafter(lo, -math.inf), math.nextafter(lo, math.inf), lo - 1.0,
                hi, math.nextafter(hi, math.inf), math.nextafter(hi, -math.inf), hi * 2 + 1, "1", None]
        return st.one_of(st.sampled_from(near), st.floats(lo - 10, hi + 10, allow_nan=False))
    if p["type"] == "vector":
        number = st.floats(-1e3, 1e3, allow_nan=False)
        return st.one_of(st.lists(number, min_size=3, max_size=3), st.lists(number, max_size=4),
                         st.sampled_from([[0, 0, 0], [1, 0, 0], "x"]))
    if p["type"] == "choice":
        return st.sampled_from([*p["options"], "neither", None])
    raise AssertionError(f"no strategy for {p['type']}")


@settings(max_examples=400, deadline=None)
@given(st.sampled_from(DECLARED).flatmap(lambda d: st.tuples(st.just(d), _values(d[2]))))
def test_python_and_the_core_accept_and_refuse_the_same_values(case):
    (kind, path, _), value = case
    params = _nested(path, value)
    assert python_accepts(kind, params) == core_accepts(kind, params), (kind, params)


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(sorted(SCHEMAS)), st.floats(0.01, 200), st.integers(1, 200_000), st.integers(1, 64))
def test_the_checks_that_join_fields_agree(kind, rate_hz, beams, channels):
    shape = {"beams": beams} if kind == "hokuyo" else {"azimuth_steps": beams, "channels": channels}
    params = {"rate_hz": rate_hz, **shape}
    assert python_accepts(kind, params) == core_accepts(kind, params), (kind, params)


def mapping_core_accepts(options: dict) -> bool:
    return accepts(ValueError, _core.SensorMap.check_options, json.dumps(options, allow_nan=False))


def mapping_python_accepts(options: dict) -> bool:
    return accepts(ValidationError, OctoMapSettings.model_validate, options)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(MAPPING).flatmap(lambda p: st.tuples(st.just(p["name"]), _values(p))),
                min_size=1, max_size=3))
def test_python_and_the_core_accept_and_refuse_the_same_mapping_options(items):
    options = dict(items)
    assert mapping_python_accepts(options) == mapping_core_accepts(options), options
