//! Theta* (A. Nash, K. Daniel, S. Koenig, A. Felner, "Theta*: Any-angle path
//! planning on grids", AAAI 2007; the 3-D form as in Nash, Koenig, Tovey,
//! AAAI 2010) on the 26-connected voxel lattice of the inflated grid.
//!
//! A* whose parent pointers may jump: when a node `s` is expanded, each
//! successor `s'` is reached either along the grid edge from `s` ("path 1")
//! or straight from `s`'s own parent when that parent has line of sight to
//! `s'` ("path 2"). Costs and the heuristic are straight-line distances
//! between voxel centres; line of sight is the grid's own `segment_free`
//! between them, so every leg of the result is flyable on this world.
//!
//! Path 2 is never longer than path 1 (triangle inequality, as `g(s) =
//! g(parent(s)) + c(parent(s), s)`), so the line of sight is checked only
//! when path 2 would lower `g(s')`: the same updates as the paper's
//! `UpdateVertex`, with fewer walks. The straight-line heuristic is
//! consistent with the grid edges, so the goal is reached at a cost no
//! greater than A*'s on the same lattice.

use super::gridplan::{GridPlanner, VoxelSearch};
use crate::gridsearch::{euclidean, GridPath, Lattice, OpenList, SearchError, SearchNodes};

/// Whether the straight segment between the centres of voxels `a` and `b`
/// is free on the lattice's grid.
pub(crate) fn line_of_sight(lattice: &Lattice, a: [usize; 3], b: [usize; 3]) -> bool {
    use crate::grid::CollisionWorld;
    let grid = lattice.grid;
    grid.segment_free(grid.center(a), grid.center(b))
}

/// The path from the search's start to `t` once it is expanded.
pub(crate) fn reached(lattice: &Lattice, nodes: &SearchNodes, s: usize, t: usize, expanded: usize) -> GridPath {
    GridPath { voxels: nodes.trace(lattice, s, t), cost: nodes.g(t) * lattice.grid.resolution, expanded }
}

#[derive(Clone, Debug, PartialEq)]
pub struct ThetaStarSearch;

impl VoxelSearch for ThetaStarSearch {
    const SHORTEN: bool = false;

    fn search(lattice: &Lattice, s: usize, t: usize, nodes: &mut SearchNodes) -> Result<GridPath, SearchError> {
        let goal = lattice.coords(t);
        nodes.begin(lattice.len());
        let mut open = OpenList::start(s, euclidean(lattice.coords(s), goal), nodes);
        let mut expanded = 0usize;
        while let Some(i) = open.pop(nodes) {
            expanded += 1;
            if i == t {
                return Ok(reached(lattice, nodes, s, t, expanded));
            }
            nodes.close(i);
            let v = lattice.coords(i);
            let (gn, p) = (nodes.g(i), nodes.parent(i));
            let (vp, gp) = (lattice.coords(p), nodes.g(p));
            for (j, step) in lattice.successors(v, i) {
                if nodes.closed(j) {
                    continue;
                }
                let vj = lattice.coords(j);
                // UpdateVertex(s, s').
                let via_parent = gp + euclidean(vp, vj);
                if via_parent >= nodes.g(j) {
                    continue; // neither path improves s'
                }
                let (gj, parent) = if p != i && line_of_sight(lattice, vp, vj) {
                    (via_parent, p) // path 2
                } else {
                    (gn + step, i) // path 1
                };
                if gj < nodes.g(j) {
                    open.reach(nodes, j, gj, parent, euclidean(vj, goal));
                }
            }
        }
        Err(SearchError::NoPath)
    }
}

pub type ThetaStar = GridPlanner<ThetaStarSearch>;

#[cfg(test)]
mod tests {
    use crate::planner::testing::{movingai_costs, named, random_worlds};

    #[test]
    fn no_longer_than_astar_on_movingai() {
        for map in ["Simple.3dmap", "Complex.3dmap"] {
            let costs = movingai_costs(named("theta_star"), map, 6);
            for &(best, cost) in &costs {
                assert!(cost <= best + 1e-6, "{map}: {cost} vs {best}");
            }
            // Any-angle: strictly shorter somewhere.
            assert!(costs.is_empty() || costs.iter().any(|&(b, c)| c < b - 1e-3));
        }
    }

    #[test]
    fn random_worlds_give_checked_paths() {
        random_worlds(named("theta_star"), true, 128);
    }
}
