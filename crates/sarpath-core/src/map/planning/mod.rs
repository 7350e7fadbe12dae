//! The planners' inflated grid over the flight volume, updated in the same
//! pass as the map, only where a cell's occupancy flipped.
//!
//! Each planning voxel counts the occupied map cells within `radius + half
//! diagonal` of its centre (the grid's own marking rule, through a
//! precomputed Euclidean stencil); a voxel changes only when its count
//! leaves or reaches zero. Counts are kept in hashed bricks aligned with
//! the grid's own, so only the inflated surroundings of occupied cells cost
//! memory, and a stencil row within a brick is one run of counts and one
//! word of the grid's bits.

use crate::geometry::{Aabb, Vec3};
use crate::world::{Clearance, CollisionWorld, VoxelGrid};

use super::bricks::{brick_of, BrickTable, Cursor, CELLS, SIDE};
use super::key::{lattice, Key, TREE_MAX_VAL};
use super::occupancy::{CellChange, Leaf, LogOdds, OccupancyMap, ScanUpdate};
use super::returns::{CellBox, ReturnBound, Returns};
use super::stencil::{exact_run, for_runs, grown_runs, Stencil};
use super::{MapError, Unknown};

mod frontier;
pub use frontier::ToGoal;
use frontier::WaysKept;

/// Counts of cells within reach of each planning voxel, in hashed bricks.
type Counts = BrickTable<[u16; CELLS]>;

/// The bits `i < len` of a row of counts starting at voxel `v` where
/// `test(count)` holds (a missing brick counts zero).
#[inline]
fn row_mask(counts: &Counts, v: [usize; 3], len: usize, test: impl Fn(u16) -> bool) -> u64 {
    let first = count_cell(v);
    match counts.slot(count_brick(v)) {
        Some(s) => counts.get(s)[first..first + len].iter().enumerate().fold(0, |m, (i, &n)| m | (test(n) as u64) << i),
        None if test(0) => (1 << len) - 1,
        None => 0,
    }
}

/// The inflated grid and the counts behind it.
#[derive(Clone, Debug)]
struct Inflation {
    grid: VoxelGrid,
    /// Occupied cells within reach of each voxel.
    counts: Counts,
    /// The last brick of counts used: flips are near each other.
    cursor: Cursor,
    /// With `Unknown::Occupied`: known cells within reach of each voxel; a
    /// voxel is free only when all of its stencil's cells are known.
    known: Counts,
    known_cursor: Cursor,
    stencil: Stencil,
    /// How far (m) from an occupied cell a voxel centre is blocked (along
    /// an axis, with `Clearance::Exact`).
    reach: f64,
    /// The vehicle's radius (m).
    radius: f64,
    /// Map keys of planning voxel (0, 0, 0) and one past the last.
    key_lo: [i32; 3],
    key_hi: [i32; 3],
    unknown: Unknown,
}

