"""Load an OctoMap file into the native map plus the planning grid over the
whole map (radius 0.5 m) in this fresh process: wall and CPU time, peak RSS.

    .venv/bin/python benchmarks/load_map.py MAP.bt RESOLUTION
"""

import json
import sys
import time

from sarpath import _core


def rss_mb(field: str) -> float:
    # VmHWM: this process's peak (getrusage's maxrss carries the parent's peak over exec)
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith(field)) / 1024


def main() -> None:
    path, resolution = sys.argv[1], float(sys.argv[2])
    extent = _core.bt_occupied_cells(path)
    lo, hi = list(extent["metric_min"]), list(extent["metric_max"])
    before = rss_mb("VmRSS")
    wall, cpu = time.perf_counter(), time.process_time()
    m = _core.SensorMap.from_bt(path, lo, hi, 0.5, resolution=resolution)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    print(json.dumps({"wall_s": round(wall, 2), "cpu_s": round(cpu, 2), "rss_before_mb": round(before),
                      "peak_rss_mb": round(rss_mb("VmHWM")), "dims": m.dims,
                      "occupied_in_volume": len(m.occupied_lattice())}))


if __name__ == "__main__":
    main()
