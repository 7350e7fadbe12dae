"""fr_campus at 0.1 m, for the load benchmark at that resolution (issue 12:
<= 2 GB peak): every known 0.2 m cell of the real map split into its 8
children, each updated once as occupied or free in OctoMap's own tree and
written by OctoMap's `writeBinary`. No 0.1 m campus map exists; this one
holds the same observed volume at 8 x the cells, which is what the native
map's memory grows with.

    .venv/bin/python benchmarks/make_campus_fine.py out/maps/fr_campus_01.bt
    .venv/bin/python benchmarks/load_map.py out/maps/fr_campus_01.bt 0.1
"""

import sys
import time

import numpy as np
import octomap

from sarpath import _core
from sarpath.scenario import data_root

CHUNK = 500_000  # coarse cells per batch: 4 M points, about 100 MB


def main() -> None:
    src, dst = data_root() / "freiburg-octomap" / "fr_campus.bt", sys.argv[1]
    extent = _core.bt_occupied_cells(src)
    coarse = _core.SensorMap.from_bt(src, list(extent.metric_min), list(extent.metric_max), 0.5, resolution=0.2)
    cells, log_odds = coarse.leaves()
    del coarse
    tree = octomap.OcTree(0.1)
    children = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], dtype=np.int64)
    started = time.time()
    for a in range(0, len(cells), CHUNK):
        fine = (2 * cells[a:a + CHUNK, None, :] + children[None]).reshape(-1, 3)
        points = (fine + 0.5) * 0.1
        occupied = np.repeat(log_odds[a:a + CHUNK] > 0, 8)
        tree.updateNodes(np.ascontiguousarray(points[occupied]), True, lazy_eval=True)
        tree.updateNodes(np.ascontiguousarray(points[~occupied]), False, lazy_eval=True)
    tree.updateInnerOccupancy()
    tree.writeBinary(dst.encode())
    print(f"{len(cells)} cells at 0.2 m -> {dst} at 0.1 m ({tree.getNumLeafNodes()} leaves after pruning) in "
          f"{time.time() - started:.0f} s")


if __name__ == "__main__":
    main()
