//! Lazy PRM*: the roadmap joins each node to its `k(n) = ceil(e (1 + 1/d)
//! ln n)` nearest neighbours (d = 3), the connection rule under which PRM*
//! is asymptotically optimal (Karaman & Frazzoli, "Sampling-based
//! algorithms for optimal motion planning", IJRR 2011), and checks edges
//! lazily (Bohlin & Kavraki, "Path planning using lazy PRM", ICRA 2000):
//! the shortest path on the unchecked roadmap is found (A* on search state
//! kept between searches, `Roadmap::shortest_path_in`: the path Dijkstra
//! finds), the edges of the path found are checked, the blocked ones are
//! removed, and the search repeats until the path is free or none is left.
//! Most edges are never checked. The roadmap grows as in `prm_grow` when
//! there is no path, keeping what its edge checks found, and the path is
//! shortcut on the planner's map.

use std::collections::HashSet;
use std::time::Instant;

use crate::planner::variants::prm_grow::Growth;
use crate::planner::params::{above, block, count, Reach, Shortening};
use crate::planner::{environment_area, require, secs, shortened, Plan, PlanFailure, PlanOutcome, PlanStats,
            Planner};
use crate::geometry::Vec3;
use crate::world::CollisionWorld;
use crate::search::SearchNodes;
use crate::roadmap::Roadmap;
use crate::sampling::{seeded, PlannerRng};

crate::parameters! {
    pub struct PrmStarParams {
        n_samples: usize = 100 => count(1, 100_000).about("valid states of the first roadmap"),
        max_samples: usize = 3200 => count(1, 100_000).about("valid states at most (growth by doubling)"),
        /// Multiplies PRM*'s `e (1 + 1/d)`: 1 is the paper's rule.
        k_factor: f64 = 1.0 => above(0.0, 10.0).about("multiplies PRM*'s e (1 + 1/d)"),
        #[serde(flatten)]
        reach: Reach = Reach::default() => block::<Reach>(),
        #[serde(flatten)]
        shortening: Shortening = Shortening::default() => block::<Shortening>(),
    }
    joint |p| { require(p.max_samples >= p.n_samples, "max_samples", p.max_samples, &format!("must be at least n_samples {}", p.n_samples)) }
}

/// PRM*'s neighbour count for `n` nodes in 3 dimensions.
pub fn k_star(n: usize, factor: f64) -> usize {
    let k = factor * std::f64::consts::E * (1.0 + 1.0 / 3.0) * (n.max(2) as f64).ln();
    (k.ceil() as usize).max(1)
}

crate::planner! {
    pub struct PrmStar |seed| {
        params: PrmStarParams,
        rng: PlannerRng = seeded(seed),
    }
    "prm_star", "Lazy PRM*", Variant,
    "PRM* neighbour rule k = e(1+1/d) ln n (Karaman & Frazzoli 2011) with lazy edge checks \
     (Bohlin & Kavraki 2000), growing, shortcut",
    &[("Valid samples (first)", "n_samples"), ("Samples at most", "max_samples"), ("k factor", "k_factor")]
}

/// The edges checked so far in one plan, by node ids: the growth keeps the
/// ids of the nodes it had, so a larger roadmap need not check them again.
#[derive(Default)]
struct Checked {
    free: HashSet<(u32, u32)>,
    blocked: HashSet<(u32, u32)>,
}

