//! The thesis method: algorithms 2-3 on an ordered vector of voxel centres.

use super::*;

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
