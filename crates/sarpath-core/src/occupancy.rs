//! The planning grid derived from OctoMap, kept in step scan by scan.
//!
//! OctoMap holds the map of record; extracting its tree takes seconds, so
//! instead each scan is applied a second time to a dense log-odds mirror of
//! the flight volume with OctoMap's own update rule (`computeUpdate`,
//! `computeRayKeys`, `updateNodeLogOdds`: the same key arithmetic in the
//! same float widths, the same hit/miss/clamp constants read from the real
//! tree). The mirror's occupied voxels then equal OctoMap's occupied leaves
//! exactly, and only the voxels whose occupancy flipped touch the inflated
//! planning grid, through a precomputed Euclidean stencil with counts.

use crate::geometry::{Aabb, Vec3};
use crate::grid::{CollisionWorld, GridError, VoxelGrid};

/// OctoMap's key offset (`tree_max_val`) and key range of a 16-level tree.
const TREE_MAX_VAL: i64 = 32768;

/// Log-odds constants, as OctoMap's getters report them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogOdds {
    pub hit: f32,
    pub miss: f32,
    pub clamp_min: f32,
    pub clamp_max: f32,
    pub occupied: f32,
}

/// How the planners see space no scan has reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unknown {
    /// The thesis' optimism.
    Free,
    /// Conservative: the vehicle centre stays in observed free space.
    Occupied,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ScanUpdate {
    pub free_updates: usize,
    pub occupied_updates: usize,
    pub became_occupied: usize,
    pub became_free: usize,
}

/// OctoMap's `coordToKeyChecked` for one axis: `floor(coord / res)` computed
/// as `floor(resolution_factor * coord)`, as OctoMap does.
#[inline]
fn key_of(coord: f32, resolution_factor: f64) -> Option<i64> {
    let k = (resolution_factor * coord as f64).floor() as i64 + TREE_MAX_VAL;
    (0..2 * TREE_MAX_VAL).contains(&k).then_some(k)
}

#[inline]
fn keys_of(p: [f32; 3], rf: f64) -> Option<[i64; 3]> {
    Some([key_of(p[0], rf)?, key_of(p[1], rf)?, key_of(p[2], rf)?])
}

/// `point3d::norm()`: the sum of squares in float, the root in double.
#[inline]
fn norm(v: [f32; 3]) -> f64 {
    ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64).sqrt()
}

#[inline]
fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// OctoMap's `computeRayKeys`: the keys a beam from `origin` to `end`
/// crosses, without the end's own key. `None` when either end is outside
/// the tree (OctoMap then skips the beam).
fn ray_keys(origin: [f32; 3], end: [f32; 3], resolution: f64, out: &mut Vec<[i64; 3]>) -> bool {
    out.clear();
    let rf = 1.0 / resolution;
    let (Some(key_origin), Some(key_end)) = (keys_of(origin, rf), keys_of(end, rf)) else {
        return false;
    };
    if key_origin == key_end {
        return true;
    }
    out.push(key_origin);
    let mut direction = sub(end, origin);
    let length = norm(direction) as f32;
    for d in &mut direction {
        *d /= length;
    }
    let mut step = [0i64; 3];
    let mut t_max = [f64::MAX; 3];
    let mut t_delta = [f64::MAX; 3];
    for i in 0..3 {
        step[i] = if direction[i] > 0.0 {
            1
        } else if direction[i] < 0.0 {
            -1
        } else {
            0
        };
        if step[i] != 0 {
            let mut border = ((key_origin[i] - TREE_MAX_VAL) as f64 + 0.5) * resolution;
            border += (step[i] as f64 * resolution * 0.5) as f32 as f64;
            t_max[i] = (border - origin[i] as f64) / direction[i] as f64;
            t_delta[i] = resolution / (direction[i] as f64).abs();
        }
    }
    let mut key = key_origin;
    loop {
        let dim = if t_max[0] < t_max[1] {
            if t_max[0] < t_max[2] { 0 } else { 2 }
        } else if t_max[1] < t_max[2] {
            1
        } else {
            2
        };
        key[dim] += step[dim];
        t_max[dim] += t_delta[dim];
        if key == key_end {
            return true;
        }
        // Rounding can carry the walk past the end's key: stop at the length.
        if t_max[0].min(t_max[1]).min(t_max[2]) > length as f64 {
            return true;
        }
        out.push(key);
    }
}

/// Dense log-odds mirror of OctoMap over a box of voxels.
#[derive(Clone, Debug)]
pub struct OccupancyMirror {
    /// OctoMap key of voxel (0, 0, 0).
    key_min: [i64; 3],
    dims: [usize; 3],
    resolution: f64,
    /// Log-odds per voxel; NaN where no scan has reached.
    values: Vec<f32>,
    /// Per-scan marks: `2 * scan + 1` occupied update, `2 * scan + 2` free.
    marks: Vec<u32>,
    scan: u32,
    pub log_odds: LogOdds,
    ray: Vec<[i64; 3]>,
}

