"""Why the loop looks round (`loop.look_around`): free voxels of the
planning grid, with unknown space occupied, after a vehicle hovering at the
start of a small generated maze has scanned 20 to 120 times with the
spinning Hokuyo, not turning, turning by the golden angle after every scan,
and as the loop's `look_around` turns (45 deg/s).

    .venv/bin/python benchmarks/look_around.py

The figures are quoted in docs/loop.md.
"""

import numpy as np

from sarpath.onboard import LOOK_YAW_RATE, SensedMap
from sarpath.planners import planner_params
from sarpath.scenegen import generate
from sarpath.sim import GroundTruth

SCANS = (20, 40, 80, 120)


def main() -> None:
    scene = generate("maze", 0, (12.0, 12.0, 3.0))
    scene = scene.replace(mapping={**scene.mapping.model_dump(), "unknown": "occupied"})
    truth = GroundTruth.of(scene)
    params = planner_params("gprm_route", scene.preset("gprm_route"), None)
    print("turn between scans | free voxels after " + ", ".join(map(str, SCANS)) + " scans")
    def free(world: SensedMap) -> int:
        occupancy = world.world.occupancy()
        return int(occupancy.size - occupancy.sum())

    for name, step in (("none", 0.0), ("golden angle", 180.0 * (3.0 - 5.0 ** 0.5))):
        world = SensedMap(scene, truth, 0, params)
        position, heading, counts = np.asarray(scene.start), 0.0, []
        for k in range(1, SCANS[-1] + 1):
            world.sense(position, heading)
            heading += step
            if k in SCANS:
                counts.append(free(world))
        print(f"{name} | " + ", ".join(map(str, counts)))
    # the loop's own look round, LOOK_S of scans a call, continued to each count
    world = SensedMap(scene, truth, 0, params)
    heading, done, counts = 0.0, 0, []
    for n in SCANS:
        while done < n:
            sensed, heading = world.look_around(np.asarray(scene.start), heading, n - done)
            done += sensed.scans
        counts.append(free(world))
    print(f"{LOOK_YAW_RATE:g} deg/s | " + ", ".join(map(str, counts)))


if __name__ == "__main__":
    main()
