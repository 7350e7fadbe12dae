//! Planners share one interface: plan from the current position to the goal
//! on a collision world, return the path and per-phase statistics. A planner
//! owns its random stream, so one flight is reproducible from its seed.
//!
//! Every native planner is built by name from its parameters in JSON
//! ([`build`]): its parameter struct is declared once, with serde, and the
//! planner is one line of [`REGISTRY`].

use std::time::Instant;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer, Serialize};

use crate::geometry::{Aabb, Vec3};
use crate::grid::CollisionWorld;
use crate::gridsearch::polyline_length;

pub mod astar;
pub mod dijkstra;
#[cfg(test)]
pub(crate) mod testing;
pub mod dstar_lite;
pub mod gprm;
pub mod gprm_route;
pub mod gridplan;
pub mod lazy_theta_star;
pub mod potential_field;
pub mod pprm;
pub mod pprm_carry;
pub mod prm;
pub mod prm_grow;
pub mod prm_star;
pub mod rrt;
pub mod rrt_star;
pub mod theta_star;
pub mod trapezoidal;
pub mod voronoi;
pub mod wavefront;

pub use gprm::{Gprm, GprmParams};
pub use pprm::{Pprm, PprmParams, PprmStats};
pub use prm::{Prm, PrmParams};

#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PlanStats {
    pub samples_drawn: usize,
    pub samples_kept: usize,
    pub nodes: usize,
    pub edges_tried: usize,
    pub edges_kept: usize,
    /// Voxels a grid search took off its open list.
    pub expanded: usize,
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

    /// What this planner did in its last iteration beyond the common
    /// statistics (PPRM's particles), for the iteration log.
    fn details(&self) -> Option<serde_json::Value> {
        None
    }
}

/// A planner the registry builds from its parameters.
pub trait FromParams: Planner + Sized + 'static {
    /// Deserialised with unknown fields refused and missing ones at their
    /// defaults, then validated by `new`.
    type Params: DeserializeOwned;

    fn new(params: Self::Params, seed: u64) -> Result<Self, ParamError>;
}

#[derive(Debug, thiserror::Error)]
#[error("{field}: {reason}, got {value}")]
pub struct ParamError {
    pub field: String,
    pub value: String,
    pub reason: String,
}

pub(crate) fn require(ok: bool, field: &str, value: impl ToString, reason: &str) -> Result<(), ParamError> {
    if ok {
        Ok(())
    } else {
        Err(ParamError { field: field.into(), value: value.to_string(), reason: reason.into() })
    }
}

type Builder = fn(&str, u64) -> Result<Box<dyn Planner>, ParamError>;

fn build_as<P: FromParams>(params: &str, seed: u64) -> Result<Box<dyn Planner>, ParamError> {
    let parsed: P::Params = serde_json::from_str(params).map_err(|e| ParamError {
        field: "parameters".into(),
        value: params.into(),
        reason: e.to_string(),
    })?;
    Ok(Box::new(P::new(parsed, seed)?))
}

/// Every native planner, by the name scene files and the command line use.
pub const REGISTRY: &[(&str, Builder)] = &[
    ("prm", build_as::<Prm>),
    ("gprm", build_as::<Gprm>),
    ("pprm", build_as::<Pprm>),
    ("prm_grow", build_as::<prm_grow::PrmGrow>),
    ("gprm_route", build_as::<gprm_route::GprmRoute>),
    ("prm_star", build_as::<prm_star::PrmStar>),
    ("pprm_carry", build_as::<pprm_carry::PprmCarry>),
    ("dijkstra", build_as::<dijkstra::Dijkstra>),
    ("astar", build_as::<astar::Astar>),
    ("theta_star", build_as::<theta_star::ThetaStar>),
    ("lazy_theta_star", build_as::<lazy_theta_star::LazyThetaStar>),
    ("dstar_lite", build_as::<dstar_lite::DstarLite>),
    ("wavefront", build_as::<wavefront::Wavefront>),
    ("potential_field", build_as::<potential_field::PotentialField>),
    ("voronoi", build_as::<voronoi::Voronoi>),
    ("rrt", build_as::<rrt::Rrt>),
    ("rrt_star", build_as::<rrt_star::RrtStar>),
    ("trapezoidal", build_as::<trapezoidal::Trapezoidal>),
];

/// The planner `name` with parameters `params` (a JSON object) and `seed`.
pub fn build(name: &str, params: &str, seed: u64) -> Result<Box<dyn Planner>, ParamError> {
    let Some((_, make)) = REGISTRY.iter().find(|(n, _)| *n == name) else {
        let known: Vec<&str> = REGISTRY.iter().map(|(n, _)| *n).collect();
        return Err(ParamError { field: "planner".into(), value: name.into(), reason: format!("unknown; known: {}", known.join(", ")) });
    };
    make(params, seed)
}