impl OccupancyMirror {
    fn new(key_min: [i64; 3], dims: [usize; 3], resolution: f64, log_odds: LogOdds) -> Self {
        let n = dims.iter().product();
        Self {
            key_min,
            dims,
            resolution,
            values: vec![f32::NAN; n],
            marks: vec![0; n],
            scan: 0,
            log_odds,
            ray: Vec::new(),
        }
    }

    #[inline]
    fn index(&self, key: [i64; 3]) -> Option<usize> {
        let mut i = 0usize;
        for a in (0..3).rev() {
            let c = key[a] - self.key_min[a];
            if c < 0 || c >= self.dims[a] as i64 {
                return None;
            }
            i = i * self.dims[a] + c as usize;
        }
        Some(i)
    }

    fn key(&self, index: usize) -> [i64; 3] {
        let x = index % self.dims[0];
        let y = (index / self.dims[0]) % self.dims[1];
        let z = index / (self.dims[0] * self.dims[1]);
        [self.key_min[0] + x as i64, self.key_min[1] + y as i64, self.key_min[2] + z as i64]
    }

    #[inline]
    fn occupied_value(&self, v: f32) -> bool {
        v >= self.log_odds.occupied // NaN (unknown) compares false
    }

    pub fn is_known(&self, index: usize) -> bool {
        !self.values[index].is_nan()
    }

    pub fn is_occupied(&self, index: usize) -> bool {
        self.occupied_value(self.values[index])
    }

    /// OctoMap's `computeUpdate`: the voxels this scan updates, occupied
    /// endpoints preferred over free cells, each voxel once. Only voxels in
    /// the mirror are kept. Returns `(index, hit)` pairs.
    fn scan_updates(&mut self, origin: [f32; 3], points: &[[f32; 3]], max_range: f64) -> Vec<(usize, bool)> {
        self.scan += 1;
        let occupied_mark = 2 * self.scan - 1;
        let free_mark = 2 * self.scan;
        if free_mark == u32::MAX - 1 {
            self.marks.fill(0);
            self.scan = 1;
            return self.scan_updates(origin, points, max_range);
        }
        let rf = 1.0 / self.resolution;
        let mut updates = Vec::new();
        let mut ends = Vec::with_capacity(points.len());
        for &p in points {
            let diff = sub(p, origin);
            if max_range < 0.0 || norm(diff) <= max_range {
                ends.push((p, true));
                if let Some(i) = keys_of(p, rf).and_then(|k| self.index(k)) {
                    if self.marks[i] != occupied_mark {
                        self.marks[i] = occupied_mark;
                        updates.push((i, true));
                    }
                }
            } else {
                // `(p - origin).normalized()`, then `origin + direction * maxrange`.
                let len = norm(diff) as f32;
                let m = max_range as f32;
                let end = [origin[0] + diff[0] / len * m, origin[1] + diff[1] / len * m, origin[2] + diff[2] / len * m];
                ends.push((end, false));
            }
        }
        let mut ray = std::mem::take(&mut self.ray);
        for (end, _) in ends {
            if !ray_keys(origin, end, self.resolution, &mut ray) {
                continue;
            }
            for &k in &ray {
                if let Some(i) = self.index(k) {
                    let m = self.marks[i];
                    if m != occupied_mark && m != free_mark {
                        self.marks[i] = free_mark;
                        updates.push((i, false));
                    }
                }
            }
        }
        self.ray = ray;
        updates
    }

    /// `updateNodeLogOdds`: add the hit or miss, clamp.
    fn apply(&mut self, index: usize, hit: bool) {
        let lo = self.log_odds;
        let mut v = self.values[index];
        if v.is_nan() {
            v = 0.0;
        }
        v += if hit { lo.hit } else { lo.miss };
        if v < lo.clamp_min {
            v = lo.clamp_min;
        } else if v > lo.clamp_max {
            v = lo.clamp_max;
        }
        self.values[index] = v;
    }
}

/// The mirror plus the planners' inflated grid over the flight volume.
pub struct SensorGrid {
    pub mirror: OccupancyMirror,
    pub grid: VoxelGrid,
    /// Occupied mirror voxels within reach of each planning voxel.
    counts: Vec<u16>,
    /// Mirror offsets whose cube lies within `radius + half diagonal` of a
    /// voxel centre.
    stencil: Vec<[i64; 3]>,
    /// Mirror voxels beyond the planning grid on each side (stencil reach).
    margin: i64,
    pub unknown: Unknown,
}