impl Inflation {
    fn new(bounds: Aabb, resolution: f64, radius: f64, unknown: Unknown, clearance: Clearance) -> Result<Self, MapError> {
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(MapError::BadRadius(radius));
        }
        let mut grid = VoxelGrid::aligned(bounds, resolution)?;
        let centre_reach = grid.reach(radius, Clearance::Centre);
        let stencil = Stencil::new(clearance, centre_reach, resolution, radius)?;
        let reach = match clearance {
            Clearance::Centre => centre_reach,
            Clearance::Exact => radius + 0.5 * resolution,
        };
        let lattice = (grid.origin / resolution).round();
        let key_lo = [lattice.x, lattice.y, lattice.z].map(|l| l as i64 + TREE_MAX_VAL as i64);
        let key_hi = [0, 1, 2].map(|a| key_lo[a] + grid.dims[a] as i64);
        if key_lo.iter().chain(&key_hi).any(|&k| !(0..=2 * TREE_MAX_VAL as i64).contains(&k)) {
            return Err(MapError::OutsideTree { min: bounds.min.to_array(), max: bounds.max.to_array(), resolution });
        }
        if unknown == Unknown::Occupied {
            let [nx, ny, nz] = grid.dims;
            for z in 0..nz {
                for y in 0..ny {
                    for x in (0..nx).step_by(SIDE) {
                        grid.set_occupied_mask([x, y, z], (1 << (nx - x).min(SIDE)) - 1, true);
                    }
                }
            }
        }
        Ok(Self {
            grid,
            counts: Counts::default(),
            cursor: Cursor::default(),
            known: Counts::default(),
            known_cursor: Cursor::default(),
            stencil,
            reach,
            radius,
            key_lo: key_lo.map(|k| k as i32),
            key_hi: key_hi.map(|k| k as i32),
            unknown,
        })
    }

    fn count(&self, v: [usize; 3]) -> u16 {
        self.counts.slot(count_brick(v)).map_or(0, |s| self.counts.get(s)[count_cell(v)])
    }

    /// Whether a voxel is blocked only by unknown space within reach.
    fn unseen(&self, v: [usize; 3]) -> bool {
        self.unknown == Unknown::Occupied && self.count(v) == 0 && self.grid.occupied(v)
    }

    /// The map cell of voxel `v`.
    fn key_of(&self, v: [usize; 3]) -> Key {
        [0, 1, 2].map(|a| (v[a] as i32 + self.key_lo[a]) as u16)
    }

    /// Map cell `key` in voxel coordinates (it may lie outside the grid).
    fn cell(&self, key: Key) -> [i32; 3] {
        [0, 1, 2].map(|a| key[a] as i32 - self.key_lo[a])
    }

    /// Adds (`occupied`) or removes the occupied cell `key` from the counts
    /// of the voxels within reach, row by row: a row is one run of counts
    /// and one word of the grid's bits. With `Clearance::Exact`, the cell
    /// counts as the box `part` of it.
    fn apply(&mut self, key: Key, occupied: bool, part: CellBox) {
        self.tally(key, occupied, part, None);
    }

    /// Adds the voxels the grown box `new` of occupied cell `key` reaches
    /// that its box `old` did not.
    fn regrow(&mut self, key: Key, old: CellBox, new: CellBox) {
        self.tally(key, true, new, Some(old));
    }

    /// `apply`, or with `old` only the runs `part` adds to `old`'s.
    fn tally(&mut self, key: Key, occupied: bool, part: CellBox, old: Option<CellBox>) {
        let (c, dims) = (self.cell(key), self.grid.dims);
        let full = self.stencil.cells;
        let unknown_blocks = self.unknown == Unknown::Occupied;
        let (counts, cursor, grid, known) = (&mut self.counts, &mut self.cursor, &mut self.grid, &self.known);
        let mut count = |v: [usize; 3], len: usize| {
            let slot = cursor.slot_or_insert_with(counts, count_brick(v), || [0; CELLS]);
            let first = count_cell(v);
            let row = &mut counts.get_mut(slot)[first..first + len];
            if occupied {
                row.iter_mut().for_each(|n| *n += 1);
                grid.set_occupied_mask(v, (1 << len) - 1, true);
                return;
            }
            let mut emptied = 0u64;
            for (i, n) in row.iter_mut().enumerate() {
                *n -= 1;
                emptied |= ((*n == 0) as u64) << i;
            }
            if emptied != 0 && unknown_blocks {
                emptied &= row_mask(known, v, len, |n| n == full);
            }
            if emptied != 0 {
                grid.set_occupied_mask(v, emptied, false);
            }
        };
        match (self.stencil.exact_r2, old) {
            (Some(r2), Some(old)) => {
                let (units, was) = (part.units(), old.units());
                let run = |dy, dz| grown_runs(exact_run(was, r2, dy, dz), exact_run(units, r2, dy, dz));
                for_runs(c, self.stencil.margin, dims, run, &mut count);
            }
            (Some(r2), None) if part != CellBox::WHOLE => {
                let units = part.units();
                for_runs(c, self.stencil.margin, dims, |dy, dz| [exact_run(units, r2, dy, dz), None], &mut count);
            }
            _ => self.stencil.rows(c, dims, &mut count),
        }
    }

    /// Counts cell `key`, seen for the first time, as known for the voxels
    /// within reach; those whose whole stencil is now known and holds no
    /// occupied cell open.
    fn see(&mut self, key: Key) {
        let (c, dims) = (self.cell(key), self.grid.dims);
        let full = self.stencil.cells;
        self.stencil.rows(c, dims, |v, len| {
            let slot = self.known_cursor.slot_or_insert_with(&mut self.known, count_brick(v), || [0; CELLS]);
            let first = count_cell(v);
            let mut complete = 0u64;
            for (i, n) in self.known.get_mut(slot)[first..first + len].iter_mut().enumerate() {
                *n += 1;
                complete |= ((*n == full) as u64) << i;
            }
            if complete != 0 {
                complete &= row_mask(&self.counts, v, len, |n| n == 0);
                self.grid.set_occupied_mask(v, complete, false);
            }
        });
    }

    /// The part of `leaf` within the grid grown by `grow` cells, as
    /// inclusive key ranges.
    fn overlap(&self, leaf: &Leaf, grow: i32) -> Option<([i32; 3], [i32; 3])> {
        let side = leaf.side() as i32;
        let lo = [0, 1, 2].map(|a| (leaf.key[a] as i32).max(self.key_lo[a] - grow));
        let hi = [0, 1, 2].map(|a| (leaf.key[a] as i32 + side - 1).min(self.key_hi[a] - 1 + grow));
        (0..3).all(|a| lo[a] <= hi[a]).then_some((lo, hi))
    }
}

