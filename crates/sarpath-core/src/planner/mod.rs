//! Planners share one interface: plan from the current position to the goal
//! on a collision world, return the path and per-phase statistics. A planner
//! owns its random stream, so one flight is reproducible from its seed.
//!
//! Every native planner is built by name from its parameters in JSON
//! ([`build`]): its parameters are declared once ([`params::parameters!`]),
//! with their defaults, ranges and descriptions, and the planner is one line
//! of [`REGISTRY`]. Python builds its parameter classes from the same
//! declarations ([`Entry::schema`]).

use std::time::Instant;

use serde::{Deserialize, Deserializer, Serialize};

use crate::geometry::{Aabb, Vec3};
use crate::world::CollisionWorld;
use crate::path::polyline_length;
use crate::roadmap::Roadmap;

#[cfg(test)]
pub(crate) mod testing;
/// `docs/planners.md`, whose worked example of a new planner `cargo test
/// --doc` compiles and runs.
#[cfg(doctest)]
#[doc = include_str!("../../../../docs/planners.md")]
pub struct NewPlannerExample;
pub mod classic;
pub mod grid;
pub mod params;
pub mod sampling;
pub mod thesis;
pub mod variants;

pub use thesis::gprm::{Gprm, GprmParams};
pub use thesis::pprm::{Pprm, PprmParams, PprmStats};
pub use params::{Parameters, Reach, Shortening};
pub use crate::params::ParamError;
pub(crate) use crate::params::require;
pub use thesis::prm::{Prm, PrmParams};

/// Work of one planning iteration. Roadmap planners count samples and
/// edges; grid searches count the voxels they expanded. Python reads it as
/// `sarpath._core.PlanStats` (its methods are in `python.rs`).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
#[cfg_attr(feature = "python", pyo3::pyclass(frozen, get_all, eq, from_py_object, module = "sarpath._core"))]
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

    /// From now on keep (`on`) or not each iteration's roadmap, for
    /// `take_roadmap`; a planner without a roadmap ignores it.
    fn keep_roadmap(&mut self, _on: bool) {}

    /// The last iteration's roadmap, once, when kept and the planner made one.
    fn take_roadmap(&mut self) -> Option<Roadmap> {
        None
    }
}

/// A planner's last roadmap, kept only when asked: a flight's recorder
/// wants it, a flight without one pays nothing.
#[derive(Clone, Debug, Default)]
pub struct KeptRoadmap {
    on: bool,
    last: Option<Roadmap>,
}

impl KeptRoadmap {
    pub fn set(&mut self, on: bool) {
        self.on = on;
        self.last = None;
    }

    /// This iteration's roadmap (the one before is dropped, kept or not).
    pub fn keep(&mut self, roadmap: Roadmap) {
        self.last = self.on.then_some(roadmap);
    }

    /// A new iteration with no roadmap (yet): the last one is stale.
    pub fn clear(&mut self) {
        self.last = None;
    }

    pub fn take(&mut self) -> Option<Roadmap> {
        self.last.take()
    }
}

/// The two `Planner` methods of a planner that keeps its roadmap in a
/// `KeptRoadmap` field named `kept`.
macro_rules! keeps_roadmap {
    () => {
        fn keep_roadmap(&mut self, on: bool) {
            self.kept.set(on);
        }

        fn take_roadmap(&mut self) -> Option<crate::roadmap::Roadmap> {
            self.kept.take()
        }
    };
}
pub(crate) use keeps_roadmap;

/// The `Planner::details` of a planner whose last iteration's own
/// statistics are its field `last`.
macro_rules! reports_last {
    () => {
        fn details(&self) -> Option<serde_json::Value> {
            serde_json::to_value(&self.last).ok()
        }
    };
}
pub(crate) use reports_last;