impl SensorGrid {
    pub fn new(bounds: Aabb, resolution: f64, radius: f64, log_odds: LogOdds, unknown: Unknown) -> Result<Self, GridError> {
        let mut grid = VoxelGrid::aligned(bounds, resolution)?;
        let reach = radius + grid.half_diagonal() + 1e-9;
        let margin = (reach / resolution + 0.5).ceil() as i64;
        let mut stencil = Vec::new();
        for z in -margin..=margin {
            for y in -margin..=margin {
                for x in -margin..=margin {
                    let gap = Vec3::new(x as f64, y as f64, z as f64).abs() - Vec3::splat(0.5);
                    if gap.max(Vec3::ZERO).length() * resolution <= reach {
                        stencil.push([x, y, z]);
                    }
                }
            }
        }
        let lattice = (grid.origin / resolution).round();
        let key_min = [
            lattice.x as i64 + TREE_MAX_VAL - margin,
            lattice.y as i64 + TREE_MAX_VAL - margin,
            lattice.z as i64 + TREE_MAX_VAL - margin,
        ];
        let dims = grid.dims.map(|d| d + 2 * margin as usize);
        let mirror = OccupancyMirror::new(key_min, dims, resolution, log_odds);
        let n = grid.dims.iter().product();
        if unknown == Unknown::Occupied {
            for z in 0..grid.dims[2] {
                for y in 0..grid.dims[1] {
                    for x in 0..grid.dims[0] {
                        grid.set_occupied([x, y, z], true);
                    }
                }
            }
        }
        Ok(Self { mirror, grid, counts: vec![0; n], stencil, margin, unknown })
    }

    /// Planning voxel of mirror voxel `index` shifted by `offset`, if in the grid.
    #[inline]
    fn planning_voxel(&self, key: [i64; 3], offset: [i64; 3]) -> Option<([usize; 3], usize)> {
        let d = self.grid.dims;
        let mut v = [0usize; 3];
        for a in 0..3 {
            let c = key[a] - self.mirror.key_min[a] - self.margin + offset[a];
            if c < 0 || c >= d[a] as i64 {
                return None;
            }
            v[a] = c as usize;
        }
        Some((v, v[0] + d[0] * (v[1] + d[1] * v[2])))
    }

    fn refresh(&mut self, v: [usize; 3], flat: usize, mirror_index: Option<usize>) {
        let unknown_blocks = self.unknown == Unknown::Occupied
            && mirror_index.is_some_and(|i| !self.mirror.is_known(i));
        self.grid.set_occupied(v, self.counts[flat] > 0 || unknown_blocks);
    }

    /// Insert one scan (world frame, as OctoMap receives it: float points).
    pub fn insert(&mut self, origin: [f32; 3], points: &[[f32; 3]], max_range: f64) -> ScanUpdate {
        let updates = self.mirror.scan_updates(origin, points, max_range);
        let mut out = ScanUpdate::default();
        for (i, hit) in updates {
            if hit {
                out.occupied_updates += 1;
            } else {
                out.free_updates += 1;
            }
            let was_known = self.mirror.is_known(i);
            let before = self.mirror.is_occupied(i);
            self.mirror.apply(i, hit);
            let after = self.mirror.is_occupied(i);
            let key = self.mirror.key(i);
            if before != after {
                if after {
                    out.became_occupied += 1;
                } else {
                    out.became_free += 1;
                }
                for k in 0..self.stencil.len() {
                    let o = self.stencil[k];
                    if let Some((v, flat)) = self.planning_voxel(key, o) {
                        // Only a count leaving or reaching 0 changes the voxel.
                        let changed = if after {
                            self.counts[flat] += 1;
                            self.counts[flat] == 1
                        } else {
                            self.counts[flat] -= 1;
                            self.counts[flat] == 0
                        };
                        if changed {
                            let own = (o == [0, 0, 0]).then_some(i);
                            self.refresh(v, flat, own.or_else(|| self.mirror_index_of(v)));
                        }
                    }
                }
            } else if !was_known && self.unknown == Unknown::Occupied {
                if let Some((v, flat)) = self.planning_voxel(key, [0, 0, 0]) {
                    self.refresh(v, flat, Some(i));
                }
            }
        }
        out
    }

    fn mirror_index_of(&self, v: [usize; 3]) -> Option<usize> {
        let m = self.margin;
        self.mirror.index([
            v[0] as i64 + m + self.mirror.key_min[0],
            v[1] as i64 + m + self.mirror.key_min[1],
            v[2] as i64 + m + self.mirror.key_min[2],
        ])
    }