/// The shortest path on the unchecked roadmap, checking every edge of the
/// path found and removing the blocked ones (all of them, not only the first:
/// each search then removes as many as it can) until a free path or none
/// is left.
fn lazy_search(mut roadmap: Roadmap, world: &dyn CollisionWorld, checked: &mut Checked,
               stats: &mut PlanStats) -> Option<(Vec<u32>, f64)> {
    for &(i, j) in &checked.blocked {
        roadmap.remove_edge(i, j);
    }
    let mut state = SearchNodes::new();
    loop {
        let t = Instant::now();
        let (ids, length) = roadmap.shortest_path_in(0, 1, &mut state)?;
        stats.search_s += secs(t);
        let t = Instant::now();
        let mut clear = true;
        for edge in ids.windows(2).map(|w| (w[0].min(w[1]), w[0].max(w[1]))) {
            if checked.free.contains(&edge) {
                continue;
            }
            stats.edges_tried += 1;
            if world.segment_free(roadmap.nodes[edge.0 as usize], roadmap.nodes[edge.1 as usize]) {
                checked.free.insert(edge);
            } else {
                checked.blocked.insert(edge);
                roadmap.remove_edge(edge.0, edge.1);
                clear = false;
            }
        }
        stats.roadmap_s += secs(t);
        if clear {
            stats.edges_kept = checked.free.len();
            return Some((ids, length));
        }
    }
}

impl Planner for PrmStar {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let p = self.params.clone();
        let area = environment_area(start, goal, p.reach.area_margin, &world.bounds());
        let growth = Growth { first: p.n_samples, max: p.max_samples };
        let mut checked = Checked::default();
        let outcome = growth.run(&mut self.rng, &area, start, goal, world, |nodes, mut stats, started| {
            let t = Instant::now();
            stats.nodes = nodes.len();
            let roadmap = Roadmap::connect(nodes, k_star(stats.nodes, p.k_factor), p.reach.radius, |_, _| true);
            stats.roadmap_s += secs(t);
            let found = lazy_search(roadmap.clone(), world, &mut checked, &mut stats);
            stats.total_s = secs(started);
            match found {
                Some((ids, length)) => Ok(Plan { path: roadmap.points(&ids), length, stats }),
                None => Err(PlanFailure { reason: "no path in the roadmap".into(), stats }),
            }
        });
        shortened(outcome, world, &p.shortening)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::FromParams;
    use crate::planner::tests::narrow_passage;

    #[test]
    fn k_follows_prm_star() {
        assert_eq!(k_star(100, 1.0), (std::f64::consts::E * 4.0 / 3.0 * 100f64.ln()).ceil() as usize);
        assert!(k_star(1000, 1.0) > k_star(100, 1.0));
    }

    #[test]
    fn lazy_checks_few_edges_and_returns_a_free_path() {
        let (world, s, g) = narrow_passage();
        let plan = PrmStar::new(PrmStarParams::default(), 2).unwrap().plan(s, g, &world).unwrap();
        assert!(plan.path.windows(2).all(|w| world.segment_free(w[0], w[1])));
        let nodes = plan.stats.nodes;
        // Far fewer edges checked than the roadmap holds (n k / 2 at least).
        assert!(plan.stats.edges_tried * 4 < nodes * k_star(nodes, 1.0), "{:?}", plan.stats);
    }

    #[test]
    fn lazy_search_finds_the_shortest_free_path_of_the_checked_roadmap() {
        let (world, s, g) = narrow_passage();
        let mut rng = seeded(4);
        let area = world.bounds();
        for n in [50, 200, 800] {
            let mut nodes = vec![s, g];
            nodes.extend(crate::sampling::uniform_in(&mut rng, &area, n).into_iter().filter(|&q| world.point_free(q)));
            let k = k_star(nodes.len(), 1.0);
            let checked = Roadmap::connect(nodes.clone(), k, f64::INFINITY, |a, b| world.segment_free(a, b));
            let lazy = Roadmap::connect(nodes, k, f64::INFINITY, |_, _| true);
            let found = lazy_search(lazy, &world, &mut Checked::default(), &mut PlanStats::default());
            match (found, checked.shortest_path(0, 1)) {
                (Some((_, a)), Some((_, b))) => assert!((a - b).abs() < 1e-9, "{a} vs {b}"),
                (None, None) => {}
                (a, b) => panic!("lazy {:?} against checked {:?}", a.map(|x| x.1), b.map(|x| x.1)),
            }
        }
    }
}
