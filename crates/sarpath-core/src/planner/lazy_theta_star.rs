//! Lazy Theta* (A. Nash, S. Koenig, C. Tovey, "Lazy Theta*: Any-angle path
//! planning and path length analysis in 3D", AAAI 2010), on the
//! 26-connected voxel lattice of the inflated grid; Faria et al. ("Applying
//! frontier cells based exploration and Lazy Theta* path planning over
//! single grid-based world representation for autonomous inspection of
//! large 3D structures with an UAS", J. Intell. Robot. Syst. 93, 2019) fly
//! it on OctoMap with UAVs.
//!
//! Theta* with its line-of-sight checks deferred: `UpdateVertex` assumes
//! that the parent of the expanded node sees each successor ("path 2") and
//! checks nothing; `SetVertex`, when a node is taken off the open list,
//! checks that one line of sight and, if it is blocked, gives the node the
//! best of its closed neighbours as parent ("path 1"). One walk per
//! expansion instead of one per successor. Line of sight and costs as in
//! `theta_star`.

use super::gridplan::{GridPlanner, VoxelSearch};
use super::theta_star::{line_of_sight, reached};
use crate::gridsearch::{euclidean, GridPath, Lattice, OpenList, SearchError, SearchNodes};

#[derive(Clone, Debug, PartialEq)]
pub struct LazyThetaStarSearch;

impl VoxelSearch for LazyThetaStarSearch {
    const SHORTEN: bool = false;

    fn search(lattice: &Lattice, s: usize, t: usize, nodes: &mut SearchNodes) -> Result<GridPath, SearchError> {
        let goal = lattice.coords(t);
        nodes.begin(lattice.len());
        let mut open = OpenList::start(s, euclidean(lattice.coords(s), goal), nodes);
        let mut expanded = 0usize;
        while let Some(i) = open.pop(nodes) {
            let v = lattice.coords(i);
            // SetVertex(s).
            let p = nodes.parent(i);
            if p != i && !line_of_sight(lattice, lattice.coords(p), v) {
                let best = lattice
                    .successors(v, i)
                    .filter(|&(j, _)| nodes.closed(j))
                    .map(|(j, step)| (nodes.g(j) + step, j))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                // The node was generated from a closed neighbour, so there is one.
                if let Some((g, q)) = best {
                    nodes.set(i, g, q);
                }
            }
            expanded += 1;
            if i == t {
                return Ok(reached(lattice, nodes, s, t, expanded));
            }
            nodes.close(i);
            let p = nodes.parent(i);
            let (vp, gp) = (lattice.coords(p), nodes.g(p));
            for (j, _) in lattice.successors(v, i) {
                if nodes.closed(j) {
                    continue;
                }
                // UpdateVertex(s, s'), path 2 assumed.
                let vj = lattice.coords(j);
                let gj = gp + euclidean(vp, vj);
                if gj < nodes.g(j) {
                    open.reach(nodes, j, gj, p, euclidean(vj, goal));
                }
            }
        }
        Err(SearchError::NoPath)
    }
}

pub type LazyThetaStar = GridPlanner<LazyThetaStarSearch>;

#[cfg(test)]
mod tests {
    use crate::planner::testing::{movingai_costs, named, random_worlds};

    #[test]
    fn no_longer_than_astar_on_movingai() {
        for map in ["Simple.3dmap", "Complex.3dmap"] {
            let costs = movingai_costs(named("lazy_theta_star"), map, 6);
            for &(best, cost) in &costs {
                assert!(cost <= best + 1e-6, "{map}: {cost} vs {best}");
            }
            assert!(costs.is_empty() || costs.iter().any(|&(b, c)| c < b - 1e-3));
        }
    }

    #[test]
    fn random_worlds_give_checked_paths() {
        random_worlds(named("lazy_theta_star"), true, 128);
    }
}