    /// OctoMap keys (minus the key offset, i.e. integer lattice indices) of
    /// the occupied mirror voxels inside the planning grid.
    pub fn occupied_lattice(&self) -> Vec<[i64; 3]> {
        let [nx, ny, nz] = self.grid.dims;
        let mut out = Vec::new();
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let i = self.mirror_index_of([x, y, z]).expect("planning voxels are mirrored");
                    if self.mirror.is_occupied(i) {
                        let k = self.mirror.key(i);
                        out.push([k[0] - TREE_MAX_VAL, k[1] - TREE_MAX_VAL, k[2] - TREE_MAX_VAL]);
                    }
                }
            }
        }
        out
    }
}

impl CollisionWorld for SensorGrid {
    fn bounds(&self) -> Aabb {
        self.grid.bounds()
    }
    fn point_free(&self, p: Vec3) -> bool {
        self.grid.point_free(p)
    }
    fn segment_free(&self, a: Vec3, b: Vec3) -> bool {
        self.grid.segment_free(a, b)
    }
    fn segment_free_within(&self, a: Vec3, b: Vec3, area: &Aabb) -> bool {
        self.grid.segment_free_within(a, b, area)
    }
    fn voxels(&self) -> &VoxelGrid {
        &self.grid
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OCTOMAP_DEFAULTS: LogOdds =
        LogOdds { hit: 0.847_297_85, miss: -0.405_465_1, clamp_min: -2.000_027_9, clamp_max: 3.511_030_7, occupied: 0.0 };

    fn map(unknown: Unknown) -> SensorGrid {
        let b = Aabb::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(6.0, 6.0, 3.0));
        SensorGrid::new(b, 0.1, 0.3, OCTOMAP_DEFAULTS, unknown).unwrap()
    }

    #[test]
    fn ray_keys_cross_the_voxels_to_the_end() {
        let mut ray = Vec::new();
        assert!(ray_keys([0.05, 0.05, 0.05], [0.95, 0.05, 0.05], 0.1, &mut ray));
        let xs: Vec<i64> = ray.iter().map(|k| k[0] - TREE_MAX_VAL).collect();
        assert_eq!(xs, (0..9).collect::<Vec<_>>());
        assert!(ray_keys([0.05, 0.05, 0.05], [0.06, 0.05, 0.05], 0.1, &mut ray));
        assert!(ray.is_empty());
    }

    #[test]
    fn a_wall_scan_marks_the_wall_and_inflates_it() {
        let mut m = map(Unknown::Free);
        let origin = [1.0f32, 3.0, 1.5];
        let points: Vec<[f32; 3]> = (0..50).map(|i| [4.05f32, 2.0 + i as f32 * 0.04, 1.5]).collect();
        let u = m.insert(origin, &points, 30.0);
        assert!(u.became_occupied > 0 && u.free_updates > 0);
        let occ = m.occupied_lattice();
        assert!(occ.iter().all(|k| k[0] == 40));
        // Inflated by 0.3 m: a point 0.25 m in front of the wall is blocked,
        // the sensor's own position is free.
        assert!(!m.point_free(Vec3::new(3.8, 3.0, 1.55)));
        assert!(m.point_free(Vec3::new(1.0, 3.0, 1.5)));
        // Clearing the same voxels again and again frees them.
        // Beams along the same directions, ending beyond the wall.
        let through: Vec<[f32; 3]> = points
            .iter()
            .map(|p| [origin[0] + (p[0] - origin[0]) * 1.4, origin[1] + (p[1] - origin[1]) * 1.4, p[2]])
            .collect();
        for _ in 0..10 {
            m.insert(origin, &through, 30.0);
        }
        // The old wall is gone; the new endpoints (x = 5.2 m) are occupied.
        assert!(m.occupied_lattice().iter().all(|k| k[0] == 52));
        assert!(m.point_free(Vec3::new(3.8, 3.0, 1.55)));
    }

    #[test]
    fn unknown_space_can_block_the_vehicle_centre() {
        let mut m = map(Unknown::Occupied);
        assert!(!m.point_free(Vec3::new(2.0, 3.0, 1.5)));
        m.insert([1.0, 3.0, 1.5], &[[3.0, 3.0, 1.5]], 30.0);
        assert!(m.point_free(Vec3::new(2.0, 3.0, 1.55)));
        assert!(!m.point_free(Vec3::new(2.0, 3.5, 1.55)));
    }

    #[test]
    fn max_range_beams_clear_but_do_not_mark() {
        let mut m = map(Unknown::Free);
        let u = m.insert([1.0, 3.0, 1.5], &[[5.0, 3.0, 1.5]], 2.0);
        assert_eq!(u.occupied_updates, 0);
        assert!(u.free_updates >= 19 && u.free_updates <= 21, "{u:?}");
    }
}
