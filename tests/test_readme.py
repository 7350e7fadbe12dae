"""Every shell and Python block of the README runs as written.

Shell lines run one by one in a fresh folder (with the project's `.venv`
beside them, so `.venv/bin/sarpath` works as the README writes it), `make`
lines in the project's root; Python blocks run in that folder too. A block
preceded by `<!-- readme-test: skip (why) -->` is not run: only blocks of
`make` targets that take long (the test suite itself, campaigns) may be.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from sarpath.scenario.paths import data_path

from helpers import need_data

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()
#: targets a skipped block may hold: the tests themselves and campaigns of minutes to hours
LONG_TARGETS = {"test", "test-fast", "bench", "bench-thesis", "bench-generalization", "bench-heldout", "bench-micro", "fuzz",
                "audit"}
BLOCK = re.compile(r"(?P<before>[^\n]*)\n```(?P<lang>sh|python)\n(?P<body>.*?)\n```", re.S)


def _blocks() -> list[tuple[str, str, bool]]:
    return [(m["lang"], m["body"], m["before"].strip().startswith("<!-- readme-test: skip"))
            for m in BLOCK.finditer(README)]


def _commands(body: str) -> list[str]:
    """Shell lines, continuation lines joined, comments dropped."""
    out, current = [], ""
    for line in body.splitlines():
        current += line.rstrip("\\").rstrip() + " " if line.rstrip().endswith("\\") else line
        if line.rstrip().endswith("\\"):
            continue
        command = re.sub(r"\s+#.*$", "", current).strip()
        if command and not command.startswith("#"):
            out.append(command)
        current = ""
    return out


def test_the_readme_has_blocks_and_skips_only_long_make_targets():
    blocks = _blocks()
    assert any(lang == "python" for lang, _, _ in blocks) and any(lang == "sh" for lang, _, _ in blocks)
    for lang, body, skipped in blocks:
        if skipped:
            assert lang == "sh"
            for command in _commands(body):
                words = command.split()
                assert words[0] == "make" and words[1] in LONG_TARGETS, f"only long make targets may be skipped: {command}"


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    f = tmp_path_factory.mktemp("readme")
    (f / ".venv").symlink_to(ROOT / ".venv")
    return f


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{ROOT / '.venv' / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env.setdefault("MPLBACKEND", "Agg")
    return env


@pytest.mark.parametrize("index", range(len(_blocks())))
def test_readme_block_runs(index, folder):
    lang, body, skipped = _blocks()[index]
    if skipped:
        pytest.skip("a long make target (see the block's comment)")
    need_data(*map(data_path, re.findall(r"data:[^\s'\"]+", body)))
    if lang == "python":
        r = subprocess.run([sys.executable, "-c", body], cwd=folder, env=_env(), capture_output=True, text=True,
                           timeout=900)
        assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
        return
    for command in _commands(body):
        cwd = ROOT if command.startswith("make ") else folder
        r = subprocess.run(["bash", "-c", command], cwd=cwd, env=_env(), capture_output=True, text=True, timeout=900)
        assert r.returncode == 0, f"{command}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
