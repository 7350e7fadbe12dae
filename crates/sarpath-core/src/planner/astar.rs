//! A* (P. E. Hart, N. J. Nilsson, B. Raphael, "A formal basis for the
//! heuristic determination of minimum cost paths", IEEE Trans. Systems
//! Science and Cybernetics 4(2), 100-107, 1968) on the 26-connected voxel
//! lattice of the inflated grid, with the Moving AI movement model of
//! `gridsearch` (no corner cutting).
//!
//! The paper's steps: open nodes are ordered by `f = g + h`, `g` the cost
//! from the start and `h` an estimate of the cost to the goal; the node of
//! least `f` is expanded and its successors' `g` relaxed; with `h` the 3-D
//! octile distance (the exact cost in free space, hence admissible and
//! consistent) no node is expanded twice and the goal's `g` is optimal when
//! it is taken off the open list.

use super::gridplan::{GridPlanner, VoxelSearch};
use crate::gridsearch::{best_first, octile, GridPath, Lattice, SearchError, SearchNodes};

#[derive(Clone, Debug, PartialEq)]
pub struct AstarSearch;

impl VoxelSearch for AstarSearch {
    const SHORTEN: bool = true;

    fn search(lattice: &Lattice, s: usize, t: usize, nodes: &mut SearchNodes) -> Result<GridPath, SearchError> {
        let goal = lattice.coords(t);
        best_first(lattice, s, t, |v| octile(v, goal), |_| true, nodes)
    }
}

pub type Astar = GridPlanner<AstarSearch>;

#[cfg(test)]
mod tests {
    use crate::planner::testing::{movingai_costs, named, random_worlds};

    #[test]
    fn equals_the_movingai_optimum() {
        for map in ["Simple.3dmap", "Complex.3dmap"] {
            for (best, cost) in movingai_costs(named("astar"), map, 6) {
                assert!((cost - best).abs() < 1e-6, "{map}: {cost} vs {best}");
            }
        }
    }

    #[test]
    #[ignore = "a few minutes: 200 queries per map"]
    fn equals_the_movingai_optimum_on_many_queries() {
        for map in ["Simple.3dmap", "Complex.3dmap"] {
            for name in ["astar", "dijkstra", "dstar_lite"] {
                for (best, cost) in movingai_costs(named(name), map, 200) {
                    assert!((cost - best).abs() < 1e-6, "{name} {map}: {cost} vs {best}");
                }
            }
            for name in ["theta_star", "lazy_theta_star"] {
                for (best, cost) in movingai_costs(named(name), map, 200) {
                    assert!(cost <= best + 1e-6, "{name} {map}: {cost} vs {best}");
                }
            }
        }
    }

    #[test]
    fn random_worlds_give_checked_paths() {
        random_worlds(named("astar"), true, 128);
    }
}
