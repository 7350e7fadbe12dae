"""`sarpath bench` stopped by SIGINT, SIGTERM or SIGKILL mid-campaign: no
worker outlives it, every run is stored once, and rerunning the same
command completes the same set of runs as an uninterrupted campaign. A
second bench on the same folder is refused."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.campaign

SARPATH = str(Path(sys.executable).with_name("sarpath"))
ARGS = ["bench", "--scenes", "demo", "--planners", "prm", "--seeds", "24", "--map", "ground_truth", "--jobs", "2"]


def _bench(out: Path, **kw) -> subprocess.Popen:
    # A shell's background job (`make test &`) ignores SIGINT, and the bench
    # would inherit that: give it the default a terminal's user has.
    return subprocess.Popen([SARPATH, *ARGS, "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL), **kw)


def _stored(out: Path, wait_s: float = 5) -> list[tuple]:
    db = out / "bench.db"
    if not db.exists():
        return []
    try:
        with sqlite3.connect(db, timeout=wait_s) as c:
            return c.execute("SELECT run_key, success, distance_m, iterations FROM runs ORDER BY run_key").fetchall()
    except sqlite3.OperationalError:
        return []


def _children(pid: int) -> set[int]:
    """Every process descending from `pid`, from /proc."""
    parent = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                parent[int(d.name)] = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        kids = {c for c, pp in parent.items() if pp == p}
        todo += list(kids - out)
        out |= kids
    return out


def _alive(pids: set[int]) -> set[int]:
    alive = set()
    for p in pids:
        try:
            state = Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            alive.add(p)
    return alive


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory) -> list[tuple]:
    out = tmp_path_factory.mktemp("whole")
    p = _bench(out)
    p.communicate(timeout=300)
    assert p.returncode == 0
    runs = _stored(out)
    assert len(runs) == 24
    return runs


def _interrupt(out: Path, sig: signal.Signals) -> tuple[subprocess.Popen, str, set[int]]:
    """A campaign in `out` signalled once it has stored two runs: (process, stderr, its workers)."""
    p = _bench(out)
    deadline = time.time() + 120
    # polled without waiting on the campaign's write lock: a reader kept waiting
    # on a loaded machine saw the whole short campaign end before its signal
    while len(_stored(out, wait_s=0)) < 2 and time.time() < deadline and p.poll() is None:
        time.sleep(0.01)
    # frozen at once, so the runs it stores while the test looks for its workers
    # cannot finish the short campaign; the signal waits for SIGCONT as a
    # terminal's Ctrl-Z then `kill` would
    p.send_signal(signal.SIGSTOP)
    workers = _children(p.pid)
    p.send_signal(sig)
    p.send_signal(signal.SIGCONT)
    _, err = p.communicate(timeout=60)
    return p, err, workers


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
def test_interrupted_campaign_resumes_to_the_same_runs(sig, tmp_path, uninterrupted):
    # a machine too loaded for the test to see two runs stored before the
    # campaign ends gets a fresh try; a bench that ignores signals fails every one
    for attempt in range(3):
        out = tmp_path / f"try{attempt}"
        p, err, workers = _interrupt(out, sig)
        stored = _stored(out)
        if len(stored) < 24:
            break
    assert workers, "the pool has workers"
    assert 2 <= len(stored) < 24, "stopped mid-campaign"
    if sig != signal.SIGKILL:
        assert p.returncode in (130, 143)
        assert f"{len(stored)} runs stored, rerun the same command to resume" in " ".join(err.split())
    deadline = time.time() + 10
    while _alive(workers) and time.time() < deadline:
        time.sleep(0.1)
    assert not _alive(workers), "no worker outlives the campaign"
    again = _bench(out)
    stdout, _ = again.communicate(timeout=300)
    assert again.returncode == 0, stdout
    assert f"{len(stored)} already stored" in stdout
    assert _stored(out) == uninterrupted


def test_a_second_bench_on_the_same_folder_is_refused(tmp_path):
    from sarpath.bench.store import FolderLock

    with FolderLock(tmp_path):
        p = _bench(tmp_path)
        _, err = p.communicate(timeout=120)
    assert p.returncode == 2
    assert f"another sarpath bench (pid {os.getpid()}) is writing to {tmp_path}" in " ".join(err.split())
    assert not (tmp_path / "bench.db").exists()
