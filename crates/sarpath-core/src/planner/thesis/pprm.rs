//! PPRM, the thesis' algorithm 7: PRM crossed with a particle filter.
//!
//! Each iteration builds a roadmap over the particles, finds the `n_paths`
//! shortest loopless paths (Yen), weights them by eqs. 6.1-6.4, and carries
//! the waypoints of the paths whose weight exceeds `accept_probability` to
//! the next iteration as its particles. Fresh uniform particles are drawn on
//! the first iteration, when fewer than `min_particles` were carried, and
//! when the carried ones yield no path (then the iteration is retried).

use std::time::Instant;

use serde::{Deserialize, Serialize};

use rand_distr::{Distribution, Normal};

use crate::planner::params::{block, choice, count, real, roadmap_fits, Reach, NEIGHBOURS};
use crate::planner::{
    environment_area, keeps_roadmap, reports_last, secs, KeptRoadmap, Plan, PlanFailure, PlanOutcome, PlanStats, Planner,
};
use crate::geometry::Vec3;
use crate::world::CollisionWorld;
use crate::roadmap::Roadmap;
use crate::sampling::{seeded, uniform_in, PlannerRng};

crate::parameters! {
    pub struct PprmParams {
        /// `nS_init`: uniform particles on the first iteration and on resampling.
        initial_samples: usize = 50 => count(1, 100_000).about("uniform particles when (re)sampling"),
        n_paths: usize = 2 => count(1, 100).about("k shortest loopless paths (Yen)"),
        /// `prob_accept`: paths weighted above it pass their waypoints on.
        accept_probability: f64 = 0.5 => real(0.0, 1.0).about("paths weighted above it pass their waypoints on"),
        /// Resample when fewer particles than this were carried (the thesis: 1).
        min_particles: usize = 1 => count(0, 100_000).about("resample below this many carried particles"),
        /// Standard deviation of a Gaussian jitter of carried particles; 0
        /// keeps them as they are (the thesis).
        jitter: f64 = 0.0 => real(0.0, 100.0).unit("m").about("std of carried-particle jitter (m)"),
        /// What the accepted paths hand on: their waypoints, kept as they are
        /// (the digest's reading of the text and fig. 6.2), or only their count
        /// `nS_P`, drawn anew uniformly (algorithm 7 as written:
        /// `S <- Sampling(nS, eA)`).
        particles: Particles = Particles::Waypoints => choice(&["waypoints", "count"]).about(
            "what accepted paths hand on: their waypoints (the text and fig. 6.2) or their count nS_P, drawn \
             anew (algorithm 7 as written)"),
        k_neighbours: usize = 10 => NEIGHBOURS,
        #[serde(flatten)]
        reach: Reach = Reach::default() => block::<Reach>(),
    }
    joint |p| { roadmap_fits(p.initial_samples, p.k_neighbours, "initial_samples", p.initial_samples) }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Particles {
    Waypoints,
    Count,
}

/// What one PPRM iteration did, beyond the common statistics.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PprmStats {
    /// Particles the roadmap was built on (after the obstacle filter).
    pub particles_used: usize,
    pub paths_found: usize,
    /// Weight of each path found, shortest first (eq. 6.1).
    pub weights: Vec<f64>,
    /// Fresh uniform particles were drawn in this iteration.
    pub resampled: bool,
    /// Particles handed to the next iteration.
    pub particles_carried: usize,
}

/// Eqs. 6.1-6.4: `err_n = dist(P_n) - dist_min`, `P_p = 1 - err_n / sum(err)`.
/// When every path is as short as the straight line (`sum(err) = 0`) the
/// formula is 0/0; each path then gets weight 1, as none has any error.
pub fn path_weights(lengths: &[f64], dist_min: f64) -> Vec<f64> {
    let err: Vec<f64> = lengths.iter().map(|l| l - dist_min).collect();
    let total: f64 = err.iter().sum();
    if total <= 0.0 {
        return vec![1.0; lengths.len()];
    }
    err.iter().map(|e| 1.0 - e / total).collect()
}

crate::planner! {
    pub struct Pprm |seed| {
        pub params: PprmParams,
        rng: PlannerRng = seeded(seed),
        /// Waypoints of the last iteration's accepted paths.
        particles: Vec<Vec3>,
        /// The statistics of the last iteration.
        pub last: PprmStats,
        kept: KeptRoadmap,
    }
    "pprm", "PPRM", Thesis,
    "PRM whose n shortest paths are weighted (eq. 6.1) and whose accepted waypoints are the \
     next iteration's particles (thesis alg. 7)",
    &[
        ("Samples", "initial_samples"),
        ("Neighbours", "k_neighbours"),
        ("Paths", "n_paths"),
        ("Accept probability", "accept_probability"),
        ("Min particles", "min_particles"),
        ("Jitter (m)", "jitter"),
    ]
}

impl Pprm {
    pub fn particles(&self) -> &[Vec3] {
        &self.particles
    }

