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

/// The key of a lattice index, `None` outside the tree.
pub fn lattice_key(l: [i64; 3]) -> Option<Key> {
    let k = l.map(|a| a + TREE_MAX_VAL as i64);
    k.iter().all(|&a| (0..=u16::MAX as i64).contains(&a)).then(|| k.map(|a| a as u16))
}

/// `point3d::norm()`.
#[inline]
pub fn norm(v: [f32; 3]) -> f64 {
    ((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64).sqrt()
}

/// `insertPointCloud`'s hit rule: a beam from `origin` to `end` marks its
/// end cell when `end` lies within `max_range` (negative: no limit).
#[inline]
pub fn within_range(origin: [f32; 3], end: [f32; 3], max_range: f64) -> bool {
    max_range < 0.0 || norm(sub(end, origin)) <= max_range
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

/// A key in one word: x in bits 0-15, y in 21-36, z in 42-57. Equal keys
/// are equal words, a step is one add, and a step off the tree sets a bit
/// in the gaps (or borrows through them).
pub type Packed = u64;

const FIELD: u32 = 21;
const OFF_TREE: Packed = (0x1f << 16) | (0x1f << (16 + FIELD)) | (0x3f << (16 + 2 * FIELD));

#[inline]
pub fn pack(k: Key) -> Packed {
    k[0] as u64 | (k[1] as u64) << FIELD | (k[2] as u64) << (2 * FIELD)
}

#[inline]
pub fn unpack(p: Packed) -> Key {
    [p as u16, (p >> FIELD) as u16, (p >> (2 * FIELD)) as u16]
}

/// OctoMap's `computeRayKeys`: the origin's cell and an iterator over the
/// cells after it that a beam from `origin` to `end` crosses, without the
/// end's own cell. `None` when there are none: either end outside the tree
/// (OctoMap then skips the beam), or both in one cell.
#[inline]
pub fn ray_cells(origin: [f32; 3], end: [f32; 3], resolution: f64) -> Option<(Packed, RayCells)> {
    let rf = 1.0 / resolution;
    let key_origin = point_key(origin, rf)?;
    let key_end = point_key(end, rf)?;
    let mut direction = sub(end, origin);
    let length = norm(direction) as f32;
    // A non-finite or zero length (not possible between two cells in the
    // tree) would give NaN borders, on which OctoMap would loop.
    if key_origin == key_end || !(length > 0.0 && length.is_finite()) {
        return None;
    }
    for d in &mut direction {
        *d /= length;
    }
    let mut step = [0u64; 3];
    let mut t_max = [f64::MAX; 3];
    let mut t_delta = [f64::MAX; 3];
    for i in 0..3 {
        let unit = 1u64 << (FIELD * i as u32);
        let sign = if direction[i] > 0.0 {
            step[i] = unit;
            1.0
        } else if direction[i] < 0.0 {
            step[i] = unit.wrapping_neg();
            -1.0
        } else {
            continue;
        };
        let mut border = axis_centre(key_origin[i], resolution);
        border += (sign * resolution * 0.5) as f32 as f64;
        t_max[i] = (border - origin[i] as f64) / direction[i] as f64;
        t_delta[i] = resolution / (direction[i] as f64).abs();
    }
    let key = pack(key_origin);
    let [tx, ty, tz] = t_max;
    let [sx, sy, sz] = step;
    let [dx, dy, dz] = t_delta;
    Some((
        key,
        RayCells { key, end: pack(key_end), tx, ty, tz, sx, sy, sz, dx, dy, dz, length: length as f64, done: false },
    ))
}

/// The walk of `ray_cells`.
#[derive(Clone, Debug)]
pub struct RayCells {
    key: Packed,
    end: Packed,
    tx: f64,
    ty: f64,
    tz: f64,
    /// Packed steps (`+1` or `-1` in the axis' field, 0 for a still axis).
    sx: u64,
    sy: u64,
    sz: u64,
    dx: f64,
    dy: f64,
    dz: f64,
    length: f64,
    done: bool,
}

impl RayCells {
    /// At least the number of cells of the whole walk, origin included:
    /// a step crosses a border within the beam's length, and an axis has
    /// at most one more such border than the cells between the ends.
    pub fn bound(&self) -> usize {
        let (k, e) = (unpack(self.key), unpack(self.end));
        8 + (0..3).map(|a| (k[a] as i32 - e[a] as i32).unsigned_abs() as usize).sum::<usize>()
    }

    /// Walks on, writing the cells into `out` until it is full or the walk
    /// ends; returns how many it wrote. The state is copied to locals, one
    /// scalar per axis, so that the loop runs in registers (an array
    /// indexed by the stepped axis would stall every step on store
    /// forwarding), and the function is kept apart from its callers, whose
    /// other live values would push the loop's floats onto the stack.
    #[inline(never)]
    pub fn fill(&mut self, out: &mut [Packed]) -> usize {
        if self.done {
            return 0;
        }
        let (mut key, mut tx, mut ty, mut tz) = (self.key, self.tx, self.ty, self.tz);
        let (end, sx, sy, sz, dx, dy, dz, length) =
            (self.end, self.sx, self.sy, self.sz, self.dx, self.dy, self.dz, self.length);
        let mut n = 0;
        while n < out.len() {
            // OctoMap's choice of axis, ties included (the borders are
            // never NaN). Branch-free selects would make each step wait on
            // the last one's comparisons: slower, although the order of
            // axes is mispredicted every few steps.
            if tx < ty && tx < tz {
                key = key.wrapping_add(sx);
                tx += dx;
            } else if tx >= ty && ty < tz {
                key = key.wrapping_add(sy);
                ty += dy;
            } else {
                key = key.wrapping_add(sz);
                tz += dz;
            }
            // Stop at the end's cell, or at the length when rounding carried
            // the walk past it (all three borders beyond it: their minimum
            // is), or where the walk would leave the tree (OctoMap asserts it
            // does not).
            if (key == end) | ((tx > length) & (ty > length) & (tz > length)) | (key & OFF_TREE != 0) {
                self.done = true;
                break;
            }
            out[n] = key;
            n += 1;
        }
        (self.key, self.tx, self.ty, self.tz) = (key, tx, ty, tz);
        n
    }
}

impl Iterator for RayCells {
    type Item = Packed;

    fn next(&mut self) -> Option<Packed> {
        let mut one = [0];
        (self.fill(&mut one) == 1).then_some(one[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(origin: [f32; 3], end: [f32; 3], res: f64) -> Option<Vec<Key>> {
        let rf = 1.0 / res;
        point_key(origin, rf)?;
        point_key(end, rf)?;
        Some(
            ray_cells(origin, end, res)
                .map_or(vec![], |(first, rest)| std::iter::once(first).chain(rest).map(unpack).collect()),
        )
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
        assert_eq!(unpack(pack([1, 65535, 7])), [1, 65535, 7]);
    }

    #[test]
    fn a_ray_crosses_the_cells_to_the_end_without_the_end() {
        let xs: Vec<i64> =
            ray([0.05, 0.05, 0.05], [0.95, 0.05, 0.05], 0.1).unwrap().iter().map(|k| lattice(*k)[0]).collect();
        assert_eq!(xs, (0..9).collect::<Vec<_>>());
        assert_eq!(ray([0.05, 0.05, 0.05], [0.06, 0.05, 0.05], 0.1), Some(vec![]));
        assert_eq!(ray([0.05, 0.05, 0.05], [4000.0, 0.05, 0.05], 0.1), None);
        // A walk along the tree's edge stops there.
        let edge = ray([-3276.75, 0.05, 0.05], [-3276.75, 3.05, 0.05], 0.1).unwrap();
        assert_eq!((edge.len(), edge[0][0]), (30, 0));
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
