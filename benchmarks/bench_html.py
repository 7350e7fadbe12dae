"""The HTML report of a 30-flight bench (`sarpath report DIR --html FILE`):
its size and how long a headless Chromium takes to draw it.

    .venv/bin/python benchmarks/bench_html.py [--out out/bench-html] [--repeats 5] [--jobs 2]
        [--screenshot docs/figures/report_html.png]

Flies (once: the store resumes) the thesis' three scenes blind with GPRM
under `smooth` motion, 10 seeds each: the largest maps built in flight and
the longest flown curves the thesis' scenes give. Then:

1. the page's size (target <= 15 MB) and the time to write it (the
   Markdown report written);
2. its render in Debian's Chromium, headless, software WebGL
   (`sarpath.bench.html.HEADLESS_CHROMIUM_ARGS`): a fresh browser each
   time, from navigation to the open section's figures drawn
   (`body[data-drawn]`), wall time and the CPU time of Chromium's
   processes (target <= 3 s);
3. the same for a page of the plotly.js the page inlines, alone, drawn
   in the same run: the floor a page with it cannot go below (the ratio is the
   steadier figure on a shared machine).

`--screenshot FILE` also saves the page's first section as drawn (the
README's picture).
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
from sarpath.bench import Store
from sarpath.bench.html import HEADLESS_CHROMIUM_ARGS, write_html_report
from sarpath.bench.html.page import plotly_js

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


def render_times(page: Path, repeats: int) -> tuple[list[float], list[float], list[float]]:
    """Wall and Chromium CPU seconds from navigation to `body[data-drawn]`,
    and to the first paint of text, a fresh browser each time."""
    from playwright.sync_api import sync_playwright

    walls, cpus, paints = [], [], []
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
            paints.append(tab.evaluate("performance.getEntriesByName('first-contentful-paint')[0]?.startTime ?? NaN")
                          / 1e3)
            browser.close()
            if errors:
                raise RuntimeError(f"{page}: {errors[0]}")
    return walls, cpus, paints


def screenshot(page: Path, out: Path) -> None:
    """The page's open section, its 3D view and box plots, as a PNG."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=HEADLESS_CHROMIUM_ARGS)
        tab = browser.new_page(viewport={"width": 1300, "height": 1100})
        tab.goto(page.as_uri())
        tab.wait_for_selector("body[data-drawn]", state="attached", timeout=120_000)
        tab.locator("details.scene-group[open]").first.screenshot(path=str(out))
        browser.close()


def plotly_alone(folder: Path) -> Path:
    page = folder / "plotly-alone.html"
    page.write_text(f"<!DOCTYPE html><html><head><meta charset='utf-8'></head><body><p>plotly.js alone</p>"
                    f"<script>{plotly_js()}</script>"
                    "<script>requestAnimationFrame(() => { document.body.dataset.drawn = 'yes'; });</script>"
                    "</body></html>")
    return page


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("out/bench-html"), help="the bench's folder (kept, resumed)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--screenshot", type=Path, help="also save the page's first section here (PNG)")
    args = ap.parse_args()
    sarpath = str(Path(sys.executable).with_name("sarpath"))
    subprocess.run([sarpath, "bench", *BENCH, "--jobs", str(args.jobs), "--out", str(args.out)], check=True,
                   stdout=subprocess.DEVNULL)
    page = (args.out / "report.html").resolve()  # a file URI needs an absolute path
    subprocess.run([sarpath, "report", str(args.out), "--html", str(page)], check=True, stdout=subprocess.DEVNULL)
    writes = []
    with Store(args.out / "bench.db") as store:
        for _ in range(3):
            t = time.perf_counter()
            write_html_report(store, args.out / "report.md", page)
            writes.append(time.perf_counter() - t)
    drawn = render_times(page, args.repeats)
    with tempfile.TemporaryDirectory() as tmp:
        floor = render_times(plotly_alone(Path(tmp)), args.repeats)
    load = os.getloadavg()[0]
    print(f"machine: {machine()}; load average {load:.1f} at the end")
    print(f"bench: sarpath bench {' '.join(BENCH)} (30 flights)")
    print(f"page: {page.stat().st_size / 1e6:.2f} MB (target <= 15 MB); "
          f"written from the store and the Markdown report in {statistics.median(writes):.2f} s (median of 3)")
    for name, (w, c, fcp) in (("render of the page", drawn), ("plotly.js alone", floor)):
        print(f"{name:<20} median wall {statistics.median(w):6.2f} s, Chromium CPU {statistics.median(c):6.2f} s "
              f"(n={len(w)}; wall {min(w):.2f}-{max(w):.2f} s); text painted at {statistics.median(fcp):.2f} s")
    print(f"page over plotly.js alone: wall {statistics.median(drawn[0]) / statistics.median(floor[0]):.2f}, "
          f"CPU {statistics.median(drawn[1]) / statistics.median(floor[1]):.2f} (target: the page's wall <= 3 s)")
    if args.screenshot is not None:
        screenshot(page, args.screenshot)
        print(f"wrote {args.screenshot}")


if __name__ == "__main__":
    main()