    /// The carried particles, jittered if asked, with the one the vehicle
    /// now stands on removed (it would make a zero-length first edge).
    fn reused_particles(&mut self, start: Vec3) -> Vec<Vec3> {
        let mut out: Vec<Vec3> = self.particles.iter().copied().filter(|p| p.distance(start) > 1e-9).collect();
        if self.params.jitter > 0.0 {
            let normal = Normal::new(0.0, self.params.jitter).expect("finite jitter");
            for p in &mut out {
                *p += Vec3::new(normal.sample(&mut self.rng), normal.sample(&mut self.rng), normal.sample(&mut self.rng));
            }
        }
        out
    }

    /// Roadmap over `particles` plus start and goal, then Yen's paths.
    fn attempt(
        &self,
        start: Vec3,
        goal: Vec3,
        particles: Vec<Vec3>,
        world: &dyn CollisionWorld,
        stats: &mut PlanStats,
    ) -> (Roadmap, Vec<(Vec<u32>, f64)>) {
        let t = Instant::now();
        let mut nodes = Vec::with_capacity(particles.len() + 2);
        nodes.push(start);
        nodes.push(goal);
        nodes.extend(particles.into_iter().filter(|&s| world.point_free(s)));
        stats.samples_kept = nodes.len() - 2;
        stats.nodes = nodes.len();
        stats.sampling_s += secs(t);
        let p = &self.params;
        shortest_paths(nodes, p.k_neighbours, p.reach.radius, p.n_paths, world, stats)
    }
}

/// The roadmap of `nodes` (start at 0, goal at 1) and its `n` shortest
/// paths, each phase timed into `stats`: the search of PPRM and its variant.
pub(crate) fn shortest_paths(
    nodes: Vec<Vec3>,
    k: usize,
    radius: f64,
    n: usize,
    world: &dyn CollisionWorld,
    stats: &mut PlanStats,
) -> (Roadmap, Vec<(Vec<u32>, f64)>) {
    let t = Instant::now();
    let roadmap = Roadmap::connect(nodes, k, radius, |a, b| world.segment_free(a, b));
    stats.edges_tried += roadmap.edges_tried;
    stats.edges_kept += roadmap.edges_kept;
    stats.roadmap_s += secs(t);
    let t = Instant::now();
    let paths = roadmap.k_shortest_paths(0, 1, n);
    stats.search_s += secs(t);
    (roadmap, paths)
}

/// The weights (eq. 6.1) of `paths` from `start` to `goal`, shortest first.
pub(crate) fn weights_of(paths: &[(Vec<u32>, f64)], start: Vec3, goal: Vec3) -> Vec<f64> {
    let lengths: Vec<f64> = paths.iter().map(|(_, l)| *l).collect();
    path_weights(&lengths, start.distance(goal))
}

/// The plan of the shortest of `paths` on `roadmap`, its statistics closed
/// at `started`.
pub(crate) fn best_plan(roadmap: &Roadmap, paths: &[(Vec<u32>, f64)], mut stats: PlanStats, started: Instant) -> Plan {
    let (best, length) = &paths[0];
    stats.total_s = secs(started);
    Plan { path: roadmap.points(best), length: *length, stats }
}

