//! Wavefront planning, as the thesis describes it (sec. 3.1.5, after its
//! refs. [43], [44]; the method of J. Barraquand, B. Langlois, J.-C.
//! Latombe, "Numerical potential field techniques for robot path planning",
//! IEEE Trans. SMC 22(2), 1992, its "NF1" navigation function): on the
//! grid the vehicle's map gives, a wave spreads from the goal cell, each
//! free cell adjacent to the wave's cells getting their value plus one,
//! until the wave reaches the start cell; the path then descends the values
//! from the start, always to the adjacent cell of least value, whichever
//! its direction, down to the goal.
//!
//! Cells are the voxels of the inflated grid and "adjacent" the 26 moves of
//! the Moving AI model; the goal's value is 0 (the thesis writes 2, its 0
//! and 1 marking free and occupied cells). The path has the fewest moves,
//! not the least length.

use crate::planner::grid::gridplan::voxel_search;
use crate::search::{breadth_first, GridPath, SearchError};

voxel_search! {
    pub type Wavefront = GridPlanner<WavefrontSearch>;
    "wavefront", "Wavefront", shorten true,
    "a breadth-first wave of values from the goal to the start, then descent to the least neighbour (thesis sec. 3.1.5)";
    fn search(lattice, s, t, nodes) {
        // The wave: breadth first from the goal; a node's g is its value.
        let (reached, expanded) = breadth_first(lattice, t, |i| i == s, nodes);
        if reached.is_none() {
            return Err(SearchError::NoPath);
        }
        // The descent: the first neighbour of least value; one exists one
        // below each cell (the cell that gave it its value).
        let mut voxels = vec![lattice.coords(s)];
        let (mut i, mut cost) = (s, 0.0);
        while i != t {
            let v = lattice.coords(i);
            let (j, step) = lattice
                .successors(v, i)
                .min_by(|a, b| nodes.g(a.0).total_cmp(&nodes.g(b.0)))
                .ok_or(SearchError::NoPath)?;
            cost += step;
            i = j;
            voxels.push(lattice.coords(i));
        }
        Ok(GridPath { voxels, cost: cost * lattice.grid.resolution, expanded })
    }
}
