//! Clustering of occupied voxel centres into obstacle faces (thesis ch. 5).
//!
//! Two methods with the same output (`Clustering`):
//!
//! * [`thesis`]: algorithms 2-3 of the thesis on an *ordered* vector of voxel
//!   centres `^W O`: runs of consecutive points that pass the distance test
//!   and the angle test of eqs. 5.1-5.2 form a cluster; a break by distance
//!   first tries to put the point into an existing cluster (`vC`), else
//!   opens a new one; a break by angle opens a new cluster. See
//!   `docs/clustering.md` for the readings taken where the thesis is silent.
//! * [`components`]: connected components (26-connectivity) of the voxel set,
//!   each split into planar faces by region growing on per-voxel normals.
//!
//! Both drop clusters below `min_points` and give per cluster its centroid,
//! axis-aligned box and oriented box (PCA of its points).
//!
//! The parts: `angle` (the angle test of eqs. 5.1-5.2), `thesis` and
//! `components` (the two methods), `boxes` (the boxes the planners check
//! against when they plan on clusters); this module holds what they share:
//! the parameters, the output, dropping small clusters and the boxes of a
//! cluster's points.

mod angle;
pub mod boxes;
mod components;
mod thesis;

pub use angle::{angle_ok, angle_ok_atan2, AngleTest};
pub use components::components;
pub use thesis::thesis;

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use crate::geometry::Vec3;

/// A multiply-rotate hasher for integer voxel keys (SipHash, the default,
/// costs more than the clustering itself).
#[derive(Default)]
struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for c in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..c.len()].copy_from_slice(c);
            self.write_u64(u64::from_le_bytes(w));
        }
    }
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_i64(&mut self, i: i64) {
        self.write_u64(i as u64);
    }
    fn write_usize(&mut self, i: usize) {
        self.write_u64(i as u64);
    }
}

type KeyMap<V> = HashMap<[i64; 3], V, BuildHasherDefault<KeyHasher>>;

/// A point or a direction as it crosses to Python; the maths on it is
/// glam's (`Vec3`), the same operations in the same order as written out.
type P = [f64; 3];

fn v(a: P) -> Vec3 {
    Vec3::from_array(a)
}
fn sub(a: P, b: P) -> P {
    (v(a) - v(b)).to_array()
}
fn dot(a: P, b: P) -> f64 {
    v(a).dot(v(b))
}
fn cross(a: P, b: P) -> P {
    v(a).cross(v(b)).to_array()
}
/// floor as an integer without libm's `floor` call (no SSE4.1 rounding in
/// the baseline x86-64 target)
#[inline]
fn ifloor(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}
fn norm(a: P) -> f64 {
    v(a).length()
}
fn unit(a: P) -> P {
    (v(a) / norm(a)).to_array()
}

/// Parameters of the thesis method.
#[derive(Clone, Copy, Debug)]
pub struct ThesisParams {
    /// consecutive points of one cluster are closer than this (m)
    pub dist_thresh: f64,
    /// largest change of direction on one face (degrees), eq. 5.2
    pub angle_thresh: f64,
    /// clusters with fewer points are dropped
    pub min_points: usize,
}

/// A neighbourhood whose second variance is below this share of the first is
/// a line (a face seen in a single layer); its feature is its direction.
const LINEAR: f64 = 0.1;
/// Voxels whose neighbourhood's smallest variance is above this share of the
/// total (edges, corners, clutter) neither seed nor grow faces; they join the
/// best-fitting neighbouring face afterwards.
const FLAT_GROW: f64 = 0.03;

/// Parameters of the components method.
#[derive(Clone, Copy, Debug)]
pub struct ComponentsParams {
    /// edge of the voxel lattice (m)
    pub voxel_size: f64,
    /// largest angle between a voxel's normal and its face's seed normal (degrees)
    pub angle_thresh: f64,
    /// clusters with fewer points are dropped
    pub min_points: usize,
    /// normals from the neighbours within this many voxels (Chebyshev)
    pub normal_radius: i64,
}

