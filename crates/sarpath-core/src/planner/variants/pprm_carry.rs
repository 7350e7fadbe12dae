//! PPRM that carries its particles along the route. The thesis' PPRM
//! carries only the waypoints of the accepted paths, a handful of points
//! that the vehicle then flies past, so most iterations resample from
//! scratch and the particle filter's reuse seldom happens. This variant
//! resamples as a particle filter does (importance resampling with
//! roughening): the next iteration's `carried` particles are drawn along the
//! accepted paths (a path chosen with probability proportional to its
//! weight, eq. 6.1, a point uniform along its length), each moved by a
//! Gaussian of `spread` metres, plus a share `explore` of uniform particles
//! so the filter keeps looking elsewhere. Fresh uniform particles
//! (`initial_samples`) are drawn on the first iteration and when the carried
//! ones find no path; while those find none either, more uniform particles
//! join them, doubling their number up to `max_particles` (as `prm_grow`
//! grows its roadmap: a maze's corridors need more states than open space).
//! The path is shortcut on the map.

use std::time::Instant;

use rand::RngExt;
use rand_distr::{Distribution, Normal};
use serde::Serialize;

use crate::planner::thesis::pprm::{best_plan, shortest_paths, weights_of};
use crate::planner::params::{block, count, real, roadmap_fits, Reach, Shortening, NEIGHBOURS};
use crate::planner::{
    environment_area, keeps_roadmap, reports_last, require, secs, shortened, KeptRoadmap, PlanFailure, PlanOutcome, PlanStats, Planner,
};
use crate::geometry::{Aabb, Vec3};
use crate::world::CollisionWorld;
use crate::sampling::{seeded, uniform_in, PlannerRng};

crate::parameters! {
    pub struct PprmCarryParams {
        initial_samples: usize = 100 => count(1, 100_000).about("uniform particles when (re)sampling"),
        /// Uniform particles at most when they alone find no path (growth by doubling).
        max_particles: usize = 1600
            => count(1, 100_000).about("uniform particles at most when they find no path (growth by doubling)"),
        /// Particles handed to the next iteration.
        carried: usize = 100 => count(1, 100_000).about("particles handed to the next iteration"),
        k_neighbours: usize = 10 => NEIGHBOURS,
        n_paths: usize = 3 => count(1, 100).about("k shortest loopless paths (Yen)"),
        accept_probability: f64 = 0.3 => real(0.0, 1.0).about("paths weighted above it (and the best) carry particles"),
        /// Standard deviation of the roughening of carried particles.
        spread: f64 = 0.5 => real(0.0, 100.0).unit("m").about("std of the roughening (m)"),
        /// Share of the carried particles drawn uniformly instead.
        explore: f64 = 0.2 => real(0.0, 1.0).about("share of uniform carried particles"),
        #[serde(flatten)]
        reach: Reach = Reach::default() => block::<Reach>(),
        #[serde(flatten)]
        shortening: Shortening = Shortening::default() => block::<Shortening>(),
    }
    joint |p| {
        require(p.max_particles >= p.initial_samples, "max_particles", p.max_particles,
                &format!("must be at least initial_samples {}", p.initial_samples))?;
        let most = p.max_particles.max(p.carried);
        roadmap_fits(most, p.k_neighbours, "max_particles", format!("{most} particles"))
    }
}

/// What one iteration did with its particles.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CarryStats {
    pub particles_used: usize,
    pub paths_found: usize,
    pub weights: Vec<f64>,
    pub resampled: bool,
    pub particles_carried: usize,
}

crate::planner! {
    pub struct PprmCarry |seed| {
        params: PprmCarryParams,
        rng: PlannerRng = seeded(seed),
        particles: Vec<Vec3>,
        last: CarryStats,
        kept: KeptRoadmap,
    }
    "pprm_carry", "PPRM (carry)", Variant,
    "PPRM resampling as a particle filter: the next particles drawn along the accepted paths \
     by weight, roughened, with a uniform share; uniform particles doubled while they find \
     no path; shortcut",
    &[
        ("Samples", "initial_samples"),
        ("Samples at most", "max_particles"),
        ("Carried", "carried"),
        ("Paths", "n_paths"),
        ("Accept probability", "accept_probability"),
        ("Spread (m)", "spread"),
        ("Explore", "explore"),
    ]
}

impl PprmCarry {
    /// The next particles: along the accepted paths by weight, roughened,
    /// and a share uniform in `area`.
    fn resample(&mut self, paths: &[(Vec<Vec3>, f64)], area: &Aabb) -> Vec<Vec3> {
        let p = &self.params;
        let uniform = ((p.carried as f64) * p.explore).round() as usize;
        let mut out = uniform_in(&mut self.rng, area, uniform);
        let total: f64 = paths.iter().map(|(_, w)| w).sum();
        let normal = (p.spread > 0.0).then(|| Normal::new(0.0, p.spread).expect("finite spread"));
        for _ in uniform..p.carried {
            let mut pick = self.rng.random::<f64>() * total;
            let (path, _) = paths.iter().find(|(_, w)| {
                pick -= w;
                pick <= 0.0
            }).unwrap_or(&paths[0]);
            let length: f64 = path.windows(2).map(|w| w[0].distance(w[1])).sum();
            let mut at = self.rng.random::<f64>() * length;
            let mut q = path[0];
            for w in path.windows(2) {
                let l = w[0].distance(w[1]);
                if at <= l {
                    q = w[0] + (w[1] - w[0]) * (at / l.max(1e-12));
                    break;
                }
                at -= l;
            }
            if let Some(n) = &normal {
                q += Vec3::new(n.sample(&mut self.rng), n.sample(&mut self.rng), n.sample(&mut self.rng));
            }
            out.push(q);
        }
        out
    }
}

