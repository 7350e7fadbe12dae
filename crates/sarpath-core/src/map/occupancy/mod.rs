//! The sparse log-odds map: OctoMap's occupancy semantics, cell for cell.
//!
//! Full-depth cells live in hashed 8^3 bricks of f32 log-odds (NaN =
//! unknown). Leaves coarser than a brick, which only maps read from files
//! have (OctoMap prunes uniform subtrees when it writes), are kept whole and
//! split down to a brick only when a scan reaches into them, as OctoMap's
//! `expandNode` does.

use hashbrown::{HashMap, HashSet};

use super::bricks::{self, brick_in, brick_of, cell_in, cell_of, BrickTable, Cursor, CELLS};
use super::key::{self, cut_at_range, pack, point_key, ray_cells, unpack, Key, Packed, TREE_DEPTH};
use super::MapError;

/// Log-odds constants, as OctoMap's getters report them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogOdds {
    pub hit: f32,
    pub miss: f32,
    pub clamp_min: f32,
    pub clamp_max: f32,
    pub occupied: f32,
}

impl LogOdds {
    /// From probabilities, as OctoMap's setters convert them (`logodds`:
    /// the logarithm in double, stored as float).
    pub fn from_probabilities(hit: f64, miss: f64, clamp_min: f64, clamp_max: f64, occupied: f64) -> Self {
        let lo = |p: f64| (p / (1.0 - p)).ln() as f32;
        Self {
            hit: lo(hit),
            miss: lo(miss),
            clamp_min: lo(clamp_min),
            clamp_max: lo(clamp_max),
            occupied: lo(occupied),
        }
    }

    /// A new `OcTree`'s values (`AbstractOccupancyOcTree`'s constructor).
    pub fn octomap_default() -> Self {
        Self::from_probabilities(0.7, 0.4, 0.1192, 0.971, 0.5)
    }

    /// `isNodeOccupied`; NaN (unknown) compares false.
    #[inline]
    pub fn is_occupied(&self, value: f32) -> bool {
        value >= self.occupied
    }

    /// `updateNodeLogOdds` of a cell that may be unknown (a new node is 0).
    #[inline]
    fn updated(&self, value: f32, delta: f32) -> f32 {
        let v = if value.is_nan() { 0.0 } else { value } + delta;
        if v < self.clamp_min {
            self.clamp_min
        } else if v > self.clamp_max {
            self.clamp_max
        } else {
            v
        }
    }
}

/// What one scan did to the map.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "python", pyo3::pyclass(frozen, get_all, eq, module = "sarpath._core"))]
pub struct ScanUpdate {
    pub free_updates: usize,
    pub occupied_updates: usize,
    pub became_occupied: usize,
    pub became_free: usize,
}

/// A cell whose occupancy flipped, or that a scan reached for the first time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellChange {
    pub key: Key,
    pub was_known: bool,
    pub was_occupied: bool,
    pub occupied: bool,
}

/// A known node: the cube of side `2^(16 - depth)` cells from `key`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leaf {
    pub key: Key,
    pub depth: u32,
    pub value: f32,
}

impl Leaf {
    pub fn side(&self) -> u32 {
        1 << (TREE_DEPTH - self.depth)
    }
}

#[derive(Clone, Debug)]
#[repr(C, align(64))]
struct CellBrick {
    /// Cells the current scan has updated: one cache line, hot while a
    /// beam crosses the brick.
    updated: [u64; CELLS / 64],
    values: [f32; CELLS],
}

impl CellBrick {
    fn filled(value: f32) -> Self {
        Self { updated: [0; CELLS / 64], values: [value; CELLS] }
    }

    /// Marks the cell as updated by this scan; false if it already was.
    #[inline]
    fn first_update(&mut self, cell: usize) -> bool {
        let (word, bit) = (cell / 64, 1u64 << (cell % 64));
        let first = self.updated[word] & bit == 0;
        self.updated[word] |= bit;
        first
    }
}

/// Depth of a brick in OctoMap's tree.
pub const BRICK_DEPTH: u32 = TREE_DEPTH - bricks::SHIFT;

/// Node index of `key`'s ancestor at `depth` (16 bits per axis).
#[inline]
fn node_of(key: Key, depth: u32) -> u64 {
    let s = TREE_DEPTH - depth;
    let k = key.map(|a| (a as u64) >> s);
    k[0] | k[1] << 16 | k[2] << 32
}

