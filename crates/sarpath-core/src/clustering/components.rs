//! The components method: connected components split into planar faces
//! by region growing on per-voxel normals.

use super::*;

/// Connected components (26-connectivity) of the voxel lattice, each split
/// into planar faces by region growing on normals.
pub fn components(pts: &[P], p: ComponentsParams) -> Clustering {
    let n = pts.len();
    let cells = Cells::new(pts, p.voxel_size);
    let shape = Shape::of(pts, &cells, p.normal_radius.max(1));
    let cos_th = p.angle_thresh.to_radians().cos();
    let mut faces = Faces { labels: vec![-1i64; n], seed_normal: Vec::new() };
    let mut comp = vec![usize::MAX; n];
    let mut nb = Vec::new();
    for s in 0..n {
        if comp[s] != usize::MAX || cells.first[&cells.keys[s]] != s {
            continue;
        }
        let mut members = cells.component(s, &mut comp, &mut nb);
        faces.grow(&mut members, &cells, &shape, cos_th, &mut nb);
        faces.join_edges(&members, &cells, &shape, &mut nb);
        // a component with no flat voxel at all is one cluster
        if members.iter().all(|&i| faces.labels[i] < 0) {
            let l = faces.open(([0.0, 0.0, 1.0], false));
            for &i in &members {
                faces.labels[i] = l;
            }
        }
    }
    // duplicates of a lattice cell take the label of the cell's first point
    let mut labels = faces.labels;
    for i in 0..n {
        let f = cells.first[&cells.keys[i]];
        if f != i {
            labels[i] = labels[f];
        }
    }
    finish(pts, labels, p.min_points)
}

/// The points on the voxel lattice: each point's cell, and each cell's
/// first point.
struct Cells {
    keys: Vec<[i64; 3]>,
    first: KeyMap<usize>,
}

impl Cells {
    fn new(pts: &[P], voxel_size: f64) -> Self {
        let key = |q: P| q.map(|c| (c / voxel_size).round() as i64);
        let mut first: KeyMap<usize> = KeyMap::with_capacity_and_hasher(pts.len(), Default::default());
        for (i, &q) in pts.iter().enumerate() {
            first.entry(key(q)).or_insert(i);
        }
        Self { keys: pts.iter().map(|&q| key(q)).collect(), first }
    }

    /// The first points of the cells within `r` cells (Chebyshev) of point
    /// `i`'s, other than `i`, into `out`.
    fn neighbours(&self, i: usize, r: i64, out: &mut Vec<usize>) {
        out.clear();
        let k = self.keys[i];
        for dx in -r..=r {
            for dy in -r..=r {
                for dz in -r..=r {
                    if let Some(&j) = self.first.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        if j != i {
                            out.push(j);
                        }
                    }
                }
            }
        }
    }

    /// The component (26-connected) of point `s`, its points marked in `comp`.
    fn component(&self, s: usize, comp: &mut [usize], nb: &mut Vec<usize>) -> Vec<usize> {
        let mut members = vec![s];
        let mut stack = vec![s];
        comp[s] = s;
        while let Some(i) = stack.pop() {
            self.neighbours(i, 1, nb);
            for &j in nb.iter() {
                if comp[j] == usize::MAX {
                    comp[j] = s;
                    members.push(j);
                    stack.push(j);
                }
            }
        }
        members
    }
}

/// Per point, the shape of its neighbourhood: its normal (the smallest
/// eigenvector of the covariance; its direction where the neighbourhood is
/// a line, a face seen in one layer), how far from flat it is (smallest
/// over total variance, the "curvature"), and whether it is a line.
struct Shape {
    normals: Vec<P>,
    flat: Vec<f64>,
    linear: Vec<bool>,
}

impl Shape {
    fn of(pts: &[P], cells: &Cells, radius: i64) -> Self {
        let n = pts.len();
        let mut shape = Self { normals: vec![[0.0; 3]; n], flat: vec![f64::INFINITY; n], linear: vec![false; n] };
        let mut nb = Vec::new();
        for i in 0..n {
            cells.neighbours(i, radius, &mut nb);
            if nb.len() < 3 {
                continue;
            }
            let mut idx = nb.clone();
            idx.push(i);
            let (_, cov) = mean_cov(pts, &idx);
            let (vals, vecs) = eigen_sym3(cov);
            let tot = vals[0] + vals[1] + vals[2];
            if vals[1] < LINEAR * vals[0] {
                shape.normals[i] = vecs[0];
                shape.linear[i] = true;
                shape.flat[i] = if tot > 0.0 { vals[1] / tot } else { 0.0 };
            } else {
                shape.normals[i] = vecs[2];
                shape.flat[i] = if tot > 0.0 { vals[2] / tot } else { 0.0 };
            }
        }
        shape
    }
}

/// The faces found so far: each point's label (-1: none yet) and each
/// face's seed normal (and whether the seed was a line).
struct Faces {
    labels: Vec<i64>,
    seed_normal: Vec<(P, bool)>,
}

impl Faces {
    /// A new face of this seed normal; its label.
    fn open(&mut self, seed: (P, bool)) -> i64 {
        self.seed_normal.push(seed);
        self.seed_normal.len() as i64 - 1
    }

    /// Region growing inside one component: seeds flattest first, a face
    /// taking the flat neighbours of its seed's kind whose normal is within
    /// the angle of the seed's.
    fn grow(&mut self, members: &mut [usize], cells: &Cells, shape: &Shape, cos_th: f64, nb: &mut Vec<usize>) {
        let Shape { normals, flat, linear } = shape;
        members.sort_by(|&a, &b| flat[a].total_cmp(&flat[b]).then(a.cmp(&b)));
        let mut stack = Vec::new();
        for &seed in members.iter() {
            if self.labels[seed] >= 0 || !(flat[seed] <= FLAT_GROW) {
                continue;
            }
            let ns = normals[seed];
            let l = self.open((ns, linear[seed]));
            self.labels[seed] = l;
            stack.push(seed);
            while let Some(i) = stack.pop() {
                cells.neighbours(i, 1, nb);
                for &j in nb.iter() {
                    if self.labels[j] < 0
                        && flat[j] <= FLAT_GROW
                        && linear[j] == linear[seed]
                        && dot(normals[j], ns).abs() >= cos_th
                    {
                        self.labels[j] = l;
                        stack.push(j);
                    }
                }
            }
        }
    }

    /// Edge and corner voxels (no clear normal) join the neighbouring face
    /// whose normal fits theirs best, layer by layer from the faces.
    fn join_edges(&mut self, members: &[usize], cells: &Cells, shape: &Shape, nb: &mut Vec<usize>) {
        loop {
            let mut changed = Vec::new();
            for &i in members {
                if self.labels[i] >= 0 {
                    continue;
                }
                cells.neighbours(i, 1, nb);
                let best = nb
                    .iter()
                    .filter(|&&j| self.labels[j] >= 0)
                    .map(|&j| {
                        let (sn, _) = self.seed_normal[self.labels[j] as usize];
                        (dot(sn, shape.normals[i]).abs(), self.labels[j])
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
                self.labels[i] = l;
            }
        }
    }
}
