"""The tuner's small YAML files (space files, presets), read as scene files
are: YAML 1.2's numbers and flags, duplicate keys refused, the same size
limits (`sarpath.scenario.yaml_io`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sarpath.scenario import SceneError
from sarpath.scenario.yaml_io import load_yaml


def read_yaml(path: Path, what: str, error: type[ValueError]) -> Any:
    """The data of the YAML file at `path`, or `error` of one line naming
    the file, `what` it is, and the problem (the line, for bad YAML)."""
    try:
        text = path.read_text()
    except OSError as e:
        raise error(f"cannot read the {what} {path}: {e.strerror or e}") from None
    try:
        return load_yaml(text, str(path))
    except SceneError as e:
        raise error(f"{what} {e}") from None
