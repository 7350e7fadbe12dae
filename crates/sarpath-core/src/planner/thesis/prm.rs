//! PRM exactly as the thesis' algorithm 4: uniform samples in the flight area,
//! those inside obstacles deleted (not redrawn), start and goal added, k
//! nearest neighbours within a radius, collision-free edges, Dijkstra.

use std::time::Instant;

use crate::planner::params::{block, count, roadmap_fits, Reach, NEIGHBOURS};
use crate::planner::{
    environment_area, keeps_roadmap, secs, KeptRoadmap, Plan, PlanFailure, PlanOutcome, PlanStats, Planner,
};
use crate::geometry::Vec3;
use crate::world::CollisionWorld;
use crate::roadmap::Roadmap;
use crate::sampling::{seeded, uniform_in, PlannerRng};

crate::parameters! {
    pub struct PrmParams {
        n_samples: usize = 50 => count(1, 100_000).about("uniform samples per iteration"),
        k_neighbours: usize = 10 => NEIGHBOURS,
        #[serde(flatten)]
        reach: Reach = Reach::default() => block::<Reach>(),
    }
    joint |p| { roadmap_fits(p.n_samples, p.k_neighbours, "n_samples", p.n_samples) }
}

crate::planner! {
    pub struct Prm |seed| {
        pub params: PrmParams,
        rng: PlannerRng = seeded(seed),
        kept: KeptRoadmap,
    }
    "prm", "PRM", Thesis,
    "uniform samples in the start-goal area, those in obstacles deleted, k nearest neighbours, Dijkstra (thesis alg. 4)",
    &[("Samples", "n_samples"), ("Neighbours", "k_neighbours"), ("Radius (m)", "radius"), ("Area margin (m)", "area_margin")]
}

/// Roadmap from `nodes` (start at 0, goal at 1), then Dijkstra: the search
/// half shared by the sampling planners.
pub(crate) fn connect_and_search(
    nodes: Vec<Vec3>,
    k: usize,
    radius: f64,
    edge_free: impl Fn(Vec3, Vec3) -> bool,
    mut stats: PlanStats,
    started: Instant,
) -> (Roadmap, PlanOutcome) {
    let t = Instant::now();
    stats.nodes = nodes.len();
    let roadmap = Roadmap::connect(nodes, k, radius, edge_free);
    stats.edges_tried += roadmap.edges_tried;
    stats.edges_kept += roadmap.edges_kept;
    stats.roadmap_s += secs(t);
    let t = Instant::now();
    let found = roadmap.shortest_path(0, 1);
    stats.search_s += secs(t);
    stats.total_s = secs(started);
    let outcome = match found {
        Some((ids, length)) => Ok(Plan { path: roadmap.points(&ids), length, stats }),
        None => Err(PlanFailure { reason: "no path in the roadmap".into(), stats }),
    };
    (roadmap, outcome)
}

impl Planner for Prm {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let started = Instant::now();
        let p = &self.params;
        let area = environment_area(start, goal, p.reach.area_margin, &world.bounds());
        let samples = uniform_in(&mut self.rng, &area, p.n_samples);
        let mut nodes = Vec::with_capacity(samples.len() + 2);
        nodes.push(start);
        nodes.push(goal);
        nodes.extend(samples.into_iter().filter(|&s| world.point_free(s)));
        let stats = PlanStats {
            samples_drawn: p.n_samples,
            samples_kept: nodes.len() - 2,
            sampling_s: secs(started),
            ..PlanStats::default()
        };
        let (roadmap, outcome) =
            connect_and_search(nodes, p.k_neighbours, p.reach.radius, |a, b| world.segment_free(a, b), stats, started);
        self.kept.keep(roadmap);
        outcome
    }

    keeps_roadmap!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::testing::obstacle_world;
    use crate::planner::FromParams;
    use crate::world::VoxelGrid;

    /// A wall across x = 5 with a gap at y in [7, 10].
    fn wall_world() -> VoxelGrid {
        obstacle_world(&[(Vec3::new(5.0, 3.5, 2.0), Vec3::new(0.2, 3.5, 2.0))], Vec3::new(10.0, 10.0, 4.0), 0.5)
    }

    #[test]
    fn prm_goes_through_the_gap_and_is_deterministic() {
        let world = wall_world();
        let (s, g) = (Vec3::new(1.0, 2.0, 2.0), Vec3::new(9.0, 2.0, 2.0));
        let params = PrmParams { n_samples: 300, k_neighbours: 10, ..PrmParams::default() };
        let a = Prm::new(params.clone(), 1).unwrap().plan(s, g, &world).unwrap();
        assert_eq!(a.path.first(), Some(&s));
        assert_eq!(a.path.last(), Some(&g));
        assert!(a.path.windows(2).all(|w| world.segment_free(w[0], w[1])));
        assert!(a.path.iter().any(|p| p.y > 7.0));
        assert!(a.stats.samples_kept < a.stats.samples_drawn);
        let b = Prm::new(params, 1).unwrap().plan(s, g, &world).unwrap();
        assert_eq!(a.path, b.path);
    }

    #[test]
    fn bad_parameters_name_the_field() {
        let e = Prm::new(PrmParams { k_neighbours: 0, ..PrmParams::default() }, 0).err().unwrap();
        assert_eq!(e.to_string(), "k_neighbours: must be a whole number in 1..=1000, got 0");
    }
}