impl Planner for PprmCarry {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let started = Instant::now();
        let p = self.params.clone();
        let area = environment_area(start, goal, p.reach.area_margin, &world.bounds());
        let mut stats = PlanStats::default();
        let mut info = CarryStats::default();
        let mut resample = self.particles.is_empty();
        let mut found = None;
        let mut nodes = vec![start, goal];
        let mut uniform = 0; // uniform particles among `nodes`
        loop {
            let t = Instant::now();
            // the carried particles alone; else uniform ones, added until their number doubled
            let particles = if resample {
                let target = if uniform == 0 { p.initial_samples } else { 2 * uniform };
                let more = uniform_in(&mut self.rng, &area, target.min(p.max_particles) - uniform);
                uniform += more.len();
                more
            } else {
                std::mem::take(&mut self.particles)
            };
            stats.samples_drawn += particles.len();
            info.resampled |= resample;
            nodes.extend(particles.into_iter().filter(|&q| area.contains(q) && world.point_free(q)));
            stats.samples_kept = nodes.len() - 2;
            stats.nodes = nodes.len();
            info.particles_used = stats.samples_kept;
            stats.sampling_s += secs(t);
            let (roadmap, paths) =
                shortest_paths(nodes.clone(), p.k_neighbours, p.reach.radius, p.n_paths, world, &mut stats);
            if !paths.is_empty() {
                found = Some((roadmap, paths));
                break;
            }
            self.kept.keep(roadmap);
            if resample && uniform >= p.max_particles {
                break;
            }
            if !resample {
                nodes.truncate(2);
                resample = true;
            }
        }
        let outcome = match found {
            None => {
                self.particles.clear();
                Err(PlanFailure { reason: "no path in the roadmap".into(), stats })
            }
            Some((roadmap, paths)) => {
                info.paths_found = paths.len();
                info.weights = weights_of(&paths, start, goal);
                // The best path always passes (its weight is the highest).
                let accepted: Vec<(Vec<Vec3>, f64)> = paths
                    .iter()
                    .zip(&info.weights)
                    .enumerate()
                    .filter(|(i, (_, &w))| *i == 0 || w > p.accept_probability)
                    .map(|(_, ((ids, _), &w))| (roadmap.points(ids), w.max(1e-6)))
                    .collect();
                self.particles = self.resample(&accepted, &area);
                info.particles_carried = self.particles.len();
                let plan = best_plan(&roadmap, &paths, stats, started);
                self.kept.keep(roadmap);
                Ok(plan)
            }
        };
        self.last = info;
        shortened(outcome, world, &p.shortening)
    }

    reports_last!();

    keeps_roadmap!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::FromParams;
    use crate::world::VoxelGrid;
    use crate::world::obstacles::ObstacleSet;
    use crate::planner::tests::narrow_passage;

    #[test]
    fn uniform_particles_double_until_the_narrow_passage_is_found() {
        let (world, s, g) = narrow_passage();
        let params = PprmCarryParams { initial_samples: 4, max_particles: 1024, ..Default::default() };
        let mut p = PprmCarry::new(params, 1).unwrap();
        let plan = p.plan(s, g, &world).unwrap();
        assert!(plan.path.windows(2).all(|w| world.segment_free(w[0], w[1])));
        // four particles are not enough: the uniform ones doubled, 4, 8, 16, ...
        assert!(plan.stats.samples_drawn > 4 && plan.stats.samples_drawn.is_power_of_two());
        let walled = Vec3::new(9.5, 9.5, 2.0); // inside a closed box of the fixture
        let mut q = PprmCarry::new(PprmCarryParams { initial_samples: 10, max_particles: 40, ..Default::default() }, 1).unwrap();
        let e = q.plan(s, walled, &world).unwrap_err();
        assert_eq!(e.stats.samples_drawn, 40, "gives up at max_particles");
        assert!(PprmCarry::new(PprmCarryParams { initial_samples: 10, max_particles: 5, ..Default::default() }, 1).is_err());
    }

    #[test]
    fn carried_particles_follow_the_route_and_are_reused() {
        // A wall across x = 10 with a 4 m gap at y 6-10.
        let mut set = ObstacleSet::new();
        set.add_box(Vec3::new(10.0, 3.0, 2.0), Vec3::new(0.2, 3.0, 2.0), [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
            .unwrap();
        let world = VoxelGrid::from_obstacles(&set, Aabb::new(Vec3::ZERO, Vec3::new(20.0, 10.0, 4.0)), 0.1, 0.5).unwrap();
        let (s, g) = (Vec3::new(2.0, 3.0, 2.0), Vec3::new(18.0, 3.0, 2.0));
        // Only the best path carries, unshortcut, no uniform share: every
        // particle is drawn along the path the vehicle follows.
        let params =
            PprmCarryParams { accept_probability: 1.0, explore: 0.0, shortening: Shortening { shortcut: false, tighten: false }, ..Default::default() };
        let mut p = PprmCarry::new(params, 5).unwrap();
        let first = p.plan(s, g, &world).unwrap();
        assert!(p.last.resampled && p.last.particles_carried == 100);
        // Nearly all carried particles lie within three spreads of that path.
        let distance = |a: Vec3, b: Vec3, q: Vec3| {
            let t = ((q - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            q.distance(a + (b - a) * t)
        };
        let near = p.particles.iter().filter(|&&q| first.path.windows(2).any(|w| distance(w[0], w[1], q) < 1.5));
        assert!(near.count() >= 90);
        let next = p.plan(first.path[1], g, &world).unwrap();
        assert!(!p.last.resampled, "the carried particles found a path");
        assert!(next.path.windows(2).all(|w| world.segment_free(w[0], w[1])));
    }
}