/// The brick of counts holding voxel `v`.
#[inline]
fn count_brick(v: [usize; 3]) -> u64 {
    brick_of(v.map(|c| c as u16))
}

/// A voxel's place in its brick of counts, x fastest: a run along x is a
/// run of counts, as it is a run of bits in one word of the grid.
#[inline]
fn count_cell(v: [usize; 3]) -> usize {
    (v[0] & 7) | (v[1] & 7) << 3 | (v[2] & 7) << 6
}

/// Every cell of an inclusive key box, x fastest.
fn cells_of(lo: [i32; 3], hi: [i32; 3]) -> impl Iterator<Item = Key> {
    (lo[2]..=hi[2]).flat_map(move |z| {
        (lo[1]..=hi[1]).flat_map(move |y| (lo[0]..=hi[0]).map(move |x| [x as u16, y as u16, z as u16]))
    })
}

/// The map of record and the planners' inflated grid, kept in step.
#[derive(Clone, Debug)]
pub struct PlanningMap {
    map: OccupancyMap,
    inflation: Inflation,
    /// With `Clearance::Exact`: the box of the returns in each cell.
    returns: Option<Returns>,
    changes: Vec<CellChange>,
    /// While kept (`keep_journal`): the cells whose occupancy flipped, in
    /// the order the scans flipped them, for a flight's recorder.
    journal: Option<Vec<(Key, bool)>>,
    /// The last ways round to a goal (`way_round`), kept while the coarse
    /// grid they were found on holds: most scans change no coarse voxel.
    ways: WaysKept,
}

impl PlanningMap {
    /// An empty map and an all-free (or, with `Unknown::Occupied`, all
    /// blocked) grid over `bounds`, on the map's lattice.
    pub fn new(
        bounds: Aabb,
        resolution: f64,
        radius: f64,
        log_odds: LogOdds,
        unknown: Unknown,
    ) -> Result<Self, MapError> {
        Self::from_map(OccupancyMap::new(resolution, log_odds)?, bounds, radius, unknown)
    }

    /// The grid over `bounds` for a map that already holds cells (read
    /// from a file).
    pub fn from_map(map: OccupancyMap, bounds: Aabb, radius: f64, unknown: Unknown) -> Result<Self, MapError> {
        Self::with_clearance(map, bounds, radius, unknown, Clearance::Centre, ReturnBound::default())
    }

