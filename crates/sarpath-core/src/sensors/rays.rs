//! Casting rays against the scene's true obstacles.

use std::sync::Arc;

use parry3d_f64::partitioning::Bvh;
use parry3d_f64::query::Ray;
use rayon::prelude::*;

use crate::geometry::Vec3;
use crate::world::obstacles::ObstacleSet;

/// The obstacles of a scene, ready for ray casting.
pub struct RayScene {
    obstacles: Arc<ObstacleSet>,
    bvh: Bvh,
}

impl RayScene {
    pub fn new(obstacles: Arc<ObstacleSet>) -> Self {
        Self { bvh: obstacles.hierarchy(), obstacles }
    }

    pub fn obstacles(&self) -> &Arc<ObstacleSet> {
        &self.obstacles
    }

    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// Distance along the UNIT direction `dir` from `origin` to the first
    /// obstacle surface, if closer than `max_range`. A ray starting inside
    /// a solid obstacle hits at 0.
    pub fn cast_one(&self, origin: Vec3, dir: Vec3, max_range: f64) -> Option<f64> {
        if self.bvh.is_empty() || !(max_range > 0.0) {
            return None;
        }
        let ray = Ray::new(origin, dir);
        let inv = dir.recip();
        let obs = &self.obstacles.obstacles;
        self.bvh
            .cast_ray(&ray, max_range, |i, best| {
                let o = &obs[i as usize];
                if o.is_aabb {
                    aabb_ray(&o.aabb, origin, dir, inv, best)
                } else {
                    o.shape.cast_ray(&o.pose, &ray, best, true)
                }
            })
            .map(|(_, t)| t)
    }

    /// The same as [`cast_one`](Self::cast_one) by a loop over every
    /// obstacle (the reference for the tests).
    #[cfg(test)]
    pub fn cast_one_brute(&self, origin: Vec3, dir: Vec3, max_range: f64) -> Option<f64> {
        let ray = Ray::new(origin, dir);
        self.obstacles
            .obstacles
            .iter()
            .filter_map(|o| o.shape.cast_ray(&o.pose, &ray, max_range, true))
            .filter(|&t| t < max_range)
            .min_by(f64::total_cmp)
    }

    /// One ray per origin/direction pair (directions need not be unit:
    /// they are normalised; a zero or non-finite direction never hits).
    /// `parallel` spreads the rays over the current rayon pool.
    pub fn cast(&self, origins: &[Vec3], dirs: &[Vec3], max_range: f64, parallel: bool) -> Vec<Option<f64>> {
        assert_eq!(origins.len(), dirs.len(), "origins and directions differ in length");
        let one = |(&o, &d): (&Vec3, &Vec3)| match d.try_normalize() {
            Some(u) if o.is_finite() => self.cast_one(o, u, max_range),
            _ => None,
        };
        if parallel {
            origins.par_iter().zip(dirs.par_iter()).with_min_len(64).map(one).collect()
        } else {
            origins.iter().zip(dirs.iter()).map(one).collect()
        }
    }

    /// Rays from one origin along UNIT directions.
    pub fn cast_from(&self, origin: Vec3, dirs: &[Vec3], max_range: f64, parallel: bool) -> Vec<Option<f64>> {
        if parallel {
            // Chunks keep rayon's per-item overhead small next to a cast.
            dirs.par_chunks(64)
                .flat_map_iter(|c| c.iter().map(move |&d| self.cast_one(origin, d, max_range)))
                .collect()
        } else {
            dirs.iter().map(|&d| self.cast_one(origin, d, max_range)).collect()
        }
    }
}

