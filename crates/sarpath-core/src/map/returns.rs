//! The box of the returns that fell in each cell (`Clearance::Exact` on a
//! map built in flight): a laser's returns from a wall lie on its surface,
//! a thin slab of the cell they mark, and inflating the slab instead of the
//! whole cell keeps passages open that whole cells would close, such as a
//! door whose jambs the noise spreads over two cells.
//!
//! Each return counts as the box of the points its noise bound allows:
//! range noise moves it along its beam only, so a beam grazing a door's
//! jamb keeps a thin box however noisy its range, while pose errors move it
//! any way. The box is clipped to the return's cell: a surface the noise
//! puts in the next cell is that cell's to mark, as OctoMap's hit counting
//! already has it. Boxes are kept
//! in sixteenths of a cell, rounded outwards, and only grow until the cell
//! turns free.

use hashbrown::HashMap;

use super::key::{axis_centre, lattice, norm, point_key, within_range, Key};
use super::occupancy::OccupancyMap;

/// Sixteenths of a cell a box bound is kept in.
const STEPS: f64 = 16.0;

/// How far (m) a return may lie from the surface it hit: `range` along
/// its beam (the range noise), and `metres` plus `per_metre` times its
/// range in any direction (the pose's position and attitude errors).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReturnBound {
    pub range: f64,
    pub metres: f64,
    pub per_metre: f64,
}

impl ReturnBound {
    pub fn valid(&self) -> bool {
        [self.range, self.metres, self.per_metre].iter().all(|v| v.is_finite() && *v >= 0.0)
    }
}

/// A box inside its cell: minimum and maximum corner per axis, in
/// sixteenths of the cell from its minimum corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellBox {
    pub lo: [u8; 3],
    pub hi: [u8; 3],
}

impl CellBox {
    pub const WHOLE: CellBox = CellBox { lo: [0; 3], hi: [STEPS as u8; 3] };

    /// In cell units, for `stencil::exact_run`.
    pub fn units(&self) -> ([f64; 3], [f64; 3]) {
        (self.lo.map(|q| q as f64 / STEPS), self.hi.map(|q| q as f64 / STEPS))
    }

    fn union(self, o: CellBox) -> CellBox {
        CellBox { lo: [0, 1, 2].map(|a| self.lo[a].min(o.lo[a])), hi: [0, 1, 2].map(|a| self.hi[a].max(o.hi[a])) }
    }
}

/// A cell occupied before a scan whose box the scan grew: the grid drops
/// `old` and inflates `new`.
pub struct Regrown {
    pub key: Key,
    pub old: CellBox,
    pub new: CellBox,
}

/// The boxes of the returns per cell. A cell without one is whole: read
/// from a file, or turned occupied without a return of its own.
#[derive(Clone, Debug, Default)]
pub struct Returns {
    pub bound: ReturnBound,
    boxes: HashMap<Key, CellBox>,
}

impl Returns {
    pub fn new(bound: ReturnBound) -> Self {
        Self { bound, boxes: HashMap::new() }
    }

    /// The box the grid inflates for cell `key` while it is occupied.
    pub fn of(&self, key: Key) -> CellBox {
        self.boxes.get(&key).copied().unwrap_or(CellBox::WHOLE)
    }

    /// The cell turned free: its next returns start a new box.
    pub fn forget(&mut self, key: Key) {
        self.boxes.remove(&key);
    }

    /// Adds a scan's returns (those the map counts as hits: within
    /// `max_range` of `origin`, measured to the cell centre when the scan is
    /// `discretize`d, as `insert_scan` measures it) to their cells' boxes,
    /// before the map takes the scan. Returns the cells already occupied
    /// whose box grew. A cell occupied whole keeps its whole box.
    pub fn add_scan(&mut self, map: &OccupancyMap, origin: [f32; 3], points: &[[f32; 3]], max_range: f64,
                    discretize: bool) -> Vec<Regrown> {
        let rf = 1.0 / map.resolution();
        let mut regrown: Vec<Regrown> = Vec::new();
        for &p in points {
            let Some(key) = point_key(p, rf) else { continue };
            let end = if discretize { key.map(|a| axis_centre(a, map.resolution()) as f32) } else { p };
            if !within_range(origin, end, max_range) {
                continue;
            }
            let b = self.box_of(key, p, origin, rf);
            let occupied = map.is_occupied(key);
            let old = match self.boxes.get(&key) {
                Some(&old) => old,
                None if occupied => continue,
                None => {
                    self.boxes.insert(key, b);
                    continue;
                }
            };
            let new = old.union(b);
            if new == old {
                continue;
            }
            self.boxes.insert(key, new);
            if occupied {
                // Several returns of a scan may grow one cell: the first
                // record keeps the box the grid holds.
                match regrown.iter_mut().find(|r| r.key == key) {
                    Some(r) => r.new = new,
                    None => regrown.push(Regrown { key, old, new }),
                }
            }
        }
        regrown
    }

