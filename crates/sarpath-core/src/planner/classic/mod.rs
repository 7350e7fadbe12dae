//! The classic planners the thesis surveys: potential field, Voronoi roadmap, trapezoidal decomposition.

pub mod potential_field;
pub mod trapezoidal;
pub mod voronoi;
