//! Seeded uniform sampling. ChaCha8 keeps a run reproducible from its seed
//! across platforms and rand releases.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::geometry::{Aabb, Vec3};

pub type PlannerRng = ChaCha8Rng;

pub fn seeded(seed: u64) -> PlannerRng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// `n` points uniformly distributed in `area` (a flat area gives flat samples).
pub fn uniform_in(rng: &mut PlannerRng, area: &Aabb, n: usize) -> Vec<Vec3> {
    let ext = area.extent();
    (0..n)
        .map(|_| {
            let u = Vec3::new(rng.random::<f64>(), rng.random::<f64>(), rng.random::<f64>());
            area.min + u * ext
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_lie_in_area_and_repeat_per_seed() {
        let area = Aabb::new(Vec3::new(-1.0, 2.0, 0.0), Vec3::new(1.0, 3.0, 0.0));
        let a = uniform_in(&mut seeded(3), &area, 500);
        assert!(a.iter().all(|p| area.contains(*p)));
        assert_eq!(a, uniform_in(&mut seeded(3), &area, 500));
        assert_ne!(a, uniform_in(&mut seeded(4), &area, 500));
    }
}
