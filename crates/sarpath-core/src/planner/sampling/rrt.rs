//! RRT (S. M. LaValle, "Rapidly-exploring random trees: a new tool for path
//! planning", TR 98-11, Iowa State University, 1998), with the goal bias of
//! LaValle & Kuffner ("Randomized kinodynamic planning", IJRR 20(5), 2001).
//!
//! The paper's steps, `BUILD_RRT` and `EXTEND`: the tree starts at the
//! vehicle; each sample `x_rand` (the goal with probability `goal_bias`,
//! else uniform over the flight volume, `RANDOM_STATE`) is reached for from
//! its nearest tree node `x_near` (`NEAREST_NEIGHBOR`) by at most
//! `step_size` (`NEW_STATE`); the new node `x_new` joins the tree when the
//! segment from `x_near` is free. The plan is found when a new node sees the
//! goal within one step. A fresh tree each plan: the vehicle has moved.
//!
//! `max_samples` bounds a plan and decides when it stops, so a flight is
//! reproducible from its seed; `budget_ms` is only a guard against a slow
//! world.

use std::time::Instant;

use kiddo::{MutableKdTree, SquaredEuclidean};
use rand::RngExt;

use crate::planner::params::{above, count, flag, real, Param};
use crate::planner::{checked, secs, PlanFailure, PlanOutcome, PlanStats, Planner};
use crate::geometry::{Aabb, Vec3};
use crate::world::CollisionWorld;
use crate::path::shorten;
use crate::sampling::{seeded, PlannerRng};

/// Longest extension (m), the paper's incremental distance.
pub(crate) const STEP_SIZE: Param = above(0.0, 100.0).unit("m").about("longest extension of the tree, in m");
pub(crate) const GOAL_BIAS: Param = real(0.0, 1.0).about("probability of sampling the goal");
/// Only a guard against a slow world: the sample count decides first, so a
/// flight is reproducible from its seed.
pub(crate) const BUDGET_MS: Param =
    above(0.0, 600_000.0).unit("ms").about("wall-time guard per plan, in ms (the sample count decides first)");
pub(crate) const SHORTEN: Param = flag().about("string-pull the tree's path before it is returned");

crate::parameters! {
    pub struct RrtParams {
        step_size: f64 = 1.0 => STEP_SIZE,
        goal_bias: f64 = 0.05 => GOAL_BIAS,
        max_samples: usize = 5000 => count(1, 1_000_000).about("samples drawn per plan at most"),
        budget_ms: f64 = 1000.0 => BUDGET_MS,
        shorten: bool = true => SHORTEN,
    }
}

/// A tree of points rooted at the start, with a k-d tree for its nearest
/// neighbours. Node 0 is the root.
pub(crate) struct Tree {
    pub(crate) points: Vec<Vec3>,
    pub(crate) parent: Vec<u32>,
    index: MutableKdTree<f64, 3>,
}

impl Tree {
    pub(crate) fn new(root: Vec3, capacity: usize) -> Self {
        let mut t = Self { points: Vec::with_capacity(capacity), parent: Vec::with_capacity(capacity), index: MutableKdTree::default() };
        t.add(root, 0);
        t
    }

    pub(crate) fn add(&mut self, p: Vec3, parent: usize) -> usize {
        let id = self.points.len();
        self.points.push(p);
        self.parent.push(parent as u32);
        // Finite points, never one already in (callers skip those): the
        // k-d tree accepts them.
        let _ = self.index.add(&p.to_array(), id as u32);
        id
    }

    pub(crate) fn nearest(&self, p: Vec3) -> usize {
        self.index.query(&p.to_array()).nearest_one::<SquaredEuclidean<f64>>().execute().item as usize
    }

    /// The node nearest `x_rand` and the point a step of at most `step` from
    /// it toward `x_rand`, when that point is new and the segment to it free
    /// (each segment checked counted in `stats`): both RRTs' extension.
    pub(crate) fn extension(&self, x_rand: Vec3, step: f64, world: &dyn CollisionWorld, stats: &mut PlanStats) -> Option<(usize, Vec3)> {
        let x_nearest = self.nearest(x_rand);
        let x_new = steer(self.points[x_nearest], x_rand, step);
        if x_new == self.points[x_nearest] {
            return None; // nothing new
        }
        stats.edges_tried += 1;
        if !world.segment_free(self.points[x_nearest], x_new) {
            return None; // Trapped
        }
        stats.edges_kept += 1;
        Some((x_nearest, x_new))
    }

    /// Nodes within `radius` of `p`, in no order.
    pub(crate) fn near(&self, p: Vec3, radius: f64) -> Vec<usize> {
        let found = self.index.query(&p.to_array()).within::<SquaredEuclidean<f64>>(radius * radius).unsorted().execute();
        found.into_iter().map(|r| r.item as usize).collect()
    }

    /// The points from the root to node `n`.
    pub(crate) fn path_to(&self, mut n: usize) -> Vec<Vec3> {
        let mut path = vec![self.points[n]];
        while n != 0 {
            n = self.parent[n] as usize;
            path.push(self.points[n]);
        }
        path.reverse();
        path
    }
}

