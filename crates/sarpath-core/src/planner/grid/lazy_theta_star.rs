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

use crate::planner::grid::gridplan::{ANY_ANGLE_SHORTEN, voxel_search};
use crate::planner::grid::theta_star::{any_angle, line_of_sight};
use crate::search::{euclidean, Lattice, SearchNodes};

voxel_search! {
    pub type LazyThetaStar = GridPlanner<LazyThetaStarSearch>;
    "lazy_theta_star", "Lazy Theta*", shorten false (ANY_ANGLE_SHORTEN),
    "Theta* checking line of sight once per expansion, when a node leaves the open list (Nash, Koenig, Tovey 2010; Faria et al. 2019 on OctoMap)";
    fn search(lattice, s, t, nodes) {
        // SetVertex(s).
        let set = |lattice: &Lattice, nodes: &mut SearchNodes, i: usize| {
            let (v, p) = (lattice.coords(i), nodes.parent(i));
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
        };
        // UpdateVertex(s, s'), path 2 assumed.
        let update = |lattice: &Lattice, nodes: &SearchNodes, i: usize, j: usize, _step: f64| {
            let p = nodes.parent(i);
            let g = nodes.g(p) + euclidean(lattice.coords(p), lattice.coords(j));
            Some((g, p)).filter(|&(g, _)| g < nodes.g(j))
        };
        any_angle(lattice, s, t, nodes, set, update)
    }
}