/// `null` in the parameters means no limit: infinity.
pub(crate) fn null_is_infinite<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

/// The thesis' `Environment_area(x_init, x_goal)`: the box spanned by start
/// and goal, grown by `margin` and clipped to the flight volume.
pub fn environment_area(start: Vec3, goal: Vec3, margin: f64, bounds: &Aabb) -> Aabb {
    Aabb::spanned_by(start, goal).grown(margin).intersection(bounds)
}

/// The plan with its path shortcut on `world` when `shortcut` (greedy
/// string pulling: never longer, every leg still free), and pulled taut
/// after that when `tighten` (`gridsearch::tighten`).
pub(crate) fn shortened(outcome: PlanOutcome, world: &dyn CollisionWorld, shortcut: bool, tighten: bool) -> PlanOutcome {
    outcome.map(|mut plan| {
        if shortcut || tighten {
            plan.path = if tighten {
                crate::gridsearch::tighten(world, &plan.path)
            } else {
                crate::gridsearch::shorten(world, &plan.path)
            };
            plan.length = crate::gridsearch::polyline_length(&plan.path);
        }
        plan
    })
}

/// The plan of `path`, or a failure when one of its legs is blocked: every
/// planner passes its path through here, so none returns a path its own
/// world calls blocked, whatever its search assumed along the way.
pub(crate) fn checked(world: &dyn CollisionWorld, path: Vec<Vec3>, mut stats: PlanStats, started: Instant) -> PlanOutcome {
    stats.total_s = secs(started);
    if let Some(k) = path.windows(2).position(|w| !world.segment_free(w[0], w[1])) {
        let reason = format!("leg {k} of the path ({:?} -> {:?}) is blocked", path[k].to_array(), path[k + 1].to_array());
        return Err(PlanFailure { reason, stats });
    }
    Ok(Plan { length: polyline_length(&path), path, stats })
}

/// Seconds since `t`, for phase timings.
pub(crate) fn secs(t: Instant) -> f64 {
    t.elapsed().as_secs_f64()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::grid::VoxelGrid;
    use crate::obstacles::ObstacleSet;

    /// A 20 x 20 x 4 m volume cut at x = 10 by a wall with one 1.6 m gap (y
    /// 16.2-17.8, free for a 0.5 m vehicle centre over 0.6 m), and a closed
    /// box around (9.5, 9.5, 2): start and goal on either side of the wall.
    pub(crate) fn narrow_passage() -> (VoxelGrid, Vec3, Vec3) {
        const I: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut set = ObstacleSet::new();
        set.add_box(Vec3::new(10.0, 8.1, 2.0), Vec3::new(0.2, 8.1, 2.0), I).unwrap();
        set.add_box(Vec3::new(10.0, 18.9, 2.0), Vec3::new(0.2, 1.1, 2.0), I).unwrap();
        for (c, h) in [((9.5, 9.5, 0.6), (1.5, 1.5, 0.2)), ((9.5, 9.5, 3.4), (1.5, 1.5, 0.2)),
                       ((8.2, 9.5, 2.0), (0.2, 1.5, 1.6)), ((10.8, 9.5, 2.0), (0.2, 1.5, 1.6)),
                       ((9.5, 8.2, 2.0), (1.5, 0.2, 1.6)), ((9.5, 10.8, 2.0), (1.5, 0.2, 1.6))] {
            set.add_box(Vec3::new(c.0, c.1, c.2), Vec3::new(h.0, h.1, h.2), I).unwrap();
        }
        let world = VoxelGrid::from_obstacles(&set, Aabb::new(Vec3::ZERO, Vec3::new(20.0, 20.0, 4.0)), 0.1, 0.5).unwrap();
        (world, Vec3::new(3.0, 3.0, 2.0), Vec3::new(17.0, 3.0, 2.0))
    }

    #[test]
    fn built_by_name_with_defaults_and_nulls() {
        assert!(build("prm", "{}", 0).is_ok());
        assert!(build("gprm", r#"{"grid_cells": [6, 8], "radius": null}"#, 0).is_ok());
        let e = build("prm", r#"{"n_sample": 5}"#, 0).err().unwrap().to_string();
        assert!(e.contains("unknown field `n_sample`"), "{e}");
        let e = build("prm", r#"{"k_neighbours": 0}"#, 0).err().unwrap().to_string();
        assert_eq!(e, "k_neighbours: must be at least 1, got 0");
        let e = build("nope", "{}", 0).err().unwrap().to_string();
        assert!(e.starts_with("planner: unknown; known: prm, gprm, pprm"), "{e}");
    }
}
