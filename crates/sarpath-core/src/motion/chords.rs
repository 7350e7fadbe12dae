//! A curve as the chords the judge and the map check it by.

use crate::Vec3;

/// The largest distance (m) between a curve and the chords the judge and
/// the map check it by (`path`).
pub const CHORD_ERROR: f64 = 0.005;

/// The times, from `t0` to `duration`, of the chords of a curve whose
/// acceleration is at most `accel`: it strays at most accel h^2 / 8 from
/// the chord of a step of h seconds, so steps of sqrt(8 CHORD_ERROR /
/// accel) keep it within CHORD_ERROR (numpy's `linspace`, the end exact).
pub fn chord_times(t0: f64, duration: f64, accel: f64) -> Vec<f64> {
    let h = (8.0 * CHORD_ERROR / accel).sqrt();
    let n = (((duration - t0) / h).ceil() as i64).max(1) as usize;
    let step = (duration - t0) / n as f64;
    let mut t: Vec<f64> = (0..=n).map(|i| i as f64 * step + t0).collect();
    t[n] = duration;
    t
}

/// The curve `position` from `t0` as chords within CHORD_ERROR.
pub fn curve(t0: f64, duration: f64, accel: f64, position: impl Fn(&[f64]) -> Vec<Vec3>) -> (Vec<Vec3>, f64) {
    (position(&chord_times(t0, duration, accel)), CHORD_ERROR)
}
