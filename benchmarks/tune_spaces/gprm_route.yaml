# gprm_route (the recommended planner) flown blind: the coarse route map, the corridor of cells along it,
# what unseen space costs and which unseen openings are planned shut; the rest fixed at its defaults
coarse: {low: 0.25, high: 1.0}
corridor: {low: 0, high: 3}
seal: {low: 0.0, high: 3.0}
unseen_cost: {low: 1.0, high: 10.0, log: true}
cell_size: 1.0
samples_per_cell: 1
max_per_cell: 8
k_neighbours: 15
reuse: true
keep: false
hold: false
shortcut: true
tighten: true
