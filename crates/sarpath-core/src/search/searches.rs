//! The searches over the lattice: A*, the flood fill, and the least-score
//! search of the frontier.

use super::lattice::{best_first, Lattice, SearchNodes};
use super::{octile, GridPath, SearchError};
use crate::geometry::Vec3;
use crate::world::VoxelGrid;
/// Optimal 26-connected path between two free voxels (see the module docs).
pub fn astar(grid: &VoxelGrid, start: [usize; 3], goal: [usize; 3]) -> Result<GridPath, SearchError> {
    astar_weighted(grid, start, goal, |_| 1.0)
}

/// A* where a move into voxel `v` costs its length times `weight(v)`, at
/// least 1 everywhere: the cheapest path by that measure, which detours
/// around the voxels weighed up while the detour costs less than their
/// weight. `cost` is the weighted cost.
pub fn astar_weighted(grid: &VoxelGrid, start: [usize; 3], goal: [usize; 3], weight: impl Fn([usize; 3]) -> f64)
                      -> Result<GridPath, SearchError> {
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(start, "start")?;
    let t = lattice.check(goal, "goal")?;
    let w = |j: usize| weight(lattice.coords(j));
    best_first(&lattice, s, t, |v| octile(v, goal), w, &mut SearchNodes::new())
}

/// Whether `goal` can be reached from `start` by 26-connected moves without
/// corner cutting (the A* model). A flood fill with a bitset of visited
/// voxels and an explicit stack: linear in the free voxels reached.
pub fn connected(grid: &VoxelGrid, start: [usize; 3], goal: [usize; 3]) -> Result<bool, SearchError> {
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(start, "start")?;
    let t = lattice.check(goal, "goal")?;
    Ok(flood(&lattice, s, Some(t)).0)
}

/// Flood fill from `s`; stops early at `target`. Returns (target reached,
/// voxels visited, the visited voxels as a bitset over the linear index).
fn flood(lattice: &Lattice, s: usize, target: Option<usize>) -> (bool, usize, Vec<u64>) {
    let mut seen = vec![0u64; lattice.len().div_ceil(64)];
    let mark = |seen: &mut [u64], i: usize| -> bool {
        let (w, b) = (i >> 6, 1u64 << (i & 63));
        let new = seen[w] & b == 0;
        seen[w] |= b;
        new
    };
    mark(&mut seen, s);
    let mut stack = vec![s as u32];
    let mut visited = 1usize;
    while let Some(idx) = stack.pop() {
        let i = idx as usize;
        if Some(i) == target {
            return (true, visited, seen);
        }
        for (j, _) in lattice.successors(lattice.coords(i), i) {
            if mark(&mut seen, j) {
                if Some(j) == target {
                    return (true, visited + 1, seen);
                }
                visited += 1;
                stack.push(j as u32);
            }
        }
    }
    (false, visited, seen)
}

/// Number of free voxels reachable from `start` (its connected component).
pub fn component_size(grid: &VoxelGrid, start: [usize; 3]) -> Result<usize, SearchError> {
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(start, "start")?;
    Ok(flood(&lattice, s, None).1)
}

/// The free voxels reachable from `start` (its connected component): one
/// flag per voxel, x fastest (the order of `VoxelGrid::occupancy_xyz`), so
/// that many candidate goals are tested against one flood fill.
pub fn component(grid: &VoxelGrid, start: [usize; 3]) -> Result<Vec<bool>, SearchError> {
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(start, "start")?;
    let seen = flood(&lattice, s, None).2;
    let n = grid.dims.iter().product::<usize>();
    Ok((0..n).map(|i| seen[i >> 6] >> (i & 63) & 1 == 1).collect())
}

/// Travel cost from `start` to every free voxel it reaches, in tenths of a
/// voxel (`u32::MAX` where it does not reach): Dijkstra over the lattice's
/// moves with their costs rounded to 10, 14 and 17 (1, sqrt 2, sqrt 3; at
/// most 2 % short), so that a circular queue of 18 buckets (Dial 1969)
/// replaces the heap and the whole component costs about a flood fill.
/// The tests' exhaustive oracle of [`least_score`], and the way round to a
/// target (`PlanningMap::frontier_toward`).
pub(crate) fn distances(grid: &VoxelGrid, start: [usize; 3]) -> Result<Vec<u32>, SearchError> {
    const BUCKETS: usize = 18;
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(start, "start")?;
    let mut dist = Costs::new(lattice.len());
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); BUCKETS];
    dist.set(s, 0);
    buckets[0].push(s as u32);
    let (mut queued, mut cost) = (1usize, 0u32);
    while queued > 0 {
        let bucket = std::mem::take(&mut buckets[cost as usize % BUCKETS]);
        queued -= bucket.len();
        for &idx in &bucket {
            let i = idx as usize;
            if dist.get(i) != cost {
                continue; // reached more cheaply since it was queued
            }
            for (j, step) in lattice.successors(lattice.coords(i), i) {
                let d = cost + tenths(step);
                if d < dist.get(j) {
                    dist.set(j, d);
                    buckets[d as usize % BUCKETS].push(j as u32);
                    queued += 1;
                }
            }
        }
        cost += 1;
    }
    Ok((0..lattice.len()).map(|i| dist.get(i)).collect())
}

