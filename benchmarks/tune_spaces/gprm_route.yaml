# gprm_route (the recommended planner) flown blind: the coarse route map, the corridor of cells along it,
# what unseen space costs and which unseen openings are planned shut; the roadmap's own sizes keep their defaults
coarse: {low: 0.25, high: 1.0}
corridor: {low: 0, high: 3}
seal: {low: 0.0, high: 3.0}
unseen_cost: {low: 1.0, high: 10.0, log: true}
