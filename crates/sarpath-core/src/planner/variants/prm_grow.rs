//! PRM that keeps drawing: the thesis' PRM deletes the samples that fall in
//! obstacles, so in a cluttered site a roadmap of `nS = 50` draws may hold a
//! handful of nodes and no path. This variant keeps drawing until it holds
//! `n_samples` valid states (as OMPL's PRM does), and when the roadmap has no
//! path it grows: the number of valid states doubles until a path is found or
//! `max_samples` is reached. The path found is shortcut on the planner's map
//! (`shortcut`).
//!
//! The growth limit is a number of samples, not a time: a run stays
//! reproducible from its seed on any machine and under any load.

use std::time::Instant;

use crate::planner::thesis::prm::connect_and_search;
use crate::planner::params::{block, count, roadmap_fits, Reach, Shortening, NEIGHBOURS};
use crate::planner::{
    environment_area, keeps_roadmap, require, secs, shortened, KeptRoadmap, PlanFailure, PlanOutcome,
    PlanStats, Planner,
};
use crate::geometry::{Aabb, Vec3};
use crate::world::CollisionWorld;
use crate::sampling::{free_samples_in, seeded, PlannerRng};

/// Draws allowed per valid state wanted, before an area counts as blocked.
pub(crate) const DRAWS_PER_SAMPLE: usize = 20;

crate::parameters! {
    pub struct PrmGrowParams {
        n_samples: usize = 50 => count(1, 100_000).about("valid states of the first roadmap"),
        max_samples: usize = 1600 => count(1, 100_000).about("valid states at most (growth by doubling)"),
        k_neighbours: usize = 10 => NEIGHBOURS,
        #[serde(flatten)]
        reach: Reach = Reach::default() => block::<Reach>(),
        #[serde(flatten)]
        shortening: Shortening = Shortening::default() => block::<Shortening>(),
    }
    joint |p| {
        require(p.max_samples >= p.n_samples, "max_samples", p.max_samples, &format!("must be at least n_samples {}", p.n_samples))?;
        roadmap_fits(p.max_samples, p.k_neighbours, "max_samples", p.max_samples)
    }
}

crate::planner! {
    pub struct PrmGrow |seed| {
        params: PrmGrowParams,
        rng: PlannerRng = seeded(seed),
        kept: KeptRoadmap,
    }
    "prm_grow", "PRM (grow)", Variant,
    "PRM that keeps drawing until it holds n_samples valid states and doubles them until a \
     path is found, then shortcuts it",
    &[("Valid samples (first)", "n_samples"), ("Samples at most", "max_samples"), ("Neighbours", "k_neighbours")]
}

impl Planner for PrmGrow {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let p = self.params.clone();
        let area = environment_area(start, goal, p.reach.area_margin, &world.bounds());
        let growth = Growth { first: p.n_samples, max: p.max_samples };
        let kept = &mut self.kept;
        kept.clear();
        let outcome = growth.run(&mut self.rng, &area, start, goal, world, |nodes, stats, started| {
            let (roadmap, outcome) =
                connect_and_search(nodes, p.k_neighbours, p.reach.radius, |a, b| world.segment_free(a, b), stats, started);
            kept.keep(roadmap);
            outcome
        });
        shortened(outcome, world, &p.shortening)
    }

    keeps_roadmap!();
}

/// A roadmap over `first` valid states, doubled until `search` finds a path
/// or `max` states are held.
pub(crate) struct Growth {
    pub first: usize,
    pub max: usize,
}

impl Growth {
    pub(crate) fn run(
        &self,
        rng: &mut PlannerRng,
        area: &Aabb,
        start: Vec3,
        goal: Vec3,
        world: &dyn CollisionWorld,
        mut search: impl FnMut(Vec<Vec3>, PlanStats, Instant) -> PlanOutcome,
    ) -> PlanOutcome {
        let started = Instant::now();
        let mut nodes = vec![start, goal];
        let mut stats = PlanStats::default();
        let mut want = self.first;
        loop {
            let t = Instant::now();
            let more = want - (nodes.len() - 2);
            let (batch, drawn) = free_samples_in(rng, area, more, DRAWS_PER_SAMPLE * more, |q| world.point_free(q));
            stats.samples_drawn += drawn;
            let exhausted = batch.len() < more;
            nodes.extend(batch);
            stats.samples_kept = nodes.len() - 2;
            stats.sampling_s += secs(t);
            match search(nodes.clone(), stats.clone(), started) {
                Ok(plan) => return Ok(plan),
                Err(PlanFailure { stats: s, .. }) => stats = s,
            }
            if exhausted || want >= self.max {
                return Err(PlanFailure { reason: format!("no path in a roadmap of {} valid states", nodes.len() - 2), stats });
            }
            want = (want * 2).min(self.max);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::FromParams;
    use crate::planner::tests::narrow_passage;

    #[test]
    fn grows_until_the_narrow_passage_is_found_and_shortcuts() {
        let (world, s, g) = narrow_passage();
        let params = PrmGrowParams { n_samples: 4, ..PrmGrowParams::default() };
        let plan = PrmGrow::new(params.clone(), 1).unwrap().plan(s, g, &world).unwrap();
        assert!(plan.path.windows(2).all(|w| world.segment_free(w[0], w[1])));
        // Four states are not enough; the roadmap grew by doubling.
        assert!(plan.stats.samples_kept > 4 && plan.stats.samples_kept.is_power_of_two());
        // The same roadmap, not shortcut: longer, with more waypoints.
        let raw = PrmGrow::new(PrmGrowParams { shortening: Shortening { shortcut: false, tighten: false }, ..params }, 1).unwrap().plan(s, g, &world).unwrap();
        assert!(plan.length <= raw.length && plan.path.len() <= raw.path.len());
        assert!((plan.length - crate::path::polyline_length(&plan.path)).abs() < 1e-9);
    }

    #[test]
    fn gives_up_at_max_samples() {
        let (world, s, _) = narrow_passage();
        let walled = Vec3::new(9.5, 9.5, 2.0); // inside a closed box of the fixture
        let mut p = PrmGrow::new(PrmGrowParams { n_samples: 10, max_samples: 40, ..PrmGrowParams::default() }, 1).unwrap();
        let e = p.plan(s, walled, &world).unwrap_err();
        assert!(e.reason.starts_with("no path in a roadmap of"), "{}", e.reason);
        assert!(e.stats.samples_kept <= 40);
    }
}
