//! What the planners on the voxel lattice share: start and goal points to
//! their voxels (with the reason when a point cannot be planned from), and a
//! voxel path back to a flyable path of points, start point first and goal
//! point last, each joined to the centre of its own voxel as
//! `search::plan` does (a segment inside one free voxel is free).

use std::marker::PhantomData;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::planner::params::{flag, Param, Parameters};
use crate::planner::{checked, secs, FromParams, Kind, PlanFailure, PlanOutcome, PlanStats, Planner};
use crate::geometry::{Aabb, Vec3};
use crate::world::CollisionWorld;
use crate::search::{voxel_at, GridPath, Lattice, SearchError, SearchNodes};
use crate::path::shorten;

/// The lattice of `world` and the linear indices of the start and goal
/// voxels, or the failure that says why there is no search to run.
pub(crate) fn endpoints<'w>(
    world: &'w dyn CollisionWorld,
    start: Vec3,
    goal: Vec3,
) -> Result<(Lattice<'w>, usize, usize), SearchError> {
    let grid = world.voxels();
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(voxel_at(grid, start, "start")?, "start")?;
    let t = lattice.check(voxel_at(grid, goal, "goal")?, "goal")?;
    Ok((lattice, s, t))
}

/// `endpoints`, or the failure of a plan that did nothing else since
/// `started`.
pub(crate) fn endpoints_or_failure<'w>(
    world: &'w dyn CollisionWorld,
    start: Vec3,
    goal: Vec3,
    started: Instant,
) -> Result<(Lattice<'w>, usize, usize), PlanFailure> {
    endpoints(world, start, goal).map_err(|e| failure(e, PlanStats::default(), started))
}

pub(crate) fn failure(e: impl ToString, mut stats: PlanStats, started: Instant) -> PlanFailure {
    stats.total_s = secs(started);
    PlanFailure { reason: e.to_string(), stats }
}

/// The start point, the centres of `voxels`, the goal point; string-pulled
/// by `path::shorten` when `pull` (then `P(2)` is the first corner
/// rather than the next voxel); checked leg by leg.
pub(crate) fn voxel_plan(
    world: &dyn CollisionWorld,
    start: Vec3,
    goal: Vec3,
    voxels: &[[usize; 3]],
    pull: bool,
    stats: PlanStats,
    started: Instant,
) -> PlanOutcome {
    let grid = world.voxels();
    let mut path = Vec::with_capacity(voxels.len() + 2);
    path.push(start);
    path.extend(voxels.iter().map(|&v| grid.center(v)));
    path.push(goal);
    // A start or goal at its voxel's centre would make a zero-length leg.
    path.dedup();
    if path.len() == 1 {
        path.push(goal);
    }
    let path = if pull { shorten(world, &path) } else { path };
    checked(world, path, stats, started)
}

/// One search from scratch per plan on the lattice, the algorithm of a grid
/// planner: Dijkstra, A*, Theta*, Lazy Theta*, wavefront.
pub trait VoxelSearch: Clone + std::fmt::Debug + PartialEq + Send + Sync + 'static {
    /// The planner's name, title and summary, as [`FromParams`] has them.
    const NAME: &'static str;
    const TITLE: &'static str;
    const SUMMARY: &'static str;
    /// Whether the path is string-pulled unless the parameters say otherwise.
    const SHORTEN: bool;
    /// What string-pulling does to this search's path.
    const SHORTEN_ABOUT: &'static str = VOXEL_PATH_SHORTEN;

    /// The voxels from `s` to `t` (linear indices of `lattice`) and the
    /// path's cost between their centres.
    fn search(lattice: &Lattice, s: usize, t: usize, nodes: &mut SearchNodes) -> Result<GridPath, SearchError>;
}

