"""Which code flew a run: the git commit of the source tree sarpath runs
from and whether it had uncommitted changes, stored with every run, so a
report can say what it was made from and refuse a store flown by several
versions of the code."""

from __future__ import annotations

import functools
import subprocess
from collections import Counter
from pathlib import Path

from sarpath.bench.record import RunRow

#: the commit of a run flown by code outside a git checkout, or before runs
#: stored their commit
UNRECORDED = "unrecorded"
#: what can change a flight, relative to the checkout's root
FLIGHT_PATHS = (":/crates", ":/python", ":/scenarios", ":/Cargo.toml", ":/Cargo.lock", ":/pyproject.toml")


@functools.cache
def code_version() -> tuple[str, bool]:
    """(commit, dirty) of the checkout holding this package; (UNRECORDED,
    False) for an installed copy with no checkout around it."""
    return version_of(Path(__file__).resolve().parent)


def version_of(here: Path) -> tuple[str, bool]:
    """(commit, dirty) of the git checkout holding the folder `here`: the
    last commit that changed a file of FLIGHT_PATHS, and whether such a file
    has changes not committed."""
    def git(*args: str) -> str | None:
        try:
            done = subprocess.run(["git", "-C", str(here), *args], capture_output=True, text=True, timeout=30)
        except (OSError, subprocess.TimeoutExpired):
            return None
        return done.stdout.strip() if done.returncode == 0 else None

    # the last commit that changed what can change a flight: a commit to
    # docs/ (a campaign's own report) leaves the code, and its store, one version
    commit = git("log", "-1", "--format=%H", "--", *FLIGHT_PATHS) or git("rev-parse", "HEAD")
    if not commit:
        return UNRECORDED, False
    # tracked files that can change a flight, changed, staged or not (a report a
    # campaign rewrote into docs/ is not code that ran; files git does not track are not either)
    status = git("status", "--porcelain", "--untracked-files=no", "--", *FLIGHT_PATHS)
    return commit, bool(status)


def label(commit: str | None, dirty: int | bool | None) -> str:
    if not commit or commit == UNRECORDED:
        return "an unrecorded commit"
    return f"commit {commit[:12]}" + (" with uncommitted changes" if dirty else "")


def provenance(runs: list[RunRow], allow_mixed: bool) -> str:
    """One line naming the code the runs were flown with; ValueError when
    they come from more than one version (unless `allow_mixed`, which the
    line then says), as such a store is reproduced by no single command."""
    versions = Counter(label(r.code_commit, r.code_dirty) for r in runs)
    if len(versions) <= 1:
        return f"Every run flown at {next(iter(versions), 'no commit')}."
    listed = "; ".join(f"{n:,} at {v}" for v, n in versions.most_common())
    if not allow_mixed:
        raise ValueError(f"the store holds runs of {len(versions)} code versions ({listed}): no single commit "
                         "reproduces it; fly the campaign again into a new --out, or give --allow-mixed to report "
                         "it anyway, saying so")
    return f"**Mixed code versions (`--allow-mixed`)**: {listed}."