    /// `from_map` with the rule that blocks voxels: with
    /// `Clearance::Exact`, the cells' boxes of returns are inflated, each
    /// return taken as the points within `bound` of it (a map read from a
    /// file has none: its cells are whole).
    pub fn with_clearance(
        map: OccupancyMap,
        bounds: Aabb,
        radius: f64,
        unknown: Unknown,
        clearance: Clearance,
        bound: ReturnBound,
    ) -> Result<Self, MapError> {
        if !bound.valid() {
            return Err(MapError::BadReturnBound(bound.range, bound.metres, bound.per_metre));
        }
        let mut inflation = Inflation::new(bounds, map.resolution(), radius, unknown, clearance)?;
        let margin = inflation.stencil.margin;
        for leaf in map.leaves() {
            let occupied = map.log_odds.is_occupied(leaf.value);
            if !(occupied || unknown == Unknown::Occupied) {
                continue;
            }
            if let Some((lo, hi)) = inflation.overlap(&leaf, margin) {
                for cell in cells_of(lo, hi) {
                    if occupied {
                        inflation.apply(cell, true, CellBox::WHOLE);
                    }
                    if unknown == Unknown::Occupied {
                        inflation.see(cell);
                    }
                }
            }
        }
        let returns = (clearance == Clearance::Exact).then(|| Returns::new(bound));
        Ok(Self { map, inflation, returns, changes: Vec::new(), journal: None, ways: WaysKept::default() })
    }

    pub fn map(&self) -> &OccupancyMap {
        &self.map
    }

    pub fn grid(&self) -> &VoxelGrid {
        &self.inflation.grid
    }

    pub fn unknown(&self) -> Unknown {
        self.inflation.unknown
    }

    /// Insert one scan (world frame, float points, as OctoMap receives it)
    /// into the map and the grid.
    pub fn insert(&mut self, origin: [f32; 3], points: &[[f32; 3]], max_range: f64, discretize: bool) -> ScanUpdate {
        let track_known = self.inflation.unknown == Unknown::Occupied;
        let regrown = self.returns.as_mut().map(|r| r.add_scan(&self.map, origin, points, max_range, discretize));
        let mut changes = std::mem::take(&mut self.changes);
        let update = self.map.insert_scan(origin, points, max_range, discretize, track_known, &mut changes);
        self.follow(&changes);
        self.changes = changes;
        // A return only raises a cell's odds: a cell occupied before the
        // scan that a return grew is occupied after it.
        for r in regrown.into_iter().flatten() {
            self.inflation.regrow(r.key, r.old, r.new);
        }
        update
    }

    /// Start (or stop and drop) the journal of the cells whose occupancy
    /// flips. Off, the scans pay nothing for it.
    pub fn keep_journal(&mut self, on: bool) {
        self.journal = on.then(Vec::new);
    }

    /// The cells whose occupancy flipped since the last call (their key,
    /// and whether they became occupied), oldest first; empty when no
    /// journal is kept.
    pub fn take_journal(&mut self) -> Vec<(Key, bool)> {
        self.journal.as_mut().map(std::mem::take).unwrap_or_default()
    }

    /// Brings the grid up to date with the map's changed cells.
    fn follow(&mut self, changes: &[CellChange]) {
        for c in changes {
            if c.was_occupied != c.occupied {
                if let Some(journal) = self.journal.as_mut() {
                    journal.push((c.key, c.occupied));
                }
                let part = self.returns.as_ref().map_or(CellBox::WHOLE, |r| r.of(c.key));
                self.inflation.apply(c.key, c.occupied, part);
                if !c.occupied {
                    if let Some(r) = self.returns.as_mut() {
                        r.forget(c.key);
                    }
                }
            }
            if !c.was_known && self.inflation.unknown == Unknown::Occupied {
                self.inflation.see(c.key);
            }
        }
    }

