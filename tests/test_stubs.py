"""The hand-written stubs `python/sarpath/_core.pyi` say what the compiled
`sarpath._core` has: mypy's stubtest compares them (names, parameters,
defaults, static methods, properties) and finds nothing.

Without a `py.typed` mypy skips stubs it finds through the installed
package, and stubtest says nothing about a private module it finds no stubs
for: a bare `python -m mypy.stubtest sarpath._core` would pass without
looking at them. The package has one now; stubtest still runs here with the
package's folder on MYPYPATH, so that it checks this tree's stubs whichever
copy of the package is installed, and a first test checks that mypy finds
the stubs that way.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import sarpath

SOURCE = Path(sarpath.__file__).parent.parent  # holds the package folder sarpath/
STUBS = SOURCE / "sarpath" / "_core.pyi"


def _env() -> dict[str, str]:
    return {**os.environ, "MYPYPATH": str(SOURCE)}


def test_stubtest_finds_the_stubs():
    from mypy import build, modulefinder, options

    opts = options.Options()
    opts.mypy_path = [str(SOURCE)]
    search = modulefinder.compute_search_paths([], opts, build.default_data_dir())
    found = modulefinder.FindModuleCache(search, fscache=None, options=opts).find_module("sarpath._core")
    assert isinstance(found, str) and Path(found).resolve() == STUBS.resolve(), found


@pytest.mark.slow
def test_stubs_match_the_compiled_module():
    run = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "sarpath._core"],
        env=_env(), capture_output=True, text=True, timeout=300,
    )
    assert run.returncode == 0, f"stubtest found differences:\n{run.stdout}{run.stderr}"