    /// The box of the points the noise bound allows of return `p` (seen
    /// from `origin`) in its cell `key`, clipped to the cell and rounded
    /// outwards.
    fn box_of(&self, key: Key, p: [f32; 3], origin: [f32; 3], rf: f64) -> CellBox {
        let range = norm([p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]]);
        let any_way = (self.bound.metres + self.bound.per_metre * range) * rf;
        let along = if range > 0.0 { self.bound.range * rf / range } else { 0.0 };
        let cell = lattice(key);
        let (mut lo, mut hi) = ([0u8; 3], [0u8; 3]);
        for a in 0..3 {
            let f = rf * p[a] as f64 - cell[a] as f64;
            // the beam's share of the range noise on this axis
            let grow = (p[a] as f64 - origin[a] as f64).abs() * along + any_way;
            lo[a] = ((f - grow) * STEPS).floor().clamp(0.0, STEPS) as u8;
            hi[a] = ((f + grow) * STEPS).ceil().clamp(0.0, STEPS) as u8;
        }
        CellBox { lo, hi }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::key::point_key;
    use crate::map::LogOdds;

    #[test]
    fn a_return_s_box_is_its_cell_s_part_within_the_noise_bound() {
        let r = Returns::new(ReturnBound { range: 0.0, metres: 0.01, per_metre: 0.0 });
        let p = [4.05f32, 3.0, 1.5];
        let b = r.box_of(point_key(p, 10.0).unwrap(), p, [1.05, 3.0, 1.5], 10.0);
        // x = 4.05 is half way through cell 40: 0.4 to 0.6 of it, outwards.
        assert_eq!((b.lo[0], b.hi[0]), (6, 10));
        // y = 3.0 is the cell's minimum corner: the bound's part below it is the next cell's.
        assert_eq!((b.lo[1], b.hi[1]), (0, 2));
    }

    #[test]
    fn range_noise_moves_a_return_along_its_beam_only() {
        // A beam along x grazing a face at y = 3.0: 3 cm of range noise
        // spreads the box along x, not across the face.
        let r = Returns::new(ReturnBound { range: 0.03, metres: 0.0, per_metre: 0.0 });
        let p = [4.05f32, 3.0, 1.5625];
        let b = r.box_of(point_key(p, 10.0).unwrap(), p, [1.05, 3.0, 1.5625], 10.0);
        assert_eq!((b.lo[0], b.hi[0]), (3, 13));
        assert_eq!((b.lo[1], b.hi[1]), (0, 0));
        assert_eq!((b.lo[2], b.hi[2]), (10, 10));
    }

    /// A 0.1 m map that took one return 3.01 m along x from `origin`, and
    /// the boxes that saw it first (while its cell was not yet occupied:
    /// nothing grew).
    fn one_return() -> (OccupancyMap, Returns, [f32; 3], [[f32; 3]; 1]) {
        let mut map = OccupancyMap::new(0.1, LogOdds::octomap_default()).unwrap();
        let mut r = Returns::new(ReturnBound::default());
        let origin = [1.0f32, 3.05, 1.55];
        let first = [[4.01f32, 3.05, 1.55]];
        assert!(r.add_scan(&map, origin, &first, 30.0, false).is_empty(), "not yet occupied");
        map.insert_scan(origin, &first, 30.0, false, false, &mut Vec::new());
        (map, r, origin, first)
    }

    #[test]
    fn boxes_grow_with_returns_and_never_shrink_a_whole_cell() {
        let (map, mut r, origin, first) = one_return();
        let key = point_key(first[0], 10.0).unwrap();
        assert!(map.is_occupied(key));
        let grown = r.add_scan(&map, origin, &[[4.09f32, 3.05, 1.55]], 30.0, false);
        assert_eq!(grown.len(), 1);
        assert_eq!((grown[0].old.hi[0], grown[0].new.hi[0]), (2, 15));
        assert!(r.add_scan(&map, origin, &[[4.05f32, 3.05, 1.55]], 30.0, false).is_empty(), "inside the box");
        // Beyond the range: no hit, no box.
        assert!(r.add_scan(&map, origin, &[[4.099f32, 3.05, 1.55]], 1.0, false).is_empty());
        r.forget(key);
        assert_eq!(r.of(key), CellBox::WHOLE);
        assert!(r.add_scan(&map, origin, &first, 30.0, false).is_empty(), "occupied whole stays whole");
        assert_eq!(r.of(key), CellBox::WHOLE);
    }

    #[test]
    fn a_return_is_a_hit_where_the_map_counts_one() {
        // A discretized scan measures the range to the end cell's centre: a
        // return past `max_range` in a cell whose centre is within it is a
        // hit, and grows its cell's box.
        let (map, mut r, origin, _) = one_return();
        let past = [[4.09f32, 3.05, 1.55]]; // 3.09 m away, its cell's centre 3.05 m
        assert!(r.add_scan(&map, origin, &past, 3.07, false).is_empty());
        assert_eq!(r.add_scan(&map, origin, &past, 3.07, true).len(), 1);
    }
}
