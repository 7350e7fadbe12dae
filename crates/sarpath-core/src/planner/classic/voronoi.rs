//! Voronoi roadmap: the generalised Voronoi diagram of the free space as
//! the roadmap (the thesis, sec. 3.1.4, after its ref. [42], F. Aurenhammer,
//! "Voronoi diagrams - a survey of a fundamental geometric data structure",
//! ACM Computing Surveys 23(3), 1991; for robot paths C. Ó'Dúnlaing, C. K.
//! Yap, "A 'retraction' method for planning the motion of a disc", J.
//! Algorithms 6, 1985), on the voxel grid as B. Lau, C. Sprunk, W. Burgard
//! build it ("Efficient grid-based spatial representations for robot
//! navigation in dynamic environments", RAS 61(10), 2013): from the
//! distance field with its nearest obstacle voxel per voxel (`edt`).
//!
//! Steps:
//! 1. the diagram: two free face neighbours lie on it when their nearest
//!    obstacle voxels are at least `min_separation` voxels apart: the two
//!    are closest to different obstacles, or to parts of one far apart
//!    (Lau et al. compare obstacle labels instead, but one connected
//!    obstacle, a building's walls, has sides facing each other). Both
//!    voxels of such a pair are marked: a ridge two voxels thick keeps the
//!    diagram connected under the moves' no-corner-cutting rule where a
//!    one-voxel sheet runs diagonally. Made once per map with the distance
//!    field;
//! 2. the retraction: start and goal join the diagram by the fewest moves
//!    to the nearest diagram voxel (breadth first);
//! 3. Dijkstra over the diagram's voxels between the two joining voxels.

use std::time::Instant;

use serde::Serialize;

use crate::planner::grid::gridplan::{endpoints_or_failure, failure, voxel_plan, PerMap, VOXEL_PATH_SHORTEN};
use crate::planner::params::{flag, real};
use crate::planner::{reports_last, secs, PlanOutcome, PlanStats, Planner};
use crate::world::edt::DistanceField;
use crate::geometry::Vec3;
use crate::world::CollisionWorld;
use crate::search::{best_first, breadth_first, Lattice, SearchNodes};

crate::parameters! {
    pub struct VoronoiParams {
        /// Least distance (voxels) between the nearest obstacle voxels of two
        /// neighbouring voxels for them to straddle the diagram.
        min_separation: f64 = 3.0 => real(1.0, 1000.0).unit("voxels").about(
            "least distance, in voxels, between the nearest obstacle voxels of two neighbouring voxels for them to \
             straddle the diagram"),
        shorten: bool = true => flag().about(VOXEL_PATH_SHORTEN),
    }
}

/// The diagram of one map: one bit per voxel.
struct Diagram {
    ridge: Vec<u64>,
    voxels: usize,
}

impl Diagram {
    /// Step 1.
    fn of(lattice: &Lattice, min_separation: f64) -> Self {
        let field = DistanceField::of(lattice);
        let n = lattice.len();
        let mut ridge = vec![0u64; n.div_ceil(64)];
        let mut voxels = 0;
        let sep2 = (min_separation * min_separation).ceil() as i64;
        let dims = lattice.dims;
        for i in 0..n {
            let v = lattice.coords(i);
            if !lattice.free(v) {
                continue;
            }
            let fi = field.feature(i);
            let on = (0..3).any(|axis| {
                [v[axis].checked_sub(1), Some(v[axis] + 1).filter(|&c| c < dims[axis])].into_iter().flatten().any(|c| {
                    let mut u = v;
                    u[axis] = c;
                    let j = lattice.index(u);
                    let fj = field.feature(j);
                    let apart: i64 = (0..3).map(|k| (fi[k] as i64 - fj[k] as i64).pow(2)).sum();
                    lattice.free(u) && apart >= sep2
                })
            });
            if on {
                ridge[i / 64] |= 1 << (i % 64);
                voxels += 1;
            }
        }
        Self { ridge, voxels }
    }

    #[inline]
    fn on(&self, i: usize) -> bool {
        self.ridge[i / 64] & (1 << (i % 64)) != 0
    }
}

/// What one plan did, beyond the common statistics.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct VoronoiStats {
    /// Voxels of the diagram.
    pub diagram_voxels: usize,
    /// The diagram was made in this plan (first plan or a changed map).
    pub diagram_made: bool,
    /// Moves from the start and from the goal to the diagram.
    pub start_access: usize,
    pub goal_access: usize,
}