/// One cluster's geometry.
#[derive(Clone, Debug)]
pub struct ClusterBox {
    pub size: usize,
    pub centroid: P,
    pub aabb_min: P,
    pub aabb_max: P,
    pub obb_center: P,
    /// rows: the box's axes (unit, right-handed), largest spread first
    pub obb_axes: [P; 3],
    pub obb_half_extents: P,
}

impl ClusterBox {
    /// The 8 corners of the axis-aligned box, bit i of the index picks max on axis i.
    pub fn aabb_corners(&self) -> [P; 8] {
        let mut c = [[0.0; 3]; 8];
        for (k, ck) in c.iter_mut().enumerate() {
            for i in 0..3 {
                ck[i] = if k >> i & 1 == 1 { self.aabb_max[i] } else { self.aabb_min[i] };
            }
        }
        c
    }
    /// The 8 corners of the oriented box (same bit convention on its axes).
    pub fn obb_corners(&self) -> [P; 8] {
        let mut c = [[0.0; 3]; 8];
        for (k, ck) in c.iter_mut().enumerate() {
            let mut p = self.obb_center;
            for a in 0..3 {
                let s = if k >> a & 1 == 1 { 1.0 } else { -1.0 } * self.obb_half_extents[a];
                for i in 0..3 {
                    p[i] += s * self.obb_axes[a][i];
                }
            }
            *ck = p;
        }
        c
    }
}

/// Output of both methods: `labels[i]` the cluster of point `i` (-1 =
/// dropped), clusters numbered 0.. in order of their first point.
#[derive(Clone, Debug)]
pub struct Clustering {
    pub labels: Vec<i64>,
    pub clusters: Vec<ClusterBox>,
}

/// The points of each of `m` clusters, grouped by label with a counting sort:
/// cluster `c`'s point indices, ascending, are `members[start[c]..start[c + 1]]`;
/// points with a negative label belong to none. Returns `(start, members)`.
pub(crate) fn members_by_label(labels: &[i64], m: usize) -> (Vec<usize>, Vec<usize>) {
    let mut start = vec![0usize; m + 1];
    for &l in labels {
        if l >= 0 {
            assert!((l as usize) < m, "label {l} out of range ({m} clusters)");
            start[l as usize + 1] += 1;
        }
    }
    for c in 0..m {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut members = vec![0usize; start[m]];
    for (i, &l) in labels.iter().enumerate() {
        if l >= 0 {
            members[fill[l as usize]] = i;
            fill[l as usize] += 1;
        }
    }
    (start, members)
}

fn finish(pts: &[P], mut labels: Vec<i64>, min_points: usize) -> Clustering {
    let m = labels.iter().copied().max().map_or(0, |x| (x + 1).max(0) as usize);
    let (start, flat) = members_by_label(&labels, m);
    let size = |c: usize| start[c + 1] - start[c];
    // renumber kept clusters in order of their first point (members are ascending)
    let mut order: Vec<usize> = (0..m).filter(|&c| size(c) > 0 && size(c) >= min_points).collect();
    order.sort_by_key(|&c| flat[start[c]]);
    let mut new_id = vec![-1i64; m];
    for (k, &c) in order.iter().enumerate() {
        new_id[c] = k as i64;
    }
    for l in labels.iter_mut() {
        if *l >= 0 {
            *l = new_id[*l as usize];
        }
    }
    let clusters = order.iter().map(|&c| cluster_box(pts, &flat[start[c]..start[c + 1]])).collect();
    Clustering { labels, clusters }
}

fn mean_cov(pts: &[P], idx: &[usize]) -> (P, [[f64; 3]; 3]) {
    let n = idx.len() as f64;
    let mut m = [0.0; 3];
    for &i in idx {
        for k in 0..3 {
            m[k] += pts[i][k];
        }
    }
    m = m.map(|v| v / n);
    let mut c = [[0.0; 3]; 3];
    for &i in idx {
        let d = sub(pts[i], m);
        // the upper triangle; the matrix is symmetric
        for a in 0..3 {
            for b in a..3 {
                c[a][b] += d[a] * d[b] / n;
            }
        }
    }
    for a in 0..3 {
        for b in 0..a {
            c[a][b] = c[b][a];
        }
    }
    (m, c)
}

/// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations:
/// eigenvalues in decreasing order and their unit eigenvectors (a
/// right-handed frame).
pub fn eigen_sym3(a: [[f64; 3]; 3]) -> (P, [P; 3]) {
    let mut a = a;
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]; // columns = eigenvectors
    for _ in 0..50 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let scale = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2);
        if off <= 1e-22 * scale || scale == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // A' = J^T A J
            for k in 0..3 {
                let akp = a[k][p];
                let akq = a[k][q];
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let apk = a[p][k];
                let aqk = a[q][k];
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in v.iter_mut() {
                let vp = row[p];
                let vq = row[q];
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&x, &y| a[y][y].total_cmp(&a[x][x]));
    let vals = idx.map(|k| a[k][k]);
    let col = |k: usize| [v[0][k], v[1][k], v[2][k]];
    let e0 = unit(col(idx[0]));
    let e1 = unit(col(idx[1]));
    let e2 = cross(e0, e1);
    (vals, [e0, e1, e2])
}

