"""The flight recorder and the Rerun replay: what recording costs a blind
flight, and how large and how slow to write its `.rrd` is.

    .venv/bin/python benchmarks/bench_recorder.py [--scenes rescue,window,maze,demo] [--seeds 0,1] [--rounds 2]
        [--screenshot docs/figures/replay_rescue.png]

Each flight (`sarpath run SCENE --map sensor`, the recommended planner) is
flown with the recorder off and on, the two alternating within a round so
that a change in the machine's load falls on both. Printed: per flight,
the median CPU time (process time, one core) off and on and their ratio,
then the median of the ratios; then, for each scene's seed-0 flight, the
`.rrd`'s size and the CPU time to write it.

`--screenshot FILE` also opens the first scene's seed-0 recording in
Rerun's web viewer (`rerun --serve-web`, as `sarpath view --web` does) in
headless Chromium, and saves the viewer as drawn once the recording has
loaded (two views a few seconds apart alike), at the end of the flight.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("RAYON_NUM_THREADS", "1")
os.environ.setdefault("RERUN_ANALYTICS", "0")

from common import machine  # noqa: E402
from sarpath import fly  # noqa: E402
from sarpath.replay import write_rrd  # noqa: E402
from sarpath.scenario import load_scene  # noqa: E402


def flight_cpu(scene, seed: int, record: bool):
    t = time.process_time()
    result = fly(scene, map_mode="sensor", seed=seed, record=record)
    return time.process_time() - t, result


def screenshot(recording: Path, out: Path, port: int = 9877, web_port: int = 9091, least_s: float = 120.0,
               most_s: float = 400.0) -> None:
    """`recording` in Rerun's web viewer, drawn in headless Chromium, saved at `out`."""
    from playwright.sync_api import sync_playwright

    from sarpath.bench.html.page import HEADLESS_CHROMIUM_ARGS

    # its own process group: the `rerun` script starts the viewer's binary as a child, which must end with it
    viewer = subprocess.Popen([str(Path(sys.executable).parent / "rerun"), "--serve-web", "--port", str(port),
                               "--web-viewer-port", str(web_port), str(recording)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        time.sleep(3)
        url = f"http://127.0.0.1:{web_port}?url=rerun%2Bhttp%3A%2F%2Flocalhost%3A{port}%2Fproxy"
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=shutil.which("chromium") or "/usr/bin/chromium",
                                        args=HEADLESS_CHROMIUM_ARGS)
            tab = browser.new_page(viewport={"width": 1400, "height": 850})
            tab.goto(url)
            # the viewer streams the recording in over gRPC, slowly under software GL: draw after a
            # while, then until two views 20 s apart are alike
            started, last = time.monotonic(), b""
            time.sleep(least_s)
            while time.monotonic() - started < most_s:
                shot = tab.screenshot()
                if shot == last:
                    break
                last = shot
                time.sleep(20)
            out.write_bytes(last)
            browser.close()
    finally:
        os.killpg(viewer.pid, signal.SIGTERM)
        viewer.wait(timeout=30)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenes", default="rescue,window,maze,demo")
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--screenshot", type=Path, help="also save the first scene's recording in Rerun's web viewer "
                                                    "here (PNG)")
    args = ap.parse_args()
    print(machine())
    ratios = []
    for name in args.scenes.split(","):
        scene = load_scene(name)
        for seed in (int(s) for s in args.seeds.split(",")):
            off, on = [], []
            for _ in range(args.rounds):
                off.append(flight_cpu(scene, seed, False)[0])
                cpu, result = flight_cpu(scene, seed, True)
                on.append(cpu)
            ratio = statistics.median(on) / statistics.median(off)
            ratios.append(ratio)
            print(f"{name} seed {seed}: {result.scans} scans, {result.sim_time_s:.1f} s simulated; CPU off "
                  f"{statistics.median(off):.2f} s, on {statistics.median(on):.2f} s, on / off {ratio:.3f}")
            if seed == int(args.seeds.split(",")[0]):
                with tempfile.TemporaryDirectory() as folder:
                    t = time.process_time()
                    path = write_rrd(result, scene, Path(folder) / "flight.rrd")
                    print(f"  {name} .rrd: {path.stat().st_size / 1e6:.1f} MB, written in "
                          f"{time.process_time() - t:.2f} s CPU")
                    if args.screenshot is not None and name == args.scenes.split(",")[0]:
                        screenshot(path, args.screenshot)
                        print(f"  wrote {args.screenshot}")
    print(f"recorder on / off, median over {len(ratios)} flights: {statistics.median(ratios):.3f} "
          f"(range {min(ratios):.3f} to {max(ratios):.3f})")


if __name__ == "__main__":
    main()
