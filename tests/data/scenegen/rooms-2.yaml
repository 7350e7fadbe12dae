name: rooms-2
description: 'Generated rooms site (18 x 30 x 4 m, seed 2): a grid of rooms joined by doorways, with some debris'
bounds: {min: [0.0, 0.0, 0.5], max: [18.0, 30.0, 3.5]}
vehicle: {radius: 0.5, speed: 1.0}
start: [3.0, 2.0, 1.5]
goal: [15.0, 28.0, 1.5]
goal_tolerance: 0.5
grid: {resolution: 0.1}
obstacles:
- {type: box, center: [6.0, 3.0, 2.5], size: [0.2, 6.2, 5.0]}
- {type: box, center: [6.0, 7.74, 2.5], size: [0.2, 3.68, 5.0]}
- {type: box, center: [6.0, 11.77, 2.5], size: [0.2, 0.67, 5.0]}
- {type: box, center: [6.0, 15.0, 2.5], size: [0.2, 6.2, 5.0]}
- {type: box, center: [6.0, 19.29, 2.5], size: [0.2, 2.77, 5.0]}
- {type: box, center: [6.0, 23.38, 2.5], size: [0.2, 1.45, 5.0]}
- {type: box, center: [6.0, 24.29, 2.5], size: [0.2, 0.79, 5.0]}
- {type: box, center: [6.0, 28.24, 2.5], size: [0.2, 3.73, 5.0]}
- {type: box, center: [12.0, 3.0, 2.5], size: [0.2, 6.2, 5.0]}
- {type: box, center: [12.0, 7.71, 2.5], size: [0.2, 3.62, 5.0]}
- {type: box, center: [12.0, 11.69, 2.5], size: [0.2, 0.82, 5.0]}
- {type: box, center: [12.0, 13.48, 2.5], size: [0.2, 3.17, 5.0]}
- {type: box, center: [12.0, 17.65, 2.5], size: [0.2, 0.89, 5.0]}
- {type: box, center: [12.0, 21.0, 2.5], size: [0.2, 6.2, 5.0]}
- {type: box, center: [12.0, 24.77, 2.5], size: [0.2, 1.74, 5.0]}
- {type: box, center: [12.0, 28.93, 2.5], size: [0.2, 2.35, 5.0]}
- {type: box, center: [1.1, 6.0, 2.5], size: [2.41, 0.2, 5.0]}
- {type: box, center: [5.21, 6.0, 2.5], size: [1.78, 0.2, 5.0]}
- {type: box, center: [0.78, 12.0, 2.5], size: [1.76, 0.2, 5.0]}
- {type: box, center: [5.03, 12.0, 2.5], size: [2.15, 0.2, 5.0]}
- {type: box, center: [1.05, 18.0, 2.5], size: [2.29, 0.2, 5.0]}
- {type: box, center: [5.3, 18.0, 2.5], size: [1.59, 0.2, 5.0]}
- {type: box, center: [0.88, 24.0, 2.5], size: [1.96, 0.2, 5.0]}
- {type: box, center: [5.11, 24.0, 2.5], size: [1.97, 0.2, 5.0]}
- {type: box, center: [6.65, 6.0, 2.5], size: [1.5, 0.2, 5.0]}
- {type: box, center: [10.83, 6.0, 2.5], size: [2.55, 0.2, 5.0]}
- {type: box, center: [6.47, 12.0, 2.5], size: [1.13, 0.2, 5.0]}
- {type: box, center: [10.57, 12.0, 2.5], size: [3.05, 0.2, 5.0]}
- {type: box, center: [6.17, 18.0, 2.5], size: [0.54, 0.2, 5.0]}
- {type: box, center: [10.11, 18.0, 2.5], size: [3.98, 0.2, 5.0]}
- {type: box, center: [9.0, 24.0, 2.5], size: [6.2, 0.2, 5.0]}
- {type: box, center: [12.84, 6.0, 2.5], size: [1.88, 0.2, 5.0]}
- {type: box, center: [17.02, 6.0, 2.5], size: [2.16, 0.2, 5.0]}
- {type: box, center: [15.0, 12.0, 2.5], size: [6.2, 0.2, 5.0]}
- {type: box, center: [13.39, 18.0, 2.5], size: [2.97, 0.2, 5.0]}
- {type: box, center: [17.65, 18.0, 2.5], size: [0.91, 0.2, 5.0]}
- {type: box, center: [15.0, 24.0, 2.5], size: [6.2, 0.2, 5.0]}
- {type: box, center: [-0.1, 15.0, 2.5], size: [0.2, 30.4, 5.0]}
- {type: box, center: [18.1, 15.0, 2.5], size: [0.2, 30.4, 5.0]}
- {type: box, center: [9.0, -0.1, 2.5], size: [18.0, 0.2, 5.0]}
- {type: box, center: [9.0, 30.1, 2.5], size: [18.0, 0.2, 5.0]}
- {type: oriented_box, center: [4.89, 3.37, 0.31], size: [1.27, 0.91, 0.62], rpy: [0.0, 0.0, 15.5]}
- {type: oriented_box, center: [3.42, 7.45, 0.25], size: [0.52, 1.33, 0.51], rpy: [0.0, 0.0, 40.6]}
- {type: oriented_box, center: [3.48, 15.02, 0.52], size: [1.44, 1.25, 1.03], rpy: [0.0, 0.0, 55.6]}
- {type: oriented_box, center: [9.76, 3.22, 0.71], size: [0.54, 0.8, 1.42], rpy: [0.0, 0.0, 70.6]}
- {type: oriented_box, center: [8.19, 7.04, 0.23], size: [1.33, 0.61, 0.46], rpy: [0.0, 0.0, 88.4]}
- {type: oriented_box, center: [8.27, 13.2, 0.49], size: [0.89, 0.87, 0.98], rpy: [0.0, 0.0, 0.6]}
- {type: oriented_box, center: [7.84, 20.76, 0.36], size: [0.8, 1.11, 0.71], rpy: [0.0, 0.0, 81.9]}
- {type: oriented_box, center: [13.84, 3.25, 0.3], size: [1.27, 0.56, 0.6], rpy: [0.0, 0.0, 41.1]}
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
