name: forest-0
description: 'Generated forest site (20 x 40 x 6 m, seed 0): random tree trunks and fallen trunks'
bounds: {min: [0.0, 0.0, 0.5], max: [20.0, 40.0, 5.5]}
vehicle: {radius: 0.5, speed: 1.0}
start: [10.0, 2.0, 1.5]
goal: [10.0, 38.0, 1.5]
goal_tolerance: 0.5
grid: {resolution: 0.1}
obstacles:
- {type: oriented_box, center: [0.82, 0.66, 3.5], size: [0.41, 0.41, 7.0], rpy: [2.5, 3.3, 54.6]}
- {type: oriented_box, center: [14.59, 7.03, 3.5], size: [0.31, 0.31, 7.0], rpy: [2.9, 0.3, 27.0]}
- {type: oriented_box, center: [0.57, 4.97, 3.5], size: [0.47, 0.47, 7.0], rpy: [1.4, 1.2, 55.4]}
- {type: oriented_box, center: [19.94, 39.23, 3.5], size: [0.45, 0.45, 7.0], rpy: [1.5, 1.2, 62.0]}
- {type: oriented_box, center: [2.7, 28.86, 3.5], size: [0.46, 0.46, 7.0], rpy: [0.2, -1.5, 43.7]}
- {type: oriented_box, center: [18.68, 14.31, 3.5], size: [0.66, 0.66, 7.0], rpy: [0.6, -1.4, 53.5]}
- {type: oriented_box, center: [7.83, 35.61, 3.5], size: [0.44, 0.44, 7.0], rpy: [-2.2, 1.0, 7.6]}
- {type: oriented_box, center: [15.74, 9.57, 3.5], size: [0.63, 0.63, 7.0], rpy: [3.0, -3.5, 30.3]}
- {type: oriented_box, center: [9.01, 31.85, 3.5], size: [0.36, 0.36, 7.0], rpy: [-2.2, -3.6, 36.4]}
- {type: oriented_box, center: [1.82, 23.21, 3.5], size: [0.38, 0.38, 7.0], rpy: [-1.6, 1.4, 18.0]}
- {type: oriented_box, center: [7.3, 4.22, 3.5], size: [0.68, 0.68, 7.0], rpy: [1.0, 3.4, 39.6]}
- {type: oriented_box, center: [10.0, 17.01, 3.5], size: [0.68, 0.68, 7.0], rpy: [1.0, 4.0, 85.4]}
- {type: oriented_box, center: [15.15, 19.9, 3.5], size: [0.48, 0.48, 7.0], rpy: [0.2, 2.3, 37.3]}
- {type: oriented_box, center: [14.22, 37.28, 3.5], size: [0.59, 0.59, 7.0], rpy: [-3.1, 1.8, 83.5]}
- {type: oriented_box, center: [0.29, 34.55, 3.5], size: [0.69, 0.69, 7.0], rpy: [3.8, 3.7, 13.4]}
- {type: oriented_box, center: [17.8, 32.89, 3.5], size: [0.69, 0.69, 7.0], rpy: [-0.2, -2.1, 72.2]}
- {type: oriented_box, center: [5.32, 21.56, 3.5], size: [0.67, 0.67, 7.0], rpy: [-0.5, 3.4, 3.6]}
- {type: oriented_box, center: [12.29, 1.13, 3.5], size: [0.59, 0.59, 7.0], rpy: [1.8, -3.9, 68.2]}
- {type: oriented_box, center: [18.58, 2.64, 3.5], size: [0.51, 0.51, 7.0], rpy: [2.7, -3.5, 31.0]}
- {type: oriented_box, center: [19.32, 22.49, 3.5], size: [0.47, 0.47, 7.0], rpy: [-1.9, -2.1, 79.9]}
- {type: oriented_box, center: [2.49, 11.53, 3.5], size: [0.39, 0.39, 7.0], rpy: [0.7, 0.4, 72.9]}
- {type: oriented_box, center: [5.77, 16.52, 3.5], size: [0.52, 0.52, 7.0], rpy: [2.5, 1.0, 86.3]}
- {type: oriented_box, center: [11.05, 23.76, 3.5], size: [0.45, 0.45, 7.0], rpy: [2.8, -2.8, 36.6]}
- {type: oriented_box, center: [1.57, 26.1, 3.5], size: [0.45, 0.45, 7.0], rpy: [-1.8, 1.6, 84.9]}
- {type: oriented_box, center: [15.51, 12.35, 3.5], size: [0.69, 0.69, 7.0], rpy: [-1.8, 2.9, 79.3]}
- {type: oriented_box, center: [6.89, 39.8, 3.5], size: [0.5, 0.5, 7.0], rpy: [-1.5, -2.5, 79.2]}
- {type: oriented_box, center: [6.39, 7.5, 3.5], size: [0.54, 0.54, 7.0], rpy: [1.4, -2.4, 52.0]}
- {type: oriented_box, center: [18.25, 30.64, 3.5], size: [0.49, 0.49, 7.0], rpy: [3.3, -3.0, 6.6]}
- {type: oriented_box, center: [17.38, 25.36, 3.5], size: [0.33, 0.33, 7.0], rpy: [0.0, -2.7, 60.6]}
- {type: oriented_box, center: [3.94, 32.33, 3.5], size: [0.53, 0.53, 7.0], rpy: [-0.1, 3.9, 16.5]}
- {type: oriented_box, center: [10.83, 4.5, 3.5], size: [0.47, 0.47, 7.0], rpy: [-0.7, -4.0, 67.0]}
- {type: oriented_box, center: [17.28, 28.06, 3.5], size: [0.49, 0.49, 7.0], rpy: [-1.6, 2.1, 51.4]}
- {type: oriented_box, center: [2.45, 37.35, 3.5], size: [0.53, 0.53, 7.0], rpy: [1.5, 2.6, 80.7]}
- {type: oriented_box, center: [11.29, 19.38, 3.5], size: [0.65, 0.65, 7.0], rpy: [3.2, -3.3, 62.7]}
- {type: oriented_box, center: [18.47, 6.08, 3.5], size: [0.7, 0.7, 7.0], rpy: [0.7, 1.6, 12.3]}
- {type: oriented_box, center: [9.53, 10.25, 3.5], size: [0.53, 0.53, 7.0], rpy: [-3.4, -3.9, 52.2]}
- {type: oriented_box, center: [12.87, 29.03, 3.5], size: [0.6, 0.6, 7.0], rpy: [-3.3, -1.2, 46.8]}
- {type: oriented_box, center: [0.81, 7.76, 3.5], size: [0.47, 0.47, 7.0], rpy: [3.6, -2.7, 76.7]}
- {type: oriented_box, center: [7.83, 18.67, 3.5], size: [0.63, 0.63, 7.0], rpy: [2.6, 1.4, 75.3]}
- {type: oriented_box, center: [13.56, 14.75, 3.5], size: [0.64, 0.64, 7.0], rpy: [0.6, 0.5, 84.3]}
- {type: oriented_box, center: [3.3, 35.08, 3.5], size: [0.46, 0.46, 7.0], rpy: [3.2, -3.6, 17.8]}
- {type: oriented_box, center: [4.34, 3.01, 3.5], size: [0.63, 0.63, 7.0], rpy: [0.4, -2.5, 6.1]}
- {type: oriented_box, center: [16.42, 15.93, 3.5], size: [0.61, 0.61, 7.0], rpy: [-1.6, -1.8, 32.5]}
- {type: oriented_box, center: [10.56, 14.21, 3.5], size: [0.53, 0.53, 7.0], rpy: [1.1, 1.4, 50.2]}
- {type: oriented_box, center: [10.02, 7.33, 3.5], size: [0.61, 0.61, 7.0], rpy: [-1.6, 0.6, 12.9]}
- {type: oriented_box, center: [11.36, 36.0, 3.5], size: [0.59, 0.59, 7.0], rpy: [-0.4, -0.7, 27.6]}
- {type: oriented_box, center: [13.02, 10.59, 3.5], size: [0.39, 0.39, 7.0], rpy: [2.9, -1.8, 60.6]}
- {type: oriented_box, center: [4.33, 14.24, 3.5], size: [0.49, 0.49, 7.0], rpy: [-2.2, -1.7, 83.4]}
- {type: oriented_box, center: [7.72, 24.45, 3.5], size: [0.47, 0.47, 7.0], rpy: [1.3, 1.3, 7.6]}
- {type: oriented_box, center: [14.72, 31.82, 3.5], size: [0.53, 0.53, 7.0], rpy: [0.7, -3.0, 7.5]}
- {type: oriented_box, center: [18.55, 18.9, 3.5], size: [0.43, 0.43, 7.0], rpy: [3.2, -0.3, 68.0]}
- {type: oriented_box, center: [13.53, 26.28, 3.5], size: [0.59, 0.59, 7.0], rpy: [1.5, 0.7, 10.4]}
- {type: oriented_box, center: [13.37, 17.17, 3.5], size: [0.6, 0.6, 7.0], rpy: [-2.9, 1.3, 67.5]}
- {type: oriented_box, center: [14.74, 34.42, 3.5], size: [0.33, 0.33, 7.0], rpy: [3.1, 0.1, 13.8]}
- {type: oriented_box, center: [19.56, 16.79, 3.5], size: [0.53, 0.53, 7.0], rpy: [3.9, -0.7, 16.4]}
- {type: oriented_box, center: [16.35, 4.95, 3.5], size: [0.69, 0.69, 7.0], rpy: [2.8, -1.9, 22.3]}
- {type: oriented_box, center: [18.6, 9.58, 3.5], size: [0.3, 0.3, 7.0], rpy: [-1.8, -1.0, 84.7]}
- {type: oriented_box, center: [7.59, 13.07, 3.5], size: [0.33, 0.33, 7.0], rpy: [0.6, 1.2, 16.3]}
- {type: oriented_box, center: [19.84, 0.63, 3.5], size: [0.49, 0.49, 7.0], rpy: [-1.0, -1.3, 36.5]}
- {type: oriented_box, center: [17.13, 0.01, 3.5], size: [0.43, 0.43, 7.0], rpy: [1.1, -1.6, 56.6]}
- {type: oriented_box, center: [4.2, 25.05, 3.5], size: [0.4, 0.4, 7.0], rpy: [0.0, -2.5, 79.8]}
- {type: oriented_box, center: [3.59, 19.01, 3.5], size: [0.64, 0.64, 7.0], rpy: [0.7, 2.2, 84.7]}
- {type: oriented_box, center: [6.8, 0.01, 3.5], size: [0.31, 0.31, 7.0], rpy: [-0.1, 0.9, 8.4]}
- {type: oriented_box, center: [16.39, 22.58, 3.5], size: [0.51, 0.51, 7.0], rpy: [-3.0, 1.1, 15.5]}
- {type: oriented_box, center: [18.65, 37.18, 3.5], size: [0.44, 0.44, 7.0], rpy: [2.4, -0.8, 77.2]}
- {type: oriented_box, center: [7.15, 33.28, 3.5], size: [0.5, 0.5, 7.0], rpy: [-0.2, 0.4, 34.9]}
- {type: oriented_box, center: [6.91, 27.67, 3.5], size: [0.63, 0.63, 7.0], rpy: [3.9, 1.6, 81.6]}
- {type: oriented_box, center: [0.2, 31.35, 3.5], size: [0.52, 0.52, 7.0], rpy: [-0.9, -3.1, 49.2]}
- {type: oriented_box, center: [0.64, 19.92, 3.5], size: [0.54, 0.54, 7.0], rpy: [-1.4, -1.2, 86.3]}
- {type: oriented_box, center: [4.31, 5.45, 3.5], size: [0.31, 0.31, 7.0], rpy: [2.4, -2.8, 30.6]}
- {type: oriented_box, center: [2.06, 39.86, 3.5], size: [0.53, 0.53, 7.0], rpy: [1.2, -0.3, 51.0]}
- {type: oriented_box, center: [4.8, 38.99, 3.5], size: [0.31, 0.31, 7.0], rpy: [-3.4, -2.9, 51.6]}
- {type: oriented_box, center: [19.38, 34.92, 3.5], size: [0.36, 0.36, 7.0], rpy: [3.0, -0.2, 3.2]}
- {type: oriented_box, center: [15.43, 39.92, 3.5], size: [0.47, 0.47, 7.0], rpy: [-3.4, 1.7, 81.3]}
- {type: oriented_box, center: [8.69, 21.31, 3.5], size: [0.46, 0.46, 7.0], rpy: [1.4, -2.8, 28.7]}
- {type: oriented_box, center: [10.16, 26.09, 3.5], size: [0.45, 0.45, 7.0], rpy: [-1.3, -2.0, 81.7]}
- {type: oriented_box, center: [15.06, 20.52, 0.79], size: [3.04, 0.69, 0.69], rpy: [0.0, -8.4, 41.6]}
- {type: oriented_box, center: [15.35, 36.25, 0.56], size: [3.11, 0.47, 0.47], rpy: [0.0, -7.0, 160.6]}
- {type: oriented_box, center: [8.84, 12.96, 0.66], size: [4.97, 0.68, 0.68], rpy: [0.0, 4.3, 108.9]}
- {type: oriented_box, center: [19.47, 22.91, 0.38], size: [4.39, 0.55, 0.55], rpy: [0.0, -2.2, 47.2]}
- {type: oriented_box, center: [2.91, 9.41, 0.39], size: [4.68, 0.65, 0.65], rpy: [0.0, -0.3, 150.5]}
- {type: oriented_box, center: [7.76, 23.99, 0.83], size: [7.3, 0.63, 0.63], rpy: [0.0, -4.1, 168.0]}
- {type: oriented_box, center: [10.65, 18.7, 1.07], size: [7.92, 0.61, 0.61], rpy: [0.0, -7.3, 107.8]}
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
