//! OctoMap's key arithmetic and ray walk, in OctoMap's own float widths.
//!
//! Points are float32 (`point3d`), keys are computed in double from the
//! float coordinate, `norm()` sums squares in float and takes the root in
//! double, and the walk (`computeRayKeys`) mixes both exactly as OctoMap
//! does: the same rounding puts every beam through the same cells.

/// Levels of OctoMap's tree; a key is a 16-bit cell index per axis.
pub const TREE_DEPTH: u32 = 16;
/// OctoMap's key offset (`tree_max_val`): key = lattice index + 32768.
pub const TREE_MAX_VAL: i32 = 32768;

/// OctoMap's `OcTreeKey`: a full-depth cell.
pub type Key = [u16; 3];

/// `coordToKeyChecked` for one axis: `floor(resolution_factor * coord)`
/// plus the offset, `None` outside the tree. Non-finite coordinates are
/// outside too (OctoMap's int conversion gives INT_MIN for them on x86).
#[inline]
pub fn axis_key(coord: f32, resolution_factor: f64) -> Option<u16> {
    let scaled = resolution_factor * coord as f64;
    (scaled >= -(TREE_MAX_VAL as f64) && scaled < TREE_MAX_VAL as f64)
        .then(|| (scaled.floor() as i32 + TREE_MAX_VAL) as u16)
}

/// `coordToKeyChecked` of a point.
#[inline]
pub fn point_key(p: [f32; 3], resolution_factor: f64) -> Option<Key> {
    Some([axis_key(p[0], resolution_factor)?, axis_key(p[1], resolution_factor)?, axis_key(p[2], resolution_factor)?])
}

/// `keyToCoord` at full depth: the cell centre, in double.
#[inline]
pub fn axis_centre(key: u16, resolution: f64) -> f64 {
    ((key as i32 - TREE_MAX_VAL) as f64 + 0.5) * resolution
}

/// The cell's integer lattice index (key minus the offset).
#[inline]
pub fn lattice(key: Key) -> [i64; 3] {
    key.map(|k| k as i64 - TREE_MAX_VAL as i64)
}

/// `point3d::norm()`.
#[inline]
pub fn norm(v: [f32; 3]) -> f64 {
    ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64).sqrt()
}

#[inline]
pub fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// A beam cut at `max_range`: `origin + (p - origin).normalized() * (float) max_range`.
#[inline]
pub fn cut_at_range(origin: [f32; 3], p: [f32; 3], max_range: f64) -> [f32; 3] {
    let diff = sub(p, origin);
    let len = norm(diff) as f32;
    let m = max_range as f32;
    [origin[0] + diff[0] / len * m, origin[1] + diff[1] / len * m, origin[2] + diff[2] / len * m]
}

/// OctoMap's `computeRayKeys` as an iterator: the cells a beam from
/// `origin` to `end` crosses, from the origin's cell on, without the end's
/// own cell. `None` when either end is outside the tree: OctoMap then skips
/// the beam.
#[inline]
pub fn ray_cells(origin: [f32; 3], end: [f32; 3], resolution: f64) -> Option<RayCells> {
    let rf = 1.0 / resolution;
    let key_origin = point_key(origin, rf)?;
    let key_end = point_key(end, rf)?;
    let mut direction = sub(end, origin);
    let length = norm(direction) as f32;
    for d in &mut direction {
        *d /= length;
    }
    let mut step = [0i32; 3];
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
            let mut border = axis_centre(key_origin[i], resolution);
            border += (step[i] as f64 * resolution * 0.5) as f32 as f64;
            t_max[i] = (border - origin[i] as f64) / direction[i] as f64;
            t_delta[i] = resolution / (direction[i] as f64).abs();
        }
    }
    let [x, y, z] = key_origin.map(|k| k as i32);
    let [ex, ey, ez] = key_end.map(|k| k as i32);
    let [tx, ty, tz] = t_max;
    let [sx, sy, sz] = step;
    let [dx, dy, dz] = t_delta;
    // A non-finite or zero length (not possible between two cells in the
    // tree) would give NaN borders: no walk, where OctoMap would loop.
    let state = if key_origin == key_end || !(length > 0.0 && length.is_finite()) {
        RayState::Done
    } else {
        RayState::AtOrigin
    };
    Some(RayCells { x, y, z, ex, ey, ez, tx, ty, tz, sx, sy, sz, dx, dy, dz, length: length as f64, state })
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RayState {
    AtOrigin,
    Walking,
    Done,
}