#[inline]
fn node_key(node: u64, depth: u32) -> Key {
    let s = TREE_DEPTH - depth;
    [node & 0xffff, (node >> 16) & 0xffff, node >> 32].map(|k| (k << s) as u16)
}

/// The child of `node` (at `depth`) with OctoMap's child index `child`
/// (bit 0: x, bit 1: y, bit 2: z).
#[inline]
fn child_node(node: u64, child: usize) -> u64 {
    let x = node & 0xffff;
    let y = (node >> 16) & 0xffff;
    let z = node >> 32;
    (2 * x + (child & 1) as u64) | (2 * y + ((child >> 1) & 1) as u64) << 16 | (2 * z + ((child >> 2) & 1) as u64) << 32
}

/// Leaves at depths 0 (a root without children) to `BRICK_DEPTH`, one
/// table per depth.
#[derive(Clone, Debug, Default)]
struct CoarseLeaves {
    levels: [HashMap<u64, f32>; BRICK_DEPTH as usize + 1],
}

impl CoarseLeaves {
    fn is_empty(&self) -> bool {
        self.levels.iter().all(|l| l.is_empty())
    }

    fn len(&self) -> usize {
        self.levels.iter().map(|l| l.len()).sum()
    }

    fn covering(&self, key: Key) -> Option<(u32, f32)> {
        (0..=BRICK_DEPTH).find_map(|d| self.levels[d as usize].get(&node_of(key, d)).map(|&v| (d, v)))
    }

    /// Splits the leaf covering `key` down to `key`'s brick, which it
    /// removes and returns the value of (`expandNode` along the path).
    fn split_to_brick(&mut self, key: Key) -> Option<f32> {
        let (depth, value) = self.covering(key)?;
        self.levels[depth as usize].remove(&node_of(key, depth));
        for d in depth..BRICK_DEPTH {
            let on_path = node_of(key, d + 1);
            for child in 0..8 {
                let c = child_node(node_of(key, d), child);
                if c != on_path {
                    self.levels[d as usize + 1].insert(c, value);
                }
            }
        }
        Some(value)
    }

    fn leaves(&self) -> impl Iterator<Item = Leaf> + '_ {
        self.levels.iter().enumerate().flat_map(|(d, level)| {
            level.iter().map(move |(&node, &value)| Leaf { key: node_key(node, d as u32), depth: d as u32, value })
        })
    }
}

/// Sparse log-odds occupancy map with OctoMap's update rules.
#[derive(Clone, Debug)]
pub struct OccupancyMap {
    resolution: f64,
    pub log_odds: LogOdds,
    bricks: BrickTable<CellBrick>,
    coarse: CoarseLeaves,
    /// Bricks the current scan has updated, to clear their marks after it.
    touched: Vec<u32>,
    /// Beam ends and cell keys of the current scan (scratch kept between scans).
    ends: Vec<[f32; 3]>,
    keys: Vec<Packed>,
}

