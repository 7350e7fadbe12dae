//! The independent exact checker: segment against the true obstacle shapes
//! at the vehicle radius. It shares no code with the voxel grid, so it can
//! judge the paths the planners produce.

use std::sync::Arc;

use parry3d_f64::math::Pose;
use parry3d_f64::partitioning::Bvh;
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, Segment};

use crate::geometry::{Aabb, Vec3};
use crate::world::obstacles::{Obstacle, ObstacleSet};

pub struct ExactChecker {
    pub obstacles: Arc<ObstacleSet>,
    /// The volume the vehicle centre must stay in.
    pub bounds: Aabb,
    pub radius: f64,
    /// `ObstacleSet::hierarchy`: a query touches only the obstacles near
    /// the segment.
    tree: Bvh,
}

/// Distance from a segment (or a point, when `a == b`) to one obstacle.
fn obstacle_distance(o: &Obstacle, a: Vec3, b: Vec3) -> f64 {
    // An open mesh has no inside; a segment that starts inside a closed
    // one must be caught by the containment test, as it may never touch
    // the surface.
    if o.solid && o.distance_to_point(a) == 0.0 {
        return 0.0;
    }
    let d = if a == b {
        query::distance(&Pose::from_translation(a), &Ball::new(0.0), &o.pose, &*o.shape)
    } else {
        query::distance(&Pose::IDENTITY, &Segment::new(a, b), &o.pose, &*o.shape)
    };
    d.map(|d| d.distance)
        .unwrap_or_else(|_| o.distance_to_point(a).min(o.distance_to_point(b)))
}

fn aabb_segment_lower_bound(bx: &Aabb, a: Vec3, b: Vec3) -> f64 {
    // The distance between the segment's bounding box and the obstacle's:
    // a cheap lower bound that lets far obstacles be skipped.
    let s = Aabb::spanned_by(a, b);
    let gap = (bx.min - s.max).max(s.min - bx.max).max(Vec3::ZERO);
    let by_boxes = gap.length();
    // For small boxes near long diagonal segments, the segment's box is a
    // poor proxy: also bound by the box's bounding sphere.
    let c = (bx.min + bx.max) * 0.5;
    let r = (bx.max - bx.min).length() * 0.5;
    by_boxes.max(point_segment_distance(c, a, b) - r)
}

