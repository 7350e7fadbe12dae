"""The HTML report of a 30-flight bench (`sarpath report DIR --html FILE`):
its size and how long a headless Chromium takes to draw it.

    .venv/bin/python benchmarks/bench_html.py [--out out/bench-html] [--repeats 5] [--jobs 2]

Flies (once: the store resumes) the thesis' three scenes blind with GPRM
under `smooth` motion, 10 seeds each: the largest maps built in flight and
the longest flown curves the thesis' scenes give. Then:

1. the page's size (target <= 15 MB) and the time to write it;
2. its render in Debian's Chromium, headless, software WebGL
   (`sarpath.bench.html.HEADLESS_CHROMIUM_ARGS`): a fresh browser each
   time, from navigation to the open section's figures drawn
   (`body[data-drawn]`), wall time and the CPU time of Chromium's
   processes (target <= 3 s);
3. the same for a page of plotly.js alone, drawn in the same run: the
   floor a page with plotly inline cannot go below (the ratio is the
   steadier figure on a shared machine).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import machine
from sarpath.bench.html import HEADLESS_CHROMIUM_ARGS

CHROMIUM = "/usr/bin/chromium"
BENCH = ["--scenes", "window,maze,rescue", "--planners", "gprm", "--seeds", "10", "--map", "sensor",
         "--motion", "smooth"]
_TICK = os.sysconf("SC_CLK_TCK")


def _children_cpu_s() -> float:
    """CPU time (user + system) of every process below this one: Chromium's."""
    parent, cpu = {}, {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()
        parent[int(entry)] = int(fields[1])
        cpu[int(entry)] = (int(fields[11]) + int(fields[12])) / _TICK
    below, grown = {os.getpid()}, True
    while grown:
        new = {p for p, pp in parent.items() if pp in below} - below
        below |= new
        grown = bool(new)
    return sum(cpu[p] for p in below - {os.getpid()})


def render_times(page: Path, repeats: int) -> tuple[list[float], list[float]]:
    """Wall and Chromium CPU seconds from navigation to `body[data-drawn]`, a fresh browser each time."""
    from playwright.sync_api import sync_playwright

    walls, cpus = [], []
    with sync_playwright() as p:
        for _ in range(repeats):
            browser = p.chromium.launch(executable_path=CHROMIUM, args=HEADLESS_CHROMIUM_ARGS)
            tab = browser.new_page(viewport={"width": 1300, "height": 900})
            errors: list[str] = []
            tab.on("pageerror", lambda e: errors.append(str(e)))
            tab.goto("about:blank")
            cpu, wall = _children_cpu_s(), time.perf_counter()
            tab.goto(page.as_uri(), wait_until="commit")
            tab.wait_for_selector("body[data-drawn]", state="attached", timeout=120_000)
            walls.append(time.perf_counter() - wall)
            cpus.append(_children_cpu_s() - cpu)
            browser.close()
            if errors:
                raise RuntimeError(f"{page}: {errors[0]}")
    return walls, cpus


def plotly_alone(folder: Path) -> Path:
    from plotly.offline import get_plotlyjs

    page = folder / "plotly-alone.html"
    page.write_text(f"<!DOCTYPE html><html><head><meta charset='utf-8'><script>{get_plotlyjs()}</script></head>"
                    "<body><script>requestAnimationFrame(() => { document.body.dataset.drawn = 'yes'; });"
                    "</script></body></html>")
    return page


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("out/bench-html"), help="the bench's folder (kept, resumed)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    sarpath = str(Path(sys.executable).with_name("sarpath"))
    subprocess.run([sarpath, "bench", *BENCH, "--jobs", str(args.jobs), "--out", str(args.out)], check=True,
                   stdout=subprocess.DEVNULL)
    page = args.out / "report.html"
    writes = []
    for _ in range(3):
        t = time.perf_counter()
        subprocess.run([sarpath, "report", str(args.out), "--html", str(page)], check=True, stdout=subprocess.DEVNULL)
        writes.append(time.perf_counter() - t)
    walls, cpus = render_times(page, args.repeats)
    with tempfile.TemporaryDirectory() as tmp:
        floor_walls, floor_cpus = render_times(plotly_alone(Path(tmp)), args.repeats)
    load = os.getloadavg()[0]
    print(f"machine: {machine()}; load average {load:.1f} at the end")
    print(f"bench: sarpath bench {' '.join(BENCH)} (30 flights)")
    print(f"page: {page.stat().st_size / 1e6:.2f} MB (target <= 15 MB); "
          f"`sarpath report --html` (Markdown report, figures and page) median {statistics.median(writes):.2f} s")
    for name, w, c in (("render of the page", walls, cpus), ("plotly.js alone", floor_walls, floor_cpus)):
        print(f"{name:<20} median wall {statistics.median(w):6.2f} s, Chromium CPU {statistics.median(c):6.2f} s "
              f"(n={len(w)}; wall {min(w):.2f}-{max(w):.2f} s)")
    print(f"page over plotly.js alone: wall {statistics.median(walls) / statistics.median(floor_walls):.2f}, "
          f"CPU {statistics.median(cpus) / statistics.median(floor_cpus):.2f} (target: the page's wall <= 3 s)")


if __name__ == "__main__":
    main()
