"""Why the loop looks round (`loop.look_around`): free voxels of the
planning grid, with unknown space occupied, after a vehicle hovering at the
start of a small generated maze has scanned 20 to 120 times with the
spinning Hokuyo, not turning, turning by the golden angle after every scan,
and turning at 45 deg/s (what `look_around` does).

    .venv/bin/python benchmarks/look_around.py

The figures are quoted in docs/loop.md.
"""

import numpy as np

from sarpath.loop import LOOK_YAW_RATE, _SensedMap
from sarpath.planners import planner_params
from sarpath.scenegen import generate
from sarpath.sim import GroundTruth

SCANS = (20, 40, 80, 120)


def main() -> None:
    scene = generate("maze", 0, (12.0, 12.0, 3.0))
    scene = scene.replace(mapping={**scene.mapping.model_dump(), "unknown": "occupied"})
    truth = GroundTruth.of(scene)
    params = planner_params("gprm_route", scene.preset("gprm_route"), None)
    rate = scene.sensor.params.rate_hz
    print("turn between scans | free voxels after " + ", ".join(map(str, SCANS)) + " scans")
    for name, step in (("none", 0.0), ("golden angle", 180.0 * (3.0 - 5.0 ** 0.5)),
                       (f"{LOOK_YAW_RATE:g} deg/s", LOOK_YAW_RATE / rate)):
        world = _SensedMap(scene, truth, 0, params)
        position, heading, counts = np.asarray(scene.start), 0.0, []
        for k in range(1, SCANS[-1] + 1):
            world.sense(position, heading)
            heading += step
            if k in SCANS:
                occupancy = world.world.occupancy()
                counts.append(int(occupancy.size - occupancy.sum()))
        print(f"{name} | " + ", ".join(map(str, counts)))


if __name__ == "__main__":
    main()
