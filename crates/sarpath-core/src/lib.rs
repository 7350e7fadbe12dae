//! sarpath-core: the hot loops of sarpath.
//!
//! The layers follow OMPL's split: a state space (`geometry::Aabb` volumes),
//! validity checkers (`grid::VoxelGrid` for planners, `exact::ExactChecker`
//! as the independent judge of executed paths), roadmaps and graph search,
//! and planners that combine them.

pub mod clustering;
pub mod geometry;
pub mod map;
pub mod motion;
pub mod params;
pub mod path;
pub mod planner;
#[cfg(feature = "python")]
pub mod python;
pub mod roadmap;
pub mod sampling;
pub mod search;
pub mod sensors;
pub mod world;

pub use geometry::{Aabb, Vec3};