impl Planner for Pprm {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let started = Instant::now();
        let p = self.params.clone();
        let area = environment_area(start, goal, p.reach.area_margin, &world.bounds());
        let mut stats = PlanStats::default();
        let mut info = PprmStats::default();
        let reused = match p.particles {
            Particles::Waypoints => self.reused_particles(start),
            Particles::Count => uniform_in(&mut self.rng, &area, self.particles.len()),
        };
        let mut resample = reused.len() < p.min_particles;
        let mut found = None;
        for _ in 0..2 {
            let t = Instant::now();
            let particles = if resample {
                uniform_in(&mut self.rng, &area, p.initial_samples)
            } else {
                reused.iter().copied().filter(|&q| area.contains(q)).collect()
            };
            stats.samples_drawn = particles.len();
            stats.sampling_s += secs(t);
            info.resampled |= resample;
            let (roadmap, paths) = self.attempt(start, goal, particles, world, &mut stats);
            info.particles_used = stats.samples_kept;
            if !paths.is_empty() {
                found = Some((roadmap, paths));
                break;
            }
            self.kept.keep(roadmap);
            if resample {
                break;
            }
            // No path with the reused particles: resample and retry.
            resample = true;
        }
        let outcome = match found {
            None => {
                self.particles.clear();
                Err(PlanFailure { reason: "no path in the roadmap".into(), stats })
            }
            Some((roadmap, paths)) => {
                info.paths_found = paths.len();
                info.weights = weights_of(&paths, start, goal);
                self.particles = paths
                    .iter()
                    .zip(&info.weights)
                    .filter(|(_, &w)| w > p.accept_probability)
                    .flat_map(|((ids, _), _)| ids[1..ids.len() - 1].iter().copied())
                    .collect::<std::collections::BTreeSet<u32>>()
                    .into_iter()
                    .map(|i| roadmap.nodes[i as usize])
                    .collect();
                info.particles_carried = self.particles.len();
                let plan = best_plan(&roadmap, &paths, stats, started);
                self.kept.keep(roadmap);
                Ok(plan)
            }
        };
        self.last = info;
        outcome
    }

    reports_last!();

    keeps_roadmap!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::testing::obstacle_world;
    use crate::planner::FromParams;
    use crate::world::VoxelGrid;

    /// PPRM of `params` and `seed`, a wall across x = 10 with a way round
    /// at y > 6, and a start and a goal on either side of it.
    fn across_the_wall(params: PprmParams, seed: u64) -> (Pprm, VoxelGrid, Vec3, Vec3) {
        let w = obstacle_world(&[(Vec3::new(10.0, 3.0, 2.0), Vec3::new(0.2, 3.0, 2.0))], Vec3::new(20.0, 10.0, 4.0), 0.5);
        (Pprm::new(params, seed).unwrap(), w, Vec3::new(2.0, 3.0, 2.0), Vec3::new(18.0, 3.0, 2.0))
    }

    #[test]
    fn weights_by_hand() {
        // dist_min 10; lengths 12, 13, 15 -> err 2, 3, 5, sum 10.
        let w = path_weights(&[12.0, 13.0, 15.0], 10.0);
        let expect = [0.8, 0.7, 0.5];
        assert!(w.iter().zip(expect).all(|(a, b)| (a - b).abs() < 1e-12), "{w:?}");
        // One path: err / sum(err) = 1, weight 0 (eq. 6.1 as written).
        assert_eq!(path_weights(&[12.0], 10.0), vec![0.0]);
        assert_eq!(path_weights(&[10.0, 10.0], 10.0), vec![1.0, 1.0]);
    }

    #[test]
    fn carried_particles_are_the_waypoints_of_accepted_paths() {
        let params = PprmParams { initial_samples: 200, n_paths: 3, accept_probability: 0.0, ..PprmParams::default() };
        let (mut p, w, s, g) = across_the_wall(params, 4);
        let plan = p.plan(s, g, &w).unwrap();
        assert!(p.last.resampled && p.last.paths_found == 3);
        // With accept 0 every path with weight > 0 passes.
        let mut lengths_ok = p.last.weights.windows(2).all(|x| x[0] >= x[1]);
        lengths_ok &= p.last.weights[0] > 0.0;
        assert!(lengths_ok, "{:?}", p.last.weights);
        let carried = p.particles().to_vec();
        assert_eq!(carried.len(), p.last.particles_carried);
        // The best path's interior waypoints are among the carried particles.
        for q in &plan.path[1..plan.path.len() - 1] {
            assert!(carried.contains(q));
        }
        assert!(!carried.contains(&s) && !carried.contains(&g));
        // Next iteration reuses them (no resampling) from P(2).
        let next = p.plan(plan.path[1], g, &w).unwrap();
        assert!(!p.last.resampled);
        assert_eq!(next.stats.samples_drawn, carried.len() - 1);
    }

    #[test]
    fn resamples_when_too_few_particles_remain() {
        let params = PprmParams { initial_samples: 200, n_paths: 2, accept_probability: 0.5, min_particles: 1000, ..PprmParams::default() };
        let (mut p, w, s, g) = across_the_wall(params, 5);
        let plan = p.plan(s, g, &w).unwrap();
        assert!(p.particles().len() < 1000);
        let next = p.plan(plan.path[1], g, &w).unwrap();
        assert!(p.last.resampled);
        assert_eq!(next.stats.samples_drawn, 200);
    }

    #[test]
    fn resamples_and_retries_when_reused_particles_find_no_path() {
        let params = PprmParams { initial_samples: 200, n_paths: 2, accept_probability: 0.0, ..PprmParams::default() };
        let (mut p, w, s, g) = across_the_wall(params, 6);
        p.plan(s, g, &w).unwrap();
        assert!(!p.particles().is_empty());
        // One carried particle that sees neither side's way round the wall:
        // the roadmap over it has no path, so the iteration resamples.
        p.particles = vec![Vec3::new(19.0, 9.5, 3.5)];
        let plan = p.plan(s, g, &w).unwrap();
        assert!(p.last.resampled, "retried with fresh particles");
        assert_eq!(plan.path.last(), Some(&g));
    }

    #[test]
    fn the_count_reading_draws_as_many_fresh_particles_as_were_accepted() {
        let params = PprmParams { initial_samples: 200, n_paths: 3, accept_probability: 0.0, particles: Particles::Count,
                                  ..PprmParams::default() };
        let (mut p, w, s, g) = across_the_wall(params, 4);
        let plan = p.plan(s, g, &w).unwrap();
        let carried = p.particles().len();
        let next = p.plan(plan.path[1], g, &w).unwrap();
        assert!(!p.last.resampled);
        // as many drawn, uniformly, as were carried (the waypoint reading would drop the one at P(2))
        assert_eq!(next.stats.samples_drawn, carried);
    }

    #[test]
    fn bad_probability_names_the_field() {
        let e = Pprm::new(PprmParams { accept_probability: 1.5, ..PprmParams::default() }, 0).err().unwrap();
        assert_eq!(e.to_string(), "accept_probability: must be a finite number in [0, 1], got 1.5");
    }
}