crate::planner! {
    pub struct Voronoi |_seed| {
        pub params: VoronoiParams,
        diagram: PerMap<Diagram>,
        nodes: SearchNodes,
        last: VoronoiStats,
    }
    "voronoi", "Voronoi", Baseline,
    "Dijkstra on the ridge voxels of the grid's distance field (the generalised Voronoi \
     diagram), start and goal joined by their fewest moves onto it (thesis sec. 3.1.4)",
    &[("Min separation (voxels)", "min_separation"), ("Shorten", "shorten")]
}

impl Planner for Voronoi {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let started = Instant::now();
        let mut stats = PlanStats::default();
        self.last = VoronoiStats::default();
        let (lattice, s, t) = endpoints_or_failure(world, start, goal, started)?;
        let sep = self.params.min_separation;
        let (diagram, made) = self.diagram.get(&lattice, |l| Diagram::of(l, sep));
        self.last.diagram_voxels = diagram.voxels;
        self.last.diagram_made = made;
        stats.sampling_s = secs(started);
        let nodes = &mut self.nodes;
        // Step 2, each end's way onto the diagram, diagram end first.
        let mut access = |from: usize, expanded: &mut usize| {
            let (hit, n) = breadth_first(&lattice, from, |i| diagram.on(i), nodes);
            *expanded += n;
            hit.map(|a| {
                let mut way = nodes.trace(&lattice, from, a);
                way.reverse();
                (a, way)
            })
        };
        let Some((a, onto_from_start)) = access(s, &mut stats.expanded) else {
            return Err(failure("no Voronoi diagram voxel is reachable from the start", stats, started));
        };
        let Some((b, onto_from_goal)) = access(t, &mut stats.expanded) else {
            return Err(failure("no Voronoi diagram voxel is reachable from the goal", stats, started));
        };
        self.last.start_access = onto_from_start.len() - 1;
        self.last.goal_access = onto_from_goal.len() - 1;
        // Step 3.
        let along = match best_first(&lattice, a, b, |_| 0.0, |j| if diagram.on(j) { 1.0 } else { f64::INFINITY }, nodes) {
            Ok(p) => p,
            Err(_) => return Err(failure("start and goal join the Voronoi diagram in pieces it does not connect", stats, started)),
        };
        stats.expanded += along.expanded;
        stats.search_s = secs(started) - stats.sampling_s;
        let mut voxels: Vec<[usize; 3]> = onto_from_start.into_iter().rev().collect();
        voxels.extend(&along.voxels[1..]);
        voxels.extend(onto_from_goal.into_iter().skip(1));
        voxel_plan(world, start, goal, &voxels, self.params.shorten, stats, started)
    }

    reports_last!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::FromParams;
    use crate::planner::testing::box_world;

    #[test]
    fn the_diagram_keeps_clear_of_the_walls() {
        // A wall across x = 8 from y = 0 to 2, the whole height: A* rounds
        // its end closely, the diagram keeps between it and the far side.
        let world = box_world(&[([8, 0, 0], [1, 3, 8])]);
        let (s, g) = (Vec3::new(2.5, 1.5, 3.5), Vec3::new(13.5, 1.5, 3.5));
        let mut p = Voronoi::new(VoronoiParams { shorten: false, ..Default::default() }, 0).unwrap();
        let plan = p.plan(s, g, &world).unwrap();
        assert!(p.last.diagram_made && p.last.diagram_voxels > 0);
        let lattice = Lattice::new(&world).unwrap();
        let field = DistanceField::of(&lattice);
        let clearance = |q: &Vec3| field.dist2(lattice.index(world.voxel_of(*q).map(|c| c as usize)));
        // Start and goal are voxel centres: the path is voxel centres only.
        let n = plan.path.len();
        let on_diagram: Vec<u32> = plan.path[p.last.start_access..n - p.last.goal_access].iter().map(clearance).collect();
        assert!(on_diagram.iter().all(|&c| c >= 4), "{on_diagram:?}");
        let mut a = crate::planner::build("astar", r#"{"shorten": false}"#, 0).unwrap();
        let close = a.plan(s, g, &world).unwrap().path.iter().map(clearance).min().unwrap();
        assert_eq!(close, 1);
        p.plan(s, g, &world).unwrap();
        assert!(!p.last.diagram_made);
    }
}
