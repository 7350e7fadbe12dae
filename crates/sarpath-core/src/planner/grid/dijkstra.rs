//! Dijkstra's algorithm (E. W. Dijkstra, "A note on two problems in
//! connexion with graphs", Numerische Mathematik 1, 269-271, 1959) on the
//! 26-connected voxel lattice of the inflated grid, with the Moving AI
//! movement model of `search` (no corner cutting). The thesis names it
//! as its roadmaps' `Shortestpath`; here it searches the voxels directly.
//!
//! The paper's steps: every node starts at distance infinity but the source
//! at 0; repeatedly the unsettled node of least tentative distance is
//! settled (taken off the open list) and its neighbours relaxed; the search
//! stops when the goal is settled, its distance then being optimal.

use crate::planner::grid::gridplan::voxel_search;
use crate::search::best_first;

voxel_search! {
    pub type Dijkstra = GridPlanner<DijkstraSearch>;
    "dijkstra", "Dijkstra", shorten true,
    "least-cost search of the 26-connected voxel lattice, settling nodes by distance (Dijkstra 1959)";
    fn search(lattice, s, t, nodes) {
        // Settling in order of distance alone is best-first with h = 0.
        best_first(lattice, s, t, |_| 0.0, |_| 1.0, nodes)
    }
}
