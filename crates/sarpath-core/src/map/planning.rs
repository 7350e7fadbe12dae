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
use crate::search;
use crate::world::{Clearance, CollisionWorld, VoxelGrid};

use super::bricks::{brick_of, BrickTable, Cursor, CELLS, SIDE};
use super::key::{lattice, Key, TREE_MAX_VAL};
use super::occupancy::{CellChange, Leaf, LogOdds, OccupancyMap, ScanUpdate};
use super::returns::{CellBox, ReturnBound, Returns};
use super::stencil::{exact_run, for_runs, grown_runs, Stencil};
use super::{MapError, Unknown};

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
        Ok(Self { map, inflation, returns, changes: Vec::new() })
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

    /// Brings the grid up to date with the map's changed cells.
    fn follow(&mut self, changes: &[CellChange]) {
        for c in changes {
            if c.was_occupied != c.occupied {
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

    /// On a grid where unknown space blocks: the free voxel reachable from
    /// `start` that borders unknown space (a frontier) with the least
    /// straight-line distance to `goal` plus half the way there from
    /// `start`, as a point: flying there shows more of the way to a goal no
    /// path reaches yet. Counting the way there keeps the vehicle on the
    /// frontier it is exploring instead of crossing the site to one a little
    /// nearer the goal each time the map grows; counting it in full would
    /// make the frontier nearest the vehicle win whenever it lies towards
    /// the goal (way plus distance left is least at the start itself).
    /// `None` without one (or where unknown space is free).
    pub fn frontier_toward(&self, start: Vec3, goal: Vec3) -> Option<Vec3> {
        if self.inflation.unknown != Unknown::Occupied {
            return None;
        }
        let grid = self.grid();
        let s = search::voxel_at(grid, start, "start").ok()?;
        let unseen = |v: [usize; 3]| self.inflation.unseen(v);
        let borders = |v: [usize; 3]| {
            (0..3).any(|a| {
                [-1i64, 1].iter().any(|&d| {
                    let mut n = v.map(|c| c as i64);
                    n[a] += d;
                    grid.in_grid(n) && unseen(n.map(|c| c as usize))
                })
            })
        };
        let v = search::least_score(grid, s, goal, 0.5, borders).ok()??;
        Some(grid.center(v))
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
mod tests {
    use super::*;
    use crate::map::key::point_key;
    use proptest::prelude::*;

    fn map(unknown: Unknown) -> PlanningMap {
        let b = Aabb::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(6.0, 6.0, 3.0));
        PlanningMap::new(b, 0.1, 0.3, LogOdds::octomap_default(), unknown).unwrap()
    }

    #[test]
    fn the_inflation_is_the_radius_and_half_a_voxel_diagonal() {
        let reach = 0.3 + 0.05 * 3f64.sqrt();
        assert!((map(Unknown::Free).inflation() - reach).abs() < 1e-6);
        assert!(map(Unknown::Free).has_unseen() && !map(Unknown::Occupied).has_unseen());
    }

    #[test]
    fn a_wall_scan_marks_the_wall_and_inflates_it() {
        let mut m = map(Unknown::Free);
        let origin = [1.0f32, 3.0, 1.5];
        let points: Vec<[f32; 3]> = (0..50).map(|i| [4.05f32, 2.0 + i as f32 * 0.04, 1.5]).collect();
        let u = m.insert(origin, &points, 30.0, false);
        assert!(u.became_occupied > 0 && u.free_updates > 0);
        let occ = m.occupied_lattice().unwrap();
        assert!(occ.iter().all(|k| k[0] == 40));
        // Inflated by 0.3 m: a point 0.25 m in front of the wall is blocked,
        // the sensor's own position is free.
        assert!(!m.point_free(Vec3::new(3.8, 3.0, 1.55)));
        assert!(m.point_free(Vec3::new(1.0, 3.0, 1.5)));
        // Beams along the same directions ending beyond the wall clear it.
        let through: Vec<[f32; 3]> = points
            .iter()
            .map(|p| [origin[0] + (p[0] - origin[0]) * 1.4, origin[1] + (p[1] - origin[1]) * 1.4, p[2]])
            .collect();
        for _ in 0..10 {
            m.insert(origin, &through, 30.0, false);
        }
        assert!(m.occupied_lattice().unwrap().iter().all(|k| k[0] == 52));
        assert!(m.point_free(Vec3::new(3.8, 3.0, 1.55)));
    }

    #[test]
    fn only_a_map_that_takes_unknown_space_free_calls_a_voxel_unseen() {
        let voxel = |m: &PlanningMap, p: Vec3| m.grid().voxel_of(p).map(|c| c as usize);
        for unknown in [Unknown::Free, Unknown::Occupied] {
            let mut m = map(unknown);
            let (on_the_beam, far) = (voxel(&m, Vec3::new(2.05, 3.05, 1.55)), voxel(&m, Vec3::new(5.5, 5.5, 2.5)));
            let before = m.unseen(on_the_beam);
            m.insert([1.0, 3.0, 1.5], &[[4.05, 3.0, 1.5]], 30.0, false);
            let expected = unknown == Unknown::Free;
            assert_eq!((before, m.unseen(on_the_beam), m.unseen(far)), (expected, false, expected), "{unknown:?}");
        }
    }

    #[test]
    fn the_grid_s_stamp_changes_with_every_scan_that_changes_it() {
        // Planners keep what they derived from the grid (a coarse map, the
        // last plan) while its stamp holds: a scan that blocks or clears
        // voxels must change it, one that changes nothing need not.
        let mut m = map(Unknown::Free);
        let origin = [1.0f32, 3.0, 1.5];
        let wall: Vec<[f32; 3]> = (0..50).map(|i| [4.05f32, 2.0 + i as f32 * 0.04, 1.5]).collect();
        let before = m.grid().stamp();
        m.insert(origin, &wall, 30.0, false);
        let marked = m.grid().stamp();
        assert_ne!(before, marked);
        let through: Vec<[f32; 3]> = wall.iter().map(|p| [p[0] + 2.0 * (p[0] - origin[0]) / 3.05, p[1], p[2]]).collect();
        let mut cleared = marked;
        for _ in 0..10 {
            m.insert(origin, &through, 30.0, false);
            if m.point_free(Vec3::new(3.8, 3.0, 1.55)) {
                cleared = m.grid().stamp();
                break;
            }
        }
        assert!(m.point_free(Vec3::new(3.8, 3.0, 1.55)));
        assert_ne!(cleared, marked);
    }

    /// The room of `map`'s bounds seen from (1, 3, 1.5): beams every 5 cm
    /// to every wall but the one at y = 6, which leaves a pyramid of space
    /// unseen.
    fn room_view(m: &mut PlanningMap) {
        let face = |n: usize, k: usize, at: &dyn Fn(f32, f32) -> [f32; 3]| {
            (0..=n).flat_map(|i| (0..=k).map(move |j| (i as f32 * 0.05, j as f32 * 0.05))).map(|(u, w)| at(u, w)).collect::<Vec<_>>()
        };
        let mut points = Vec::new();
        points.extend(face(119, 59, &|u, w| [0.05, u + 0.025, w + 0.025]));
        points.extend(face(119, 59, &|u, w| [5.95, u + 0.025, w + 0.025]));
        points.extend(face(119, 59, &|u, w| [u + 0.025, 0.05, w + 0.025]));
        points.extend(face(119, 119, &|u, w| [u + 0.025, w + 0.025, 0.05]));
        points.extend(face(119, 119, &|u, w| [u + 0.025, w + 0.025, 2.95]));
        points.retain(|p| p[1] < 5.99);
        m.insert([1.0, 3.0, 1.5], &points, 30.0, false);
    }

    #[test]
    fn the_frontier_toward_the_goal_borders_unknown_space() {
        let mut m = map(Unknown::Occupied);
        let start = Vec3::new(1.05, 3.05, 1.55);
        m.seen_free_around(start);
        room_view(&mut m);
        let goal = Vec3::new(5.5, 5.5, 1.5);
        let q = m.frontier_toward(start, goal).expect("a frontier");
        assert!(m.point_free(q));
        // a voxel on the rim of the unseen pyramid, towards the goal
        assert!(q.y > 3.5 && q.x > 1.5, "{q:?}");
        assert_eq!(map(Unknown::Free).frontier_toward(Vec3::new(1.0, 3.0, 1.5), goal), None);
    }

    #[test]
    fn the_frontier_is_the_first_reachable_border_voxel_of_least_score() {
        // The rim of the unseen pyramid: many free voxels next to unseen
        // space, at many scores.
        let mut m = map(Unknown::Occupied);
        let start = Vec3::new(1.05, 3.05, 1.55);
        m.seen_free_around(start);
        room_view(&mut m);
        // Goals all round, so that the way's length and the distance to
        // the goal trade against each other.
        for goal in (0..12).map(|k| {
            let a = k as f64 * std::f64::consts::PI / 6.0;
            Vec3::new(1.0 + 6.0 * a.cos(), 3.0 + 2.5 * a.sin(), 1.5)
        }) {
            assert_eq!(m.frontier_toward(start, goal), best_frontier(&m, start, goal), "goal {goal:?}");
        }
    }

    /// The rule of `frontier_toward`, scored independently: every reached
    /// voxel next to an unseen one, the first of least score.
    fn best_frontier(m: &PlanningMap, start: Vec3, goal: Vec3) -> Option<Vec3> {
        let grid = m.grid();
        let way = search::distances(grid, search::voxel_at(grid, start, "start").unwrap()).unwrap();
        let [nx, ny, _] = grid.dims;
        let mut best: Option<(f64, Vec3)> = None;
        for (i, &w) in way.iter().enumerate().filter(|(_, &w)| w != u32::MAX) {
            let v = [i % nx, (i / nx) % ny, i / (nx * ny)];
            let borders = [[1i64, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]].iter().any(|o| {
                let n = [v[0] as i64 + o[0], v[1] as i64 + o[1], v[2] as i64 + o[2]];
                grid.in_grid(n) && {
                    let n = n.map(|c| c as usize);
                    blocked_by_unknown(m, n) && !near_occupied(m, n)
                }
            });
            let q = grid.center(v);
            let d = 0.5 * (w as f64 * 0.1 * grid.resolution) + q.distance(goal);
            if borders && best.is_none_or(|(b, _)| d < b) {
                best = Some((d, q));
            }
        }
        best.map(|(_, q)| q)
    }

    #[test]
    fn a_closed_in_vehicle_is_sent_to_space_seen_free() {
        let mut m = map(Unknown::Free);
        m.insert([1.0, 3.0, 1.5], &[[5.0, 3.0, 1.5]], 30.0, false);
        let p = Vec3::new(2.05, 3.45, 1.55);
        // Unknown space counts as free: the vehicle's own voxel is nearest...
        assert!((m.grid().nearest_free(p, 1.0).unwrap() - p).length() < 0.1);
        // ...but only the beam's voxels were seen free.
        let q = m.nearest_seen_free(p, 1.0).expect("the beam is within reach");
        assert!((q.y - 3.0).abs() < 0.1 && m.point_free(q), "{q:?}");
        assert_eq!(m.nearest_seen_free(Vec3::new(2.05, 5.0, 1.55), 1.0), None);
    }

    #[test]
    fn unknown_space_within_the_radius_blocks_the_vehicle() {
        let mut m = map(Unknown::Occupied);
        assert!(!m.point_free(Vec3::new(2.0, 3.0, 1.5)));
        // One beam makes its own cells known, not the space around them: a
        // vehicle centred on it would reach into space nobody has seen.
        m.insert([1.0, 3.0, 1.5], &[[3.0, 3.0, 1.5]], 30.0, false);
        assert!(m.map().is_known(point_key([2.05, 3.05, 1.55], 10.0).unwrap()));
        assert!(!m.point_free(Vec3::new(2.05, 3.05, 1.55)));
        // Seen all round, it opens; space next to the unseen pyramid stays shut.
        room_view(&mut m);
        assert!(m.point_free(Vec3::new(2.05, 3.05, 1.55)));
        assert!(!m.point_free(Vec3::new(3.05, 5.0, 1.55)));
    }

    #[test]
    fn the_start_is_seen_free_to_the_inflation_s_reach_and_no_further() {
        let mut m = map(Unknown::Occupied);
        let start = Vec3::new(3.05, 3.05, 1.55);
        let marked = m.seen_free_around(start).len();
        assert_eq!(marked, m.inflation.stencil.cells as usize);
        assert!(m.point_free(start));
        let [nx, ny, nz] = m.grid().dims;
        let free = (0..nz).flat_map(|z| (0..ny).flat_map(move |y| (0..nx).map(move |x| [x, y, z])))
            .filter(|&v| !m.grid().occupied(v))
            .count();
        assert_eq!(free, 1, "only the start's own voxel opens");
        // Cells already known are left as they are.
        assert!(m.seen_free_around(start).is_empty());
        assert!(map(Unknown::Free).seen_free_around(Vec3::new(-1.0, 3.0, 1.5)).is_empty());
    }

    #[test]
    fn cells_outside_the_flight_volume_are_mapped_but_not_planned_on() {
        let mut m = map(Unknown::Free);
        m.insert([1.0, 3.0, 1.5], &[[9.05, 3.05, 1.55]], -1.0, false);
        assert!(m.map().is_occupied(point_key([9.05, 3.05, 1.55], 10.0).unwrap()));
        assert!(m.occupied_lattice().unwrap().is_empty());
        assert_eq!(m.grid().occupied_count(), 0);
    }

    #[test]
    fn bad_settings_are_errors() {
        let b = Aabb::new(Vec3::ZERO, Vec3::splat(2.0));
        let lo = LogOdds::octomap_default();
        assert!(matches!(PlanningMap::new(b, 0.0, 0.3, lo, Unknown::Free), Err(MapError::BadResolution(_))));
        assert!(matches!(PlanningMap::new(b, 0.1, -1.0, lo, Unknown::Free), Err(MapError::BadRadius(_))));
        assert!(matches!(PlanningMap::new(b, 0.01, 1.0, lo, Unknown::Free), Err(MapError::StencilTooLarge { .. })));
        let far = Aabb::new(Vec3::new(3270.0, 0.0, 0.0), Vec3::new(3280.0, 1.0, 1.0));
        assert!(matches!(PlanningMap::new(far, 0.1, 0.3, lo, Unknown::Free), Err(MapError::OutsideTree { .. })));
    }

    #[test]
    fn a_large_volume_costs_memory_only_where_it_is_observed() {
        // 160 x 250 x 32 m at 0.2 m: 160 M voxels, 20 MB of grid bits.
        let b = Aabb::new(Vec3::ZERO, Vec3::new(160.0, 250.0, 32.0));
        let mut m = PlanningMap::new(b, 0.2, 0.5, LogOdds::octomap_default(), Unknown::Free).unwrap();
        let points: Vec<[f32; 3]> =
            (0..1000).map(|i| [20.0 + (i % 40) as f32 * 0.2, 30.0, 1.0 + (i / 40) as f32 * 0.2]).collect();
        m.insert([24.0, 20.0, 3.0], &points, -1.0, false);
        assert!(m.inflation.counts.len() < 200, "{} count bricks", m.inflation.counts.len());
    }

    /// The map cells whose boxes lie within `radius + half diagonal` of the
    /// centre of voxel `v`, found by brute force.
    fn cells_within_reach(m: &PlanningMap, v: [usize; 3], reach: f64) -> Vec<Key> {
        let g = m.grid();
        let lattice0 = (g.origin / g.resolution).round();
        let c = [lattice0.x as i64 + v[0] as i64, lattice0.y as i64 + v[1] as i64, lattice0.z as i64 + v[2] as i64];
        let n = (reach / g.resolution).ceil() as i64 + 1;
        let mut out = Vec::new();
        for dz in -n..=n {
            for dy in -n..=n {
                for dx in -n..=n {
                    let gap = (Vec3::new(dx as f64, dy as f64, dz as f64).abs() - Vec3::splat(0.5)).max(Vec3::ZERO);
                    if gap.length() * g.resolution <= reach {
                        out.push([c[0] + dx, c[1] + dy, c[2] + dz].map(|a| (a + TREE_MAX_VAL as i64) as u16));
                    }
                }
            }
        }
        out
    }

    fn near_occupied(m: &PlanningMap, v: [usize; 3]) -> bool {
        cells_within_reach(m, v, m.inflation()).iter().any(|&k| m.map().is_occupied(k))
    }

    fn blocked_by_unknown(m: &PlanningMap, v: [usize; 3]) -> bool {
        m.unknown() == Unknown::Occupied && cells_within_reach(m, v, m.inflation()).iter().any(|&k| !m.map().is_known(k))
    }

    /// Whether planning voxel `v` is blocked, straight from the rule: an
    /// occupied cell within `radius + half diagonal` of its centre (or,
    /// when unknown blocks, an unknown one).
    fn blocked_by_rule(m: &PlanningMap, v: [usize; 3], radius: f64) -> bool {
        let unknown_blocks = m.unknown() == Unknown::Occupied;
        let reach = radius + m.grid().half_diagonal() + 1e-9;
        cells_within_reach(m, v, reach).iter().any(|&k| m.map().is_occupied(k) || (unknown_blocks && !m.map().is_known(k)))
    }

    /// `Clearance::Exact`'s rule, by the distance between boxes: some point
    /// of voxel `v` lies within `radius` of the box of returns of an
    /// occupied cell (or, when unknown blocks, of an unknown cell).
    fn blocked_exactly(m: &PlanningMap, v: [usize; 3], radius: f64) -> bool {
        let g = m.grid();
        let res = g.resolution;
        let lattice0 = (g.origin / res).round();
        let c = [lattice0.x as i64 + v[0] as i64, lattice0.y as i64 + v[1] as i64, lattice0.z as i64 + v[2] as i64];
        let n = (radius / res).ceil() as i64 + 2;
        let returns = m.returns.as_ref().expect("exact");
        let touches = |b: CellBox, d: [i64; 3]| {
            // voxel [c, c + 1] against the box [d + lo, d + hi] (cell units)
            let (lo, hi) = b.units();
            let gap: f64 = (0..3)
                .map(|a| ((d[a] as f64 + lo[a]) - 1.0).max(-(d[a] as f64 + hi[a])).max(0.0).powi(2))
                .sum();
            gap.sqrt() * res <= radius + 1e-9
        };
        (-n..=n).any(|dz| {
            (-n..=n).any(|dy| {
                (-n..=n).any(|dx| {
                    let k = [c[0] + dx, c[1] + dy, c[2] + dz].map(|a| (a + TREE_MAX_VAL as i64) as u16);
                    (m.map().is_occupied(k) && touches(returns.of(k), [dx, dy, dz]))
                        || (m.unknown() == Unknown::Occupied && !m.map().is_known(k) && touches(CellBox::WHOLE, [dx, dy, dz]))
                })
            })
        })
    }

    #[test]
    fn an_exact_map_keeps_open_a_corridor_the_centre_rule_closes() {
        // Walls 0.88 m apart, their faces on cell boundaries, seen through
        // noise that puts each face's returns in two cells: the centre rule
        // over whole cells leaves no voxel for a 0.3 m vehicle, the exact
        // rule over the returns' boxes one (the true corridor fits centres
        // within 0.28 m).
        let b = Aabb::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(4.0, 4.0, 2.0));
        let mut free = Vec::new();
        for clearance in [Clearance::Centre, Clearance::Exact] {
            let map = OccupancyMap::new(0.08, LogOdds::octomap_default()).unwrap();
            let bound = ReturnBound { range: 0.03, metres: 0.0, per_metre: 0.0 };
            let mut m = PlanningMap::with_clearance(map, b, 0.3, Unknown::Free, clearance, bound).unwrap();
            let points: Vec<[f32; 3]> = (0..200)
                .flat_map(|i| {
                    let (y, side) = (1.0 + i as f32 * 0.01, if i % 2 == 0 { -0.005f32 } else { 0.005 });
                    [[1.6 + side, y, 1.0], [2.48 + side, y, 1.0]]
                })
                .collect();
            m.insert([2.04, 2.0, 1.0], &points, 30.0, false);
            assert!(m.map().is_occupied(point_key([1.595, 2.0, 1.0], 12.5).unwrap()));
            assert!(m.map().is_occupied(point_key([1.605, 2.0, 1.0], 12.5).unwrap()));
            free.push((0..m.grid().dims[0]).filter(|&x| !m.grid().occupied([x, 25, 12])).map(|x| x as f64 * 0.08).collect::<Vec<_>>());
        }
        assert!(free[0].iter().all(|&x| !(1.6..2.48).contains(&x)), "whole cells close it: {free:?}");
        assert_eq!(free[1].iter().filter(|&&x| (1.6..2.48).contains(&x)).count(), 1, "{free:?}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn the_grid_follows_the_map_through_flips(
            scans in prop::collection::vec(
                (prop::array::uniform3(0.5f32..2.5), prop::collection::vec(prop::array::uniform3(-0.5f32..3.5), 1..300)),
                1..8),
            radius in 0.0f64..0.35,
            unknown_blocks in any::<bool>(),
            exact in any::<bool>(),
            noise in 0.0f64..0.05,
        ) {
            let b = Aabb::new(Vec3::ZERO, Vec3::new(3.0, 3.0, 2.0));
            let unknown = if unknown_blocks { Unknown::Occupied } else { Unknown::Free };
            let clearance = if exact { Clearance::Exact } else { Clearance::Centre };
            let bound = ReturnBound { range: noise, metres: noise / 2.0, per_metre: noise / 10.0 };
            let map = OccupancyMap::new(0.1, LogOdds::octomap_default()).unwrap();
            let mut m = PlanningMap::with_clearance(map, b, radius, unknown, clearance, bound).unwrap();
            let o = scans[0].0;
            m.seen_free_around(Vec3::new(o[0] as f64, o[1] as f64, o[2] as f64));
            for (origin, points) in &scans {
                m.insert(*origin, points, 2.0, false);
                // Then the same beams cut short, so cells flip back to free.
                let short: Vec<[f32; 3]> = points.iter().map(|p| [0, 1, 2].map(|a| origin[a] + (p[a] - origin[a]) * 0.5)).collect();
                m.insert(*origin, &short, 2.0, false);
            }
            let [nx, ny, nz] = m.grid().dims;
            let rebuilt = PlanningMap::with_clearance(m.map().clone(), b, radius, unknown, clearance, bound).unwrap();
            for z in 0..nz {
                for y in 0..ny {
                    for x in 0..nx {
                        let v = [x, y, z];
                        let rule = if exact { blocked_exactly(&m, v, radius) } else { blocked_by_rule(&m, v, radius) };
                        prop_assert_eq!(m.grid().occupied(v), rule, "voxel {:?}", v);
                        // Whole cells block all their returns' boxes block, and the
                        // exact rule no more than the centre rule.
                        prop_assert!(!m.grid().occupied(v) || rebuilt.grid().occupied(v), "voxel {:?}", v);
                        prop_assert!(!exact || !m.grid().occupied(v) || blocked_by_rule(&m, v, radius), "voxel {:?}", v);
                    }
                }
            }
            if !exact {
                prop_assert_eq!(rebuilt.grid().occupancy_xyz(), m.grid().occupancy_xyz());
            }
        }
    }
}
