"""Where scene files and large data live."""

from __future__ import annotations

import os
from pathlib import Path


def builtin_dir() -> Path:
    """Folder of the built-in scenes."""
    return Path(__file__).parent.parent / "scenarios"


def data_root() -> Path:
    """Root of the large data files: ``$SARPATH_DATA`` or ``<repository>/../shared/data``."""
    env = os.environ.get("SARPATH_DATA")
    if env:
        return Path(os.path.abspath(Path(env).expanduser()))
    repo = Path(builtin_dir()).resolve().parent
    return repo.parent / "shared" / "data"


#: prefix of a path relative to :func:`data_root`, e.g. ``data:octomap/geb079.bt``
DATA_PREFIX = "data:"


def data_path(spec: str | Path) -> Path:
    """``spec`` as a path: ``data:...`` is relative to :func:`data_root`, anything else is taken as written."""
    if isinstance(spec, str) and spec.startswith(DATA_PREFIX):
        return data_root() / spec[len(DATA_PREFIX):].lstrip("/")
    return Path(spec).expanduser()