/// First time of impact of the ray `origin + t dir` (t >= 0) with the solid
/// box `b` if below `max_t` (0 from inside): the slab method, exact for the
/// axis-aligned obstacles that make most of a scene's walls.
#[inline]
fn aabb_ray(b: &crate::geometry::Aabb, origin: Vec3, dir: Vec3, inv: Vec3, max_t: f64) -> Option<f64> {
    let (mut t0, mut t1) = (0.0_f64, max_t);
    for k in 0..3 {
        if dir[k] == 0.0 {
            if origin[k] < b.min[k] || origin[k] > b.max[k] {
                return None;
            }
            continue;
        }
        let (ta, tb) = ((b.min[k] - origin[k]) * inv[k], (b.max[k] - origin[k]) * inv[k]);
        let (lo, hi) = if ta <= tb { (ta, tb) } else { (tb, ta) };
        t0 = t0.max(lo);
        t1 = t1.min(hi);
        if t0 > t1 {
            return None;
        }
    }
    (t0 < max_t).then_some(t0)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::sampling::seeded;
    use crate::sensors::rpy_matrix;
    use rand::RngExt;

    /// A room 10 x 8 x 4 (walls 0.2 thick), an oriented box and a mesh
    /// tetrahedron inside.
    pub(crate) fn room() -> RayScene {
        let mut s = ObstacleSet::new();
        s.add_aabb(Vec3::new(-0.2, -0.2, -0.2), Vec3::new(10.2, 8.2, 0.0)).unwrap(); // floor
        s.add_aabb(Vec3::new(-0.2, -0.2, 4.0), Vec3::new(10.2, 8.2, 4.2)).unwrap(); // ceiling
        s.add_aabb(Vec3::new(-0.2, -0.2, 0.0), Vec3::new(0.0, 8.2, 4.0)).unwrap();
        s.add_aabb(Vec3::new(10.0, -0.2, 0.0), Vec3::new(10.2, 8.2, 4.0)).unwrap();
        s.add_aabb(Vec3::new(0.0, -0.2, 0.0), Vec3::new(10.0, 0.0, 4.0)).unwrap();
        s.add_aabb(Vec3::new(0.0, 8.0, 0.0), Vec3::new(10.0, 8.2, 4.0)).unwrap();
        let (c, sn) = (45f64.to_radians().cos(), 45f64.to_radians().sin());
        s.add_box(Vec3::new(7.0, 2.0, 1.0), Vec3::new(0.5, 0.3, 1.0), [[c, -sn, 0.0], [sn, c, 0.0], [0.0, 0.0, 1.0]])
            .unwrap();
        add_tetrahedron(&mut s, Vec3::new(2.0, 6.0, 0.0), 1.0, 2.0);
        RayScene::new(Arc::new(s))
    }

    /// A closed mesh tetrahedron on the floor: base corners `corner`, `width`
    /// along x, and `width` along y at half of it; apex `height` above the
    /// base's middle.
    fn add_tetrahedron(s: &mut ObstacleSet, corner: Vec3, width: f64, height: f64) {
        let v = vec![
            corner,
            corner + Vec3::new(width, 0.0, 0.0),
            corner + Vec3::new(width / 2.0, width, 0.0),
            corner + Vec3::new(width / 2.0, width / 2.0, height),
        ];
        s.add_mesh(v, vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]], true).unwrap();
    }

    fn random_scene(seed: u64, n: usize) -> RayScene {
        let mut rng = seeded(seed);
        let mut s = ObstacleSet::new();
        for _ in 0..n {
            let c = Vec3::new(rng.random::<f64>() * 20.0, rng.random::<f64>() * 20.0, rng.random::<f64>() * 5.0);
            let h = Vec3::new(0.1, 0.1, 0.1) + Vec3::new(rng.random::<f64>(), rng.random::<f64>(), rng.random::<f64>());
            if rng.random::<f64>() < 0.5 {
                s.add_aabb(c - h, c + h).unwrap();
            } else {
                let rpy = [rng.random::<f64>() * 90.0, rng.random::<f64>() * 90.0, rng.random::<f64>() * 180.0];
                let m = rpy_matrix(rpy);
                let r = [
                    [m.x_axis.x, m.y_axis.x, m.z_axis.x],
                    [m.x_axis.y, m.y_axis.y, m.z_axis.y],
                    [m.x_axis.z, m.y_axis.z, m.z_axis.z],
                ];
                s.add_box(c, h, r).unwrap();
            }
        }
        add_tetrahedron(&mut s, Vec3::new(10.0, 10.0, 0.0), 2.0, 3.0);
        RayScene::new(Arc::new(s))
    }

    #[test]
    fn bvh_matches_brute_force() {
        for seed in 0..4 {
            let scene = random_scene(seed, 60);
            let mut rng = seeded(100 + seed);
            let mut hits = 0;
            for _ in 0..3000 {
                let o = Vec3::new(rng.random::<f64>() * 24.0 - 2.0, rng.random::<f64>() * 24.0 - 2.0, rng.random::<f64>() * 7.0 - 1.0);
                let mut d = Vec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5);
                // a third of the rays lie in a coordinate plane or on an axis
                // (zero direction components, as in a level scan)
                match rng.random_range(0..6) {
                    0 => d.z = 0.0,
                    1 => d = Vec3::new(0.0, 0.0, d.z.signum()),
                    _ => {}
                }
                let d = d.normalize();
                let max = 1.0 + rng.random::<f64>() * 30.0;
                let (a, b) = (scene.cast_one(o, d, max), scene.cast_one_brute(o, d, max));
                match (a, b) {
                    (Some(a), Some(b)) => {
                        assert!((a - b).abs() < 1e-9, "seed {seed}: {a} vs {b} from {o:?} along {d:?}");
                        hits += 1;
                    }
                    (None, None) => {}
                    _ => panic!("seed {seed}: {a:?} vs {b:?} from {o:?} along {d:?} (max {max})"),
                }
            }
            assert!(hits > 300, "too few hits to be a test: {hits}");
        }
    }

    #[test]
    fn batched_parallel_equals_serial() {
        let scene = random_scene(7, 80);
        let mut rng = seeded(1);
        let o: Vec<Vec3> = (0..2000).map(|_| Vec3::new(rng.random::<f64>() * 20.0, rng.random::<f64>() * 20.0, 2.0)).collect();
        let d: Vec<Vec3> =
            (0..2000).map(|_| Vec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, 0.1)).collect();
        assert_eq!(scene.cast(&o, &d, 25.0, true), scene.cast(&o, &d, 25.0, false));
    }

    #[test]
    fn empty_scene_and_bad_rays_miss() {
        let scene = RayScene::new(Arc::new(ObstacleSet::new()));
        assert_eq!(scene.cast_one(Vec3::ZERO, Vec3::X, 10.0), None);
        let s = room();
        assert_eq!(s.cast(&[Vec3::new(5.0, 4.0, 2.0)], &[Vec3::ZERO], 10.0, false), vec![None]);
        // non-unit directions are normalised
        let t = s.cast(&[Vec3::new(5.0, 4.0, 2.0)], &[Vec3::new(0.0, 0.0, -7.0)], 10.0, false)[0].unwrap();
        assert!((t - 2.0).abs() < 1e-12);
    }

    #[test]
    fn oriented_box_and_mesh_are_hit() {
        let scene = room();
        // oriented box at (7, 2, 1), yaw 45, half extents 0.5 x 0.3: the
        // world y axis through its centre runs along local (1, 1)/sqrt2 and
        // leaves the box through the short side at 0.3 sqrt2.
        let t = scene.cast_one(Vec3::new(7.0, 4.0, 1.0), -Vec3::Y, 10.0).unwrap();
        let expect = 2.0 - 0.3 * 2f64.sqrt();
        assert!((t - expect).abs() < 1e-9, "{t} vs {expect}");
        // tetrahedron: from above its apex (2.5, 6.5, 2) looking down
        let t = scene.cast_one(Vec3::new(2.5, 6.5, 3.5), -Vec3::Z, 10.0).unwrap();
        assert!((t - 1.5).abs() < 1e-9, "{t}");
    }
}
