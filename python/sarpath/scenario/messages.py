"""Pydantic's validation errors of a scene, in plain words: the field as
the scene file writes it (`obstacles[2].size`, `sensor.noise`), what it must
be and the value, a close match for a mistyped key."""

from __future__ import annotations

import difflib
from typing import Any

from pydantic import BaseModel, ValidationError

from sarpath.scenario.errors import SceneError
from sarpath.scenario.fields import fmt as _fmt
from sarpath.scenario.obstacles import OBSTACLE_TYPES, Face
from sarpath.scenario.sensors import SENSOR_TYPES

__all__ = ["translate"]


def _model_at(root: type[BaseModel], loc: tuple[Any, ...]) -> type[BaseModel] | None:
    """The model class addressed by a (tag-stripped-or-not) pydantic loc
    from the scene model `root`."""
    cur: Any = root
    for part in loc:
        if isinstance(cur, type) and issubclass(cur, BaseModel) and isinstance(part, str):
            if cur is root and part == "obstacles":
                cur = "obstacle_list"
                continue
            if cur is root and part == "faces":
                cur = "face_list"
                continue
            finfo = cur.model_fields.get(part)
            ann = getattr(finfo, "annotation", None)
            cur = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else None
        elif cur == "obstacle_list" and isinstance(part, int):
            cur = "obstacle"
        elif cur == "face_list" and isinstance(part, int):
            cur = Face
        elif cur == "obstacle" and isinstance(part, str):
            cur = OBSTACLE_TYPES.get(part)
        else:
            return None
        if cur is None:
            return None
    return cur if isinstance(cur, type) else None


def _strip_tags(loc: tuple[Any, ...]) -> tuple[Any, ...]:
    """Remove the discriminator tags pydantic inserts after ``obstacles[i]``
    and ``sensor``."""
    out: list[Any] = []
    for i, part in enumerate(loc):
        obstacle_tag = (i >= 2 and loc[i - 2] == "obstacles" and isinstance(loc[i - 1], int)
                        and part in OBSTACLE_TYPES)
        sensor_tag = i == 1 and loc[0] == "sensor" and part in SENSOR_TYPES
        if (obstacle_tag or sensor_tag) and len(out) == i:  # nothing stripped before
            continue
        out.append(part)
    return tuple(out)


def _loc_str(loc: tuple[Any, ...]) -> str:
    s = ""
    for part in loc:
        if isinstance(part, int):
            s += f"[{part}]"
        else:
            s += ("." if s else "") + str(part)
    return s


def _describe(root: type[BaseModel], err: dict[str, Any]) -> list[str]:
    raw_loc = tuple(err.get("loc", ()))
    loc = _strip_tags(raw_loc)
    where = _loc_str(loc)
    typ = err.get("type", "")
    ctx = err.get("ctx") or {}
    value = err.get("input")

    if typ == "scene_value":
        lines = str(ctx.get("message", err.get("msg", ""))).split("\n")
        return [f"{where}: {line}" if where else line for line in lines]
    if typ == "extra_forbidden":
        key = loc[-1] if loc else "?"
        parent = _loc_str(loc[:-1]) or "the top level"
        model = _model_at(root, raw_loc[:-1])
        hint = ""
        if model is not None:
            allowed = [k for k in model.model_fields]
            close = difflib.get_close_matches(str(key), allowed, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else f" (allowed keys: {', '.join(allowed)})"
        return [f"unknown key {str(key)!r} at {parent}{hint}"]
    if typ == "missing":
        return [f"{where}: required key is missing"]
    if typ == "union_tag_invalid":
        return [
            f"{where}.type: unknown obstacle type {ctx.get('tag')!r} "
            f"(expected one of: {', '.join(OBSTACLE_TYPES)})"
        ]
    if typ == "union_tag_not_found":
        return [f"{where}: obstacle has no 'type' key (expected one of: {', '.join(OBSTACLE_TYPES)})"]
    if typ in ("model_attributes_type", "model_type", "dict_type"):
        return [f"{where or 'scene'}: must be a mapping of key: value pairs, got {_fmt(value)}"]
    if typ == "list_type":
        return [f"{where}: must be a list, got {_fmt(value)}"]
    if typ in ("string_type", "str_type"):
        return [f"{where}: must be text, got {_fmt(value)}"]
    msg = err.get("msg", "invalid value")
    msg = msg[:1].lower() + msg[1:]
    return [f"{where}: {msg}, got {_fmt(value)}" if where else f"{msg}, got {_fmt(value)}"]


def translate(e: ValidationError, label: str, root: type[BaseModel]) -> SceneError:
    """The scene error of pydantic's `e`, in plain words: each problem names
    the field (as the file writes it) and the value; `root` is the scene
    model, `label` the file."""
    problems: list[str] = []
    for err in e.errors(include_url=False):
        for line in _describe(root, err):
            if line not in problems:
                problems.append(line)
    return SceneError("; ".join(problems), file=label, problems=problems)