/// The walk of `ray_cells`, one scalar per axis: an array indexed by the
/// stepped axis would live in memory and stall every step on store
/// forwarding.
#[derive(Clone, Debug)]
pub struct RayCells {
    x: i32,
    y: i32,
    z: i32,
    ex: i32,
    ey: i32,
    ez: i32,
    tx: f64,
    ty: f64,
    tz: f64,
    sx: i32,
    sy: i32,
    sz: i32,
    dx: f64,
    dy: f64,
    dz: f64,
    length: f64,
    state: RayState,
}

impl Iterator for RayCells {
    type Item = Key;

    #[inline(always)]
    fn next(&mut self) -> Option<Key> {
        match self.state {
            RayState::Walking => {}
            RayState::AtOrigin => {
                self.state = RayState::Walking;
                return Some([self.x as u16, self.y as u16, self.z as u16]);
            }
            RayState::Done => return None,
        }
        // OctoMap's choice of axis, ties included. (Branch-free selects make
        // each step wait on the last one's comparisons: slower, although
        // the order of axes is mispredicted every few steps.)
        if self.tx < self.ty && self.tx < self.tz {
            self.x += self.sx;
            self.tx += self.dx;
        } else if !(self.tx < self.ty) && self.ty < self.tz {
            self.y += self.sy;
            self.ty += self.dy;
        } else {
            self.z += self.sz;
            self.tz += self.dz;
        }
        // Stop at the end's cell, or at the length when rounding carried
        // the walk past it (all three borders beyond it: their minimum is),
        // or where the walk would leave the tree (OctoMap asserts it does not).
        let at_end = ((self.x ^ self.ex) | (self.y ^ self.ey) | (self.z ^ self.ez)) == 0;
        let past = (self.tx > self.length) & (self.ty > self.length) & (self.tz > self.length);
        if at_end | past | ((self.x | self.y | self.z) as u32 >= 2 * TREE_MAX_VAL as u32) {
            self.state = RayState::Done;
            return None;
        }
        Some([self.x as u16, self.y as u16, self.z as u16])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(origin: [f32; 3], end: [f32; 3], res: f64) -> Option<Vec<Key>> {
        ray_cells(origin, end, res).map(|r| r.collect())
    }

    #[test]
    fn keys_are_floors_offset_by_the_tree_centre() {
        assert_eq!(point_key([0.05, -0.05, 0.0], 10.0), Some([32768, 32767, 32768]));
        assert_eq!(axis_key(-3276.7, 10.0), Some(1));
        assert_eq!(axis_key(3276.8, 10.0), None);
        assert_eq!(axis_key(-3276.81, 10.0), None);
        assert_eq!(axis_key(f32::NAN, 10.0), None);
        assert_eq!(axis_key(f32::INFINITY, 10.0), None);
        assert_eq!(lattice([32768, 32767, 0]), [0, -1, -32768]);
        assert!((axis_centre(32767, 0.1) + 0.05).abs() < 1e-12);
    }

    #[test]
    fn a_ray_crosses_the_cells_to_the_end_without_the_end() {
        let xs: Vec<i64> = ray([0.05, 0.05, 0.05], [0.95, 0.05, 0.05], 0.1).unwrap().iter().map(|k| lattice(*k)[0]).collect();
        assert_eq!(xs, (0..9).collect::<Vec<_>>());
        assert_eq!(ray([0.05, 0.05, 0.05], [0.06, 0.05, 0.05], 0.1), Some(vec![]));
        assert_eq!(ray([0.05, 0.05, 0.05], [4000.0, 0.05, 0.05], 0.1), None);
    }

    #[test]
    fn a_diagonal_ray_moves_one_axis_per_step() {
        let keys = ray([0.01, 0.02, 0.03], [2.04, -1.27, 0.73], 0.1).unwrap();
        assert_eq!(keys[0], point_key([0.01, 0.02, 0.03], 10.0).unwrap());
        for w in keys.windows(2) {
            let d: i32 = (0..3).map(|a| (w[1][a] as i32 - w[0][a] as i32).abs()).sum();
            assert_eq!(d, 1);
        }
        let end = lattice(point_key([2.04, -1.27, 0.73], 10.0).unwrap());
        let last = lattice(*keys.last().unwrap());
        assert_eq!((0..3).map(|a| (end[a] - last[a]).abs()).sum::<i64>(), 1);
    }
}
