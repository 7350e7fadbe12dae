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

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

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

type P = [f64; 3];

fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: P, b: P) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: P, b: P) -> P {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
/// floor as an integer without libm's `floor` call (no SSE4.1 rounding in
/// the baseline x86-64 target)
#[inline]
fn ifloor(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}
fn norm(a: P) -> f64 {
    dot(a, a).sqrt()
}
fn unit(a: P) -> P {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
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

// ---- the angle test of eqs. 5.1-5.2 ------------------------------------------

/// The three projected angles (alpha in y-z, beta in z-x, gamma in x-y) of a
/// direction as eq. 5.1 defines them, with atan2 in place of atan of the
/// ratio; `None` where the direction's projection on that plane is too short
/// for its angle to mean anything.
fn projected_angles(u: P, min_frac: f64) -> [Option<f64>; 3] {
    let n = norm(u);
    let ang = |num: f64, den: f64| {
        if (num * num + den * den).sqrt() <= min_frac * n {
            None
        } else {
            Some(num.atan2(den))
        }
    };
    [ang(u[1], u[2]), ang(u[2], u[0]), ang(u[1], u[0])]
}

/// Difference of two angles modulo pi (atan of a ratio does not tell a
/// direction from its reverse), reduced to [0, pi/2].
fn line_angle_diff(a: f64, b: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let d = (a - b).rem_euclid(pi);
    d.min(pi - d)
}

/// Eq. 5.2 in the three planes: the direction `next` stays within `thresh`
/// (radians, < pi/2) of `prev`; planes where either projection degenerates
/// are skipped. Same result as comparing the atan2 angles of
/// [`projected_angles`] modulo pi, without trigonometry: the line angle
/// between 2D vectors a and b is at most `thresh` iff
/// |a x b| <= tan(thresh) |a . b|.
pub fn angle_ok(prev: P, next: P, thresh: f64) -> bool {
    AngleTest::new(thresh).ok(prev, next)
}

/// [`angle_ok`] with its constants computed once.
#[derive(Clone, Copy, Debug)]
pub struct AngleTest {
    tan_th: f64,
    min_frac2: f64,
}

impl AngleTest {
    pub fn new(thresh: f64) -> Self {
        let min_frac = thresh.sin().clamp(0.05, 0.5);
        // a lattice diagonal at exactly the threshold passes
        Self { tan_th: thresh.tan() * (1.0 + 1e-9), min_frac2: min_frac * min_frac }
    }

    #[inline]
    pub fn ok(&self, prev: P, next: P) -> bool {
        let (ma, mb) = (self.min_frac2 * dot(prev, prev), self.min_frac2 * dot(next, next));
        // (first, second) components of the y-z (alpha), z-x (beta), x-y (gamma) projections
        const PLANES: [(usize, usize); 3] = [(2, 1), (0, 2), (0, 1)];
        PLANES.iter().all(|&(i, j)| {
            let (ax, ay, bx, by) = (prev[i], prev[j], next[i], next[j]);
            let (la, lb) = (ax * ax + ay * ay, bx * bx + by * by);
            if la <= ma || lb <= mb {
                return true;
            }
            (ax * by - ay * bx).abs() <= self.tan_th * (ax * bx + ay * by).abs()
        })
    }
}

/// Reference form of [`angle_ok`] with the angles of eq. 5.1 (tests only).
pub fn angle_ok_atan2(prev: P, next: P, thresh: f64) -> bool {
    let min_frac = thresh.sin().clamp(0.05, 0.5);
    let a = projected_angles(prev, min_frac);
    let b = projected_angles(next, min_frac);
    (0..3).all(|k| match (a[k], b[k]) {
        (Some(x), Some(y)) => line_angle_diff(x, y) <= thresh * (1.0 + 1e-9),
        _ => true,
    })
}

// ---- the thesis method ---------------------------------------------------------

#[derive(Clone, Copy, PartialEq, Debug)]
enum Break {
    Start,
    Distance,
    Angle,
}

struct Face {
    anchor: P,
    /// the cluster's line (unit) while its points are collinear
    dir: Option<P>,
    /// squared distance from the anchor to the line's farthest point
    far2: f64,
    /// the cluster's plane normal once its points span a plane
    normal: Option<P>,
}

/// The clustered points by cell of edge `2 dist_thresh`: a ball of radius
/// `dist_thresh` meets at most the 2 x 2 x 2 cells next to its centre. Each
/// cell holds the head of a linked list through `next` (most recently
/// clustered first); every point's cell slot is computed once up front. The
/// cells are a dense array over the points' bounding box when that is small
/// enough, else a hash map.
struct Hash {
    cell: f64,
    lo: [i64; 3],
    dims: [i64; 3],
    dense: Vec<u32>,
    map: KeyMap<u32>,
    next: Vec<u32>,
    /// dense layout: the slot of each point's cell
    slot_of: Vec<u32>,
}

const NIL: u32 = u32::MAX;
const DENSE_CELLS: i64 = 1 << 24;

impl Hash {
    fn new(pts: &[P], cell: f64) -> Self {
        let mut h = Hash {
            cell,
            lo: [0; 3],
            dims: [0; 3],
            dense: Vec::new(),
            map: KeyMap::default(),
            next: vec![NIL; pts.len()],
            slot_of: Vec::new(),
        };
        if pts.is_empty() {
            return h;
        }
        // the key is monotonic in each coordinate: the keys' bounds are the
        // bounds' keys
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in pts {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        let (lo, hi) = (h.key(lo), h.key(hi));
        // one cell of margin all round, so that the 2 x 2 x 2 block is always inside
        let dims = [0, 1, 2].map(|a| hi[a] - lo[a] + 3);
        if dims.iter().try_fold(1i64, |acc, &d| acc.checked_mul(d)).is_some_and(|c| c <= DENSE_CELLS) {
            h.lo = lo.map(|v| v - 1);
            h.dims = dims;
            h.dense = vec![NIL; (dims[0] * dims[1] * dims[2]) as usize];
            h.slot_of = pts.iter().map(|&p| h.dense_slot(h.key(p))).collect();
        }
        h
    }
    fn key(&self, p: P) -> [i64; 3] {
        p.map(|c| ifloor(c / self.cell))
    }
    fn dense_slot(&self, k: [i64; 3]) -> u32 {
        (((k[2] - self.lo[2]) * self.dims[1] + (k[1] - self.lo[1])) * self.dims[0] + (k[0] - self.lo[0])) as u32
    }
    fn head(&self, k: [i64; 3]) -> u32 {
        if self.dense.is_empty() {
            self.map.get(&k).copied().unwrap_or(NIL)
        } else {
            self.dense[self.dense_slot(k) as usize]
        }
    }
    fn insert(&mut self, i: usize, p: P) {
        let head = if self.dense.is_empty() {
            let k = self.key(p);
            self.map.entry(k).or_insert(NIL)
        } else {
            &mut self.dense[self.slot_of[i] as usize]
        };
        self.next[i] = std::mem::replace(head, i as u32);
    }
    /// Calls `f` on every stored point of the cells a ball of radius
    /// `cell / 2` around `p` meets; cells farther than that are skipped.
    fn near(&self, p: P, mut f: impl FnMut(usize)) {
        let s = p.map(|c| c / self.cell);
        let base = s.map(ifloor);
        let lo = [0, 1, 2].map(|a| if s[a] - base[a] as f64 >= 0.5 { base[a] } else { base[a] - 1 });
        // squared distance from p to the other cell of the block along each
        // axis (`base` contains p), less a margin for rounding in `key`
        let gap2 = [0, 1, 2].map(|a| {
            let boundary = if lo[a] == base[a] { base[a] + 1 } else { base[a] } as f64 * self.cell;
            let g = ((boundary - p[a]).abs() - 1e-9 * (1.0 + p[a].abs())).max(0.0);
            g * g
        });
        let r2 = 0.25 * self.cell * self.cell;
        for dz in 0..2 {
            for dy in 0..2 {
                for dx in 0..2 {
                    let k = [lo[0] + dx, lo[1] + dy, lo[2] + dz];
                    let g2 = (0..3).fold(0.0, |acc, a| if k[a] == base[a] { acc } else { acc + gap2[a] });
                    if g2 >= r2 {
                        continue;
                    }
                    let mut i = self.head(k);
                    while i != NIL {
                        f(i as usize);
                        i = self.next[i as usize];
                    }
                }
            }
        }
    }
}

struct Thesis<'a> {
    pts: &'a [P],
    p: ThesisParams,
    sin_th: f64,
    angle: AngleTest,
    labels: Vec<i64>,
    faces: Vec<Face>,
    hash: Hash,
}

impl Thesis<'_> {
    fn assign(&mut self, i: usize, c: usize) {
        self.labels[i] = c as i64;
        self.hash.insert(i, self.pts[i]);
        let p = self.pts[i];
        let plane_dist = 0.6 * self.p.dist_thresh;
        let f = &mut self.faces[c];
        if f.normal.is_some() {
            return;
        }
        let v = sub(p, f.anchor);
        let lv2 = dot(v, v);
        if lv2 < 1e-24 {
            return;
        }
        match f.dir {
            None => {
                f.dir = Some(unit(v));
                f.far2 = lv2;
            }
            Some(d) => {
                let off = cross(d, v);
                // a cluster spans a plane only across layers of the order: within
                // one layer a face is a (possibly thick) line
                if dot(off, off) > plane_dist * plane_dist && v[2].abs() >= 0.5 * self.p.dist_thresh {
                    f.normal = Some(unit(off));
                } else if lv2 > f.far2 && v[2].abs() < 0.5 * self.p.dist_thresh {
                    // the line's direction from its two farthest points of one layer
                    f.dir = Some(unit(v));
                    f.far2 = lv2;
                }
            }
        }
    }

    fn new_cluster(&mut self, i: usize) -> usize {
        self.faces.push(Face { anchor: self.pts[i], dir: None, far2: 0.0, normal: None });
        let c = self.faces.len() - 1;
        self.assign(i, c);
        c
    }

    /// `vC`: the existing cluster that point `i` joins after a break by
    /// distance, if any (the nearest of those that accept it).
    fn existing_cluster(&self, i: usize) -> Option<usize> {
        let o = self.pts[i];
        let n = self.pts.len();
        let dt = self.p.dist_thresh;
        let ahead = if i + 1 < n && norm(sub(self.pts[i + 1], o)) < dt { Some(sub(self.pts[i + 1], o)) } else { None };
        let sin_th = self.sin_th;
        let mut best: Option<(f64, usize)> = None;
        let dt2 = dt * dt;
        self.hash.near(o, |q| {
            let step = sub(o, self.pts[q]);
            let d2 = dot(step, step);
            if d2 >= dt2 || best.is_some_and(|(bd, _)| bd * bd <= d2) {
                return;
            }
            let d = d2.sqrt();
            let c = self.labels[q] as usize;
            let f = &self.faces[c];
            let ok = if let Some(nrm) = f.normal {
                // a face: the step (and the run ahead) stay in its plane
                dot(step, nrm).abs() <= sin_th * d && ahead.is_none_or(|a| dot(a, nrm).abs() <= sin_th * norm(a))
            } else if let Some(dir) = f.dir {
                // a line: the step follows it, or climbs to the next layer
                // of the order, spanning the face
                self.angle.ok(dir, step)
                    || (step[2] > 0.5 * d && dot(step, dir).abs() <= sin_th * d)
            } else {
                true
            };
            if ok {
                best = Some((d, c));
            }
        });
        best.map(|(_, c)| c)
    }
}

/// The thesis' algorithms 2-3 on the ordered points `pts`.
pub fn thesis(pts: &[P], p: ThesisParams) -> Clustering {
    let n = pts.len();
    let mut t = Thesis {
        pts,
        p,
        sin_th: p.angle_thresh.to_radians().sin(),
        angle: AngleTest::new(p.angle_thresh.to_radians()),
        labels: vec![-1; n],
        faces: Vec::new(),
        hash: Hash::new(pts, 2.0 * p.dist_thresh.max(1e-9)),
    };
    let dt2 = p.dist_thresh * p.dist_thresh;
    let mut brk = Break::Start;
    let mut i = 0;
    while i < n {
        // algorithm 2 forms the first two clusters by runs alone; algorithm 3
        // then branches on what broke the previous run
        let c = match brk {
            Break::Distance if t.faces.len() >= 2 => t.existing_cluster(i).unwrap_or_else(|| t.faces.len()),
            _ => t.faces.len(),
        };
        if c == t.faces.len() {
            t.new_cluster(i);
        } else {
            t.assign(i, c);
        }
        // next_pts_add: absorb the following points that pass both tests
        let mut prev: Option<P> = None;
        let mut j = i;
        loop {
            let k = j + 1;
            if k >= n {
                break;
            }
            let step = sub(pts[k], pts[j]);
            if dot(step, step) >= dt2 {
                brk = Break::Distance;
                break;
            }
            if prev.is_some_and(|d| !t.angle.ok(d, step)) {
                brk = Break::Angle;
                break;
            }
            t.assign(k, c);
            prev = Some(step);
            j = k;
        }
        i = j + 1;
    }
    finish(pts, t.labels, p.min_points)
}

// ---- the components method -----------------------------------------------------

/// Connected components (26-connectivity) of the voxel lattice, each split
/// into planar faces by region growing on normals.
pub fn components(pts: &[P], p: ComponentsParams) -> Clustering {
    let n = pts.len();
    let vs = p.voxel_size;
    let key = |q: P| q.map(|c| (c / vs).round() as i64);
    let mut map: KeyMap<usize> = KeyMap::with_capacity_and_hasher(n, Default::default());
    for (i, &q) in pts.iter().enumerate() {
        map.entry(key(q)).or_insert(i);
    }
    let keys: Vec<[i64; 3]> = pts.iter().map(|&q| key(q)).collect();
    let neighbours = |i: usize, r: i64, out: &mut Vec<usize>| {
        out.clear();
        let k = keys[i];
        for dx in -r..=r {
            for dy in -r..=r {
                for dz in -r..=r {
                    if let Some(&j) = map.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        if j != i {
                            out.push(j);
                        }
                    }
                }
            }
        }
    };
    // normals: smallest eigenvector of the neighbourhood's covariance
    let mut normals = vec![[0.0; 3]; n];
    let mut flat = vec![f64::INFINITY; n]; // smallest / total variance ("curvature")
    let mut linear = vec![false; n];
    let mut nb = Vec::new();
    for i in 0..n {
        neighbours(i, p.normal_radius.max(1), &mut nb);
        if nb.len() < 3 {
            continue;
        }
        let mut idx = nb.clone();
        idx.push(i);
        let (_, cov) = mean_cov(pts, &idx);
        let (vals, vecs) = eigen_sym3(cov);
        let tot = vals[0] + vals[1] + vals[2];
        if vals[1] < LINEAR * vals[0] {
            // a linear neighbourhood (a face seen in one layer): its direction
            normals[i] = vecs[0];
            linear[i] = true;
            flat[i] = if tot > 0.0 { vals[1] / tot } else { 0.0 };
        } else {
            normals[i] = vecs[2];
            flat[i] = if tot > 0.0 { vals[2] / tot } else { 0.0 };
        }
    }
    let cos_th = p.angle_thresh.to_radians().cos();
    let mut labels = vec![-1i64; n];
    let mut comp = vec![usize::MAX; n];
    let mut next_label = 0i64;
    let mut seed_normal: Vec<(P, bool)> = Vec::new();
    let mut stack = Vec::new();
    for s in 0..n {
        if comp[s] != usize::MAX || keys[s] != keys[map[&keys[s]]] || map[&keys[s]] != s {
            continue;
        }
        // one component
        let mut members = vec![s];
        comp[s] = s;
        stack.push(s);
        while let Some(i) = stack.pop() {
            neighbours(i, 1, &mut nb);
            for &j in &nb {
                if comp[j] == usize::MAX {
                    comp[j] = s;
                    members.push(j);
                    stack.push(j);
                }
            }
        }
        // region growing inside it: seeds flattest first
        members.sort_by(|&a, &b| flat[a].total_cmp(&flat[b]).then(a.cmp(&b)));
        for &seed in &members {
            if labels[seed] >= 0 || !(flat[seed] <= FLAT_GROW) {
                continue;
            }
            let ns = normals[seed];
            let l = next_label;
            next_label += 1;
            seed_normal.push((ns, linear[seed]));
            labels[seed] = l;
            stack.push(seed);
            while let Some(i) = stack.pop() {
                neighbours(i, 1, &mut nb);
                for &j in &nb {
                    if labels[j] < 0
                        && flat[j] <= FLAT_GROW
                        && linear[j] == linear[seed]
                        && dot(normals[j], ns).abs() >= cos_th
                    {
                        labels[j] = l;
                        stack.push(j);
                    }
                }
            }
        }
        // edge and corner voxels (no clear normal) join the neighbouring face
        // whose normal fits theirs best, layer by layer from the faces
        loop {
            let mut changed = Vec::new();
            for &i in &members {
                if labels[i] >= 0 {
                    continue;
                }
                neighbours(i, 1, &mut nb);
                let best = nb
                    .iter()
                    .filter(|&&j| labels[j] >= 0)
                    .map(|&j| {
                        let (sn, _) = seed_normal[labels[j] as usize];
                        (dot(sn, normals[i]).abs(), labels[j])
                    })
                    .max_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
                if let Some((_, l)) = best {
                    changed.push((i, l));
                }
            }
            if changed.is_empty() {
                break;
            }
            for (i, l) in changed {
                labels[i] = l;
            }
        }
        // a component with no flat voxel at all is one cluster
        if members.iter().all(|&i| labels[i] < 0) {
            let l = next_label;
            next_label += 1;
            seed_normal.push(([0.0, 0.0, 1.0], false));
            for &i in &members {
                labels[i] = l;
            }
        }
    }
    // duplicates of a lattice cell take the label of the cell's first point
    for i in 0..n {
        let f = map[&keys[i]];
        if f != i {
            labels[i] = labels[f];
        }
    }
    finish(pts, labels, p.min_points)
}

// ---- shared: dropping small clusters, boxes ------------------------------------------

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