fn cluster_box(pts: &[P], idx: &[usize]) -> ClusterBox {
    let (mean, cov) = mean_cov(pts, idx);
    // plain comparisons: the points are finite (f64::min also handles NaN)
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &i in idx {
        for k in 0..3 {
            let x = pts[i][k];
            if x < lo[k] {
                lo[k] = x;
            }
            if x > hi[k] {
                hi[k] = x;
            }
        }
    }
    let (_, axes) = eigen_sym3(cov);
    let mut plo = [f64::INFINITY; 3];
    let mut phi = [f64::NEG_INFINITY; 3];
    for &i in idx {
        let d = sub(pts[i], mean);
        for a in 0..3 {
            let s = dot(d, axes[a]);
            if s < plo[a] {
                plo[a] = s;
            }
            if s > phi[a] {
                phi[a] = s;
            }
        }
    }
    let mut center = mean;
    let mut half = [0.0; 3];
    for a in 0..3 {
        let mid = 0.5 * (plo[a] + phi[a]);
        half[a] = 0.5 * (phi[a] - plo[a]);
        for k in 0..3 {
            center[k] += mid * axes[a][k];
        }
    }
    ClusterBox {
        size: idx.len(),
        centroid: mean,
        aabb_min: lo,
        aabb_max: hi,
        obb_center: center,
        obb_axes: axes,
        obb_half_extents: half,
    }
}

/// Indices of `pts` in scan-line order of their voxel keys: by z, then y,
/// then x (keys are the coordinates rounded to `voxel_size`).
pub fn scanline_order(pts: &[P], voxel_size: f64) -> Vec<usize> {
    let keys: Vec<[i64; 3]> = pts.iter().map(|q| q.map(|c| (c / voxel_size).round() as i64)).collect();
    let mut lo = [i64::MAX; 3];
    let mut hi = [i64::MIN; 3];
    for k in &keys {
        for a in 0..3 {
            lo[a] = lo[a].min(k[a]);
            hi[a] = hi[a].max(k[a]);
        }
    }
    let mut idx: Vec<usize> = (0..pts.len()).collect();
    if pts.is_empty() || (0..3).any(|a| hi[a] - lo[a] >= 1 << 21) {
        idx.sort_by_key(|&i| (keys[i][2], keys[i][1], keys[i][0], i));
        return idx;
    }
    // each axis in as many bits as its range needs, z highest; ties keep the
    // input order
    let bits = [0, 1, 2].map(|a| 64 - ((hi[a] - lo[a]) as u64).leading_zeros());
    let pack = |k: &[i64; 3]| {
        ((k[2] - lo[2]) as u64) << (bits[0] + bits[1]) | ((k[1] - lo[1]) as u64) << bits[0] | (k[0] - lo[0]) as u64
    };
    if bits.iter().sum::<u32>() <= 32 && pts.len() <= u32::MAX as usize {
        // key and index in one u64: one plain integer sort
        let mut ki: Vec<u64> = keys.iter().enumerate().map(|(i, k)| pack(k) << 32 | i as u64).collect();
        ki.sort_unstable();
        return ki.into_iter().map(|v| (v & 0xffff_ffff) as usize).collect();
    }
    let packed: Vec<u64> = keys.iter().map(pack).collect();
    idx.sort_unstable_by_key(|&i| (packed[i], i));
    idx
}

