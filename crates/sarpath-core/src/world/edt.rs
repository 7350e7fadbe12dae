//! Exact Euclidean distance transform of the voxel lattice (P. F.
//! Felzenszwalb, D. P. Huttenlocher, "Distance transforms of sampled
//! functions", Theory of Computing 8, 415-428, 2012), with its feature
//! transform: for every voxel, the squared distance (in voxels, between
//! centres) to the nearest blocked voxel, and which voxel that is.
//!
//! Blocked are the lattice's non-nodes (occupied, or centre outside the
//! flight volume) and everything outside the grid: each 1-D pass has a site
//! of value 0 just before and just after its line, so the result is exact
//! for the blocked set united with the grid's complement.
//!
//! The transform is separable: a 1-D transform of every row along x (the
//! lower envelope of parabolas rooted at the sites), then of every column
//! along y over the result, then along z. The envelope's root gives the
//! nearest site along the pass, and following it into the previous pass's
//! features gives the nearest site in 3-D.

use crate::search::Lattice;

/// Distances (and optionally features) of every voxel of a lattice.
pub struct DistanceField {
    dims: [usize; 3],
    /// Squared distance in voxels to the nearest blocked voxel (0 on them).
    dist2: Vec<u32>,
    /// The nearest blocked voxel, possibly just outside the grid.
    feature: Vec<[i32; 3]>,
}

/// Scratch of one 1-D transform over a line of `n` samples plus the two
/// boundary sites (positions -1 and n).
struct Envelope {
    /// Roots of the parabolas of the lower envelope.
    v: Vec<i64>,
    /// Boundaries between them.
    z: Vec<f64>,
}

impl Envelope {
    fn new(n: usize) -> Self {
        Self { v: vec![0; n + 2], z: vec![0.0; n + 3] }
    }

    /// Squared distance and nearest site of each sample of `f` (values at
    /// positions 0..n, `f64::INFINITY` where there is no site), with sites
    /// of value 0 at -1 and n.
    fn transform(&mut self, f: &[f64], out: &mut [(f64, i64)]) {
        let n = f.len() as i64;
        let value = |q: i64| if q < 0 || q >= n { 0.0 } else { f[q as usize] };
        let (v, z) = (&mut self.v, &mut self.z);
        let mut k = 0usize;
        v[0] = -1;
        z[0] = f64::NEG_INFINITY;
        z[1] = f64::INFINITY;
        for q in 0..=n {
            let fq = value(q);
            if fq.is_infinite() {
                continue;
            }
            // Drop the parabolas the new one hides, then append it.
            let s = loop {
                let p = v[k];
                let s = ((fq + (q * q) as f64) - (value(p) + (p * p) as f64)) / (2 * (q - p)) as f64;
                if s <= z[k] && k > 0 {
                    k -= 1;
                } else {
                    break s;
                }
            };
            k += 1;
            v[k] = q;
            z[k] = s;
            z[k + 1] = f64::INFINITY;
        }
        k = 0;
        for q in 0..n {
            while z[k + 1] < q as f64 {
                k += 1;
            }
            let p = v[k];
            out[q as usize] = ((q - p) as f64 * (q - p) as f64 + value(p), p);
        }
    }
}

impl DistanceField {
    /// The transform of `lattice`'s blocked voxels.
    pub fn of(lattice: &Lattice) -> Self {
        let dims = lattice.dims;
        let n = lattice.len();
        let mut dist = vec![f64::INFINITY; n];
        let mut feature = vec![[0i32; 3]; n];
        for (i, d) in dist.iter_mut().enumerate() {
            if !lattice.free(lattice.coords(i)) {
                *d = 0.0;
            }
        }
        let longest = dims.iter().copied().max().unwrap_or(0);
        let mut env = Envelope::new(longest);
        let mut f = vec![0.0; longest];
        let mut out = vec![(0.0, 0i64); longest];
        let mut line_features = vec![[0i32; 3]; longest];
        for axis in 0..3 {
            let len = dims[axis];
            let stride = [1, dims[0], dims[0] * dims[1]][axis];
            let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
            for ca in 0..dims[a] {
                for cb in 0..dims[b] {
                    let mut base = [0usize; 3];
                    base[a] = ca;
                    base[b] = cb;
                    let first = lattice.index(base);
                    for q in 0..len {
                        f[q] = dist[first + q * stride];
                        line_features[q] = feature[first + q * stride];
                    }
                    env.transform(&f[..len], &mut out[..len]);
                    for q in 0..len {
                        let (d, p) = out[q];
                        let i = first + q * stride;
                        dist[i] = d;
                        feature[i] = if axis > 0 && (0..len as i64).contains(&p) {
                            line_features[p as usize]
                        } else {
                            // A site on this line itself, or the boundary across it.
                            let mut s = [base[0] as i32, base[1] as i32, base[2] as i32];
                            s[axis] = p as i32;
                            s
                        };
                    }
                }
            }
        }
        Self { dims, dist2: dist.into_iter().map(|d| d as u32).collect(), feature }
    }

    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Squared distance in voxels from voxel `i` to the nearest blocked one.
    #[inline]
    pub fn dist2(&self, i: usize) -> u32 {
        self.dist2[i]
    }

    /// The nearest blocked voxel of voxel `i` (may lie just outside the grid).
    #[inline]
    pub fn feature(&self, i: usize) -> [i32; 3] {
        self.feature[i]
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::planner::testing::{box_world, boxes};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn equals_brute_force(b in boxes()) {
            let world = box_world(&b);
            let lattice = Lattice::new(&world).unwrap();
            let field = DistanceField::of(&lattice);
            let dims = lattice.dims.map(|d| d as i64);
            let mut sites = Vec::new();
            for z in -1..=dims[2] {
                for y in -1..=dims[1] {
                    for x in -1..=dims[0] {
                        let inside = x >= 0 && y >= 0 && z >= 0 && x < dims[0] && y < dims[1] && z < dims[2];
                        if !inside || !lattice.free([x as usize, y as usize, z as usize]) {
                            sites.push([x, y, z]);
                        }
                    }
                }
            }
            for i in 0..lattice.len() {
                let v = lattice.coords(i).map(|c| c as i64);
                let d2 = |s: [i64; 3]| (0..3).map(|a| (s[a] - v[a]).pow(2)).sum::<i64>();
                let best = sites.iter().map(|&s| d2(s)).min().unwrap();
                prop_assert_eq!(field.dist2(i) as i64, best);
                let f = field.feature(i).map(|c| c as i64);
                prop_assert_eq!(d2(f), best, "feature {:?} of {:?}", f, v);
                prop_assert!(sites.contains(&f));
            }
        }
    }
}