/// Declares a planner: its struct, whose first field is its parameters and
/// whose others start at their `Default` unless given a value (which may
/// use the seed, named between the bars), and its [`FromParams`] lines
/// (name, title, kind, summary, summary rows), so that each is written once:
///
/// ```ignore
/// planner! {
///     pub struct Prm |seed| {
///         pub params: PrmParams,
///         rng: PlannerRng = seeded(seed),
///         kept: KeptRoadmap,
///     }
///     "prm", "PRM", Thesis,
///     "uniform samples in the start-goal area, ... (thesis alg. 4)",
///     &[("Samples", "n_samples"), ("Neighbours", "k_neighbours")]
/// }
/// ```
#[macro_export]
macro_rules! planner {
    (@start) => { Default::default() };
    (@start $start:expr) => { $start };
    (
        $(#[$meta:meta])*
        pub struct $name:ident |$seed:ident| {
            $pvis:vis params: $params:ty,
            $( $(#[$fmeta:meta])* $fvis:vis $field:ident : $ty:ty $(= $start:expr)? ),* $(,)?
        }
        $nm:literal, $title:literal, $kind:ident,
        $summary:literal,
        $table:expr $(,)?
    ) => {
        $(#[$meta])*
        pub struct $name {
            $pvis params: $params,
            $( $(#[$fmeta])* $fvis $field: $ty, )*
        }

        impl $crate::planner::FromParams for $name {
            type Params = $params;
            const NAME: &'static str = $nm;
            const TITLE: &'static str = $title;
            const KIND: $crate::planner::Kind = $crate::planner::Kind::$kind;
            const SUMMARY: &'static str = $summary;
            const TABLE: &'static [(&'static str, &'static str)] = $table;

            fn with(params: $params, $seed: u64) -> Self {
                Self { params, $( $field: $crate::planner!(@start $($start)?), )* }
            }
        }
    };
}

/// What a planner is, for `sarpath planners` and the reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// As the thesis defines it.
    Thesis,
    /// A method the thesis names as the state of the art.
    Baseline,
    /// The thesis' idea with one weakness addressed.
    Variant,
}

/// A planner the registry builds from its parameters.
pub trait FromParams: Planner + Sized + 'static {
    type Params: Parameters;
    /// The name scene files and the command line use.
    const NAME: &'static str;
    /// Its title in tables, thesis-style.
    const TITLE: &'static str;
    const KIND: Kind;
    /// One line: the idea, and where it comes from.
    const SUMMARY: &'static str;
    /// (row label, parameter) of the run summary, in the thesis' order.
    const TABLE: &'static [(&'static str, &'static str)] = &[];

    /// The planner of parameters already checked.
    fn with(params: Self::Params, seed: u64) -> Self;

    /// The planner of `params` once they are checked.
    fn new(params: Self::Params, seed: u64) -> Result<Self, ParamError> {
        Ok(Self::with(params.validated()?, seed))
    }
}

/// One native planner as the registry knows it.
pub struct Entry {
    pub name: &'static str,
    pub title: &'static str,
    pub kind: Kind,
    pub summary: &'static str,
    pub table: &'static [(&'static str, &'static str)],
    /// The planner from its parameters (a JSON object) and seed.
    pub build: fn(&str, u64) -> Result<Box<dyn Planner>, ParamError>,
    /// Its parameters, each with its default ([`Parameters::schema`]).
    pub schema: fn() -> serde_json::Value,
    /// Whether its parameters (a JSON object) are all in range and fit
    /// together.
    pub check: fn(&str) -> Result<(), ParamError>,
    /// Whether its parameters fit a flight volume of this extent (m) for a
    /// vehicle of this radius (m).
    pub fit: fn(&str, [f64; 3], f64) -> Result<(), ParamError>,
}

/// The registry's line of planner `P`.
pub const fn entry<P: FromParams>() -> Entry {
    Entry {
        name: P::NAME,
        title: P::TITLE,
        kind: P::KIND,
        summary: P::SUMMARY,
        table: P::TABLE,
        build: build_as::<P>,
        schema: P::Params::schema,
        check: check_as::<P>,
        fit: fit_as::<P>,
    }
}

fn build_as<P: FromParams>(json: &str, seed: u64) -> Result<Box<dyn Planner>, ParamError> {
    Ok(Box::new(P::with(P::Params::parse(json)?, seed)))
}

fn check_as<P: FromParams>(json: &str) -> Result<(), ParamError> {
    P::Params::parse(json).map(drop)
}

fn fit_as<P: FromParams>(json: &str, extent: [f64; 3], radius: f64) -> Result<(), ParamError> {
    P::Params::parse(json)?.fit(extent, radius)
}

/// Every native planner: the thesis' first, then the baselines and the
/// variants, each in the order `sarpath planners` lists them.
pub const REGISTRY: &[Entry] = &[
    entry::<Prm>(),
    entry::<Gprm>(),
    entry::<Pprm>(),
    entry::<grid::dijkstra::Dijkstra>(),
    entry::<grid::astar::Astar>(),
    entry::<grid::theta_star::ThetaStar>(),
    entry::<grid::lazy_theta_star::LazyThetaStar>(),
    entry::<grid::dstar_lite::DstarLite>(),
    entry::<grid::wavefront::Wavefront>(),
    entry::<sampling::rrt::Rrt>(),
    entry::<sampling::rrt_star::RrtStar>(),
    entry::<classic::potential_field::PotentialField>(),
    entry::<classic::voronoi::Voronoi>(),
    entry::<classic::trapezoidal::Trapezoidal>(),
    entry::<variants::prm_grow::PrmGrow>(),
    entry::<variants::prm_star::PrmStar>(),
    entry::<variants::gprm_route::GprmRoute>(),
    entry::<variants::pprm_carry::PprmCarry>(),
];

impl Entry {
    /// What Python builds the planner's parameter class from: its name,
    /// title, kind, summary, summary rows and parameters.
    pub fn describe(&self) -> serde_json::Value {
        serde_json::json!({
            "name": self.name,
            "title": self.title,
            "kind": self.kind,
            "summary": self.summary,
            "table": self.table,
            "params": (self.schema)(),
        })
    }
}

/// The registry's line of planner `name`, or an error listing the known ones.
pub fn entry_of(name: &str) -> Result<&'static Entry, ParamError> {
    REGISTRY.iter().find(|e| e.name == name).ok_or_else(|| {
        let known: Vec<&str> = REGISTRY.iter().map(|e| e.name).collect();
        ParamError::new("planner", name, format!("unknown; known: {}", known.join(", ")))
    })
}

/// The planner `name` with parameters `params` (a JSON object) and `seed`.
pub fn build(name: &str, params: &str, seed: u64) -> Result<Box<dyn Planner>, ParamError> {
    (entry_of(name)?.build)(params, seed)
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
/// after that when `tighten` (`path::tighten`).
pub(crate) fn shortened(outcome: PlanOutcome, world: &dyn CollisionWorld, how: &Shortening) -> PlanOutcome {
    let (shortcut, tighten) = (how.shortcut, how.tighten);
    outcome.map(|mut plan| {
        if shortcut || tighten {
            plan.path = if tighten {
                crate::path::tighten(world, &plan.path)
            } else {
                crate::path::shorten(world, &plan.path)
            };
            plan.length = crate::path::polyline_length(&plan.path);
        }
        plan
    })
}

/// The plan of `path`, or a failure when one of its legs is blocked: every
/// planner passes its path through here, so none returns a path its own
/// world calls blocked, whatever its search assumed along the way.
pub fn checked(world: &dyn CollisionWorld, path: Vec<Vec3>, mut stats: PlanStats, started: Instant) -> PlanOutcome {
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
    use crate::world::VoxelGrid;

    /// A 20 x 20 x 4 m volume cut at x = 10 by a wall with one 1.6 m gap (y
    /// 16.2-17.8, free for a 0.5 m vehicle centre over 0.6 m), and a closed
    /// box around (9.5, 9.5, 2): start and goal on either side of the wall.
    pub(crate) fn narrow_passage() -> (VoxelGrid, Vec3, Vec3) {
        let mut boxes = vec![
            (Vec3::new(10.0, 8.1, 2.0), Vec3::new(0.2, 8.1, 2.0)),
            (Vec3::new(10.0, 18.9, 2.0), Vec3::new(0.2, 1.1, 2.0)),
        ];
        for (c, h) in [((9.5, 9.5, 0.6), (1.5, 1.5, 0.2)), ((9.5, 9.5, 3.4), (1.5, 1.5, 0.2)),
                       ((8.2, 9.5, 2.0), (0.2, 1.5, 1.6)), ((10.8, 9.5, 2.0), (0.2, 1.5, 1.6)),
                       ((9.5, 8.2, 2.0), (1.5, 0.2, 1.6)), ((9.5, 10.8, 2.0), (1.5, 0.2, 1.6))] {
            boxes.push((Vec3::new(c.0, c.1, c.2), Vec3::new(h.0, h.1, h.2)));
        }
        let world = crate::planner::testing::obstacle_world(&boxes, Vec3::new(20.0, 20.0, 4.0), 0.5);
        (world, Vec3::new(3.0, 3.0, 2.0), Vec3::new(17.0, 3.0, 2.0))
    }

    #[test]
    fn built_by_name_with_defaults_and_nulls() {
        assert!(build("prm", "{}", 0).is_ok());
        assert!(build("gprm", r#"{"grid_cells": [6, 8], "radius": null}"#, 0).is_ok());
        let e = build("prm", r#"{"n_sample": 5}"#, 0).err().unwrap().to_string();
        assert!(e.starts_with("n_sample: unknown parameter; known: n_samples, k_neighbours, radius, area_margin"), "{e}");
        let e = build("prm", r#"{"k_neighbours": 0}"#, 0).err().unwrap().to_string();
        assert_eq!(e, "k_neighbours: must be a whole number in 1..=1000, got 0");
        let e = build("nope", "{}", 0).err().unwrap().to_string();
        assert!(e.starts_with("planner: unknown; known: prm, gprm, pprm"), "{e}");
    }
}
