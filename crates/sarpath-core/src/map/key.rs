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

/// OctoMap's `computeRayKeys`: calls `visit` with each cell a beam from
/// `origin` to `end` crosses, from the origin's cell on, without the end's
/// own cell. False (and no cell visited) when either end is outside the
/// tree: OctoMap then skips the beam.
#[inline]
pub fn walk_ray(origin: [f32; 3], end: [f32; 3], resolution: f64, mut visit: impl FnMut(Key)) -> bool {
    let rf = 1.0 / resolution;
    let (Some(key_origin), Some(key_end)) = (point_key(origin, rf), point_key(end, rf)) else {
        return false;
    };
    if key_origin == key_end {
        return true;
    }
    visit(key_origin);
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
    let end = key_end.map(|k| k as i32);
    let mut key = key_origin.map(|k| k as i32);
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
        if key == end {
            return true;
        }
        // Rounding can carry the walk past the end's key: stop at the
        // length. The `!(<=)` also ends a walk whose direction rounded to
        // NaN, and the range test one that would leave the tree (OctoMap
        // asserts there).
        if !(t_max[0].min(t_max[1]).min(t_max[2]) <= length as f64)
            || !(0..2 * TREE_MAX_VAL).contains(&key[dim])
        {
            return true;
        }
        visit(key.map(|k| k as u16));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(origin: [f32; 3], end: [f32; 3], res: f64) -> Option<Vec<Key>> {
        let mut out = Vec::new();
        walk_ray(origin, end, res, |k| out.push(k)).then_some(out)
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
