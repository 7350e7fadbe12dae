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

use crate::planner::grid::gridplan::{GridPlanner, VoxelSearch};
use crate::search::{best_first, GridPath, Lattice, SearchError, SearchNodes};

#[derive(Clone, Debug, PartialEq)]
pub struct DijkstraSearch;

impl VoxelSearch for DijkstraSearch {
    const NAME: &'static str = "dijkstra";
    const TITLE: &'static str = "Dijkstra";
    const SUMMARY: &'static str = "least-cost search of the 26-connected voxel lattice, settling nodes by distance (Dijkstra 1959)";
    const SHORTEN: bool = true;

    fn search(lattice: &Lattice, s: usize, t: usize, nodes: &mut SearchNodes) -> Result<GridPath, SearchError> {
        // Settling in order of distance alone is best-first with h = 0.
        best_first(lattice, s, t, |_| 0.0, |_| 1.0, nodes)
    }
}

pub type Dijkstra = GridPlanner<DijkstraSearch>;
