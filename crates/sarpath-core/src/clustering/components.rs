//! The components method: connected components split into planar faces
//! by region growing on per-voxel normals.

use super::*;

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
