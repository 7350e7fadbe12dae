"""Preset files: a planner and its parameters, as `sarpath tune
--write-preset` writes them and `sarpath run --preset` reads them::

    planner: gprm
    params: {grid_cells: [8, 16], k_neighbours: 12}

A preset is written whole or not at all (a temporary file beside it,
renamed over it), and never into the package's own files (the built-in
scenes) or a suite's folder, which are made from recipes, not edited.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import yaml

import sarpath
from sarpath.planners import ParameterError, planner_params
from sarpath.scenegen.suite import MANIFEST
from sarpath.scenario import SceneError, presets


class PresetError(ParameterError):
    """A preset that cannot be read or written: one line naming the file."""


def check_target(path: Path) -> None:
    """PresetError when a preset must not be written to `path` (asked before a study, not after)."""
    target = path.resolve()
    package = Path(sarpath.__file__).parent
    # the built-in scenes' folder may be a link out of the package (to the repository's scenarios/)
    protected = {package.resolve(), (package / "scenarios").resolve()}
    why = None
    if any(target.is_relative_to(p) for p in protected):
        why = f"it is inside the sarpath package ({package}) or its built-in scenes, which are not edited"
    elif (target.parent / MANIFEST).is_file():
        why = f"{target.parent} is a scene suite's folder (it has {MANIFEST}), made from recipes"
    elif target.is_dir():
        why = "it is a folder: give the preset's file name"
    elif not target.parent.is_dir():
        why = f"there is no folder {target.parent}"
    if why is not None:
        raise PresetError(f"will not write the preset {path}: {why}")


def write_preset(path: Path, planner: str, overrides: dict[str, str]) -> Path:
    """Write `planner` at `overrides` (validated first) to `path`, atomically."""
    check_target(path)
    params = planner_params(planner, overrides=overrides)
    values = json.loads(params.model_dump_json(include=set(overrides)))
    text = yaml.safe_dump({"planner": planner, "params": values}, sort_keys=False)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as e:
        Path(tmp).unlink(missing_ok=True)
        raise PresetError(f"cannot write the preset {path}: {e.strerror or e}") from None
    return path


def read_preset(path: Path) -> tuple[str, dict[str, Any]]:
    """The planner and parameters of the preset at `path` (`sarpath.scenario.presets`)."""
    try:
        return presets.read_preset(path)
    except SceneError as e:
        raise PresetError(str(e)) from None
