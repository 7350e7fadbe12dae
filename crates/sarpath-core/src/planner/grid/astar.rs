//! A* (P. E. Hart, N. J. Nilsson, B. Raphael, "A formal basis for the
//! heuristic determination of minimum cost paths", IEEE Trans. Systems
//! Science and Cybernetics 4(2), 100-107, 1968) on the 26-connected voxel
//! lattice of the inflated grid, with the Moving AI movement model of
//! `search` (no corner cutting).
//!
//! The paper's steps: open nodes are ordered by `f = g + h`, `g` the cost
//! from the start and `h` an estimate of the cost to the goal; the node of
//! least `f` is expanded and its successors' `g` relaxed; with `h` the 3-D
//! octile distance (the exact cost in free space, hence admissible and
//! consistent) no node is expanded twice and the goal's `g` is optimal when
//! it is taken off the open list.

use crate::planner::grid::gridplan::voxel_search;
use crate::search::{best_first, octile};

voxel_search! {
    pub type Astar = GridPlanner<AstarSearch>;
    "astar", "A*", shorten true,
    "A* on the 26-connected voxel lattice with the octile heuristic (Hart et al. 1968)";
    fn search(lattice, s, t, nodes) {
        let goal = lattice.coords(t);
        best_first(lattice, s, t, |v| octile(v, goal), |_| 1.0, nodes)
    }
}