    /// Marks as seen free (one free update each, as OctoMap's
    /// `updateNode(key, false)`) every unknown cell within reach of the
    /// centre of `p`'s voxel, so that a vehicle at rest there may plan where
    /// unknown space blocks. For the start only: the start is checked free
    /// of every true obstacle to that reach (its voxel is free on the true
    /// grid), so this claims nothing the scene does not guarantee. Returns
    /// the cells it marked.
    pub fn seen_free_around(&mut self, p: Vec3) -> Vec<Key> {
        let v = self.grid().voxel_of(p);
        if !self.grid().in_grid(v) {
            return Vec::new();
        }
        let centre = self.inflation.key_of(v.map(|c| c as usize)).map(|k| k as i32);
        let s = &self.inflation.stencil;
        let side = 2 * s.margin + 1;
        let mut keys = Vec::new();
        for dz in -s.margin..=s.margin {
            for dy in -s.margin..=s.margin {
                let w = s.half_widths[((dz + s.margin) * side + dy + s.margin) as usize];
                for dx in -w..=w {
                    let k = [centre[0] + dx, centre[1] + dy, centre[2] + dz];
                    if k.iter().all(|&a| (0..=2 * TREE_MAX_VAL as i32).contains(&a)) {
                        keys.push(k.map(|a| a as u16));
                    }
                }
            }
        }
        keys.retain(|&k| !self.map.is_known(k));
        let mut changes = std::mem::take(&mut self.changes);
        self.map.update_free(&keys, self.inflation.unknown == Unknown::Occupied, &mut changes);
        self.follow(&changes);
        self.changes = changes;
        keys
    }

    /// The centre of the nearest voxel within `max_distance` (m) that is free
    /// and was seen free, for a vehicle the map has closed in: where unknown
    /// space counts as free, the nearest free voxel may be one no beam has
    /// crossed, and an obstacle for all the map knows.
    pub fn nearest_seen_free(&self, p: Vec3, max_distance: f64) -> Option<Vec3> {
        let grid = self.grid();
        grid.nearest_free_where(p, max_distance, |v| self.map.is_known(self.inflation.key_of(v)))
    }

    /// Lattice indices (OctoMap key minus 32768) of the occupied map cells
    /// inside the planning grid, z slowest then y then x.
    /// `None` when the allocator refuses the room (a map read from a file
    /// can hold occupied leaves far larger than the grid's surface).
    pub fn occupied_lattice(&self) -> Option<Vec<[i64; 3]>> {
        let occupied = || {
            let lo = &self.map.log_odds;
            self.map.leaves().filter(|l| lo.is_occupied(l.value)).filter_map(|l| self.inflation.overlap(&l, 0))
        };
        let n: u64 = occupied().map(|(lo, hi)| (0..3).map(|a| (hi[a] - lo[a] + 1) as u64).product::<u64>()).sum();
        let mut out: Vec<[i64; 3]> = Vec::new();
        out.try_reserve_exact(usize::try_from(n).ok()?).ok()?;
        for (lo, hi) in occupied() {
            out.extend(cells_of(lo, hi).map(lattice));
        }
        out.sort_unstable_by_key(|k| [k[2], k[1], k[0]]);
        Some(out)
    }
}

impl CollisionWorld for PlanningMap {
    fn bounds(&self) -> Aabb {
        self.inflation.grid.bounds()
    }
    fn point_free(&self, p: Vec3) -> bool {
        self.inflation.grid.point_free(p)
    }
    fn segment_free(&self, a: Vec3, b: Vec3) -> bool {
        self.inflation.grid.segment_free(a, b)
    }
    fn segment_free_within(&self, a: Vec3, b: Vec3, area: &Aabb) -> bool {
        self.inflation.grid.segment_free_within(a, b, area)
    }
    fn voxels(&self) -> &VoxelGrid {
        &self.inflation.grid
    }
    fn unseen(&self, v: [usize; 3]) -> bool {
        self.inflation.unknown == Unknown::Free && !self.map.is_known(self.inflation.key_of(v))
    }
    fn has_unseen(&self) -> bool {
        self.inflation.unknown == Unknown::Free
    }
    fn inflation(&self) -> f64 {
        self.inflation.reach
    }
}

#[cfg(test)]
mod tests;