fn point_segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f64 {
    let d = b - a;
    let l2 = d.length_squared();
    let t = if l2 > 0.0 { ((p - a).dot(d) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (a + d * t - p).length()
}

impl ExactChecker {
    pub fn new(obstacles: Arc<ObstacleSet>, bounds: Aabb, radius: f64) -> Self {
        Self { tree: obstacles.hierarchy(), obstacles, bounds, radius }
    }

    /// Distance from segment `a`-`b` (the vehicle centre's path) to the
    /// nearest obstacle surface, or `f64::INFINITY` with no obstacles. Only
    /// distances below `cap` are computed exactly; larger ones return `cap`.
    pub fn segment_distance_capped(&self, a: Vec3, b: Vec3, cap: f64) -> f64 {
        let obstacles = &self.obstacles.obstacles;
        // Best first: a node's box bounds its obstacles' distances from
        // below, so once they are all further than the nearest so far the
        // walk stops; the answer is the least exact distance either way. A
        // leaf's box is its obstacle's, already found nearer than the best.
        let nearest = self.tree.find_best(
            cap,
            |node, _| aabb_segment_lower_bound(&Aabb::new(node.mins(), node.maxs()), a, b),
            |i, _| Some(obstacle_distance(&obstacles[i as usize], a, b)),
        );
        nearest.map_or(cap, |(_, d)| d)
    }

    /// The same query by a linear scan over all obstacles (no hierarchy):
    /// the reference the tree is tested against.
    #[cfg(test)]
    pub fn segment_distance_capped_linear(&self, a: Vec3, b: Vec3, cap: f64) -> f64 {
        let mut best = cap;
        for o in &self.obstacles.obstacles {
            if aabb_segment_lower_bound(&o.aabb, a, b) >= best {
                continue;
            }
            best = best.min(obstacle_distance(o, a, b));
            if best == 0.0 {
                break;
            }
        }
        best
    }

    pub fn segment_distance(&self, a: Vec3, b: Vec3) -> f64 {
        self.segment_distance_capped(a, b, f64::INFINITY)
    }

    pub fn point_distance(&self, p: Vec3) -> f64 {
        self.segment_distance(p, p)
    }

    /// Whether a vehicle of `radius` can fly the straight segment: it stays
    /// in the flight volume and never comes closer than the radius to an
    /// obstacle (touching counts as collision).
    pub fn segment_free(&self, a: Vec3, b: Vec3) -> bool {
        self.bounds.contains(a)
            && self.bounds.contains(b)
            // Any cap above the radius decides the test; a tight one lets
            // the hierarchy skip everything further than the radius.
            && self.segment_distance_capped(a, b, self.radius * (1.0 + 1e-9) + 1e-9) > self.radius
    }

    pub fn point_free(&self, p: Vec3) -> bool {
        self.segment_free(p, p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const I: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

    fn unit_cube_mesh(offset: Vec3) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let v: Vec<Vec3> = (0..8)
            .map(|i| offset + Vec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        // Outward-facing triangles of the cube with corners 0..7 = (x, y, z) bits.
        let t = vec![
            [0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6],
            [0, 1, 4], [1, 5, 4], [2, 6, 3], [3, 6, 7],
            [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5],
        ];
        (v, t)
    }

    fn world() -> ObstacleSet {
        let mut set = ObstacleSet::new();
        set.add_box(Vec3::new(5.0, 5.0, 5.0), Vec3::splat(1.0), I).unwrap();
        let (v, t) = unit_cube_mesh(Vec3::new(0.0, 0.0, 0.0));
        set.add_mesh(v, t, true).unwrap();
        set
    }

    #[test]
    fn segment_past_box_at_known_distance() {
        let set = Arc::new(world());
        let c = ExactChecker::new(set, Aabb::new(Vec3::splat(-10.0), Vec3::splat(20.0)), 0.5);
        let d = c.segment_distance(Vec3::new(2.0, 7.0, 5.0), Vec3::new(8.0, 7.0, 5.0));
        assert!((d - 1.0).abs() < 1e-9, "{d}");
        assert!(c.segment_free(Vec3::new(2.0, 7.0, 5.0), Vec3::new(8.0, 7.0, 5.0)));
        assert!(!c.segment_free(Vec3::new(2.0, 6.4, 5.0), Vec3::new(8.0, 6.4, 5.0)));
    }

    #[test]
    fn inside_closed_mesh_is_collision() {
        let set = Arc::new(world());
        let c = ExactChecker::new(set, Aabb::new(Vec3::splat(-10.0), Vec3::splat(20.0)), 0.1);
        assert_eq!(c.point_distance(Vec3::splat(0.5)), 0.0);
        assert!(!c.point_free(Vec3::splat(0.5)));
        assert!((c.point_distance(Vec3::new(0.5, 0.5, 3.0)) - 2.0).abs() < 1e-9);
    }

    #[test]
    fn tree_agrees_with_linear_scan() {
        let mut set = ObstacleSet::new();
        let mut r = 7u64;
        let mut next = || {
            r = r.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (r >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..500 {
            let c = Vec3::new(next() * 20.0, next() * 20.0, next() * 5.0);
            set.add_aabb(c, c + Vec3::new(0.1 + next(), 0.1 + next(), 0.1 + next())).unwrap();
        }
        let (v, t) = unit_cube_mesh(Vec3::new(3.0, 3.0, 1.0));
        set.add_mesh(v, t, true).unwrap();
        let yaw: f64 = 0.4;
        let rot = [[yaw.cos(), -yaw.sin(), 0.0], [yaw.sin(), yaw.cos(), 0.0], [0.0, 0.0, 1.0]];
        set.add_box(Vec3::new(10.0, 10.0, 2.0), Vec3::new(2.0, 0.3, 1.0), rot).unwrap();
        let c = ExactChecker::new(Arc::new(set), Aabb::new(Vec3::splat(-5.0), Vec3::splat(30.0)), 0.3);
        for _ in 0..2000 {
            let a = Vec3::new(next() * 22.0 - 1.0, next() * 22.0 - 1.0, next() * 6.0);
            let b = if next() < 0.1 { a } else { Vec3::new(next() * 22.0 - 1.0, next() * 22.0 - 1.0, next() * 6.0) };
            for cap in [f64::INFINITY, 0.3, 1.0] {
                let (t, l) = (c.segment_distance_capped(a, b, cap), c.segment_distance_capped_linear(a, b, cap));
                assert!((t - l).abs() < 1e-12, "{a:?} {b:?} cap {cap}: tree {t} linear {l}");
            }
            let free_linear = c.segment_distance_capped_linear(a, b, f64::INFINITY) > c.radius;
            assert_eq!(c.segment_distance(a, b) > c.radius, free_linear);
        }
    }

    #[test]
    fn leaving_the_volume_is_not_free() {
        let set = Arc::new(ObstacleSet::new());
        let c = ExactChecker::new(set, Aabb::new(Vec3::ZERO, Vec3::splat(1.0)), 0.1);
        assert!(c.segment_free(Vec3::splat(0.2), Vec3::splat(0.8)));
        assert!(!c.segment_free(Vec3::splat(0.2), Vec3::splat(1.2)));
    }
}