/// A search's least cost so far per voxel (`u32::MAX`: unreached), held
/// as `u32::MAX - cost` so that the array starts as zeros: the allocator
/// hands those out as untouched pages, and a search pays for the pages it
/// reaches, not for writing the whole grid (64 MB at 16 million voxels).
struct Costs(Vec<u32>);

impl Costs {
    fn new(n: usize) -> Self {
        Self(vec![0; n])
    }

    #[inline]
    fn get(&self, i: usize) -> u32 {
        u32::MAX - self.0[i]
    }

    #[inline]
    fn set(&mut self, i: usize, cost: u32) {
        self.0[i] = u32::MAX - cost;
    }
}

/// A move's cost in tenths of a voxel, rounded: 10, 14 or 17. Its squared
/// length is 1, 2 or 3 within rounding, so truncating it plus a half picks
/// the entry rounding would, without a libm call per move.
#[inline]
fn tenths(step: f64) -> u32 {
    [0, 10, 14, 17][(step * step + 0.5) as usize]
}

/// The reached voxel of least score `weight * travel + to_go(voxel)`
/// among those `accept` takes (of equal scores, the one of least index),
/// `travel` being [`distances`]' cost from `start` in metres: the same
/// voxel as scoring every entry of `distances`, found without reaching the
/// whole component. `to_go` is how far the voxel still is from `target`:
/// the straight line (`straight`), or a longer way round, never shorter
/// than `min(0.9 weight, 1)` of the straight line less `slack` m
/// (`f64::INFINITY`: not a candidate). The search is A* with
/// [`distances`]' integer costs and the integer heuristic
/// `floor(r * |centre - target|)` in tenths of a voxel, `r` the lesser of
/// 0.9 and `1 / weight`. It is consistent (a move's rounded cost is at
/// least 0.9 of its length plus the tenth a floor can lose), so a voxel is
/// taken with its final cost, in order of keys, from a circular queue of
/// buckets as in `distances`; and a key, in metres and times `weight`, less
/// `slack`, never exceeds the score of a voxel reached through it. Once it
/// exceeds the best score found, nothing left can beat that. `accept` is
/// asked only of a voxel that would be the best so far.
pub fn least_score(
    grid: &VoxelGrid,
    start: [usize; 3],
    target: Vec3,
    weight: f64,
    (to_go, slack): (impl Fn([usize; 3]) -> f64, f64),
    mut accept: impl FnMut([usize; 3]) -> bool,
) -> Result<Option<[usize; 3]>, SearchError> {
    // A move raises the key by at most 17 plus 0.9 of its 17.3 tenths plus 1.
    const BUCKETS: usize = 64;
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(start, "start")?;
    let tenth = 0.1 * grid.resolution;
    let r = 0.9f64.min(1.0 / weight);
    let heuristic = |v: [usize; 3]| (r * grid.center(v).distance(target) / tenth) as u32;
    let mut dist = Costs::new(lattice.len());
    let mut buckets: Vec<Vec<(u32, u32)>> = vec![Vec::new(); BUCKETS];
    dist.set(s, 0);
    let mut key = heuristic(start);
    buckets[key as usize % BUCKETS].push((s as u32, 0));
    let mut queued = 1usize;
    let mut best: Option<(f64, usize)> = None;
    while queued > 0 && best.is_none_or(|(b, _)| key as f64 * tenth * weight <= b + slack + 1e-9) {
        while let Some((idx, w)) = buckets[key as usize % BUCKETS].pop() {
            queued -= 1;
            let i = idx as usize;
            if dist.get(i) != w {
                continue; // reached more cheaply since it was queued
            }
            let v = lattice.coords(i);
            let score = weight * (w as f64 * 0.1 * grid.resolution) + to_go(v);
            if score.is_finite() && best.is_none_or(|(b, bi)| score < b || (score == b && i < bi)) && accept(v) {
                best = Some((score, i));
            }
            for (j, step) in lattice.successors(v, i) {
                let d = w + tenths(step);
                if d < dist.get(j) {
                    dist.set(j, d);
                    buckets[(d + heuristic(lattice.coords(j))) as usize % BUCKETS].push((j as u32, d));
                    queued += 1;
                }
            }
        }
        key += 1;
    }
    Ok(best.map(|(_, i)| lattice.coords(i)))
}

/// `least_score`'s `to_go` of the straight line to `target`.
pub fn straight(grid: &VoxelGrid, target: Vec3) -> (impl Fn([usize; 3]) -> f64 + '_, f64) {
    (move |v| grid.center(v).distance(target), 0.0)
}

