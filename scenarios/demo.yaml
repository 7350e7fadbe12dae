# Built-in demo scene for `make demo` (see docs/scenes.md for the format).
#
# A 20 x 12 m collapsed building section, walls 5.5 m high. The UAV starts in
# the west room, goes through a low doorway in wall A (x = 6), around a pillar,
# over the sill of a high opening in wall B (x = 12) and lands near the goal
# past a fallen beam. Free corridors for the vehicle CENTRE (0.5 m radius):
#   doorway A: y 2.0-4.5, z 0.5-2.7     opening B: y 7.5-10.0, z 2.5-4.5
name: demo
description: "Two broken walls with openings at different heights, a pillar, a fallen beam and a rock (20 x 12 x 5 m)"
bounds: {min: [0.0, 0.0, 0.5], max: [20.0, 12.0, 4.5]}   # vehicle centre, metres
vehicle: {radius: 0.5}
start: [2.0, 6.0, 1.5]
goal: [18.0, 6.0, 1.5]
goal_tolerance: 0.5
reference_length: 18.64   # m, by `sarpath reference --write`
grid: {resolution: 0.1}
sensor: {type: hokuyo, mount: {spin: {axis: [1, 0, 0], rate_hz: 1}}}   # Hokuyo on a spinning mount (docs/scenes.md)
# sensor: hokuyo   # the thesis' rigid level Hokuyo: sees only its own plane, not the lintel over doorway A
obstacles:
  # wall A (x = 6): doorway y 1.5-5.0, z 0-3.2
  - {type: box, center: [6.0, 0.5, 2.75], size: [0.4, 2.0, 5.5]}
  - {type: box, center: [6.0, 8.75, 2.75], size: [0.4, 7.5, 5.5]}
  - {type: box, center: [6.0, 3.25, 4.35], size: [0.4, 3.5, 2.3]}     # lintel
  # wall B (x = 12): opening y 7.0-10.5 above a 2 m sill
  - {type: box, center: [12.0, 3.25, 2.75], size: [0.4, 7.5, 5.5]}
  - {type: box, center: [12.0, 11.5, 2.75], size: [0.4, 2.0, 5.5]}
  - {type: box, center: [12.0, 8.75, 1.0], size: [0.4, 3.5, 2.0]}     # sill
  # pillar between the walls
  - {type: box, center: [9.0, 6.0, 2.75], size: [1.0, 1.0, 5.5]}
  # fallen beam, 5 m long, yawed 30 deg and tilted 10 deg (one end on the floor)
  - {type: oriented_box, center: [15.0, 3.0, 0.9], size: [5.0, 0.4, 0.4], rpy: [0.0, 10.0, 30.0]}
  # a rock (28 triangles), about 3 m across and 1.9 m high
  - {type: mesh, file: meshes/rock.obj, scale: 1.2, translation: [3.5, 9.5, 0.0], rpy: [0.0, 0.0, 20.0]}
planners:
  prm: {n_samples: 200, k_neighbours: 10}
