//! Obstacles made of many axis-aligned boxes (the occupied leaves of an
//! OctoMap): merging unit cells into fewer boxes, and a fast rasteriser of
//! box-heavy obstacle sets into the planners' inflated voxel grid.
//!
//! The rasteriser (`VoxelGrid::from_obstacles_with`) marks exactly what the
//! plain rule of one obstacle at a time marks (under `Clearance::Centre`, a
//! voxel whose centre is within `radius + half_diagonal` of an obstacle), so
//! it is as conservative, but for axis-aligned boxes it uses the closed-form
//! point-box distance and writes into per-slab bitmaps instead of collecting
//! one list of hits per obstacle (which for 10^5 boxes is 10^8 indices).

use crate::geometry::{Aabb, Vec3};
use crate::world::{Clearance, GridError, VoxelGrid};
use crate::world::obstacles::{Obstacle, ObstacleSet};

/// Merge unit cells (integer coordinates, duplicates allowed) into disjoint
/// boxes that cover exactly the same cells: runs along x, then equal runs in
/// consecutive rows along y, then equal rectangles in consecutive layers
/// along z. Boxes are `(min, max)` with `max` exclusive.
pub fn merge_cells(cells: &[[i64; 3]]) -> Vec<([i64; 3], [i64; 3])> {
    let mut c: Vec<[i64; 3]> = cells.to_vec();
    c.sort_unstable_by_key(|v| (v[2], v[1], v[0]));
    c.dedup();
    // x runs: (z, y, x0, x1)
    let mut runs: Vec<(i64, i64, i64, i64)> = Vec::new();
    for v in c {
        if let Some(r) = runs.last_mut() {
            if r.0 == v[2] && r.1 == v[1] && r.3 == v[0] {
                r.3 += 1;
                continue;
            }
        }
        runs.push((v[2], v[1], v[0], v[0] + 1));
    }
    // rectangles: merge runs with the same (z, x0, x1) in consecutive y.
    runs.sort_unstable_by_key(|r| (r.0, r.2, r.3, r.1));
    let mut rects: Vec<(i64, i64, i64, i64, i64)> = Vec::new(); // (z, x0, x1, y0, y1)
    for (z, y, x0, x1) in runs {
        if let Some(r) = rects.last_mut() {
            if r.0 == z && r.1 == x0 && r.2 == x1 && r.4 == y {
                r.4 += 1;
                continue;
            }
        }
        rects.push((z, x0, x1, y, y + 1));
    }
    // boxes: merge rectangles with the same footprint in consecutive z.
    rects.sort_unstable_by_key(|r| (r.1, r.2, r.3, r.4, r.0));
    let mut boxes: Vec<([i64; 3], [i64; 3])> = Vec::new();
    for (z, x0, x1, y0, y1) in rects {
        if let Some(b) = boxes.last_mut() {
            if b.0[0] == x0 && b.1[0] == x1 && b.0[1] == y0 && b.1[1] == y1 && b.1[2] == z {
                b.1[2] += 1;
                continue;
            }
        }
        boxes.push(([x0, y0, z], [x1, y1, z + 1]));
    }
    boxes
}

#[inline]
fn box_distance_sq(b: &Aabb, p: Vec3) -> f64 {
    (b.min - p).max(p - b.max).max(Vec3::ZERO).length_squared()
}

