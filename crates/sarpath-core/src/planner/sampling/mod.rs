//! Sampling-based tree planners: RRT and RRT*.

pub mod rrt;
pub mod rrt_star;
