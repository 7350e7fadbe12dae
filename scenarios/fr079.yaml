# Real map: the corridor of building 079, University of Freiburg (FR-079),
# from OctoMap's own test map geb079.bt (laser scans, 0.08 m voxels,
# 39 x 15 x 3 m; OctoMap/octomap, New BSD; Hornung et al., Autonomous
# Robots 2013). The file is read in place from the shared data folder
# (data: = $SARPATH_DATA or <repository>/../shared/data); it is not copied.
#
# Obstacles are the map's occupied leaves; free AND unknown space count as
# free (the ground truth has no other knowledge), so the bounds stay inside
# the scanned building: the corridor (y -1.2 .. 1.1, floor z ~0, ceiling
# ~2.6 with lamps hanging to ~2.0) and the rooms on both sides.
#
# The corridor is cut at x = 11.3 by a half-open fire door: its gap is only
# 0.8 m wide (y -0.48 .. 0.32). A 0.5 m vehicle cannot pass, so the radius
# is 0.3 m; on a 0.1 m grid the conservative inflation (radius + half voxel
# diagonal) closes the gap too, hence the 0.05 m grid. The room doors are
# closed or narrower in this map: no room is reachable from the corridor.
name: fr079
description: "Real OctoMap of the Freiburg FR-079 corridor (geb079.bt): 31 m along the corridor through a 0.8 m fire-door gap"
bounds: {min: [-6.4, -6.8, 0.4], max: [27.6, 6.8, 2.0]}   # vehicle centre, metres
vehicle: {radius: 0.3}
start: [-5.0, 0.5, 0.8]
goal: [25.0, -0.6, 1.6]
goal_tolerance: 0.5
reference_length: 30.03   # m, by `sarpath reference --write`
grid: {resolution: 0.05}
map: {octomap: "data:octomap/geb079.bt"}
planners:
  prm: {n_samples: 1000, k_neighbours: 10}   # fewer samples rarely find the fire-door gap
