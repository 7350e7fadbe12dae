name: rooms-1
description: 'Generated rooms site (12 x 12 x 3 m, seed 1): a grid of rooms joined by doorways, with some debris'
bounds: {min: [0.0, 0.0, 0.5], max: [12.0, 12.0, 2.5]}
vehicle: {radius: 0.5, speed: 1.0}
start: [3.0, 2.0, 1.5]
goal: [9.0, 10.0, 1.5]
goal_tolerance: 0.5
grid: {resolution: 0.1}
obstacles:
- {type: box, center: [6.0, 1.53, 2.0], size: [0.2, 3.26, 4.0]}
- {type: box, center: [6.0, 5.6, 2.0], size: [0.2, 1.0, 4.0]}
- {type: box, center: [6.0, 9.0, 2.0], size: [0.2, 6.2, 4.0]}
- {type: box, center: [1.05, 6.0, 2.0], size: [2.31, 0.2, 4.0]}
- {type: box, center: [5.12, 6.0, 2.0], size: [1.96, 0.2, 4.0]}
- {type: box, center: [7.52, 6.0, 2.0], size: [3.25, 0.2, 4.0]}
- {type: box, center: [11.43, 6.0, 2.0], size: [1.33, 0.2, 4.0]}
- {type: box, center: [-0.1, 6.0, 2.0], size: [0.2, 12.4, 4.0]}
- {type: box, center: [12.1, 6.0, 2.0], size: [0.2, 12.4, 4.0]}
- {type: box, center: [6.0, -0.1, 2.0], size: [12.0, 0.2, 4.0]}
- {type: box, center: [6.0, 12.1, 2.0], size: [12.0, 0.2, 4.0]}
- {type: oriented_box, center: [4.15, 8.21, 0.42], size: [0.95, 0.63, 0.84], rpy: [0.0, 0.0, 18.3]}
- {type: oriented_box, center: [10.0, 2.12, 0.73], size: [0.99, 1.48, 1.46], rpy: [0.0, 0.0, 65.2]}
planners:
  prm: {n_samples: 400, k_neighbours: 15}
map: ground_truth
sensor:
  min_range: 0.1
  max_range: 30.0
  rate_hz: 40.0
  noise: 0.01
  mount: {translation: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0], spin: null}
  pose_noise: {position: 0.0, attitude_deg: 0.0}
  type: hokuyo
  fov_deg: 270.0
  beams: 1081
mapping: {prob_hit: 0.7, prob_miss: 0.4, clamp_min: 0.1192, clamp_max: 0.971, occupancy_threshold: 0.5, unknown: free, max_range: null}
