//! The voxel grid: storage in bricks, marking the obstacles, the walks
//! of points and segments, and the reach of a segment.

use rayon::prelude::*;

use crate::geometry::{Aabb, Vec3};
use super::obstacles::{Obstacle, ObstacleSet};
use super::{Clearance, CollisionWorld};

/// Side of a brick of voxels stored together.
pub(super) const BRICK: usize = 8;

/// Slack against rounding in the marking test and the traversal.
pub(super) const EPS: f64 = 1e-9;

/// Slack of `Clearance::Exact`'s test, wider for parry's iterative
/// distances (oriented boxes, meshes): it only ever blocks more.
const EXACT_EPS: f64 = 1e-6;

#[derive(Debug)]
pub struct VoxelGrid {
    /// Minimum corner of voxel (0, 0, 0).
    pub origin: Vec3,
    pub resolution: f64,
    pub dims: [usize; 3],
    /// The flight volume; points outside it are blocked.
    pub bounds: Aabb,
    /// One bit per voxel, set = occupied, in 8 x 8 x 8 bricks of one cache
    /// line each: a segment's walk touches a few lines instead of one per
    /// voxel, and a 30 x 30 x 5 m grid fits in the L2 cache.
    pub(super) cells: Vec<u64>,
    /// Bricks along x, y, z.
    pub(super) bricks: [usize; 3],
    /// Which grid this is and how many times a voxel was set since it was
    /// made: two grids with the same stamp hold the same voxels, so a
    /// planner can keep what it derived from one until the stamp changes.
    pub(super) stamp: (u64, u64),
}

impl Clone for VoxelGrid {
    /// A copy is another grid: changed apart from the original, it must not
    /// share its stamp.
    fn clone(&self) -> Self {
        Self { cells: self.cells.clone(), stamp: new_stamp(), ..*self }
    }
}

/// Tells grids apart for `VoxelGrid::stamp`.
static GRIDS_MADE: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

pub(super) fn new_stamp() -> (u64, u64) {
    (GRIDS_MADE.fetch_add(1, std::sync::atomic::Ordering::Relaxed), 0)
}

#[derive(Debug, thiserror::Error)]
pub enum GridError {
    #[error("grid resolution must be positive and finite, got {0}")]
    BadResolution(f64),
    #[error("flight volume must have positive size, got min {min:?} max {max:?}")]
    BadBounds { min: [f64; 3], max: [f64; 3] },
    #[error("the grid would have {0} voxels (over 2e9); use a coarser resolution")]
    TooLarge(u128),
}

/// Bit of offset `d` (each coordinate -1, 0 or 1) in a 3 x 3 x 3
/// neighbourhood mask (`VoxelGrid::occupied_around`).
#[inline]
pub(crate) fn bit(d: [i64; 3]) -> u32 {
    1 << ((d[0] + 1) + 3 * (d[1] + 1) + 9 * (d[2] + 1))
}

impl VoxelGrid {
    /// A grid of `dims` voxels from `origin` whose occupied voxels are
    /// exactly `occupied` (voxels, not linear indices, so callers need not
    /// know the layout).
    pub fn from_voxels(dims: [usize; 3], origin: Vec3, resolution: f64, occupied: &[[usize; 3]]) -> Result<Self, String> {
        let max = origin + Vec3::new(dims[0] as f64, dims[1] as f64, dims[2] as f64) * resolution;
        let mut grid = Self::empty(Aabb::new(origin, max), resolution).map_err(|e| e.to_string())?;
        if grid.dims != dims {
            return Err(format!("dims {dims:?} give a grid of {:?} voxels (rounding)", grid.dims));
        }
        for &v in occupied {
            if (0..3).any(|a| v[a] >= dims[a]) {
                return Err(format!("voxel {v:?} is outside the grid of {dims:?} voxels"));
            }
            grid.set_occupied(v, true);
        }
        Ok(grid)
    }