/// Declares a grid planner: its type, the unit type of its search with the
/// [`VoxelSearch`] lines (name, title, whether it shortens by default and,
/// in brackets, what shortening does to its path when not
/// [`VOXEL_PATH_SHORTEN`], summary), and the search's body over `(lattice,
/// s, t, nodes)`:
///
/// ```ignore
/// voxel_search! {
///     pub type Astar = GridPlanner<AstarSearch>;
///     "astar", "A*", shorten true,
///     "A* on the voxel lattice with the octile heuristic (Hart et al. 1968)";
///     fn search(lattice, s, t, nodes) { best_first(lattice, s, t, h, |_| 1.0, nodes) }
/// }
/// ```
macro_rules! voxel_search {
    (
        pub type $planner:ident = GridPlanner<$search:ident>;
        $nm:literal, $title:literal, shorten $shorten:literal $(($about:expr))?,
        $summary:literal;
        fn search($lattice:ident, $s:ident, $t:ident, $nodes:ident) $body:block
    ) => {
        #[derive(Clone, Debug, PartialEq)]
        pub struct $search;

        impl $crate::planner::grid::gridplan::VoxelSearch for $search {
            const NAME: &'static str = $nm;
            const TITLE: &'static str = $title;
            const SUMMARY: &'static str = $summary;
            const SHORTEN: bool = $shorten;
            $( const SHORTEN_ABOUT: &'static str = $about; )?

            fn search(
                $lattice: &$crate::search::Lattice,
                $s: usize,
                $t: usize,
                $nodes: &mut $crate::search::SearchNodes,
            ) -> Result<$crate::search::GridPath, $crate::search::SearchError> $body
        }

        pub type $planner = $crate::planner::grid::gridplan::GridPlanner<$search>;
    };
}
pub(crate) use voxel_search;

/// `shorten` of a search that steps from voxel to voxel.
pub const VOXEL_PATH_SHORTEN: &str =
    "string-pull the voxel path before it is returned, so that P(2) is the first corner rather than the next voxel";
/// `shorten` of an any-angle search.
pub const ANY_ANGLE_SHORTEN: &str = "string-pull the any-angle path before it is returned";

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(default, bound = "K: VoxelSearch")]
pub struct GridParams<K> {
    /// String-pull the voxel path before it is returned (`path::shorten`).
    pub shorten: bool,
    #[serde(skip)]
    kind: PhantomData<K>,
}

impl<K: VoxelSearch> Default for GridParams<K> {
    fn default() -> Self {
        Self { shorten: K::SHORTEN, kind: PhantomData }
    }
}

impl<K: VoxelSearch> Parameters for GridParams<K> {
    fn declared() -> Vec<Param> {
        vec![Param { name: "shorten", ..flag().about(K::SHORTEN_ABOUT) }]
    }
}

/// A grid planner: the search of `K`, the per-voxel arrays it reuses from
/// one plan to the next, and the cost of its last path.
pub struct GridPlanner<K> {
    pub params: GridParams<K>,
    nodes: SearchNodes,
    /// Cost (m) of the last search's path between the voxel centres.
    last_cost: Option<f64>,
}

impl<K: VoxelSearch> FromParams for GridPlanner<K> {
    type Params = GridParams<K>;

    const NAME: &'static str = K::NAME;
    const TITLE: &'static str = K::TITLE;
    const KIND: Kind = Kind::Baseline;
    const SUMMARY: &'static str = K::SUMMARY;
    const TABLE: &'static [(&'static str, &'static str)] = &[("Shorten", "shorten")];

    fn with(params: GridParams<K>, _seed: u64) -> Self {
        Self { params, nodes: SearchNodes::new(), last_cost: None }
    }
}

impl<K: VoxelSearch> Planner for GridPlanner<K> {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let started = Instant::now();
        self.last_cost = None;
        let mut stats = PlanStats::default();
        let found = endpoints(world, start, goal).and_then(|(lattice, s, t)| K::search(&lattice, s, t, &mut self.nodes));
        stats.search_s = secs(started);
        match found {
            Ok(p) => {
                stats.expanded = p.expanded;
                self.last_cost = Some(p.cost);
                voxel_plan(world, start, goal, &p.voxels, self.params.shorten, stats, started)
            }
            Err(e) => Err(failure(e, stats, started)),
        }
    }

    fn details(&self) -> Option<serde_json::Value> {
        self.last_cost.map(|c| serde_json::json!({ "grid_cost_m": c }))
    }
}

/// The lattice a kept state was built on: state carries over only to the same.
#[derive(Clone, PartialEq)]
pub(crate) struct Shape {
    dims: [usize; 3],
    origin: Vec3,
    resolution: f64,
    bounds: Aabb,
}

impl Shape {
    pub(crate) fn of(lattice: &Lattice) -> Self {
        let g = lattice.grid;
        Self { dims: g.dims, origin: g.origin, resolution: g.resolution, bounds: g.bounds }
    }
}

/// A value made from a lattice (a distance field), kept until the lattice's
/// shape or occupancy changes: on a known map it is made once per flight.
pub(crate) struct PerMap<T> {
    made_for: Option<(Shape, Vec<u64>)>,
    value: Option<T>,
}

impl<T> Default for PerMap<T> {
    fn default() -> Self {
        Self { made_for: None, value: None }
    }
}

impl<T> PerMap<T> {
    /// The value for `lattice`, and whether it was made now.
    pub(crate) fn get(&mut self, lattice: &Lattice, make: impl FnOnce(&Lattice) -> T) -> (&T, bool) {
        let words = lattice.grid.occupancy_words();
        let shape = Shape::of(lattice);
        let same = matches!(&self.made_for, Some((s, w)) if *s == shape && w[..] == words[..]);
        if !same {
            self.value = None;
            self.made_for = Some((shape, words.to_vec()));
        }
        (self.value.get_or_insert_with(|| make(lattice)), !same)
    }
}
