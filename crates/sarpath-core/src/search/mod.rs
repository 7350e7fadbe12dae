//! Graph search on the voxel grid: the reference paths of a scene.
//!
//! * [`astar`]: 26-connected A* over voxels, step costs 1 / sqrt 2 / sqrt 3
//!   (times the resolution), no corner cutting: a move needs every voxel of
//!   its bounding box free (the target plus the "mixed" voxels), exactly the
//!   movement model of the Moving AI 3D benchmark (HOG2
//!   `VoxelGrid::CanMove`). Occupied voxels and everything outside the grid
//!   are blocked. The heuristic is the 3-D octile distance, which is the
//!   exact cost in free space, so it is admissible and consistent.
//! * [`connected`]: whether two voxels are joined by moves of the same model
//!   (flood fill with a bitset, no costs, no heap); [`component`]: every
//!   voxel joined to one.
//! * [`plan`]: start and goal points to a path shortened by
//!   [`crate::path::shorten`].
//!
//! The parts (`lattice`: the free voxels as a graph read straight from the
//! grid's bitset, and `SearchNodes`, per-voxel search state kept between
//! searches, reset by stamps; `open`: the open list; `searches`: the
//! searches) are what the native grid planners (`planner::{dijkstra, astar,
//! theta_star, ...}`) build on: `best_first` (the A* / Dijkstra loop) is
//! crate-internal; [`astar`] is that loop with a fresh state.
//!
//! Why a hand-written A* rather than the `pathfinding` crate's `astar`:
//! the crate keeps parents and costs in an `IndexMap` keyed by node, which
//! on grids of 10^7 voxels is no faster (measured once on a 10.8 M voxel
//! grid: 0.59 s vs 0.43 s at 2.8e5 expansions, 8.2 s vs 8.8 s at 3.4e6 expansions
//! with `SARPATH_BENCH_WALL=1`; both are bound by the binary heap), while
//! ours needs no hashing, gives the expansion count, and shares the
//! neighbourhood-mask move test with the flood fill. The crate's `dijkstra`
//! serves the tests as an independent oracle. The flood fill (bitset of
//! visited voxels, explicit stack) covers a 8.4 M voxel component in 0.5 s.

mod lattice;
mod open;
mod searches;
#[cfg(test)]
mod tests;

use std::time::Instant;

use crate::geometry::Vec3;
use crate::world::VoxelGrid;
use crate::path::{polyline_length, shorten};

pub(crate) use lattice::{best_first, breadth_first};
pub use lattice::{Lattice, SearchNodes};
pub(crate) use open::OpenList;
pub(crate) use searches::distances;
pub use searches::{astar, astar_weighted, component, component_size, connected, least_score, straight};

const SQRT2: f64 = std::f64::consts::SQRT_2;
const SQRT3: f64 = 1.732_050_807_568_877_2;

/// 3-D octile distance in voxels: the cost of the cheapest free-space path.
pub fn octile(a: [usize; 3], b: [usize; 3]) -> f64 {
    let d = [0, 1, 2].map(|i| a[i].abs_diff(b[i]) as f64);
    let lo = d[0].min(d[1]).min(d[2]);
    let hi = d[0].max(d[1]).max(d[2]);
    let mid = d[0] + d[1] + d[2] - lo - hi;
    (SQRT3 - SQRT2) * lo + (SQRT2 - 1.0) * mid + hi
}

/// Straight-line distance between voxel centres, in voxels.
pub fn euclidean(a: [usize; 3], b: [usize; 3]) -> f64 {
    let d = [0, 1, 2].map(|i| a[i].abs_diff(b[i]) as f64);
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

#[derive(Clone, Debug, PartialEq)]
pub struct GridPath {
    /// Voxels from start to goal, both included.
    pub voxels: Vec<[usize; 3]>,
    /// Path cost in metres (voxel cost times the resolution).
    pub cost: f64,
    /// Nodes taken off the open list.
    pub expanded: usize,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SearchError {
    #[error("{what} voxel {voxel:?} is outside the grid of {dims:?} voxels")]
    OutsideGrid { what: &'static str, voxel: [i64; 3], dims: [usize; 3] },
    #[error("the centre of the {what} voxel {voxel:?} lies outside the flight volume")]
    CentreOutside { what: &'static str, voxel: [usize; 3] },
    #[error("{what} {point:?} lies in an occupied voxel {voxel:?}")]
    Occupied { what: &'static str, point: [f64; 3], voxel: [usize; 3] },
    #[error("no path: the goal voxel cannot be reached from the start voxel")]
    NoPath,
    #[error("the grid has {0} voxels; the search indexes them with u32 (at most 4294967295)")]
    TooLarge(usize),
}

/// An open-list entry. `h` breaks ties in full precision, so that the

#[derive(Clone, Debug)]
pub struct GridPlan {
    /// Shortened path from the start point to the goal point.
    pub path: Vec<Vec3>,
    pub length: f64,
    /// The A* path: start point, the voxel centres, goal point.
    pub astar_path: Vec<Vec3>,
    pub astar_length: f64,
    /// A* cost between the start and goal voxels (metres).
    pub astar_cost: f64,
    pub expanded: usize,
    pub search_s: f64,
    pub shorten_s: f64,
}

/// The voxel holding point `p`, checked to be in the grid.
pub fn voxel_at(grid: &VoxelGrid, p: Vec3, what: &'static str) -> Result<[usize; 3], SearchError> {
    let q = (p - grid.origin) / grid.resolution;
    let v = [q.x.floor() as i64, q.y.floor() as i64, q.z.floor() as i64];
    if (0..3).any(|a| v[a] < 0 || v[a] >= grid.dims[a] as i64) || !grid.bounds.contains(p) {
        return Err(SearchError::OutsideGrid { what, voxel: v, dims: grid.dims });
    }
    let u = [v[0] as usize, v[1] as usize, v[2] as usize];
    if grid.occupied(u) {
        return Err(SearchError::Occupied { what, point: p.to_array(), voxel: u });
    }
    Ok(u)
}

/// Shortest grid path from point `start` to point `goal`, then shortened.
/// The start and goal points are joined to the centres of their voxels
/// (a segment inside one free voxel is free).
pub fn plan(grid: &VoxelGrid, start: Vec3, goal: Vec3) -> Result<GridPlan, SearchError> {
    let t0 = Instant::now();
    let sv = voxel_at(grid, start, "start")?;
    let gv = voxel_at(grid, goal, "goal")?;
    let found = astar(grid, sv, gv)?;
    let search_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mut astar_path = Vec::with_capacity(found.voxels.len() + 2);
    astar_path.push(start);
    astar_path.extend(found.voxels.iter().map(|&v| grid.center(v)));
    astar_path.push(goal);
    astar_path.dedup();
    let path = shorten(grid, &astar_path);
    Ok(GridPlan {
        length: polyline_length(&path),
        astar_length: polyline_length(&astar_path),
        astar_cost: found.cost,
        astar_path,
        path,
        expanded: found.expanded,
        search_s,
        shorten_s: t1.elapsed().as_secs_f64(),
    })
}

