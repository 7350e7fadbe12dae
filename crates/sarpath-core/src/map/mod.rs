//! A native occupancy map with OctoMap's semantics, and the planners'
//! inflated grid kept in step with it.
//!
//! `OccupancyMap` applies scans exactly as OctoMap's `insertPointCloud`
//! (`computeUpdate`, `computeRayKeys`, `updateNodeLogOdds`: the same key
//! arithmetic in the same float widths), so its cells equal the leaves of
//! an OctoMap tree fed the same scans; it stores them in hashed bricks
//! instead of a pointer tree. `PlanningMap` adds the inflated `VoxelGrid`
//! over the flight volume, updated in the same pass. `file` reads and
//! writes OctoMap's `.bt` files.

mod bricks;
pub mod file;
pub mod key;
mod occupancy;
pub mod options;
mod planning;
mod returns;
mod stencil;

pub use file::{read_tree, write_bt, MapFileError};
pub use key::{Key, TREE_DEPTH, TREE_MAX_VAL};
pub use occupancy::{CellChange, Leaf, LogOdds, OccupancyMap, ScanUpdate};
pub use options::{Backend, Mapping, Unknown};
pub use planning::{PlanningMap, ToGoal};
pub use returns::ReturnBound;

use crate::world::GridError;

#[derive(Debug, thiserror::Error)]
pub enum MapError {
    #[error("map resolution must be positive and finite, got {0}")]
    BadResolution(f64),
    #[error("vehicle radius must be finite and >= 0, got {0}")]
    BadRadius(f64),
    #[error(transparent)]
    Grid(#[from] GridError),
    #[error(
        "flight volume {min:?} - {max:?} at {resolution} m leaves OctoMap's key range (+-32768 cells about the origin)"
    )]
    OutsideTree { min: [f64; 3], max: [f64; 3], resolution: f64 },
    #[error(
        "radius {radius} m at {resolution} m reaches {cells} cells per voxel (at most 65535): use a coarser resolution"
    )]
    StencilTooLarge { radius: f64, resolution: f64, cells: u64 },
    #[error("a return's noise bound must be finite and >= 0, got {0} m along the beam, {1} m plus {2} m per metre of range any way")]
    BadReturnBound(f64, f64, f64),
}