impl VoxelGrid {
    /// `from_obstacles` under the rule `clearance`: `obstacles` inflated by
    /// `radius` rasterised into a grid over `bounds`. It marks the voxels the
    /// plain rule of one obstacle at a time marks (`one_by_one`, in the tests),
    /// fast for many axis-aligned boxes (`Obstacle::is_aabb`: an OctoMap's
    /// leaves are 10^4 of them); other obstacles take the general path (their
    /// exact distance per voxel).
    pub fn from_obstacles_with(
        obstacles: &ObstacleSet,
        bounds: Aabb,
        resolution: f64,
        radius: f64,
        clearance: Clearance,
    ) -> Result<Self, GridError> {
        let grid = Self::empty(bounds, resolution)?;
        let reach = grid.reach(radius, clearance);
        let [nx, ny, nz] = grid.dims;

        // Boxes with their clamped voxel ranges.
        let mut boxes: Vec<(&Obstacle, [usize; 3], [usize; 3])> = Vec::new();
        let mut others = Vec::new();
        for o in &obstacles.obstacles {
            let Some((lo, hi)) = grid.voxel_range(&o.aabb.grown(reach)) else { continue };
            if o.is_aabb {
                boxes.push((o, lo, hi));
            } else {
                others.push((o, lo, hi));
            }
        }

        // Slabs of z layers, each rasterised into its own byte map.
        let threads = rayon::current_num_threads().max(1);
        let slab = nz.div_ceil(threads * 4).max(1);
        let slabs: Vec<(usize, usize)> = (0..nz).step_by(slab).map(|z0| (z0, (z0 + slab).min(nz))).collect();
        let reach2 = reach * reach;
        Ok(grid.mark_parallel(&slabs, |g, &(z0, z1)| {
            // the centre rule compared in squares (no root per voxel); the exact rule is `blocks`
            let box_blocks = |o: &Obstacle, v: [usize; 3]| match clearance {
                Clearance::Centre => box_distance_sq(&o.aabb, g.center(v)) <= reach2,
                Clearance::Exact => g.blocks(o, v, radius, clearance),
            };
            let mut map = vec![0u8; nx * ny * (z1 - z0)];
            let at = |x: usize, y: usize, z: usize| x + nx * (y + ny * (z - z0));
            for &(o, lo, hi) in &boxes {
                let (za, zb) = (lo[2].max(z0), hi[2].min(z1 - 1));
                if za > zb {
                    continue;
                }
                for z in za..=zb {
                    for y in lo[1]..=hi[1] {
                        for x in lo[0]..=hi[0] {
                            let i = at(x, y, z);
                            if map[i] == 0 && box_blocks(o, [x, y, z]) {
                                map[i] = 1;
                            }
                        }
                    }
                }
            }
            for (o, lo, hi) in &others {
                let (za, zb) = (lo[2].max(z0), hi[2].min(z1 - 1));
                for z in za..=zb {
                    for y in lo[1]..=hi[1] {
                        for x in lo[0]..=hi[0] {
                            let i = at(x, y, z);
                            if map[i] == 0 && g.blocks(o, [x, y, z], radius, clearance) {
                                map[i] = 1;
                            }
                        }
                    }
                }
            }
            let mut hits = Vec::new();
            for z in z0..z1 {
                for y in 0..ny {
                    for x in 0..nx {
                        if map[at(x, y, z)] != 0 {
                            hits.push([x, y, z]);
                        }
                    }
                }
            }
            hits
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::CollisionWorld;
    use proptest::prelude::*;

    #[test]
    fn merge_covers_exactly() {
        let mut cells = Vec::new();
        for x in 0..5 {
            for y in 0..3 {
                for z in 0..2 {
                    cells.push([x, y, z]);
                }
            }
        }
        cells.push([10, 10, 10]);
        cells.push([10, 10, 10]);
        cells.push([11, 10, 10]);
        let boxes = merge_cells(&cells);
        assert_eq!(boxes.len(), 2, "{boxes:?}");
        let vol: i64 = boxes.iter().map(|(a, b)| (0..3).map(|i| b[i] - a[i]).product::<i64>()).sum();
        assert_eq!(vol, 30 + 2);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(60))]
        #[test]
        fn merged_boxes_are_the_cells(cells in prop::collection::vec(prop::array::uniform3(0i64..6), 0..120)) {
            let boxes = merge_cells(&cells);
            let mut covered = std::collections::HashMap::new();
            for (a, b) in &boxes {
                for x in a[0]..b[0] { for y in a[1]..b[1] { for z in a[2]..b[2] {
                    *covered.entry([x, y, z]).or_insert(0) += 1;
                }}}
            }
            let want: std::collections::HashSet<_> = cells.iter().copied().collect();
            prop_assert_eq!(covered.len(), want.len());
            for (k, n) in covered {
                prop_assert!(want.contains(&k));
                prop_assert_eq!(n, 1);
            }
        }

        #[test]
        fn rasterise_matches_one_by_one(
            boxes in prop::collection::vec((prop::array::uniform3(0.0f64..8.0), prop::array::uniform3(0.05f64..1.5)), 1..12),
            yaw in -3.0f64..3.0,
            radius in 0.0f64..0.6,
            res in 0.1f64..0.4,
        ) {
            let mut set = ObstacleSet::new();
            for (c, h) in &boxes {
                let c = Vec3::from_array(*c);
                set.add_aabb(c, c + Vec3::from_array(*h)).unwrap();
            }
            let (s, co) = yaw.sin_cos();
            set.add_box(Vec3::new(4.0, 4.0, 2.0), Vec3::new(1.0, 0.2, 0.5), [[co, -s, 0.0], [s, co, 0.0], [0.0, 0.0, 1.0]]).unwrap();
            let bounds = Aabb::new(Vec3::new(-0.5, 0.0, 0.2), Vec3::new(9.0, 8.5, 4.0));
            let a = VoxelGrid::from_obstacles_with(&set, bounds, res, radius, Clearance::Centre).unwrap();
            let b = VoxelGrid::one_by_one(&set, bounds, res, radius, Clearance::Centre).unwrap();
            prop_assert_eq!(a.dims, b.dims);
            prop_assert_eq!(a.occupancy_xyz(), b.occupancy_xyz());
            prop_assert!(a.point_free(Vec3::new(-0.4, 8.4, 0.21)) == b.point_free(Vec3::new(-0.4, 8.4, 0.21)));
            let exact = VoxelGrid::from_obstacles_with(&set, bounds, res, radius, Clearance::Exact).unwrap();
            let exact_b = VoxelGrid::one_by_one(&set, bounds, res, radius, Clearance::Exact).unwrap();
            prop_assert_eq!(exact.occupancy_xyz(), exact_b.occupancy_xyz());
            let [nx, ny, nz] = exact.dims;
            for z in 0..nz {
                for y in 0..ny {
                    for x in 0..nx {
                        let v = [x, y, z];
                        // The exact rule blocks no more than the centre rule...
                        prop_assert!(!exact.occupied(v) || a.occupied(v), "voxel {:?}", v);
                        if exact.occupied(v) {
                            continue;
                        }
                        // ...and every point of a voxel it leaves free is clear
                        // by the radius (corners, face centres, centre).
                        let cube = exact.voxel_box(v);
                        for k in 0..27 {
                            let f = Vec3::new((k % 3) as f64, ((k / 3) % 3) as f64, (k / 9) as f64) * 0.5;
                            let p = cube.min + f * res;
                            for o in &set.obstacles {
                                prop_assert!(o.distance_to_point(p) >= radius - 1e-9, "voxel {:?} point {:?}", v, p);
                            }
                        }
                    }
                }
            }
        }
    }
}
