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

use crate::planner::grid::gridplan::{ANY_ANGLE_SHORTEN, voxel_search};
use crate::search::{euclidean, GridPath, Lattice, OpenList, SearchError, SearchNodes};

/// Whether the straight segment between the centres of voxels `a` and `b`
/// is free on the lattice's grid.
pub(crate) fn line_of_sight(lattice: &Lattice, a: [usize; 3], b: [usize; 3]) -> bool {
    use crate::world::CollisionWorld;
    let grid = lattice.grid;
    grid.segment_free(grid.center(a), grid.center(b))
}

/// The main loop Theta* and Lazy Theta* share (Nash, Koenig, Tovey 2010,
/// fig. 1): A*'s with the straight-line heuristic, `set_vertex` applied to
/// each node as it leaves the open list, and `update_vertex` to each of its
/// successors not yet closed, giving the successor's new cost and parent
/// when it improves.
pub(crate) fn any_angle(
    lattice: &Lattice,
    s: usize,
    t: usize,
    nodes: &mut SearchNodes,
    set_vertex: impl Fn(&Lattice, &mut SearchNodes, usize),
    update_vertex: impl Fn(&Lattice, &SearchNodes, usize, usize, f64) -> Option<(f64, usize)>,
) -> Result<GridPath, SearchError> {
    let goal = lattice.coords(t);
    nodes.begin(lattice.len());
    let mut open = OpenList::start(s, euclidean(lattice.coords(s), goal), nodes);
    let mut expanded = 0usize;
    while let Some(i) = open.pop(nodes) {
        set_vertex(lattice, nodes, i);
        expanded += 1;
        if i == t {
            let voxels = nodes.trace(lattice, s, t);
            return Ok(GridPath { voxels, cost: nodes.g(t) * lattice.grid.resolution, expanded });
        }
        nodes.close(i);
        for (j, step) in lattice.successors(lattice.coords(i), i) {
            if nodes.closed(j) {
                continue;
            }
            if let Some((gj, parent)) = update_vertex(lattice, nodes, i, j, step) {
                open.reach(nodes, j, gj, parent, euclidean(lattice.coords(j), goal));
            }
        }
    }
    Err(SearchError::NoPath)
}

voxel_search! {
    pub type ThetaStar = GridPlanner<ThetaStarSearch>;
    "theta_star", "Theta*", shorten false (ANY_ANGLE_SHORTEN),
    "any-angle A*: a successor takes its parent's parent when in line of sight (Nash et al. 2007)";
    fn search(lattice, s, t, nodes) {
        // UpdateVertex(s, s').
        let update = |lattice: &Lattice, nodes: &SearchNodes, i: usize, j: usize, step: f64| {
            let p = nodes.parent(i);
            let (vp, vj) = (lattice.coords(p), lattice.coords(j));
            let via_parent = nodes.g(p) + euclidean(vp, vj);
            if via_parent >= nodes.g(j) {
                return None; // neither path improves s'
            }
            if p != i && line_of_sight(lattice, vp, vj) {
                Some((via_parent, p)) // path 2
            } else {
                Some((nodes.g(i) + step, i)).filter(|&(g, _)| g < nodes.g(j)) // path 1
            }
        };
        any_angle(lattice, s, t, nodes, |_, _, _| {}, update)
    }
}
