//! RRT* (S. Karaman, E. Frazzoli, "Sampling-based algorithms for optimal
//! motion planning", IJRR 30(7), 846-894, 2011, algorithm 6), our own,
//! beside OMPL's `ompl:RRTstar`.
//!
//! The paper's steps, each iteration: `SampleFree` (the goal with
//! probability `goal_bias`, else uniform over the flight volume, redrawn
//! until free), `Nearest`, `Steer` by at most `step_size` (the paper's
//! `eta`); when `ObstacleFree(x_nearest, x_new)`: `Near` within
//!
//! `r = min(gamma (log n / n)^(1/d), eta)`, `gamma = gamma_factor * gamma*`,
//! `gamma* = (2 (1 + 1/d))^(1/d) (mu(X_free) / zeta_d)^(1/d)`
//!
//! (`d = 3`, `zeta_d` the unit ball's volume, `mu(X_free)` the flight
//! volume times the grid's free fraction; the paper asks `gamma > gamma*`,
//! so `gamma_factor > 1`), connect `x_new` along a minimum-cost path
//! (the near node of least cost-to-come whose segment is free), then
//! rewire: each near node whose cost falls through `x_new` takes it as
//! parent. The solution is the least `Cost(x) + |x - goal|` over the nodes
//! that see the goal within one step, kept improving until `max_samples`.
//!
//! A fresh tree each plan (the vehicle has moved). `max_samples` decides
//! when a plan stops, so a flight is reproducible from its seed; `budget_ms`
//! is a guard.

use std::f64::consts::PI;
use std::time::Instant;

use serde::Serialize;

use crate::planner::params::{count, real};
use crate::planner::sampling::rrt::{blocked_endpoint, finish, sample, Tree, BUDGET_MS, GOAL_BIAS, SHORTEN, STEP_SIZE};
use crate::planner::{reports_last, secs, PlanFailure, PlanOutcome, PlanStats, Planner};
use crate::geometry::Vec3;
use crate::world::CollisionWorld;
use crate::sampling::{seeded, PlannerRng};

crate::parameters! {
    pub struct RrtStarParams {
        /// The paper's `eta`.
        step_size: f64 = 1.0 => STEP_SIZE,
        goal_bias: f64 = 0.05 => GOAL_BIAS,
        /// `gamma / gamma*`, above 1 for asymptotic optimality.
        gamma_factor: f64 = 1.1 => real(1.0, 100.0).about(
            "gamma / gamma*, the paper's rewiring constant over its lower bound (2 (1 + 1/d))^(1/d) \
             (mu(X_free) / zeta_d)^(1/d)"),
        max_samples: usize = 3000 => count(1, 1_000_000).about("iterations per plan"),
        budget_ms: f64 = 1000.0 => BUDGET_MS,
        shorten: bool = true => SHORTEN,
    }
}

/// What one plan did, beyond the common statistics.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RrtStarStats {
    /// Iterations and seconds until the first path to the goal.
    pub first_solution_samples: Option<usize>,
    pub first_solution_s: Option<f64>,
    /// Cost of the first and of the final path (m).
    pub first_cost: Option<f64>,
    pub best_cost: Option<f64>,
    /// Parents changed by rewiring.
    pub rewired: usize,
    /// `gamma*` of this map and the final `Near` radius (m).
    pub gamma_star: f64,
    pub final_radius: f64,
}

/// Redraws of `SampleFree` per iteration before it is given up.
const MAX_REDRAWS: usize = 1000;

crate::planner! {
    pub struct RrtStar |seed| {
        pub params: RrtStarParams,
        rng: PlannerRng = seeded(seed),
        last: RrtStarStats,
    }
    "rrt_star", "RRT*", Baseline,
    "RRT whose new nodes connect along the cheapest near node and rewire their neighbours, \
     radius gamma (log n / n)^(1/3) (Karaman & Frazzoli 2011)",
    &[
        ("Step (m)", "step_size"),
        ("Goal bias", "goal_bias"),
        ("Gamma factor", "gamma_factor"),
        ("Max samples", "max_samples"),
        ("Shorten", "shorten"),
    ]
}

/// Costs and children kept with the tree, for rewiring.
struct Costs {
    cost: Vec<f64>,
    children: Vec<Vec<u32>>,
}

impl Costs {
    fn add(&mut self, n: usize, parent: usize, cost: f64) {
        debug_assert_eq!(n, self.cost.len());
        self.cost.push(cost);
        self.children.push(Vec::new());
        self.children[parent].push(n as u32);
    }