/// `RANDOM_STATE` with the goal bias: the goal, or a uniform point of `area`.
pub(crate) fn sample(rng: &mut PlannerRng, area: &Aabb, goal: Vec3, goal_bias: f64) -> Vec3 {
    if goal_bias > 0.0 && rng.random::<f64>() < goal_bias {
        return goal;
    }
    let u = Vec3::new(rng.random::<f64>(), rng.random::<f64>(), rng.random::<f64>());
    area.min + u * area.extent()
}

/// `NEW_STATE`: from `from` towards `to`, at most `step` away.
fn steer(from: Vec3, to: Vec3, step: f64) -> Vec3 {
    let d = to - from;
    let len = d.length();
    if len <= step { to } else { from + d * (step / len) }
}

/// Why there is nothing to grow a tree from, if so.
pub(crate) fn blocked_endpoint(world: &dyn CollisionWorld, start: Vec3, goal: Vec3) -> Option<String> {
    let what = [(start, "start"), (goal, "goal")].into_iter().find(|(p, _)| !world.point_free(*p))?;
    Some(format!("the {} {:?} is not free", what.1, what.0.to_array()))
}

/// The tree's path to the goal through node `n`, string-pulled when asked,
/// checked; the common end of RRT and RRT*.
pub(crate) fn finish(world: &dyn CollisionWorld, tree: &Tree, n: usize, goal: Vec3, pull: bool, stats: PlanStats, started: Instant) -> PlanOutcome {
    let mut path = tree.path_to(n);
    if *path.last().expect("a path has its root") != goal {
        path.push(goal);
    }
    if path.len() == 1 {
        path.push(goal);
    }
    let path = if pull { shorten(world, &path) } else { path };
    checked(world, path, stats, started)
}

crate::planner! {
    pub struct Rrt |seed| {
        pub params: RrtParams,
        rng: PlannerRng = seeded(seed),
    }
    "rrt", "RRT", Baseline,
    "a tree extended by steps towards random samples (goal-biased) from its nearest node \
     until it sees the goal (LaValle 1998)",
    &[("Step (m)", "step_size"), ("Goal bias", "goal_bias"), ("Max samples", "max_samples"), ("Shorten", "shorten")]
}

impl Planner for Rrt {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let started = Instant::now();
        let p = self.params.clone();
        let mut stats = PlanStats::default();
        if let Some(reason) = blocked_endpoint(world, start, goal) {
            stats.total_s = secs(started);
            return Err(PlanFailure { reason, stats });
        }
        let area = world.bounds();
        let mut tree = Tree::new(start, p.max_samples.min(65_536) + 1);
        let reached_at = |tree: &Tree, n: usize| tree.points[n].distance(goal) <= p.step_size;
        let mut found = reached_at(&tree, 0) && world.segment_free(start, goal);
        while !found && stats.samples_drawn < p.max_samples && secs(started) * 1e3 < p.budget_ms {
            stats.samples_drawn += 1;
            // EXTEND(T, x_rand).
            let x_rand = sample(&mut self.rng, &area, goal, p.goal_bias);
            let Some((x_near, x_new)) = tree.extension(x_rand, p.step_size, world, &mut stats) else {
                continue;
            };
            let n = tree.add(x_new, x_near);
            stats.samples_kept += 1;
            if reached_at(&tree, n) {
                stats.edges_tried += 1;
                found = world.segment_free(x_new, goal);
                stats.edges_kept += usize::from(found);
            }
        }
        stats.nodes = tree.points.len();
        stats.roadmap_s = secs(started);
        if !found {
            stats.total_s = secs(started);
            let limit = if stats.samples_drawn >= p.max_samples { format!("{} samples", p.max_samples) } else { format!("{} ms", p.budget_ms) };
            return Err(PlanFailure { reason: format!("the tree did not reach the goal in {limit}"), stats });
        }
        finish(world, &tree, tree.points.len() - 1, goal, p.shorten, stats, started)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::FromParams;
    use crate::planner::testing::gap_wall;

    #[test]
    fn through_a_gap_and_reproducible() {
        let (world, s, g) = gap_wall();
        let params = RrtParams { shorten: false, ..Default::default() };
        let a = Rrt::new(params.clone(), 7).unwrap().plan(s, g, &world).unwrap();
        assert!(a.path.iter().any(|q| q.y > 12.0));
        assert!(a.path.windows(2).all(|w| w[0].distance(w[1]) <= 1.0 + 1e-9));
        let b = Rrt::new(params, 7).unwrap().plan(s, g, &world).unwrap();
        assert_eq!(a.path, b.path);
        assert_eq!(a.stats.nodes, b.stats.nodes);
    }

    #[test]
    fn bad_parameters_name_the_field() {
        let e = Rrt::new(RrtParams { step_size: -1.0, ..Default::default() }, 0).err().unwrap();
        assert!(e.to_string().starts_with("step_size:"), "{e}");
        let e = Rrt::new(RrtParams { max_samples: 0, ..Default::default() }, 0).err().unwrap();
        assert!(e.to_string().starts_with("max_samples:"), "{e}");
    }
}
