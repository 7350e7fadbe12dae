name: forest-3
description: 'Generated forest site (30 x 20 x 5 m, seed 3): random tree trunks and fallen trunks'
bounds: {min: [0.0, 0.0, 0.5], max: [30.0, 20.0, 4.5]}
vehicle: {radius: 0.5, speed: 1.0}
start: [2.0, 10.0, 1.5]
goal: [28.0, 10.0, 1.5]
goal_tolerance: 0.5
grid: {resolution: 0.1}
obstacles:
- {type: oriented_box, center: [24.04, 11.64, 3.0], size: [0.39, 0.39, 6.0], rpy: [-3.2, -0.5, 43.1]}
- {type: oriented_box, center: [22.04, 2.27, 3.0], size: [0.36, 0.36, 6.0], rpy: [-0.9, 0.1, 38.8]}
- {type: oriented_box, center: [22.14, 19.13, 3.0], size: [0.53, 0.53, 6.0], rpy: [-1.7, 1.2, 62.7]}
- {type: oriented_box, center: [0.04, 19.47, 3.0], size: [0.42, 0.42, 6.0], rpy: [-1.6, -1.5, 80.3]}
- {type: oriented_box, center: [14.14, 15.47, 3.0], size: [0.53, 0.53, 6.0], rpy: [-3.8, 1.7, 33.7]}
- {type: oriented_box, center: [19.82, 18.63, 3.0], size: [0.34, 0.34, 6.0], rpy: [-2.3, 1.0, 26.8]}
- {type: oriented_box, center: [14.39, 2.93, 3.0], size: [0.46, 0.46, 6.0], rpy: [1.6, -1.7, 78.4]}
- {type: oriented_box, center: [16.85, 7.99, 3.0], size: [0.41, 0.41, 6.0], rpy: [0.9, -2.4, 16.2]}
- {type: oriented_box, center: [28.93, 12.47, 3.0], size: [0.37, 0.37, 6.0], rpy: [0.9, 3.8, 70.8]}
- {type: oriented_box, center: [1.62, 7.39, 3.0], size: [0.62, 0.62, 6.0], rpy: [-3.3, -2.5, 19.2]}
- {type: oriented_box, center: [3.8, 5.94, 3.0], size: [0.64, 0.64, 6.0], rpy: [-0.1, 2.8, 86.9]}
- {type: oriented_box, center: [6.41, 10.9, 3.0], size: [0.58, 0.58, 6.0], rpy: [1.6, -3.6, 61.2]}
- {type: oriented_box, center: [17.69, 13.39, 3.0], size: [0.45, 0.45, 6.0], rpy: [1.4, 0.2, 49.9]}
- {type: oriented_box, center: [27.28, 7.86, 3.0], size: [0.45, 0.45, 6.0], rpy: [-1.2, -1.2, 43.3]}
- {type: oriented_box, center: [16.4, 18.43, 3.0], size: [0.34, 0.34, 6.0], rpy: [0.5, 2.0, 85.2]}
- {type: oriented_box, center: [22.32, 16.26, 3.0], size: [0.64, 0.64, 6.0], rpy: [2.6, -2.0, 43.4]}
- {type: oriented_box, center: [13.27, 7.8, 3.0], size: [0.34, 0.34, 6.0], rpy: [1.7, -3.3, 15.2]}
- {type: oriented_box, center: [12.14, 13.31, 3.0], size: [0.51, 0.51, 6.0], rpy: [-1.3, -2.4, 83.9]}
- {type: oriented_box, center: [7.1, 13.38, 3.0], size: [0.64, 0.64, 6.0], rpy: [-0.8, -1.9, 63.4]}
- {type: oriented_box, center: [16.42, 11.25, 3.0], size: [0.57, 0.57, 6.0], rpy: [1.3, -1.4, 60.2]}
- {type: oriented_box, center: [19.3, 7.82, 3.0], size: [0.56, 0.56, 6.0], rpy: [-1.1, 1.8, 7.0]}
- {type: oriented_box, center: [26.29, 19.25, 3.0], size: [0.65, 0.65, 6.0], rpy: [-2.9, -3.1, 80.5]}
- {type: oriented_box, center: [8.11, 7.64, 3.0], size: [0.46, 0.46, 6.0], rpy: [1.3, -2.7, 43.8]}
- {type: oriented_box, center: [8.4, 17.73, 3.0], size: [0.52, 0.52, 6.0], rpy: [-2.3, 0.3, 15.1]}
- {type: oriented_box, center: [13.03, 18.45, 3.0], size: [0.43, 0.43, 6.0], rpy: [-2.5, -2.8, 1.1]}
- {type: oriented_box, center: [29.66, 4.73, 3.0], size: [0.64, 0.64, 6.0], rpy: [-1.9, -2.4, 54.0]}
- {type: oriented_box, center: [24.62, 4.19, 3.0], size: [0.49, 0.49, 6.0], rpy: [3.0, -0.3, 72.7]}
- {type: oriented_box, center: [4.18, 15.9, 3.0], size: [0.35, 0.35, 6.0], rpy: [3.7, 0.2, 34.5]}
- {type: oriented_box, center: [24.88, 14.93, 3.0], size: [0.5, 0.5, 6.0], rpy: [-3.5, -2.3, 78.1]}
- {type: oriented_box, center: [19.73, 15.55, 3.0], size: [0.5, 0.5, 6.0], rpy: [1.1, 1.9, 49.1]}
- {type: oriented_box, center: [5.61, 19.87, 3.0], size: [0.39, 0.39, 6.0], rpy: [-3.9, 1.5, 79.3]}
- {type: oriented_box, center: [0.59, 1.13, 3.0], size: [0.62, 0.62, 6.0], rpy: [3.6, 2.3, 33.3]}
- {type: oriented_box, center: [22.28, 5.88, 3.0], size: [0.55, 0.55, 6.0], rpy: [-1.0, -1.9, 33.5]}
- {type: oriented_box, center: [29.23, 17.88, 3.0], size: [0.44, 0.44, 6.0], rpy: [-2.2, -2.8, 44.3]}
- {type: oriented_box, center: [28.51, 1.03, 3.0], size: [0.66, 0.66, 6.0], rpy: [-1.0, -3.7, 33.7]}
- {type: oriented_box, center: [20.38, 11.35, 3.0], size: [0.62, 0.62, 6.0], rpy: [-3.3, 2.5, 55.1]}
- {type: oriented_box, center: [10.45, 3.88, 3.0], size: [0.58, 0.58, 6.0], rpy: [-4.0, -1.9, 83.8]}
- {type: oriented_box, center: [14.97, 5.26, 3.0], size: [0.35, 0.35, 6.0], rpy: [3.0, 2.9, 68.6]}
- {type: oriented_box, center: [7.86, 1.33, 3.0], size: [0.55, 0.55, 6.0], rpy: [4.0, -2.5, 11.8]}
- {type: oriented_box, center: [0.12, 15.79, 3.0], size: [0.49, 0.49, 6.0], rpy: [-3.4, -3.7, 86.9]}
- {type: oriented_box, center: [19.6, 4.6, 3.0], size: [0.51, 0.51, 6.0], rpy: [0.0, -3.3, 25.2]}
- {type: oriented_box, center: [4.95, 8.32, 3.0], size: [0.41, 0.41, 6.0], rpy: [-3.5, -3.8, 29.9]}
- {type: oriented_box, center: [21.81, 8.55, 3.0], size: [0.7, 0.7, 6.0], rpy: [-2.4, -3.0, 37.5]}
- {type: oriented_box, center: [24.78, 9.25, 3.0], size: [0.56, 0.56, 6.0], rpy: [2.8, 2.5, 76.5]}
- {type: oriented_box, center: [22.38, 13.67, 3.0], size: [0.36, 0.36, 6.0], rpy: [-1.6, 3.0, 12.2]}
- {type: oriented_box, center: [27.19, 3.69, 3.0], size: [0.63, 0.63, 6.0], rpy: [4.0, 2.9, 29.6]}
- {type: oriented_box, center: [3.1, 2.75, 3.0], size: [0.67, 0.67, 6.0], rpy: [-3.7, 0.0, 54.3]}
- {type: oriented_box, center: [2.92, 12.88, 3.0], size: [0.33, 0.33, 6.0], rpy: [-2.3, -0.7, 58.3]}
- {type: oriented_box, center: [7.33, 5.35, 3.0], size: [0.54, 0.54, 6.0], rpy: [-2.9, 1.3, 64.8]}
- {type: oriented_box, center: [2.35, 18.68, 3.0], size: [0.65, 0.65, 6.0], rpy: [3.0, -2.1, 64.0]}
- {type: oriented_box, center: [19.13, 1.43, 3.0], size: [0.59, 0.59, 6.0], rpy: [-1.6, -2.7, 44.6]}
- {type: oriented_box, center: [9.86, 14.76, 3.0], size: [0.31, 0.31, 6.0], rpy: [-0.7, 2.6, 48.9]}
- {type: oriented_box, center: [11.08, 8.46, 3.0], size: [0.42, 0.42, 6.0], rpy: [-1.0, 1.4, 85.5]}
- {type: oriented_box, center: [9.52, 11.28, 3.0], size: [0.39, 0.39, 6.0], rpy: [3.0, 2.8, 43.8]}
- {type: oriented_box, center: [17.06, 3.59, 3.0], size: [0.61, 0.61, 6.0], rpy: [-1.3, 1.9, 16.8]}
- {type: oriented_box, center: [27.41, 15.04, 3.0], size: [0.64, 0.64, 6.0], rpy: [-3.5, -1.6, 18.0]}
- {type: oriented_box, center: [0.91, 3.99, 0.92], size: [6.18, 0.56, 0.56], rpy: [0.0, 11.3, 43.0]}
- {type: oriented_box, center: [9.97, 0.38, 0.88], size: [7.47, 0.58, 0.58], rpy: [0.0, -6.1, 103.7]}
planners:
  prm: {n_samples: 300, k_neighbours: 15}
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
