# GPRM (thesis alg. 6): the grid of cells around the vehicle, the samples in each, the neighbours
grid_cells: {choices: [6x12, 12x24, 24x48]}
cell_size: {low: 0.3, high: 2.0, log: true}
samples_per_cell: {low: 1, high: 8}
k_neighbours: {low: 5, high: 60}
clip_to_area: false  # the thesis' grid, not clipped to the flight area: a fixed value, not searched
