name: rubble-1
description: 'Generated rubble site (20 x 30 x 5 m, seed 1): random heaps of slabs and blocks and a few wall fragments'
bounds: {min: [0.0, 0.0, 0.5], max: [20.0, 30.0, 4.5]}
vehicle: {radius: 0.5, speed: 1.0}
start: [10.0, 2.0, 1.5]
goal: [10.0, 28.0, 1.5]
goal_tolerance: 0.5
grid: {resolution: 0.1}
obstacles:
- {type: oriented_box, center: [20.33, 2.54, 0.71], size: [2.27, 2.66, 0.25], rpy: [3.0, -28.3, 135.6]}
- {type: oriented_box, center: [18.34, 7.46, 1.18], size: [2.36, 1.27, 0.25], rpy: [-17.8, -14.3, 135.1]}
- {type: oriented_box, center: [24.14, 1.63, 1.78], size: [1.41, 1.16, 0.7], rpy: [-10.2, 14.1, 92.9]}
- {type: oriented_box, center: [16.04, 2.67, 2.35], size: [1.68, 0.46, 0.98], rpy: [-1.2, -13.1, 115.4]}
- {type: oriented_box, center: [19.79, 2.34, 2.74], size: [1.11, 1.12, 1.23], rpy: [-10.6, 9.6, 123.0]}
- {type: oriented_box, center: [4.28, 1.38, 0.29], size: [1.06, 0.78, 0.41], rpy: [4.4, 6.6, 150.4]}
- {type: oriented_box, center: [4.41, 4.49, 0.76], size: [1.75, 0.61, 0.93], rpy: [11.8, -2.3, 106.1]}
- {type: oriented_box, center: [5.84, 4.0, 1.27], size: [1.64, 1.32, 0.67], rpy: [8.1, -8.6, 149.6]}
- {type: oriented_box, center: [6.24, -2.69, 1.58], size: [1.95, 2.38, 0.19], rpy: [-6.2, -29.7, 47.2]}
- {type: oriented_box, center: [6.61, 3.32, 2.15], size: [3.18, 2.31, 0.26], rpy: [22.0, 7.9, 145.8]}
- {type: oriented_box, center: [3.9, 2.48, 1.99], size: [0.74, 0.76, 0.48], rpy: [-7.3, 7.9, 125.6]}
- {type: oriented_box, center: [14.41, 12.1, 0.61], size: [1.42, 0.91, 0.89], rpy: [-4.0, -11.7, 36.6]}
- {type: oriented_box, center: [11.51, 13.69, 1.05], size: [1.76, 1.48, 1.27], rpy: [7.8, 2.9, 165.2]}
- {type: oriented_box, center: [14.1, 14.21, 0.96], size: [1.64, 1.27, 0.28], rpy: [17.1, -12.3, 138.4]}
- {type: oriented_box, center: [16.36, 11.47, 1.64], size: [1.89, 2.69, 0.18], rpy: [14.0, -18.7, 70.6]}
- {type: oriented_box, center: [14.55, 17.39, 1.89], size: [1.28, 1.37, 0.97], rpy: [-5.7, -3.1, 169.4]}
- {type: oriented_box, center: [14.86, 12.6, 2.6], size: [2.92, 1.76, 0.25], rpy: [0.2, -29.0, 88.8]}
- {type: oriented_box, center: [14.95, 11.54, 3.15], size: [1.63, 2.81, 0.15], rpy: [-11.8, 29.9, 47.2]}
- {type: oriented_box, center: [13.78, 8.6, 0.44], size: [2.12, 1.95, 0.18], rpy: [-16.6, 3.7, 69.8]}
- {type: oriented_box, center: [10.53, 10.25, 1.18], size: [1.24, 0.8, 1.26], rpy: [-7.5, -12.7, 173.3]}
- {type: oriented_box, center: [11.89, 11.0, 1.5], size: [0.45, 0.66, 1.14], rpy: [2.1, -10.2, 171.4]}
- {type: oriented_box, center: [10.16, 9.28, 1.41], size: [0.79, 0.59, 0.45], rpy: [-9.8, -9.2, 96.7]}
- {type: oriented_box, center: [15.53, 20.61, 0.46], size: [0.43, 0.57, 0.8], rpy: [-12.2, 3.0, 46.9]}
- {type: oriented_box, center: [15.8, 20.7, 0.43], size: [1.31, 1.25, 0.44], rpy: [-2.1, 5.6, 28.1]}
- {type: oriented_box, center: [17.34, 16.16, 1.07], size: [2.24, 1.93, 0.37], rpy: [-11.0, -28.7, 148.7]}
- {type: oriented_box, center: [14.23, 9.26, 0.7], size: [3.62, 1.84, 0.17], rpy: [25.6, 7.3, 21.0]}
- {type: oriented_box, center: [13.98, 10.66, 0.98], size: [1.26, 0.44, 1.29], rpy: [8.6, 12.5, 120.7]}
- {type: oriented_box, center: [15.23, 10.45, 1.24], size: [3.89, 2.29, 0.39], rpy: [-9.0, 15.3, 11.8]}
- {type: oriented_box, center: [13.5, 14.97, 0.81], size: [1.75, 1.04, 1.32], rpy: [-13.3, -3.4, 100.9]}
- {type: oriented_box, center: [8.85, 14.91, 0.89], size: [1.31, 1.22, 0.47], rpy: [-13.4, -8.7, 24.8]}
- {type: oriented_box, center: [9.64, 14.66, 1.3], size: [2.92, 1.09, 0.17], rpy: [-25.2, -13.7, 103.7]}
- {type: oriented_box, center: [11.94, 17.59, 1.72], size: [1.44, 0.58, 1.29], rpy: [9.9, -9.7, 112.9]}
- {type: oriented_box, center: [10.43, 11.32, 0.63], size: [0.79, 1.68, 0.97], rpy: [-5.9, -9.8, 87.3]}
- {type: oriented_box, center: [11.67, 16.19, 1.44], size: [3.5, 1.1, 0.36], rpy: [18.8, 25.4, 119.6]}
- {type: oriented_box, center: [14.29, 11.33, 1.33], size: [0.93, 1.35, 0.62], rpy: [-4.4, 1.3, 77.0]}
- {type: oriented_box, center: [10.66, 17.12, 2.14], size: [0.9, 1.72, 1.29], rpy: [14.4, -9.1, 85.9]}
- {type: oriented_box, center: [11.68, 15.77, 2.38], size: [2.43, 2.28, 0.25], rpy: [29.2, -5.6, 54.0]}
- {type: oriented_box, center: [7.96, 13.37, 2.83], size: [3.84, 2.92, 0.31], rpy: [-13.3, 12.7, 39.0]}
- {type: oriented_box, center: [6.31, 15.76, 3.5], size: [3.92, 1.34, 0.3], rpy: [-27.7, -24.5, 37.8]}
- {type: oriented_box, center: [2.01, 20.96, 0.51], size: [3.12, 1.62, 0.28], rpy: [-14.4, -6.5, 96.0]}
- {type: oriented_box, center: [1.28, 20.12, 1.34], size: [3.4, 2.29, 0.29], rpy: [22.2, -18.2, 18.7]}
- {type: oriented_box, center: [3.27, 21.88, 1.55], size: [0.58, 1.4, 1.01], rpy: [-2.3, 12.5, 154.1]}
- {type: oriented_box, center: [0.19, 19.14, 2.36], size: [3.27, 1.63, 0.24], rpy: [3.2, 25.6, 0.4]}
- {type: oriented_box, center: [15.26, 21.28, 1.45], size: [5.85, 0.3, 2.56], rpy: [0.0, 3.4, 173.6]}
- {type: oriented_box, center: [16.06, 26.65, 2.51], size: [4.89, 0.3, 4.72], rpy: [0.0, -3.7, 112.8]}
- {type: oriented_box, center: [15.61, 0.61, 1.51], size: [3.68, 0.3, 2.56], rpy: [0.0, -7.7, 52.0]}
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
