# PRM (thesis alg. 5): the samples per iteration and the neighbours of each
n_samples: {low: 20, high: 2000, log: true}
k_neighbours: {low: 5, high: 60}