impl OccupancyMap {
    pub fn new(resolution: f64, log_odds: LogOdds) -> Result<Self, MapError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(MapError::BadResolution(resolution));
        }
        Ok(Self {
            resolution,
            log_odds,
            bricks: BrickTable::default(),
            coarse: CoarseLeaves::default(),
            touched: Vec::new(),
            ends: Vec::new(),
            keys: Vec::new(),
        })
    }

    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Log-odds of a cell; NaN where unknown.
    pub fn value(&self, key: Key) -> f32 {
        match self.bricks.slot(brick_of(key)) {
            Some(s) => self.bricks.get(s).values[cell_of(key)],
            None => self.coarse.covering(key).map_or(f32::NAN, |(_, v)| v),
        }
    }

    pub fn is_known(&self, key: Key) -> bool {
        !self.value(key).is_nan()
    }

    pub fn is_occupied(&self, key: Key) -> bool {
        self.log_odds.is_occupied(self.value(key))
    }

    /// Stored bricks of full-depth cells and leaves coarser than a brick.
    pub fn storage(&self) -> (usize, usize) {
        (self.bricks.len(), self.coarse.len())
    }

    /// Every known node: full-depth cells and, in maps read from files,
    /// the pruned leaves of a brick or more, kept whole.
    pub fn leaves(&self) -> impl Iterator<Item = Leaf> + '_ {
        let cells = self.bricks.iter().flat_map(|(b, brick)| {
            let origin = bricks::brick_origin(b);
            brick.values.iter().enumerate().filter(|(_, v)| !v.is_nan()).map(move |(c, &value)| Leaf {
                key: bricks::cell_key(origin, c),
                depth: TREE_DEPTH,
                value,
            })
        });
        cells.chain(self.coarse.leaves())
    }

    /// Every known full-depth cell as (lattice index, log-odds), pruned
    /// leaves expanded; `None` when the allocator refuses the room.
    pub fn full_depth_cells(&self) -> Option<(Vec<[i64; 3]>, Vec<f32>)> {
        let n: u64 = self.leaves().map(|l| (l.side() as u64).pow(3)).sum();
        let n = usize::try_from(n).ok()?;
        let (mut keys, mut values) = (Vec::new(), Vec::new());
        keys.try_reserve_exact(n).ok()?;
        values.try_reserve_exact(n).ok()?;
        for leaf in self.leaves() {
            let k = key::lattice(leaf.key);
            let side = leaf.side() as i64;
            for z in 0..side {
                for y in 0..side {
                    keys.extend((0..side).map(|x| [k[0] + x, k[1] + y, k[2] + z]));
                }
            }
            values.extend(std::iter::repeat_n(leaf.value, (side * side * side) as usize));
        }
        Some((keys, values))
    }

    /// Bricks as `(brick index, 512 log-odds)`, cells in Morton order.
    pub(crate) fn bricks(&self) -> impl Iterator<Item = (u64, &[f32; CELLS])> {
        self.bricks.iter().map(|(b, brick)| (b, &brick.values))
    }

    /// Room for `n` more bricks; false when the allocator refuses.
    pub(crate) fn reserve_bricks(&mut self, n: usize) -> bool {
        self.bricks.try_reserve(n)
    }

    /// Sets a known node as a file gives it. Nodes must not overlap.
    pub(crate) fn set_leaf(&mut self, leaf: Leaf, cursor: &mut Cursor) {
        if leaf.depth <= BRICK_DEPTH {
            self.coarse.levels[leaf.depth as usize].insert(node_of(leaf.key, leaf.depth), leaf.value);
            return;
        }
        let slot = cursor.slot_or_insert_with(&mut self.bricks, brick_of(leaf.key), || CellBrick::filled(f32::NAN));
        let values = &mut self.bricks.get_mut(slot).values;
        let side = leaf.side() as u16;
        for z in 0..side {
            for y in 0..side {
                for x in 0..side {
                    values[cell_of([leaf.key[0] + x, leaf.key[1] + y, leaf.key[2] + z])] = leaf.value;
                }
            }
        }
    }

    /// The brick of packed cell `key`, made (unknown, or split off a coarse
    /// leaf) when missing, and noted as touched by the current scan.
    #[inline(never)]
    fn scan_brick(&mut self, key: Packed, cursor: &mut Cursor) -> &mut CellBrick {
        let coarse = &mut self.coarse;
        let slot = cursor.slot_or_insert_with(&mut self.bricks, brick_in(key), || {
            CellBrick::filled(if coarse.is_empty() {
                f32::NAN
            } else {
                coarse.split_to_brick(unpack(key)).unwrap_or(f32::NAN)
            })
        });
        if self.bricks.get(slot).updated.iter().all(|&w| w == 0) {
            self.touched.push(slot);
        }
        self.bricks.get_mut(slot)
    }

    /// Each cell's update of the current scan, unless the scan updated it
    /// already. Returns how many were applied.
    fn update_cells(
        &mut self,
        keys: &[Packed],
        delta: f32,
        cursor: &mut Cursor,
        track_known: bool,
        changes: &mut Vec<CellChange>,
    ) -> usize {
        let lo = self.log_odds;
        let mut applied = 0;
        let mut current = u64::MAX;
        let mut here = None;
        for &key in keys {
            // Consecutive cells of a beam share bricks: look up on a change only.
            if brick_in(key) != current {
                current = brick_in(key);
                here = Some(self.scan_brick(key, cursor));
            }
            let Some(brick) = here.as_deref_mut() else { unreachable!("set on the first key") };
            let cell = cell_in(key);
            if !brick.first_update(cell) {
                continue;
            }
            applied += 1;
            let before = brick.values[cell];
            let after = lo.updated(before, delta);
            brick.values[cell] = after;
            let (was_occupied, occupied) = (lo.is_occupied(before), lo.is_occupied(after));
            let was_known = !before.is_nan();
            if was_occupied != occupied || (track_known && !was_known) {
                changes.push(CellChange { key: unpack(key), was_known, was_occupied, occupied });
            }
        }
        applied
    }

    /// One free update per cell, as OctoMap's `updateNode(key, false)`
    /// for each of `keys` (each once). `changes` receives what
    /// `insert_scan` would give.
    pub fn update_free(&mut self, keys: &[Key], track_known: bool, changes: &mut Vec<CellChange>) {
        changes.clear();
        let packed: Vec<Packed> = keys.iter().map(|&k| pack(k)).collect();
        let mut cursor = Cursor::default();
        self.update_cells(&packed, self.log_odds.miss, &mut cursor, track_known, changes);
        for slot in self.touched.drain(..) {
            self.bricks.get_mut(slot).updated = [0; CELLS / 64];
        }
    }

    /// `insertPointCloud(points, origin, max_range, lazy_eval, discretize)`:
    /// OctoMap's `computeUpdate` (or `computeDiscreteUpdate`) then one
    /// update per cell. `changes` receives the cells whose occupancy
    /// flipped and, with `track_known`, the cells seen for the first time.
    pub fn insert_scan(
        &mut self,
        origin: [f32; 3],
        points: &[[f32; 3]],
        max_range: f64,
        discretize: bool,
        track_known: bool,
        changes: &mut Vec<CellChange>,
    ) -> ScanUpdate {
        changes.clear();
        let rf = 1.0 / self.resolution;
        let mut ends = std::mem::take(&mut self.ends);
        ends.clear();
        if discretize {
            // `computeDiscreteUpdate`: one beam per end cell, to its centre.
            // (OctoMap's unchecked `coordToKey` wraps points outside the
            // tree onto other cells; they are left out here.)
            let mut seen = HashSet::with_capacity(points.len());
            for &p in points {
                if let Some(k) = point_key(p, rf).filter(|&k| seen.insert(k)) {
                    ends.push(k.map(|a| key::axis_centre(a, self.resolution) as f32));
                }
            }
        } else {
            ends.extend_from_slice(points);
        }
        let mut out = ScanUpdate::default();
        let (hit, miss) = (self.log_odds.hit, self.log_odds.miss);
        let mut cursor = Cursor::default();
        // A beam's keys are gathered first, then applied: the walk's floats
        // stay in registers, away from the map's calls.
        let mut keys = std::mem::take(&mut self.keys);
        keys.clear();
        // Occupied end cells first, so that no beam clears them.
        for end in &mut ends {
            if key::within_range(origin, *end, max_range) {
                keys.extend(point_key(*end, rf).map(pack));
            } else {
                *end = cut_at_range(origin, *end, max_range);
            }
        }
        out.occupied_updates = self.update_cells(&keys, hit, &mut cursor, track_known, changes);
        // From here on `keys` holds one beam's cells at its start.
        let resolution = self.resolution;
        for &end in &ends {
            if let Some((first, mut rest)) = ray_cells(origin, end, resolution) {
                // The walk fills a slice sized to its bound (a second round
                // only if the bound fell short).
                let bound = rest.bound();
                if keys.len() < bound {
                    keys.resize(bound, 0);
                }
                keys[0] = first;
                let mut n = 1;
                loop {
                    n += rest.fill(&mut keys[n..]);
                    if n < keys.len() {
                        break;
                    }
                    keys.resize(2 * n, 0);
                }
                out.free_updates += self.update_cells(&keys[..n], miss, &mut cursor, track_known, changes);
            }
        }
        self.keys = keys;
        self.ends = ends;
        for slot in self.touched.drain(..) {
            self.bricks.get_mut(slot).updated = [0; CELLS / 64];
        }
        for c in changes.iter().filter(|c| c.was_occupied != c.occupied) {
            if c.occupied {
                out.became_occupied += 1;
            } else {
                out.became_free += 1;
            }
        }
        out
    }
}

#[cfg(test)]
pub(crate) mod tests;
