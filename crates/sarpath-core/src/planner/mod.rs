//! Planners share one interface: plan from the current position to the goal
//! on a collision world, return the path and per-phase statistics. A planner
//! owns its random stream, so one flight is reproducible from its seed.

use std::time::Instant;

use crate::geometry::{Aabb, Vec3};
use crate::grid::CollisionWorld;

pub mod gprm;
pub mod pprm;
pub mod prm;

pub use gprm::{Gprm, GprmParams};
pub use pprm::{Pprm, PprmParams, PprmStats};
pub use prm::{Prm, PrmParams};

#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlanStats {
    pub samples_drawn: usize,
    pub samples_kept: usize,
    pub nodes: usize,
    pub edges_tried: usize,
    pub edges_kept: usize,
    pub sampling_s: f64,
    pub roadmap_s: f64,
    pub search_s: f64,
    pub total_s: f64,
}

#[derive(Clone, Debug)]
pub struct Plan {
    /// From the start to the goal; `path[1]` is the thesis' `P(2)`.
    pub path: Vec<Vec3>,
    pub length: f64,
    pub stats: PlanStats,
}

#[derive(Clone, Debug)]
pub struct PlanFailure {
    pub reason: String,
    pub stats: PlanStats,
}

pub type PlanOutcome = Result<Plan, PlanFailure>;

pub trait Planner: Send + Sync {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome;

    /// PPRM's particle bookkeeping of the last iteration.
    fn pprm_stats(&self) -> Option<&PprmStats> {
        None
    }
}

#[derive(Debug, thiserror::Error)]
#[error("{field}: {reason}, got {value}")]
pub struct ParamError {
    pub field: &'static str,
    pub value: String,
    pub reason: &'static str,
}

pub(crate) fn require(ok: bool, field: &'static str, value: impl ToString, reason: &'static str) -> Result<(), ParamError> {
    if ok {
        Ok(())
    } else {
        Err(ParamError { field, value: value.to_string(), reason })
    }
}

/// The thesis' `Environment_area(x_init, x_goal)`: the box spanned by start
/// and goal, grown by `margin` and clipped to the flight volume.
pub fn environment_area(start: Vec3, goal: Vec3, margin: f64, bounds: &Aabb) -> Aabb {
    Aabb::spanned_by(start, goal).grown(margin).intersection(bounds)
}

/// Seconds since `t`, for phase timings.
pub(crate) fn secs(t: Instant) -> f64 {
    t.elapsed().as_secs_f64()
}
