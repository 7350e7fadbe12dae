//! Artificial potential field (O. Khatib, "Real-time obstacle avoidance for
//! manipulators and mobile robots", IJRR 5(1), 90-98, 1986) in the form the
//! thesis writes it (sec. 3.1.1, eqs. 3.1-3.3): an attractive potential on
//! the squared distance to the goal and a repulsive one on the inverse
//! distance to the obstacles,
//!
//! `U(q) = attraction * dist(q, goal)^2 + repulsion * dist(q, obstacles)^-1`,
//!
//! the vehicle descending `U` until it reaches the goal.
//!
//! On the inflated grid: `dist(q, obstacles)` is the exact Euclidean
//! distance field of the blocked voxels (`edt`, made once per map), and
//! the descent is steepest descent over the lattice's moves: from each voxel
//! to the neighbour of least `U`. A voxel with no lower neighbour that is
//! not next to the goal is a local minimum of `U`, the method's known
//! failure, reported as such.

use std::time::Instant;

use crate::planner::grid::gridplan::{endpoints_or_failure, failure, voxel_plan, PerMap, VOXEL_PATH_SHORTEN};
use crate::planner::params::{above, count, flag, real};
use crate::planner::{secs, PlanOutcome, PlanStats, Planner};
use crate::world::edt::DistanceField;
use crate::geometry::Vec3;
use crate::world::CollisionWorld;

crate::parameters! {
    pub struct PotentialFieldParams {
        /// Weight of `dist(q, goal)^2`.
        attraction: f64 = 1.0
            => above(0.0, 1e6).unit("1/m2").about("weight of the squared distance to the goal (eq. 3.1), per m^2"),
        /// Weight of `dist(q, obstacles)^-1`.
        repulsion: f64 = 1.0
            => real(0.0, 1e6).unit("m").about("weight of the inverse distance to the nearest obstacle (eq. 3.2), in m"),
        max_steps: usize = 100_000 => count(1, 10_000_000).about("most descent steps (voxels) per iteration"),
        shorten: bool = true => flag().about(VOXEL_PATH_SHORTEN),
    }
}

crate::planner! {
    pub struct PotentialField |_seed| {
        pub params: PotentialFieldParams,
        field: PerMap<DistanceField>,
        /// Descent steps of the last plan.
        steps: usize,
    }
    "potential_field", "Potential field", Baseline,
    "steepest descent of attraction * dist(q, goal)^2 + repulsion / dist(q, obstacles) on \
     the grid's distance field; a local minimum is a failure (thesis eqs. 3.1-3.3)",
    &[
        ("Attraction (1/m2)", "attraction"),
        ("Repulsion (m)", "repulsion"),
        ("Max steps", "max_steps"),
        ("Shorten", "shorten"),
    ]
}

impl Planner for PotentialField {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let started = Instant::now();
        let mut stats = PlanStats::default();
        self.steps = 0;
        let (lattice, s, t) = endpoints_or_failure(world, start, goal, started)?;
        let (field, _) = self.field.get(&lattice, DistanceField::of);
        let grid = lattice.grid;
        let (zeta, eta) = (self.params.attraction, self.params.repulsion);
        // Eq. 3.3 at a voxel centre; free voxels are at least one voxel
        // from any blocked one, so the repulsion is finite.
        let u = |i: usize| {
            let to_goal = grid.center(lattice.coords(i)).distance_squared(goal);
            let to_obstacle = (field.dist2(i) as f64).sqrt() * grid.resolution;
            zeta * to_goal + eta / to_obstacle
        };
        let mut voxels = vec![lattice.coords(s)];
        let mut i = s;
        let mut ui = u(i);
        let outcome = loop {
            if i == t {
                break Ok(());
            }
            if voxels.len() > self.params.max_steps {
                break Err(format!("no goal after max_steps = {} descent steps", self.params.max_steps));
            }
            let v = lattice.coords(i);
            // Next to the goal, the goal: its own U may exceed a neighbour's
            // where the repulsion is stronger.
            let mut best = (i, ui);
            for (j, _) in lattice.successors(v, i) {
                if j == t {
                    best = (t, f64::NEG_INFINITY);
                    break;
                }
                let uj = u(j);
                if uj < best.1 {
                    best = (j, uj);
                }
            }
            if best.0 == i {
                let at = grid.center(v);
                break Err(format!("local minimum at ({:.2}, {:.2}, {:.2}) after {} steps", at.x, at.y, at.z, voxels.len() - 1));
            }
            (i, ui) = best;
            voxels.push(lattice.coords(i));
        };
        self.steps = voxels.len() - 1;
        stats.expanded = self.steps;
        stats.search_s = secs(started);
        match outcome {
            Ok(()) => voxel_plan(world, start, goal, &voxels, self.params.shorten, stats, started),
            Err(reason) => Err(failure(reason, stats, started)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::FromParams;
    use crate::planner::testing::box_world;

    #[test]
    fn open_space_goes_straight_a_cup_traps_it() {
        let (s, g) = (Vec3::new(2.5, 8.5, 3.5), Vec3::new(13.5, 8.5, 3.5));
        let mut p = PotentialField::new(PotentialFieldParams::default(), 0).unwrap();
        let plan = p.plan(s, g, &box_world(&[])).unwrap();
        assert_eq!(plan.path, vec![s, g]);
        // A cup open towards the start, across the way: the classic trap.
        let cup = box_world(&[([9, 4, 0], [1, 9, 8]), ([5, 4, 0], [4, 1, 8]), ([5, 12, 0], [4, 1, 8])]);
        let e = p.plan(s, g, &cup).unwrap_err();
        assert!(e.reason.starts_with("local minimum"), "{}", e.reason);
    }

    #[test]
    fn bad_weights_name_the_field() {
        let e = PotentialField::new(PotentialFieldParams { attraction: 0.0, ..Default::default() }, 0).err().unwrap();
        assert!(e.to_string().starts_with("attraction: must be a finite number in (0, "), "{e}");
        let e = PotentialField::new(PotentialFieldParams { repulsion: f64::NAN, ..Default::default() }, 0).err().unwrap();
        assert!(e.to_string().starts_with("repulsion:"), "{e}");
    }
}
