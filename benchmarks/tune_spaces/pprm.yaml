# PPRM (thesis alg. 7): the particles, the paths weighed, what accepted paths hand on, the neighbours
initial_samples: {low: 20, high: 2000, log: true}
n_paths: {low: 1, high: 8}
accept_probability: {low: 0.0, high: 1.0}
min_particles: {low: 1, high: 200, log: true}
jitter: {low: 0.0, high: 1.0}
particles: {choices: [waypoints, count]}
k_neighbours: {low: 5, high: 60}
