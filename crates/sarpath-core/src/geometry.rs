//! Axis-aligned volumes and segment clipping.

pub use parry3d_f64::math::Vector as Vec3;

/// An axis-aligned box: the flight volume, a flight area `eA`, a grid area `eG`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Self { min, max }
    }

    /// The box spanned by two points.
    pub fn spanned_by(a: Vec3, b: Vec3) -> Self {
        Self::new(a.min(b), a.max(b))
    }

    pub fn grown(&self, margin: f64) -> Self {
        Self::new(self.min - Vec3::splat(margin), self.max + Vec3::splat(margin))
    }

    /// The overlap of two boxes (may be empty: `is_empty` tells).
    pub fn intersection(&self, other: &Aabb) -> Self {
        Self::new(self.min.max(other.min), self.max.min(other.max))
    }

    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }

    pub fn extent(&self) -> Vec3 {
        self.max - self.min
    }

    pub fn contains(&self, p: Vec3) -> bool {
        p.x >= self.min.x
            && p.y >= self.min.y
            && p.z >= self.min.z
            && p.x <= self.max.x
            && p.y <= self.max.y
            && p.z <= self.max.z
    }

    /// The part of segment `a`-`b` inside the box, as parameters `(t0, t1)`
    /// in `[0, 1]` along it, or `None` when the segment misses the box
    /// (slab method).
    pub fn clip_segment(&self, a: Vec3, b: Vec3) -> Option<(f64, f64)> {
        let d = b - a;
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        for axis in 0..3 {
            let (o, dir, lo, hi) = (a[axis], d[axis], self.min[axis], self.max[axis]);
            if dir == 0.0 {
                if o < lo || o > hi {
                    return None;
                }
                continue;
            }
            let (mut ta, mut tb) = ((lo - o) / dir, (hi - o) / dir);
            if ta > tb {
                std::mem::swap(&mut ta, &mut tb);
            }
            t0 = t0.max(ta);
            t1 = t1.min(tb);
            if t0 > t1 {
                return None;
            }
        }
        Some((t0, t1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_segment_through_box() {
        let b = Aabb::new(Vec3::ZERO, Vec3::splat(1.0));
        let (t0, t1) = b
            .clip_segment(Vec3::new(-1.0, 0.5, 0.5), Vec3::new(2.0, 0.5, 0.5))
            .unwrap();
        assert!((t0 - 1.0 / 3.0).abs() < 1e-12 && (t1 - 2.0 / 3.0).abs() < 1e-12);
        assert!(b
            .clip_segment(Vec3::new(-1.0, 2.0, 0.5), Vec3::new(2.0, 2.0, 0.5))
            .is_none());
    }

    #[test]
    fn intersection_and_grow() {
        let a = Aabb::new(Vec3::ZERO, Vec3::splat(2.0));
        let b = Aabb::spanned_by(Vec3::splat(3.0), Vec3::splat(1.0));
        let i = a.intersection(&b);
        assert_eq!(i, Aabb::new(Vec3::splat(1.0), Vec3::splat(2.0)));
        assert!(a.intersection(&b.grown(-1.5)).is_empty());
    }
}
