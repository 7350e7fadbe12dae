//! Frontiers: where the vehicle flies to look when unknown space blocks
//! and no plan reaches the goal, scored by the straight line to the goal or
//! by the way round what the map has seen occupied (`loop.frontier`).

use std::sync::{Arc, Mutex};

use crate::map::bricks::{brick_origin, SIDE};
use super::{count_cell, Inflation, PlanningMap, Unknown};
use crate::geometry::Vec3;
use crate::search;
use crate::world::VoxelGrid;

impl Inflation {
    /// The grid as it would be were unknown space free: a voxel blocked
    /// only where an occupied cell lies within reach (or outside the
    /// volume). Only the bricks of counts are read, not every voxel.
    fn seen_occupied(&self) -> VoxelGrid {
        let mut grid = self.grid.cleared();
        let dims = grid.dims;
        for (brick, counts) in self.counts.iter() {
            let o = brick_origin(brick).map(usize::from);
            if o[0] >= dims[0] {
                continue;
            }
            let len = SIDE.min(dims[0] - o[0]);
            for z in o[2]..(o[2] + SIDE).min(dims[2]) {
                for y in o[1]..(o[1] + SIDE).min(dims[1]) {
                    let v = [o[0], y, z];
                    let first = count_cell(v);
                    let row = &counts[first..first + len];
                    let mask = row.iter().enumerate().fold(0, |m, (i, &n)| m | ((n > 0) as u64) << i);
                    if mask != 0 {
                        grid.set_occupied_mask(v, mask, true);
                    }
                }
            }
        }
        grid
    }

}

impl PlanningMap {
    /// On a grid where unknown space blocks: the free voxel reachable from
    /// `start` that borders unknown space (a frontier) with the least
    /// distance still to go to `goal` (`to_go`) plus half the way there
    /// from `start`, as a point: flying there shows more of the way to a
    /// goal no path reaches yet. Counting the way there keeps the vehicle on
    /// the frontier it is exploring instead of crossing the site to one a
    /// little nearer the goal each time the map grows; counting it in full
    /// would make the frontier nearest the vehicle win whenever it lies
    /// towards the goal (way plus distance left is least at the start
    /// itself). `None` without one (or where unknown space is free).
    pub fn frontier_toward(&self, start: Vec3, goal: Vec3, to_go: ToGoal) -> Option<Vec3> {
        if self.inflation.unknown != Unknown::Occupied {
            return None;
        }
        let grid = self.grid();
        let s = search::voxel_at(grid, start, "start").ok()?;
        let borders = |v| self.borders_unseen(v);
        // by the way round where one leads, else by the straight line
        let round = (to_go == ToGoal::Round).then(|| self.way_round(goal)).flatten()
            .and_then(|way| search::least_score(grid, s, goal, 0.5, way.to_go(grid), borders).ok().flatten());
        let v = match round {
            Some(v) => v,
            None => search::least_score(grid, s, goal, 0.5, search::straight(grid, goal), borders).ok()??,
        };
        Some(grid.center(v))
    }

    /// Whether a face neighbour of voxel `v` is unseen.
    pub(super) fn borders_unseen(&self, v: [usize; 3]) -> bool {
        let grid = self.grid();
        (0..3).any(|a| {
            [-1i64, 1].iter().any(|&d| {
                let mut n = v.map(|c| c as i64);
                n[a] += d;
                grid.in_grid(n) && self.inflation.unseen(n.map(|c| c as usize))
            })
        })
    }

    /// The ways to `goal` round what the map has seen occupied, through
    /// unknown space as though it were free, on that grid coarsened to at
    /// most the vehicle's radius (`VoxelGrid::coarsened`, which never closes
    /// a passage, and keeps an inflated wall closed), or coarser, to at most
    /// `WAY_ROUND_VOXELS` (a vehicle small against its grid: a wall thinner
    /// than a coarse voxel may then let the way through, towards the
    /// straight line); None where the goal's coarse voxel is blocked.
    fn way_round(&self, goal: Vec3) -> Option<Arc<WayRound>> {
        let fine = self.grid();
        let fits = |f: usize| fine.dims.iter().map(|d| d.div_ceil(f)).product::<usize>() <= WAY_ROUND_VOXELS;
        let factor = ((self.inflation.radius / fine.resolution + 1e-9).floor() as usize).max(1);
        let factor = (factor..).find(|&f| fits(f)).expect("a factor as large as the grid fits");
        let coarse = self.inflation.seen_occupied().coarsened(factor);
        let mut kept = self.ways.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((g, way)) = kept.as_ref() {
            if *g == goal && way.coarse.same_voxels(&coarse) {
                return Some(Arc::clone(way));
            }
        }
        let g = search::voxel_at(&coarse, goal, "goal").ok()?;
        let tenths = search::distances(&coarse, g).ok()?;
        let way = Arc::new(WayRound { coarse, factor, tenths });
        *kept = Some((goal, Arc::clone(&way)));
        Some(way)
    }
}

/// The most voxels of the coarse grid the way round is found on: its
/// Dijkstra then costs some 20 ms, paid again only when a scan changes a
/// coarse voxel or the goal moves.
const WAY_ROUND_VOXELS: usize = 1 << 18;

/// How far a frontier still is from the goal (`PlanningMap::frontier_toward`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ToGoal {
    /// The straight line, through walls the map has seen.
    Straight,
    /// The way round what the map has seen occupied (`PlanningMap::way_round`):
    /// a frontier behind a seen wall from the goal is as far as the way
    /// round it. Where the goal's coarse voxel is blocked, or no frontier
    /// has a way round (seen walls shut the goal off, or so the map says),
    /// the straight line.
    Round,
}

/// The last ways round kept by a map; a copy of the map starts without.
#[derive(Debug, Default)]
pub(super) struct WaysKept(Mutex<Option<(Vec3, Arc<WayRound>)>>);

impl Clone for WaysKept {
    fn clone(&self) -> Self {
        Self::default()
    }
}

/// The coarse ways to a goal (`PlanningMap::way_round`).
#[derive(Debug)]
struct WayRound {
    coarse: VoxelGrid,
    factor: usize,
    /// Per coarse voxel, the way to the goal in tenths of a coarse voxel.
    tenths: Vec<u32>,
}

impl WayRound {
    /// `least_score`'s `to_go` of a voxel of `fine`: the way from its coarse
    /// voxel's centre, plus the step to that centre, infinite where no way
    /// leads. The coarse way is at least 0.98 of the straight line between
    /// the centres, so a coarse voxel's half diagonal is the slack.
    fn to_go<'a>(&'a self, fine: &'a VoxelGrid) -> (impl Fn([usize; 3]) -> f64 + 'a, f64) {
        let coarse = &self.coarse;
        let [nx, ny, _] = coarse.dims;
        let to_go = move |v: [usize; 3]| {
            let c = v.map(|a| a / self.factor);
            match self.tenths[c[0] + nx * (c[1] + ny * c[2])] {
                u32::MAX => f64::INFINITY,
                t => t as f64 * 0.1 * coarse.resolution + fine.center(v).distance(coarse.center(c)),
            }
        };
        (to_go, coarse.half_diagonal())
    }
}
