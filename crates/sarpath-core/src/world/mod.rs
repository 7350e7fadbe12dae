//! The planners' collision world and the true shapes it stands for.
//!
//! * [`CollisionWorld`]: what the planners ask of a map, whatever keeps it.
//! * [`VoxelGrid`] (`grid`): a voxel grid over the flight volume, occupied
//!   where a vehicle centre could touch an obstacle; coarsened and sealed
//!   (`coarse`).
//! * `obstacles`: the scene's true shapes (parry3d); `exact`: the
//!   independent exact checker that judges every flown path against them.
//! * `boxes`: obstacles of many boxes (OctoMap leaves) merged and
//!   rasterised; `edt`: the distance transform of the lattice.
//!
//! Conservative by construction: a voxel is marked when its centre lies
//! within `radius + half_diagonal` of an obstacle, so any point of the voxel
//! within `radius` of an obstacle marks it (triangle inequality), and no voxel
//! further than one half diagonal beyond the inflated obstacle is marked.

pub mod boxes;
mod coarse;
pub mod edt;
pub mod exact;
pub mod grid;
pub mod obstacles;

pub(crate) use grid::bit;
pub use grid::{GridError, VoxelGrid};

use crate::geometry::{Aabb, Vec3};

/// What the planners ask of a map. Implemented by the voxel grid and, later,
/// by other obstacle representations (clusters), so planners stay agnostic.
pub trait CollisionWorld: Sync {
    /// The volume the vehicle centre may occupy.
    fn bounds(&self) -> Aabb;
    fn point_free(&self, p: Vec3) -> bool;
    /// Free only if every point of the segment is free.
    fn segment_free(&self, a: Vec3, b: Vec3) -> bool;
    /// Like `segment_free`, but obstacles count only inside `area` (GPRM's
    /// grid area); the parts of the segment outside it are treated as free.
    fn segment_free_within(&self, a: Vec3, b: Vec3, area: &Aabb) -> bool;
    /// The voxel lattice behind the answers, for planners that search it.
    fn voxels(&self) -> &VoxelGrid;
    /// Whether voxel `v` of `voxels()` counts free only because no scan
    /// has reached it (a map built in flight that takes unknown space as
    /// free): a route through it is a gamble. A world known everywhere, or
    /// one where unknown space blocks, never says so.
    fn unseen(&self, _v: [usize; 3]) -> bool {
        false
    }
    /// Whether `unseen` may say so anywhere: false spares a caller the walk.
    fn has_unseen(&self) -> bool {
        false
    }
    /// How far (m) the blocked voxels reach beyond the obstacles they stand
    /// for, where the world knows: a gap between obstacles is this much
    /// wider on each side than the free voxels between them.
    fn inflation(&self) -> f64 {
        0.0
    }
}

/// When an obstacle blocks a voxel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Clearance {
    /// The voxel's centre lies within `radius + half_diagonal` of it: any
    /// point of the voxel within `radius` marks it (triangle inequality),
    /// and so may points up to a whole diagonal further.
    #[default]
    Centre,
    /// Some point of the voxel lies within `radius` of it (the distance
    /// between the voxel's cube and the obstacle): exactly the voxels a
    /// segment's walk must avoid, no more, so passages a vehicle fits
    /// through stay open by up to a voxel more each side.
    Exact,
}

