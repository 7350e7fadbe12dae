"""The planners, the loop and the benchmark (its run records, store,
executors and all but three of its reports: report.py, generalization.py,
thesis_comparison.py) pass `mypy --strict` (issue 32, item 2).

mypy runs from the repository's root, so that it reads the `[tool.mypy]`
section of `pyproject.toml`: the modules not typed yet are followed there
without their errors being shown, and OMPL, which has no stubs, is let
through. No MYPYPATH is needed: given the package's files, mypy searches
the folder that holds the package (`python/`) and finds the stubs of the
compiled core, `_core.pyi`, there.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent  # the repository: pyproject.toml, python/
TARGETS = ["python/sarpath/planners", "python/sarpath/tune", "python/sarpath/loop.py", "python/sarpath/onboard.py", "python/sarpath/motion", "python/sarpath/timeline.py",
           "python/sarpath/flight.py", "python/sarpath/recorder.py", "python/sarpath/replay.py",
           *(f"python/sarpath/export/{name}.py" for name in ("frames", "mission", "qgc", "wpl", "mavlink", "folder")),
           *(f"python/sarpath/bench/{name}.py" for name in (
               "__init__", "audit", "campaign", "execute", "ompl_log", "provenance", "record", "runner",
               "significance", "stats", "store", "thesis"))]


@pytest.mark.slow
def test_the_typed_modules_pass_mypy_strict():
    env = {k: v for k, v in os.environ.items() if k != "MYPYPATH"}
    run = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", *TARGETS],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=300,
    )
    assert run.returncode == 0, f"mypy --strict found errors:\n{run.stdout}{run.stderr}"
