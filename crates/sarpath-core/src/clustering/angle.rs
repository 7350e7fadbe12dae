//! The angle test of eqs. 5.1-5.2.

use super::{dot, norm, P};

/// The three projected angles (alpha in y-z, beta in z-x, gamma in x-y) of a
/// direction as eq. 5.1 defines them, with atan2 in place of atan of the
/// ratio; `None` where the direction's projection on that plane is too short
/// for its angle to mean anything.
fn projected_angles(u: P, min_frac: f64) -> [Option<f64>; 3] {
    let n = norm(u);
    let ang = |num: f64, den: f64| {
        if (num * num + den * den).sqrt() <= min_frac * n {
            None
        } else {
            Some(num.atan2(den))
        }
    };
    [ang(u[1], u[2]), ang(u[2], u[0]), ang(u[1], u[0])]
}

/// Difference of two angles modulo pi (atan of a ratio does not tell a
/// direction from its reverse), reduced to [0, pi/2].
fn line_angle_diff(a: f64, b: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let d = (a - b).rem_euclid(pi);
    d.min(pi - d)
}

/// Eq. 5.2 in the three planes: the direction `next` stays within `thresh`
/// (radians, < pi/2) of `prev`; planes where either projection degenerates
/// are skipped. Same result as comparing the atan2 angles of
/// [`projected_angles`] modulo pi, without trigonometry: the line angle
/// between 2D vectors a and b is at most `thresh` iff
/// |a x b| <= tan(thresh) |a . b|.
pub fn angle_ok(prev: P, next: P, thresh: f64) -> bool {
    AngleTest::new(thresh).ok(prev, next)
}

/// [`angle_ok`] with its constants computed once.
#[derive(Clone, Copy, Debug)]
pub struct AngleTest {
    tan_th: f64,
    min_frac2: f64,
}

impl AngleTest {
    pub fn new(thresh: f64) -> Self {
        let min_frac = thresh.sin().clamp(0.05, 0.5);
        // a lattice diagonal at exactly the threshold passes
        Self { tan_th: thresh.tan() * (1.0 + 1e-9), min_frac2: min_frac * min_frac }
    }

    #[inline]
    pub fn ok(&self, prev: P, next: P) -> bool {
        let (ma, mb) = (self.min_frac2 * dot(prev, prev), self.min_frac2 * dot(next, next));
        // (first, second) components of the y-z (alpha), z-x (beta), x-y (gamma) projections
        const PLANES: [(usize, usize); 3] = [(2, 1), (0, 2), (0, 1)];
        PLANES.iter().all(|&(i, j)| {
            let (ax, ay, bx, by) = (prev[i], prev[j], next[i], next[j]);
            let (la, lb) = (ax * ax + ay * ay, bx * bx + by * by);
            if la <= ma || lb <= mb {
                return true;
            }
            (ax * by - ay * bx).abs() <= self.tan_th * (ax * bx + ay * by).abs()
        })
    }
}

/// Reference form of [`angle_ok`] with the angles of eq. 5.1 (tests only).
pub fn angle_ok_atan2(prev: P, next: P, thresh: f64) -> bool {
    let min_frac = thresh.sin().clamp(0.05, 0.5);
    let a = projected_angles(prev, min_frac);
    let b = projected_angles(next, min_frac);
    (0..3).all(|k| match (a[k], b[k]) {
        (Some(x), Some(y)) => line_angle_diff(x, y) <= thresh * (1.0 + 1e-9),
        _ => true,
    })
}