    /// Node `n` takes `parent` at cost `cost`; its subtree follows.
    fn reparent(&mut self, tree: &mut Tree, n: usize, parent: usize, cost: f64) {
        let old = tree.parent[n] as usize;
        self.children[old].retain(|&c| c as usize != n);
        self.children[parent].push(n as u32);
        tree.parent[n] = parent as u32;
        let delta = cost - self.cost[n];
        let mut stack = vec![n as u32];
        while let Some(m) = stack.pop() {
            self.cost[m as usize] += delta;
            stack.extend(&self.children[m as usize]);
        }
    }
}

/// The space's dimension in RRT*'s radius.
const DIMENSIONS: f64 = 3.0;

/// RRT*'s `gamma*` (Karaman and Frazzoli 2011): `(2 (1 + 1/d))^(1/d)
/// (mu(X_free) / zeta_d)^(1/d)`, the free volume from the world's voxels.
fn gamma_star(world: &dyn CollisionWorld) -> f64 {
    let (area, grid) = (world.bounds(), world.voxels());
    let total = grid.dims.iter().product::<usize>() as f64;
    let mu_free = area.extent().x * area.extent().y * area.extent().z * (1.0 - grid.occupied_count() as f64 / total);
    let d = DIMENSIONS;
    let zeta_d = 4.0 / 3.0 * PI;
    (2.0 * (1.0 + 1.0 / d)).powf(1.0 / d) * (mu_free / zeta_d).powf(1.0 / d)
}

/// The parent of `x_new` along a minimum-cost path: the nearest node, or a
/// node of `near` cheaper through a free segment; with its cost.
fn cheapest_parent(tree: &Tree, costs: &Costs, near: &[usize], x_nearest: usize, x_new: Vec3,
                   world: &dyn CollisionWorld, stats: &mut PlanStats) -> (usize, f64) {
    let (mut x_min, mut c_min) = (x_nearest, costs.cost[x_nearest] + tree.points[x_nearest].distance(x_new));
    for &x_near in near {
        let c = costs.cost[x_near] + tree.points[x_near].distance(x_new);
        if c < c_min && x_near != x_nearest {
            stats.edges_tried += 1;
            if world.segment_free(tree.points[x_near], x_new) {
                stats.edges_kept += 1;
                (x_min, c_min) = (x_near, c);
            }
        }
    }
    (x_min, c_min)
}

/// Rewire: the nodes of `near` cheaper through the new node `id` (parent
/// `x_min`) take it as their parent; how many did.
fn rewire(tree: &mut Tree, costs: &mut Costs, near: &[usize], id: usize, x_min: usize, world: &dyn CollisionWorld,
          stats: &mut PlanStats) -> usize {
    let (x_new, c_new) = (tree.points[id], costs.cost[id]);
    let mut rewired = 0;
    for &x_near in near {
        let c = c_new + x_new.distance(tree.points[x_near]);
        if x_near != x_min && c < costs.cost[x_near] {
            stats.edges_tried += 1;
            if world.segment_free(x_new, tree.points[x_near]) {
                stats.edges_kept += 1;
                costs.reparent(tree, x_near, id, c);
                rewired += 1;
            }
        }
    }
    rewired
}

impl Planner for RrtStar {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let started = Instant::now();
        let p = self.params.clone();
        self.last = RrtStarStats::default();
        let mut stats = PlanStats::default();
        if let Some(reason) = blocked_endpoint(world, start, goal) {
            stats.total_s = secs(started);
            return Err(PlanFailure { reason, stats });
        }
        let area = world.bounds();
        let gamma_star = gamma_star(world);
        let gamma = p.gamma_factor * gamma_star;
        self.last.gamma_star = gamma_star;

