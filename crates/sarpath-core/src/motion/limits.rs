//! What the vehicle can do, the peaks a motion reaches, the shares of a
//! limit per axis that keep a vector within it, and the straight-line
//! stopping distance.

use crate::Vec3;

use super::MotionError;

/// Top speed (m/s), acceleration (m/s^2) and jerk (m/s^3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub speed: f64,
    pub accel: f64,
    pub jerk: f64,
}

impl Limits {
    pub fn new(speed: f64, accel: f64, jerk: f64) -> Self {
        Self { speed, accel, jerk }
    }

    /// The limits of a `Brake` from a velocity and no acceleration: the
    /// share its frame's first axis (along the velocity) gets.
    pub fn along(&self) -> Self {
        let k = (1.0 - 2.0 * FLOOR).sqrt();
        Self::new(self.speed * k, self.accel * k, self.jerk * k)
    }
}

/// Per-axis limits, one value per degree of freedom (1 or 3) of a move.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisLimits {
    pub speed: Vec<f64>,
    pub accel: Vec<f64>,
    pub jerk: Vec<f64>,
}

impl AxisLimits {
    /// One degree of freedom under the vehicle's own limits.
    pub fn single(limits: &Limits) -> Self {
        Self { speed: vec![limits.speed], accel: vec![limits.accel], jerk: vec![limits.jerk] }
    }

    pub fn of(speed: Vec3, accel: Vec3, jerk: Vec3) -> Self {
        Self { speed: speed.to_array().to_vec(), accel: accel.to_array().to_vec(), jerk: jerk.to_array().to_vec() }
    }
}

impl std::fmt::Display for AxisLimits {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "speed {:?}, acceleration {:?}, jerk {:?}", self.speed, self.accel, self.jerk)
    }
}

/// The largest speed, acceleration and jerk of a motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peaks {
    pub speed: f64,
    pub accel: f64,
    pub jerk: f64,
}

impl Peaks {
    pub const REST: Peaks = Peaks { speed: 0.0, accel: 0.0, jerk: 0.0 };

    /// The largest of each over `parts`.
    pub fn of(parts: &[Peaks]) -> Peaks {
        parts.iter().fold(Peaks::REST, |m, p| Peaks {
            speed: m.speed.max(p.speed),
            accel: m.accel.max(p.accel),
            jerk: m.jerk.max(p.jerk),
        })
    }
}

/// The least share of a limit an axis gets (its square, of one).
pub const FLOOR: f64 = 0.01;

/// How `shares` gives out what is left: all to the frame's first axis.
pub const FIRST: Vec3 = Vec3::new(1.0, 0.0, 0.0);
/// How `shares` gives out what is left: alike to every axis.
pub const EVEN: Vec3 = Vec3::new(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0);

/// Per axis of a frame, shares w of a limit with sum(w^2) = 1, so that
/// per-axis limits of w times the limit keep the vector within it: each
/// large enough for the states `fit` (as fractions of the limit, together
/// fitting) and a floor, what is left given out in the proportions `rest`.
pub fn shares(fit: &[Vec3], rest: Vec3) -> Result<Vec3, MotionError> {
    // a hair over the states' own sizes: Ruckig refuses a state a rounding beyond a limit
    let most = fit.iter().fold(Vec3::ZERO, |m, f| m.max(*f * *f));
    let need = if fit.is_empty() { Vec3::ZERO } else { most * (1.0 + 1e-9) }.max(Vec3::splat(FLOOR));
    let left = 1.0 - need.element_sum();
    if left < -1e-12 {
        let states: Vec<[f64; 3]> = fit.iter().map(|f| f.to_array()).collect();
        return Err(MotionError::NoFit(format!("the states {states:?} do not fit one limit together")));
    }
    Ok((need + left.max(0.0) * rest).map(f64::sqrt))
}

/// How far a vehicle at `speed` and no acceleration goes braking to rest
/// in a straight line under `limits` (time-optimal: the jerk limit alone
/// below accel^2 / jerk, then the acceleration limit as well).
pub fn stopping_distance(speed: f64, limits: &Limits) -> f64 {
    let (a, j) = (limits.accel, limits.jerk);
    if speed <= a * a / j {
        return speed * (speed / j).sqrt();
    }
    speed * speed / (2.0 * a) + speed * a / (2.0 * j)
}

/// The largest speed from which `stopping_distance` is at most `distance`.
pub fn stopping_speed(distance: f64, limits: &Limits) -> f64 {
    let (a, j) = (limits.accel, limits.jerk);
    if distance <= 0.0 {
        return 0.0;
    }
    if distance <= a.powi(3) / (j * j) {
        return (distance * distance * j).powf(1.0 / 3.0);
    }
    -a * a / (2.0 * j) + (a.powi(4) / (4.0 * j * j) + 2.0 * a * distance).sqrt()
}