    /// Whether `other` lies over the same voxels and blocks the same ones
    /// (whatever their stamps).
    pub fn same_voxels(&self, other: &Self) -> bool {
        (self.origin, self.resolution, self.dims, self.bounds) == (other.origin, other.resolution, other.dims, other.bounds)
            && self.cells == other.cells
    }

    /// A grid over the same voxels and volume with every voxel free.
    pub fn cleared(&self) -> Self {
        Self { cells: vec![0; self.cells.len()], stamp: new_stamp(), ..*self }
    }

    /// An all-free grid covering `bounds`, voxel (0, 0, 0) at `bounds.min`.
    pub fn empty(bounds: Aabb, resolution: f64) -> Result<Self, GridError> {
        Self::with_origin(bounds, resolution, bounds.min)
    }

    /// An all-free grid covering `bounds` on the lattice of `resolution`
    /// through the world origin, as OctoMap's voxels are, so that a map
    /// voxel and a grid voxel are the same cell.
    pub fn aligned(bounds: Aabb, resolution: f64) -> Result<Self, GridError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(GridError::BadResolution(resolution));
        }
        let origin = (bounds.min / resolution).floor() * resolution;
        Self::with_origin(bounds, resolution, origin)
    }

    fn with_origin(bounds: Aabb, resolution: f64, origin: Vec3) -> Result<Self, GridError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(GridError::BadResolution(resolution));
        }
        let ext = bounds.extent();
        if !(ext.is_finite() && ext.min_element() > 0.0) {
            return Err(GridError::BadBounds {
                min: bounds.min.to_array(),
                max: bounds.max.to_array(),
            });
        }
        let span = bounds.max - origin;
        let n = |e: f64| ((e / resolution - EPS).ceil() as usize).max(1);
        let dims = [n(span.x), n(span.y), n(span.z)];
        let total = dims.iter().map(|&d| d as u128).product::<u128>();
        if total > 2_000_000_000 {
            return Err(GridError::TooLarge(total));
        }
        let bricks = dims.map(|d| d.div_ceil(BRICK));
        Ok(Self {
            origin,
            resolution,
            dims,
            bounds,
            cells: vec![0; bricks.iter().product::<usize>() * BRICK],
            bricks,
            stamp: new_stamp(),
        })
    }

    /// Rasterise `obstacles` inflated by the vehicle `radius` (the box
    /// rasteriser, `from_obstacles_with` in `world::boxes`).
    pub fn from_obstacles(
        obstacles: &ObstacleSet,
        bounds: Aabb,
        resolution: f64,
        radius: f64,
    ) -> Result<Self, GridError> {
        Self::from_obstacles_with(obstacles, bounds, resolution, radius, Clearance::Centre)
    }

    /// Each obstacle's voxels by their exact distance to it, one obstacle
    /// at a time: the plain rule the box rasteriser's tests hold it to.
    #[cfg(test)]
    pub(crate) fn one_by_one(
        obstacles: &ObstacleSet,
        bounds: Aabb,
        resolution: f64,
        radius: f64,
        clearance: Clearance,
    ) -> Result<Self, GridError> {
        let grid = Self::empty(bounds, resolution)?;
        let reach = grid.reach(radius, clearance);
        Ok(grid.mark_parallel(&obstacles.obstacles, |grid, o| {
            let mut hits = Vec::new();
            let Some((lo, hi)) = grid.voxel_range(&o.aabb.grown(reach)) else {
                return hits;
            };
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        if grid.blocks(o, [x, y, z], radius, clearance) {
                            hits.push([x, y, z]);
                        }
                    }
                }
            }
            hits
        }))
    }

    /// How far from an obstacle a voxel centre may be blocked under
    /// `clearance` (the bound of the voxels to test).
    pub(crate) fn reach(&self, radius: f64, clearance: Clearance) -> f64 {
        match clearance {
            Clearance::Centre => radius + self.half_diagonal() + EPS,
            Clearance::Exact => radius + self.half_diagonal() + EXACT_EPS,
        }
    }

    /// Whether obstacle `o` blocks voxel `v` for a vehicle of `radius`.
    #[inline]
    pub(crate) fn blocks(&self, o: &Obstacle, v: [usize; 3], radius: f64, clearance: Clearance) -> bool {
        match clearance {
            Clearance::Centre => o.distance_to_point(self.center(v)) <= radius + self.half_diagonal() + EPS,
            Clearance::Exact => o.distance_to_aabb(&self.voxel_box(v)) <= radius + EXACT_EPS,
        }
    }

    /// The cube of voxel `v`.
    pub fn voxel_box(&self, v: [usize; 3]) -> Aabb {
        let min = self.origin + Vec3::new(v[0] as f64, v[1] as f64, v[2] as f64) * self.resolution;
        Aabb::new(min, min + Vec3::splat(self.resolution))
    }

    /// The grid with, in addition, every voxel that `hits(grid, part)`
    /// returns for some part marked occupied; the parts are rasterised in
    /// parallel against the unchanged grid.
    pub(crate) fn mark_parallel<T: Sync>(
        mut self,
        parts: &[T],
        hits: impl Fn(&Self, &T) -> Vec<[usize; 3]> + Sync,
    ) -> Self {
        let marked: Vec<Vec<[usize; 3]>> = parts.par_iter().map(|p| hits(&self, p)).collect();
        for v in marked.into_iter().flatten() {
            self.set_occupied(v, true);
        }
        self
    }

    pub fn half_diagonal(&self) -> f64 {
        0.5 * self.resolution * 3f64.sqrt()
    }

    pub fn center(&self, v: [usize; 3]) -> Vec3 {
        self.origin
            + (Vec3::new(v[0] as f64, v[1] as f64, v[2] as f64) + Vec3::splat(0.5)) * self.resolution
    }

    /// Word index in `cells` and bit mask of voxel `v`.
    #[inline]
    pub(super) fn slot(&self, v: [usize; 3]) -> (usize, u64) {
        let brick = (v[0] / BRICK) + self.bricks[0] * ((v[1] / BRICK) + self.bricks[1] * (v[2] / BRICK));
        (brick * BRICK + v[2] % BRICK, 1u64 << ((v[0] % BRICK) + BRICK * (v[1] % BRICK)))
    }

    /// Whether voxel `v` (inside the grid) is occupied.
    #[inline]
    pub fn occupied(&self, v: [usize; 3]) -> bool {
        let (w, bit) = self.slot(v);
        self.cells[w] & bit != 0
    }

    /// The occupied voxels of the 3 x 3 x 3 block around `v` as 27 bits
    /// (`bit` of each offset),
    /// x fastest, then y, then z, read as three 3 x 3 squares of three
    /// words; `None` unless the block lies in the grid and its x and y in
    /// `v`'s brick.
    #[inline]
    pub(crate) fn occupied_around(&self, v: [usize; 3]) -> Option<u32> {
        let (x, y) = (v[0] % BRICK, v[1] % BRICK);
        if !(1..BRICK - 1).contains(&x) || !(1..BRICK - 1).contains(&y) || v[2] == 0 || v[2] + 1 >= self.dims[2] {
            return None;
        }
        let shift = x - 1 + BRICK * (y - 1);
        let mut out = 0;
        for dz in 0..3 {
            let square = self.cells[self.slot([v[0], v[1], v[2] + dz - 1]).0] >> shift;
            let rows = (square & 7) | (square >> (BRICK - 3) & 7 << 3) | (square >> (2 * BRICK - 6) & 7 << 6);
            out |= (rows as u32) << (9 * dz);
        }
        Some(out)
    }

    /// See the `stamp` field.
    pub fn stamp(&self) -> (u64, u64) {
        self.stamp
    }

    pub fn set_occupied(&mut self, v: [usize; 3], occupied: bool) {
        self.stamp.1 += 1;
        let (w, bit) = self.slot(v);
        if occupied {
            self.cells[w] |= bit;
        } else {
            self.cells[w] &= !bit;
        }
    }

    /// Sets the voxels `v + (i, 0, 0)` for each bit `i` of `mask`, all in
    /// `v`'s brick (`v[0] % 8` plus the highest bit below 8): one word of
    /// the bitset.
    #[inline]
    pub(crate) fn set_occupied_mask(&mut self, v: [usize; 3], mask: u64, occupied: bool) {
        debug_assert!(mask < 1 << (BRICK - v[0] % BRICK));
        self.stamp.1 += 1;
        let (w, first) = self.slot(v);
        let bits = mask * first;
        if occupied {
            self.cells[w] |= bits;
        } else {
            self.cells[w] &= !bits;
        }
    }

    /// The voxel holding `p`, unclamped (may lie outside the grid).
    #[inline]
    pub fn voxel_of(&self, p: Vec3) -> [i64; 3] {
        let q = (p - self.origin) / self.resolution;
        [q.x.floor() as i64, q.y.floor() as i64, q.z.floor() as i64]
    }

    /// Inclusive voxel index range covering a box, clamped to the grid.
    pub fn voxel_range(&self, b: &Aabb) -> Option<([usize; 3], [usize; 3])> {
        let lo = self.voxel_of(b.min);
        let hi = self.voxel_of(b.max);
        let mut l = [0usize; 3];
        let mut h = [0usize; 3];
        for a in 0..3 {
            let max = self.dims[a] as i64 - 1;
            if hi[a] < 0 || lo[a] > max {
                return None;
            }
            l[a] = lo[a].clamp(0, max) as usize;
            h[a] = hi[a].clamp(0, max) as usize;
        }
        Some((l, h))
    }

    #[inline]
    fn occupied_voxel(&self, v: [i64; 3]) -> bool {
        if v.iter().zip(self.dims).any(|(&c, d)| c < 0 || c >= d as i64) {
            return true;
        }
        self.occupied([v[0] as usize, v[1] as usize, v[2] as usize])
    }

    pub fn occupied_count(&self) -> usize {
        self.cells.iter().map(|w| w.count_ones() as usize).sum()
    }

    pub fn in_grid(&self, v: [i64; 3]) -> bool {
        v.iter().zip(self.dims).all(|(&c, d)| c >= 0 && c < d as i64)
    }

    /// Exact voxel traversal (Amanatides & Woo) of segment `a`-`b`: true when
    /// every voxel it crosses is free. The step count per axis is fixed in
    /// advance, so rounding can never make the walk overshoot or loop, and
    /// the walk stays in the index box of its end voxels: bounds are checked
    /// there only.
    fn traverse_free(&self, a: Vec3, b: Vec3) -> bool {
        let start = self.voxel_of(a);
        let end = self.voxel_of(b);
        if !(self.in_grid(start) && self.in_grid(end)) {
            return false;
        }
        let mut v = start.map(|c| c as usize);
        if self.occupied(v) {
            return false;
        }
        let d = b - a;
        let mut remaining = [0i64; 3];
        let mut step = [0i64; 3];
        let mut t_max = [f64::INFINITY; 3];
        let mut t_delta = [f64::INFINITY; 3];
        for axis in 0..3 {
            let delta = end[axis] - start[axis];
            remaining[axis] = delta.abs();
            step[axis] = delta.signum();
            // delta != 0 implies d[axis] != 0: equal coordinates floor alike.
            if delta != 0 {
                let boundary = self.origin[axis]
                    + (start[axis] + (delta > 0) as i64) as f64 * self.resolution;
                t_max[axis] = (boundary - a[axis]) / d[axis];
                t_delta[axis] = self.resolution / d[axis].abs();
            }
        }
        let total: i64 = remaining.iter().sum();
        for _ in 0..total {
            let first = (t_max[1] < t_max[0]) as usize;
            let axis = if t_max[2] < t_max[first] { 2 } else { first };
            v[axis] = (v[axis] as i64 + step[axis]) as usize;
            remaining[axis] -= 1;
            t_max[axis] = if remaining[axis] == 0 { f64::INFINITY } else { t_max[axis] + t_delta[axis] };
            if self.occupied(v) {
                return false;
            }
        }
        true
    }

    /// Per axis, the voxels `lo..hi` whose centre lies in the flight
    /// volume: the ones a search may enter.
    pub fn enterable(&self) -> ([usize; 3], [usize; 3]) {
        let (mut lo, mut hi) = ([0; 3], [0; 3]);
        for a in 0..3 {
            let centre = |c: usize| self.origin[a] + (c as f64 + 0.5) * self.resolution;
            let inside = |c: usize| (self.bounds.min[a]..=self.bounds.max[a]).contains(&centre(c));
            lo[a] = (0..self.dims[a]).find(|&c| inside(c)).unwrap_or(self.dims[a]);
            hi[a] = (lo[a]..self.dims[a]).rev().find(|&c| inside(c)).map_or(lo[a], |c| c + 1);
        }
        (lo, hi)
    }

    /// How far the vehicle centre can go from `a` towards `b` on this grid:
    /// the largest fraction `t` in [0, 1] found such that `a -> a + t (b - a)`
    /// is `segment_free` (0 when `a` itself is blocked). The walk stops at the
    /// first blocked voxel or where the segment leaves the flight volume, a
    /// hair before that boundary, and the result is checked by the same
    /// `segment_free`, so a caller can fly it.
    pub fn free_reach(&self, a: Vec3, b: Vec3) -> f64 {
        if !self.point_free(a) {
            return 0.0;
        }
        if self.segment_free(a, b) {
            return 1.0;
        }
        let d = b - a;
        let length = d.length();
        let t_out = self.bounds.clip_segment(a, b).map_or(0.0, |(_, t1)| t1);
        let end = a + d * t_out;
        let start = self.voxel_of(a);
        let last = self.voxel_of(end);
        let mut v = start;
        let mut t_max = [f64::INFINITY; 3];
        let mut t_delta = [f64::INFINITY; 3];
        let mut step = [0i64; 3];
        let mut remaining = [0i64; 3];
        for axis in 0..3 {
            let delta = last[axis] - start[axis];
            remaining[axis] = delta.abs();
            step[axis] = delta.signum();
            if delta != 0 {
                let boundary = self.origin[axis] + (start[axis] + (delta > 0) as i64) as f64 * self.resolution;
                t_max[axis] = (boundary - a[axis]) / d[axis];
                t_delta[axis] = self.resolution / d[axis].abs();
            }
        }
        // The t at which the walk enters the first blocked voxel, or leaves;
        // a fixed number of steps per axis, as in `traverse_free`.
        let mut blocked_at = t_out;
        for _ in 0..remaining.iter().sum::<i64>() {
            let first = (t_max[1] < t_max[0]) as usize;
            let axis = if t_max[2] < t_max[first] { 2 } else { first };
            let entry = t_max[axis];
            v[axis] += step[axis];
            remaining[axis] -= 1;
            t_max[axis] = if remaining[axis] == 0 { f64::INFINITY } else { t_max[axis] + t_delta[axis] };
            if self.occupied_voxel(v) {
                blocked_at = entry.min(t_out);
                break;
            }
        }
        // Back off a thousandth of a voxel from the boundary, then make sure.
        let mut t = (blocked_at - 1e-3 * self.resolution / length).max(0.0);
        while t > 0.0 && !self.segment_free(a, a + d * t) {
            t = if t * length < 1e-6 { 0.0 } else { t * 0.5 };
        }
        t
    }

    /// The centre of the free voxel nearest to `p` within `max_distance`
    /// (m), searched in growing cubes around `p`'s voxel; `None` if there is
    /// none. A vehicle the map has closed in (its own voxel blocked) moves
    /// there to plan again.
    pub fn nearest_free(&self, p: Vec3, max_distance: f64) -> Option<Vec3> {
        self.nearest_free_where(p, max_distance, |_| true)
    }

    /// [`Self::nearest_free`] among the free voxels `accept` takes.
    pub fn nearest_free_where(&self, p: Vec3, max_distance: f64, accept: impl Fn([usize; 3]) -> bool) -> Option<Vec3> {
        let c = self.voxel_of(p);
        let reach = (max_distance / self.resolution).ceil().max(0.0) as i64;
        let mut best: Option<(f64, Vec3)> = None;
        for r in 0..=reach {
            // Every voxel at Chebyshev distance r is at least r - 1 voxels away.
            if best.is_some_and(|(d, _)| d < (r - 1) as f64 * self.resolution) {
                break;
            }
            for dz in -r..=r {
                for dy in -r..=r {
                    for dx in -r..=r {
                        if dx.abs().max(dy.abs()).max(dz.abs()) != r {
                            continue;
                        }
                        let v = [c[0] + dx, c[1] + dy, c[2] + dz];
                        if !self.in_grid(v) || self.occupied_voxel(v) {
                            continue;
                        }
                        let u = [v[0] as usize, v[1] as usize, v[2] as usize];
                        let q = self.center(u);
                        let d = q.distance(p);
                        if d <= max_distance && self.bounds.contains(q) && best.is_none_or(|(b, _)| d < b) && accept(u) {
                            best = Some((d, q));
                        }
                    }
                }
            }
        }
        best.map(|(_, q)| q)
    }

    /// The occupancy bits as stored, one word per 8 x 8 voxel layer of a
    /// brick: two states of one grid compare word by word, 64 voxels a step.
    pub fn occupancy_words(&self) -> &[u64] {
        &self.cells
    }

    /// Calls `f(voxel, occupied now)` for every voxel whose occupancy differs
    /// from `previous`, an earlier `occupancy_words()` of a grid of the same
    /// dims.
    pub fn for_each_change(&self, previous: &[u64], mut f: impl FnMut([usize; 3], bool)) {
        for (w, (&now, &before)) in self.cells.iter().zip(previous).enumerate() {
            let mut diff = now ^ before;
            if diff == 0 {
                continue;
            }
            let brick = w / BRICK;
            let base = [
                BRICK * (brick % self.bricks[0]),
                BRICK * ((brick / self.bricks[0]) % self.bricks[1]),
                BRICK * (brick / (self.bricks[0] * self.bricks[1])) + w % BRICK,
            ];
            while diff != 0 {
                let b = diff.trailing_zeros() as usize;
                diff &= diff - 1;
                f([base[0] + b % BRICK, base[1] + b / BRICK, base[2]], now & (1u64 << b) != 0);
            }
        }
    }

    /// Occupancy as a flat array, x fastest then y then z, for inspection
    /// and figures.
    pub fn occupancy_xyz(&self) -> Vec<u8> {
        let [nx, ny, nz] = self.dims;
        let mut out = Vec::with_capacity(nx * ny * nz);
        for z in 0..nz {
            for y in 0..ny {
                out.extend((0..nx).map(|x| self.occupied([x, y, z]) as u8));
            }
        }
        out
    }
}

impl CollisionWorld for VoxelGrid {
    fn bounds(&self) -> Aabb {
        self.bounds
    }

    fn voxels(&self) -> &VoxelGrid {
        self
    }

    fn point_free(&self, p: Vec3) -> bool {
        self.bounds.contains(p) && !self.occupied_voxel(self.voxel_of(p))
    }

    fn segment_free(&self, a: Vec3, b: Vec3) -> bool {
        // The midpoint's voxel first: most blocked roadmap edges are blocked
        // there, and a free one costs one lookup more than the walk.
        self.bounds.contains(a)
            && self.bounds.contains(b)
            && !self.occupied_voxel(self.voxel_of((a + b) * 0.5))
            && self.traverse_free(a, b)
    }

    fn segment_free_within(&self, a: Vec3, b: Vec3, area: &Aabb) -> bool {
        if !(self.bounds.contains(a) && self.bounds.contains(b)) {
            return false;
        }
        match area.clip_segment(a, b) {
            None => true,
            Some((t0, t1)) => {
                let d = b - a;
                self.traverse_free(a + d * t0, a + d * t1)
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests;
