//! Seeded uniform sampling. ChaCha8 keeps a run reproducible from its seed
//! across platforms and rand releases.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::geometry::{Aabb, Vec3};

pub type PlannerRng = ChaCha8Rng;

pub fn seeded(seed: u64) -> PlannerRng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Up to `n` uniform samples in `area` that `free` accepts, drawing until
/// there are `n` or `max_draws` have been drawn (so a blocked area ends);
/// also returns how many were drawn.
pub fn free_samples_in(
    rng: &mut PlannerRng,
    area: &Aabb,
    n: usize,
    max_draws: usize,
    free: impl Fn(Vec3) -> bool,
) -> (Vec<Vec3>, usize) {
    let mut out = Vec::with_capacity(n);
    let mut drawn = 0;
    while out.len() < n && drawn < max_draws {
        let batch = uniform_in(rng, area, (n - out.len()).min(max_draws - drawn));
        drawn += batch.len();
        out.extend(batch.into_iter().filter(|&p| free(p)));
    }
    (out, drawn)
}

/// Who draws from a run's random numbers. Each consumer reads its own
/// ChaCha8 streams of the run's seed (in the spirit of numpy's
/// `SeedSequence.spawn`), so how much one of them draws (more samples, more
/// beams, one more scan) never shifts the numbers another one sees.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Consumer {
    /// The planner: stream 0, what `seeded(seed)` gives.
    Planner = 0,
    /// Range and pose noise: one stream per scan.
    Sensor = 1,
}

/// The generator of `consumer`'s stream `index` (< 2^48) of `seed`.
pub fn stream_rng(seed: u64, consumer: Consumer, index: u64) -> PlannerRng {
    assert!(index < 1 << 48, "stream index {index} over 2^48");
    let mut rng = seeded(seed);
    rng.set_stream(((consumer as u64) << 48) | index);
    rng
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

    #[test]
    fn consumers_draw_from_separate_streams() {
        let area = Aabb::new(Vec3::ZERO, Vec3::ONE);
        let planner = uniform_in(&mut stream_rng(3, Consumer::Planner, 0), &area, 50);
        assert_eq!(planner, uniform_in(&mut seeded(3), &area, 50));
        let scan0 = uniform_in(&mut stream_rng(3, Consumer::Sensor, 0), &area, 50);
        let scan1 = uniform_in(&mut stream_rng(3, Consumer::Sensor, 1), &area, 50);
        assert_ne!(planner, scan0);
        assert_ne!(scan0, scan1);
    }
}