        let mut tree = Tree::new(start, p.max_samples.min(65_536) + 1);
        let mut costs = Costs { cost: vec![0.0], children: vec![Vec::new()] };
        // Nodes seeing the goal within one step.
        let mut to_goal: Vec<u32> = Vec::new();
        let offer = |n: usize, tree: &Tree, to_goal: &mut Vec<u32>, stats: &mut PlanStats| {
            if tree.points[n].distance(goal) <= p.step_size {
                stats.edges_tried += 1;
                if world.segment_free(tree.points[n], goal) {
                    stats.edges_kept += 1;
                    to_goal.push(n as u32);
                }
            }
        };
        offer(0, &tree, &mut to_goal, &mut stats);
        let mut iterations = 0;
        while iterations < p.max_samples && secs(started) * 1e3 < p.budget_ms {
            iterations += 1;
            // SampleFree.
            let Some(x_rand) = (0..MAX_REDRAWS).find_map(|_| {
                stats.samples_drawn += 1;
                Some(sample(&mut self.rng, &area, goal, p.goal_bias)).filter(|&x| world.point_free(x))
            }) else {
                continue;
            };
            let Some((x_nearest, x_new)) = tree.extension(x_rand, p.step_size, world, &mut stats) else {
                continue;
            };
            let n = tree.points.len() as f64;
            let radius = (gamma * (n.ln() / n).powf(1.0 / DIMENSIONS)).min(p.step_size);
            self.last.final_radius = radius;
            let near = tree.near(x_new, radius);
            let (x_min, c_min) = cheapest_parent(&tree, &costs, &near, x_nearest, x_new, world, &mut stats);
            let id = tree.add(x_new, x_min);
            costs.add(id, x_min, c_min);
            stats.samples_kept += 1;
            self.last.rewired += rewire(&mut tree, &mut costs, &near, id, x_min, world, &mut stats);
            offer(id, &tree, &mut to_goal, &mut stats);
            if self.last.first_solution_samples.is_none() && !to_goal.is_empty() {
                self.last.first_solution_samples = Some(iterations);
                self.last.first_solution_s = Some(secs(started));
                self.last.first_cost = to_goal.iter().map(|&g| costs.cost[g as usize] + tree.points[g as usize].distance(goal)).reduce(f64::min);
            }
        }
        let best = to_goal
            .iter()
            .map(|&g| (g as usize, costs.cost[g as usize] + tree.points[g as usize].distance(goal)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        stats.nodes = tree.points.len();
        stats.roadmap_s = secs(started);
        let Some((n, cost)) = best else {
            stats.total_s = secs(started);
            let limit = if iterations >= p.max_samples { format!("{} samples", p.max_samples) } else { format!("{} ms", p.budget_ms) };
            return Err(PlanFailure { reason: format!("the tree did not reach the goal in {limit}"), stats });
        };
        self.last.best_cost = Some(cost);
        finish(world, &tree, n, goal, p.shorten, stats, started)
    }

    reports_last!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::FromParams;
    use crate::planner::sampling::rrt::{Rrt, RrtParams};
    use crate::planner::testing::{box_world, gap_wall};

    #[test]
    fn more_samples_shorter_paths_and_shorter_than_rrt() {
        let (world, s, g) = gap_wall();
        let cost = |n: usize, seed: u64| {
            let params = RrtStarParams { max_samples: n, shorten: false, budget_ms: 60_000.0, ..Default::default() };
            let mut p = RrtStar::new(params, seed).unwrap();
            let plan = p.plan(s, g, &world).unwrap();
            assert!((plan.length - p.last.best_cost.unwrap()).abs() < 1e-9);
            assert!(p.last.best_cost <= p.last.first_cost);
            plan.length
        };
        let rrt = |seed: u64| {
            let params = RrtParams { shorten: false, budget_ms: 60_000.0, ..Default::default() };
            Rrt::new(params, seed).unwrap().plan(s, g, &world).unwrap().length
        };
        let mean = |f: &dyn Fn(u64) -> f64| (0..8).map(f).sum::<f64>() / 8.0;
        let (few, many, plain) = (mean(&|k| cost(1500, k)), mean(&|k| cost(6000, k)), mean(&rrt));
        assert!(many < few && few < plain, "{many} {few} {plain}");
        // Round the wall's end at y = 12, no shorter than the optimum (22.5 m).
        assert!(many > 22.4, "{many}");
    }

    #[test]
    fn the_rewiring_radius_follows_the_paper() {
        let world = box_world(&[]);
        let mut p = RrtStar::new(RrtStarParams::default(), 0).unwrap();
        p.plan(Vec3::new(1.5, 1.5, 1.5), Vec3::new(14.5, 14.5, 6.5), &world).unwrap();
        // mu(X_free) = 16 * 16 * 8 m^3, all free.
        let want = (8.0f64 / 3.0).powf(1.0 / 3.0) * (2048.0 / (4.0 / 3.0 * PI)).powf(1.0 / 3.0);
        assert!((p.last.gamma_star - want).abs() < 1e-9);
        assert!(p.last.final_radius > 0.0 && p.last.final_radius <= 1.0);
    }

    #[test]
    fn bad_gamma_names_the_field() {
        let e = RrtStar::new(RrtStarParams { gamma_factor: 0.5, ..Default::default() }, 0).err().unwrap();
        assert!(e.to_string().starts_with("gamma_factor:"), "{e}");
    }
}