#[cfg(test)]
mod tests {
    use super::*;

    const TP: ThesisParams = ThesisParams { dist_thresh: 0.15, angle_thresh: 20.0, min_points: 1 };

    #[test]
    fn straight_run_is_one_cluster() {
        let pts: Vec<P> = (0..10).map(|i| [i as f64 * 0.1, 0.0, 0.0]).collect();
        let c = thesis(&pts, TP);
        assert_eq!(c.labels, vec![0; 10]);
    }

    #[test]
    fn angle_break_opens_cluster() {
        let mut pts: Vec<P> = (0..5).map(|i| [i as f64 * 0.1, 0.0, 0.0]).collect();
        pts.extend((1..5).map(|i| [0.4, i as f64 * 0.1, 0.0]));
        let c = thesis(&pts, TP);
        assert_eq!(c.labels, vec![0, 0, 0, 0, 0, 1, 1, 1, 1]);
    }

    #[test]
    fn distance_break_joins_existing_cluster() {
        // run A along x, run B far away, then A continues: after the two
        // clusters of algorithm 2, a break by distance joins A again
        let mut pts: Vec<P> = (0..4).map(|i| [i as f64 * 0.1, 0.0, 0.0]).collect();
        pts.extend((0..4).map(|i| [5.0 + i as f64 * 0.1, 0.0, 0.0]));
        pts.extend((4..8).map(|i| [i as f64 * 0.1, 0.0, 0.0]));
        let c = thesis(&pts, TP);
        assert_eq!(c.labels, [vec![0; 4], vec![1; 4], vec![0; 4]].concat());
    }

    #[test]
    fn eigen_is_orthonormal() {
        let (vals, v) = eigen_sym3([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 0.5]]);
        assert!((vals[0] - 3.0).abs() < 1e-9 && (vals[1] - 1.0).abs() < 1e-9 && (vals[2] - 0.5).abs() < 1e-9);
        assert!((dot(v[0], v[1])).abs() < 1e-9 && (dot(cross(v[0], v[1]), v[2]) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn trig_free_test_equals_atan2_form() {
        let mut x = 12345u64;
        let mut r = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x % 2001) as f64 / 1000.0 - 1.0
        };
        for _ in 0..20000 {
            let (a, b) = ([r(), r(), r()], [r(), r(), r()]);
            let t = (5.0 + 80.0 * (r() + 1.0) / 2.0f64).to_radians();
            if norm(a) < 1e-3 || norm(b) < 1e-3 {
                continue;
            }
            assert_eq!(angle_ok(a, b, t), angle_ok_atan2(a, b, t), "{a:?} {b:?} {t}");
        }
    }

    #[test]
    fn scanline_order_sorts_by_z_y_x_then_input_order() {
        let mut x = 99u64;
        let mut r = |m: u64| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x % m) as f64
        };
        // a small range (one packed u64 per point) and a wide one
        for span in [20u64, 3_000_000] {
            let pts: Vec<P> = (0..3000).map(|_| [r(span) * 0.1, r(span) * 0.1, r(20) * 0.1]).collect();
            let key = |i: usize| pts[i].map(|c| (c / 0.1).round() as i64);
            let mut want: Vec<usize> = (0..pts.len()).collect();
            want.sort_by_key(|&i| (key(i)[2], key(i)[1], key(i)[0], i));
            assert_eq!(scanline_order(&pts, 0.1), want, "span {span}");
        }
    }

    #[test]
    fn angle_wraps() {
        let t = 10f64.to_radians();
        assert!(angle_ok([1.0, 0.001, 0.0], [-1.0, 0.001, 0.0], t));
        assert!(!angle_ok([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], t));
        assert!(!angle_ok([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], t));
    }
}
