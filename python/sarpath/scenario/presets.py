"""Preset files: a planner and its parameters, as `sarpath tune
--write-preset` writes them, `sarpath run --preset` reads them and a
scene's `planners` section names them::

    planner: gprm
    params: {grid_cells: [8, 16], k_neighbours: 12}

Read as scene files are (`yaml_io`: YAML 1.2, no duplicate keys, the size
limits)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sarpath.scenario.errors import SceneError
from sarpath.scenario.yaml_io import load_yaml


def read_preset(path: Path) -> tuple[str, dict[str, Any]]:
    """The planner and parameters of the preset at `path`; a SceneError of
    one line naming the file."""
    try:
        text = path.read_text()
    except OSError as e:
        raise SceneError(f"cannot read the preset {path}: {e.strerror or e}") from None
    data = load_yaml(text, f"preset {path}")
    if not isinstance(data, dict) or not isinstance(data.get("planner"), str) or \
            not isinstance(data.get("params", {}), dict) or set(data) - {"planner", "params"}:
        raise SceneError(f"preset {path}: expected `planner: NAME` and `params: {{...}}`")
    return data["planner"], dict(data.get("params") or {})
