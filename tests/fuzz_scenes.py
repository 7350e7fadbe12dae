"""A scene-file fuzzer: mutations of the built-in scenes, each loaded and
flown briefly in a child process with a time and a memory limit.

A case is one built-in scene's data, mutated one to three times (a value
replaced by a value of the wrong type, out of range, NaN or infinite, huge
or nested deep; a key deleted or added; a file that is not there or not
what it says), then written as YAML text, which may be mutated too (alias
expansion bombs, recursive aliases, truncation, stray bytes). The child
loads it, flies it for two iterations with a random thesis planner or the
recommended one on a random map mode, and reports:

* ``flew``: loaded and flew (reaching the goal or not);
* ``refused``: a :class:`SceneError` or :class:`ParameterError`, i.e. a
  clean error naming what is wrong: it names a field the case mutated (the
  key, one of its parents, or the file it points to), or the line of a
  file whose text was mutated;
* ``vague``: a clean error that names none of them;
* ``crash``: any other exception (with its traceback);
* ``hang``: over the CPU-time limit (CPU, not wall time, so that a busy
  machine does not make a slow case a hang), or over a generous wall-time
  limit;
* ``abort``: killed by a signal (an allocation abort, a segfault).

Children are forked by a server process that imported sarpath and nothing
else ran in (no threads to fork), so a case costs milliseconds of set-up.

``make fuzz`` runs ``python tests/fuzz_scenes.py --cases 10000`` and prints
the counts per outcome; ``tests/test_fuzz.py`` runs 500 cases drawn by
hypothesis.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import random
import select
import signal
import subprocess
import sys
import tempfile
import time
import traceback
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

SCENES = ("demo", "window", "maze", "rescue", "cluttered", "polygons", "fr079")
OUTCOMES = ("flew", "refused", "vague", "crash", "hang", "abort")
#: per case: CPU seconds, wall seconds (a safety net) and address space
CPU_LIMIT_S = 30
WALL_LIMIT_S = 600
MEMORY_LIMIT_BYTES = 6 * 1024**3

_BAD_VALUES: list[Any] = [
    None, True, False, 0, -1, 1, 2**63, 10**30, -(10**30), 10**400, 1e-300, 1e308, -1e308, 0.0, -0.0,
    float("nan"), float("inf"), float("-inf"), "", "x", "1e9", "nan", [], [1], [1, 2], [1, 2, 3, 4],
    ["a", "b", "c"], [None, None, None], {}, {"type": "box"}, {"a": 1}, [[1, 2, 3]], 1e9, 1e-9, 0.5, 3,
    10_000, 10_000_000, "hokuyo", "lidar3d", "sensor", "ground_truth", "thesis", [1e9, 1e9, 1e9],
    [-1e9, -1e9, -1e9], [0, 0, 0], [float("nan")] * 3,
]


def _paths(data: Any, prefix: tuple = ()) -> list[tuple]:
    """Every key path into nested dicts and lists."""
    out = [prefix]
    if isinstance(data, dict):
        for k, v in data.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += _paths(v, prefix + (i,))
    return out


def _get(data: Any, path: tuple) -> Any:
    for p in path:
        data = data[p]
    return data


def _set(data: Any, path: tuple, value: Any) -> Any:
    if not path:
        return value
    _get(data, path[:-1])[path[-1]] = value
    return data


def _nested(depth: int, leaf: Any) -> Any:
    for _ in range(depth):
        leaf = [leaf]
    return leaf


def _names(path: tuple) -> set[str]:
    """The words a refusal may name a mutation at `path` by: its keys, and
    each list index as `[i]` (the document itself: its top level)."""
    return {f"[{p}]" if isinstance(p, int) else str(p) for p in path} or {"top level"}


def _mutate_data(rnd: random.Random, data: Any, folder: Path) -> tuple[Any, set[str]]:
    """`data` mutated once, and the names a refusal of it may give."""
    paths = _paths(data)
    path = rnd.choice(paths)
    kind = rnd.randrange(9)
    if kind <= 2:  # a bad value
        return _set(data, path, copy.deepcopy(rnd.choice(_BAD_VALUES))), _names(path)
    if kind == 3 and path and isinstance(_get(data, path[:-1]), dict):  # a key removed
        del _get(data, path[:-1])[path[-1]]
        return data, _names(path)
    if kind == 4 and isinstance(_get(data, path), dict):  # an unknown key
        key = rnd.choice(["extra", "typo", "radius", "type", "mode"])
        _get(data, path)[key] = rnd.choice(_BAD_VALUES)
        return data, _names(path) | {key}
    if kind == 5:  # nesting (deeper than a writer can write: _mutate_text)
        return _set(data, path, _nested(rnd.choice([2, 30, 100]), rnd.choice([1, "x", None]))), _names(path)
    if kind == 6:  # a number scaled by orders of magnitude, or its sign flipped
        v = _get(data, path)
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            return _set(data, path, v * rnd.choice([-1, 0, 1e-6, 1e3, 1e6, 1e12])), _names(path)
        return data, set()
    if kind == 7:  # a file that is not there, or not what it says
        bad = folder / rnd.choice(["missing.obj", "garbage.obj", "empty.obj", "missing.bt", "garbage.bt", "empty.bt"])
        if "garbage" in bad.name:
            bad.write_bytes(bytes(rnd.randrange(256) for _ in range(rnd.randrange(1, 4000))))
        elif "empty" in bad.name:
            bad.write_bytes(b"")
        if rnd.random() < 0.5 and isinstance(data, dict):
            target = str(bad) if bad.suffix == ".bt" else "data:nowhere.bt"
            data["map"] = {"octomap": target, "mode": "ground_truth"}
            return data, {"map", "octomap", Path(target).name}
        if isinstance(data, dict):
            obstacles = data.get("obstacles")
            data["obstacles"] = (obstacles if isinstance(obstacles, list) else []) + [{"type": "mesh", "file": str(bad)}]
            return data, {"obstacles", "file", bad.name}
        return data, set()
    # a subtree moved somewhere else
    other = rnd.choice(paths)
    return _set(data, path, copy.deepcopy(_get(data, other))), _names(path)


def _mutate_text(rnd: random.Random, text: str) -> str:
    kind = rnd.randrange(7)
    if kind == 6:  # nesting too deep for any parser's recursion
        depth = rnd.choice([1000, 100_000])
        return text + "\ndeep: " + "[" * depth + "1" + "]" * depth + "\n"
    if kind == 0:  # an alias expansion bomb
        depth = rnd.choice([5, 9, 20])
        lines = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
        lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, depth)]
        return text + "\n" + "\n".join(lines) + f"\nbomb: *a{depth - 1}\n"
    if kind == 1:  # a recursive alias
        return text + "\nloop: &l [*l]\n"
    if kind == 2:  # truncated
        return text[: rnd.randrange(len(text) + 1)]
    if kind == 3:  # stray bytes
        i = rnd.randrange(len(text) + 1)
        return text[:i] + rnd.choice(["\t", "\x00", ": :", "{", "]", "&", "*", "!!python/object:os.system", "\ufeff",
                                      "%YAML 9.9\n", "---\n"]) + text[i:]
    if kind == 4:  # a duplicate key
        return text + "\n" + text.splitlines()[rnd.randrange(len(text.splitlines()))] if text.strip() else text
    return text


@dataclass(frozen=True)
class Case:
    scene: str
    text: str
    planner: str
    map_mode: str
    folder: str
    #: the names a refusal may give (the mutated fields), empty when any refusal will do (the
    #: text itself was mutated, which a refusal names by its line)
    fields: tuple[str, ...] = ()

    @property
    def file(self) -> Path:
        return Path(self.folder) / "scene.yaml"


def make_case(rnd: random.Random, root: Path) -> Case:
    """One mutated scene file in a fresh folder under `root` (with the
    built-in meshes beside it, so relative mesh paths still resolve)."""
    from sarpath.scenario import builtin_dir

    name = rnd.choice(SCENES)
    folder = Path(tempfile.mkdtemp(prefix=f"{name}-", dir=root))
    (folder / "meshes").symlink_to(builtin_dir() / "meshes")
    data = yaml.safe_load((builtin_dir() / f"{name}.yaml").read_text())
    fields: set[str] = set()
    for _ in range(rnd.randint(1, 3)):
        data, named = _mutate_data(rnd, data, folder)
        fields |= named
    text = yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
    if rnd.random() < 0.3:
        text, fields = _mutate_text(rnd, text), set()
    case = Case(name, text, rnd.choice(["prm", "gprm", "pprm", "gprm_route"]), rnd.choice(["ground_truth", "sensor"]),
                str(folder), tuple(sorted(fields)))
    case.file.write_text(case.text, encoding="utf-8", errors="surrogateescape")
    return case


# ---- the child: load and fly ------------------------------------------------------------


def _names_one(detail: str, fields: list[str]) -> bool:
    """Whether a refusal names one of the mutated fields: `start` names
    `start`, `obstacles[3].size` names `obstacles`, `[3]` and `size`."""
    return not fields or any(f in detail for f in fields)


def _run_case(path: str, planner: str, map_mode: str, fields: list[str]) -> dict[str, Any]:
    from sarpath import LoopLimits, fly, load_scene
    from sarpath.planners import ParameterError
    from sarpath.scenario import SceneError

    try:
        scene = load_scene(path)
        r = fly(scene, planner, seed=0, map_mode=map_mode,
                limits=LoopLimits(max_iterations=2, max_scans=40, max_consecutive_failures=2))
        return {"outcome": "flew", "detail": r.reason}
    except (SceneError, ParameterError) as e:
        detail = str(e)
        return {"outcome": "refused" if _names_one(detail, fields) else "vague",
                "detail": detail[:2000] + ("" if _names_one(detail, fields) else f"\n(mutated: {', '.join(fields)})")}
    except BaseException as e:  # noqa: BLE001 - anything else is what the fuzzer looks for
        return {"outcome": "crash", "detail": f"{type(e).__name__}: {e}"[:500] + "\n" + traceback.format_exc()[-3000:]}


def _child(path: str, planner: str, map_mode: str, fields: list[str], out_fd: int) -> None:
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT_BYTES, MEMORY_LIMIT_BYTES))
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_LIMIT_S, CPU_LIMIT_S + 1))
    os.environ["RAYON_NUM_THREADS"] = "1"
    result = _run_case(path, planner, map_mode, fields)
    os.write(out_fd, json.dumps(result).encode())
    os._exit(0)


def serve() -> None:
    """Read `path planner map_mode fields` lines on stdin (fields as a JSON
    list); fork a child per case; answer one JSON line per case on stdout."""
    import sarpath.loop  # noqa: F401 - imported once, before any fork
    from sarpath.planners.native import native_planners

    native_planners()  # the core's schema read once, before any fork

    for line in sys.stdin:
        path, planner, map_mode, fields = line.rstrip("\n").split(" ", 3)
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:
            os.close(r)
            _child(path, planner, map_mode, json.loads(fields), w)
        os.close(w)
        started, chunks, status = time.monotonic(), [], None
        while status is None:
            left = WALL_LIMIT_S - (time.monotonic() - started)
            if left <= 0:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                status = "hang"
                break
            ready, _, _ = select.select([r], [], [], min(left, 0.5))
            if ready:
                chunk = os.read(r, 1 << 16)
                if chunk:
                    chunks.append(chunk)
                    continue
            done, code = os.waitpid(pid, os.WNOHANG)
            if done:
                status = code
        os.close(r)
        if status == "hang":
            answer = {"outcome": "hang", "detail": f"over {WALL_LIMIT_S} s of wall time"}
        elif os.WIFSIGNALED(status) and os.WTERMSIG(status) in (signal.SIGXCPU, signal.SIGKILL):
            answer = {"outcome": "hang", "detail": f"over {CPU_LIMIT_S} s of CPU time"}
        elif os.WIFSIGNALED(status):
            answer = {"outcome": "abort", "detail": f"killed by {signal.Signals(os.WTERMSIG(status)).name}"}
        elif chunks:
            answer = json.loads(b"".join(chunks))
        else:
            answer = {"outcome": "abort", "detail": f"exited {os.WEXITSTATUS(status)} without an answer"}
        print(json.dumps(answer), flush=True)


class Server:
    """A fork server in its own process."""

    def __init__(self):
        self.proc = subprocess.Popen([sys.executable, __file__, "--serve"], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True, bufsize=1)

    def run(self, case: Case) -> dict[str, Any]:
        self.proc.stdin.write(f"{case.file} {case.planner} {case.map_mode} {json.dumps(list(case.fields))}\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait(timeout=60)


def campaign(cases: int, workers: int, seed: int, problems_file: Path | None = None,
             only: int | None = None) -> Counter:
    """`cases` cases over `workers` servers; print progress, return the
    counts. Each crash, hang or abort is appended to `problems_file` (JSON
    lines with the case's index: `--only INDEX` replays it)."""
    import shutil
    import threading

    root = Path(tempfile.mkdtemp(prefix="sarpath-fuzz-"))
    counts: Counter = Counter()
    problems: list[tuple[Case, dict]] = []
    lock = threading.Lock()
    broken: list[BaseException] = []  # a fuzzer bug stops the run instead of shrinking it silently
    next_case = iter(range(cases) if only is None else [only])

    def work() -> None:
        server = Server()
        try:
            while True:
                with lock:
                    i = next(next_case, None) if not broken else None
                if i is None:
                    return
                case = make_case(random.Random(seed * 1_000_003 + i), root)
                answer = server.run(case)
                with lock:
                    counts[answer["outcome"]] += 1
                    if answer["outcome"] not in ("flew", "refused"):
                        problems.append((case, answer))
                        if problems_file is not None:
                            with open(problems_file, "a") as f:
                                f.write(json.dumps({"index": i, "seed": seed, **answer, "case": case.text[:20000],
                                                    "planner": case.planner, "map_mode": case.map_mode}) + "\n")
                    done = sum(counts.values())
                    if done % 250 == 0 or done == cases:
                        print(f"{done}/{cases}: " + ", ".join(f"{k} {counts[k]}" for k in OUTCOMES), flush=True)
                shutil.rmtree(case.folder, ignore_errors=True)
        except BaseException as e:
            broken.append(e)
            raise
        finally:
            server.close()

    threads = [threading.Thread(target=work) for _ in range(workers)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for case, answer in problems[:20]:
        print(f"\n--- {answer['outcome']}: {case.scene}, {case.planner}, {case.map_mode}\n{answer['detail']}\n"
              f"{case.text[:300]}")
    shutil.rmtree(root, ignore_errors=True)
    if broken:
        raise RuntimeError(f"the fuzzer itself failed after {sum(counts.values())} cases") from broken[0]
    return counts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--cases", type=int, default=10_000)
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--problems", type=Path, help="append each crash, hang or abort here (JSON lines)")
    ap.add_argument("--only", type=int, help="replay one case by its index")
    args = ap.parse_args()
    if args.serve:
        serve()
        return
    started = time.time()
    counts = campaign(args.cases, args.workers, args.seed, args.problems, args.only)
    print(f"\n{sum(counts.values())} cases in {time.time() - started:.0f} s: "
          + ", ".join(f"{k} {counts[k]}" for k in OUTCOMES))
    sys.exit(1 if any(counts[k] for k in ("vague", "crash", "hang", "abort")) else 0)


if __name__ == "__main__":
    main()
