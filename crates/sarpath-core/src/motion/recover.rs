//! Ruckig's solution as stretches of constant jerk, found from the states
//! Ruckig gives (`at_time`: position, velocity, acceleration), since its
//! Rust wrapper does not hand out the profiles' phases.
//!
//! Between two times in one stretch the motion is one cubic, and the two
//! states show it: with A = a2 - a1, the velocity's and position's misses
//! Y = v2 - v1 - (a1 + a2) T / 2 and X = p2 - p1 - v1 T - (2 a1 + a2) T^2 / 6
//! are zero. One change of jerk, by d at s into the interval (r = T - s
//! before its end), makes them Y = d s r / 2 and X = d s r (T + r) / 6: so
//! r = 3 X / Y - T, and the jerks on either side follow. An interval that
//! misses is solved so, the break checked by Ruckig's state there; one that
//! holds more than one break is halved until each holds one.
//!
//! Exact to rounding where each stretch found is longer than the rounding's
//! reach: an interval is taken as one cubic when its misses are within
//! `TOL` of the states' sizes (1e-11, about 10^5 roundings), and a change
//! of jerk d hidden in it shifts the acceleration by at most d min(s, r),
//! below 2 TOL (1 + |v|) / max(s, r): under 1e-9 m/s^2 for intervals over
//! 0.05 s (a move's first grid's are D / 16, a brake's D / 4).

use ruckig::Trajectory;

use crate::Vec3;

use super::phases::{Phase, Phases};

/// The misses (relative to the states' sizes) below which an interval is one cubic.
pub const TOL: f64 = 1e-11;

/// The first grid of a move: intervals of a sixteenth of it (a move
/// synchronised in time can change jerk seven times on each axis, at
/// other times on each).
pub const GRID: usize = 16;

/// The first grid of a brake: quarters (braking in phase changes jerk at
/// most twice, at the same times on every axis; where it cannot be in
/// phase the intervals that hold more than one change are halved).
pub const BRAKE_GRID: usize = 4;

/// How often an interval is halved at most (to 2^-40 of it).
const DEPTH: u32 = 40;

#[derive(Clone, Copy)]
struct Known {
    t: f64,
    p: Vec3,
    v: Vec3,
    a: Vec3,
}

struct Finder<'a> {
    traj: &'a Trajectory,
    dofs: usize,
    out: Vec<Phase>,
}

fn vec_of(x: &[f64]) -> Vec3 {
    Vec3::new(x[0], x.get(1).copied().unwrap_or(0.0), x.get(2).copied().unwrap_or(0.0))
}

impl Finder<'_> {
    fn state(&self, t: f64) -> Known {
        let (p, v, a) = self.traj.at_time(t);
        debug_assert_eq!(p.len(), self.dofs);
        Known { t, p: vec_of(&p), v: vec_of(&v), a: vec_of(&a) }
    }

    /// Whether `jerk` from `s1` reaches `s2`, to TOL.
    fn holds(s1: &Known, s2: &Known, jerk: Vec3) -> bool {
        let dt = s2.t - s1.t;
        let a = s1.a + jerk * dt;
        let v = s1.v + s1.a * dt + jerk * (dt * dt / 2.0);
        let p = s1.p + s1.v * dt + s1.a * (dt * dt / 2.0) + jerk * (dt * dt * dt / 6.0);
        let size = |x: Vec3, y: Vec3| 1.0 + x.abs().max_element().max(y.abs().max_element());
        let tol_a = TOL * size(s1.a, s2.a);
        let tol_v = TOL * (size(s1.v, s2.v) + s1.a.abs().max(s2.a.abs()).max_element() * dt);
        let tol_p = TOL * (size(s1.p, s2.p) + s1.v.abs().max(s2.v.abs()).max_element() * dt);
        (a - s2.a).abs().max_element() <= tol_a
            && (v - s2.v).abs().max_element() <= tol_v
            && (p - s2.p).abs().max_element() <= tol_p
    }

    fn push(&mut self, s1: &Known, end: f64, jerk: Vec3) {
        self.out.push(Phase { start: s1.t, end, jerk, p: s1.p, v: s1.v, a: s1.a });
    }

    /// The stretches from `s1` to `s2`.
    fn between(&mut self, s1: Known, s2: Known, depth: u32) {
        let dt = s2.t - s1.t;
        if dt <= 0.0 {
            return;
        }
        let mean = (s2.a - s1.a) / dt;
        if Self::holds(&s1, &s2, mean) || depth >= DEPTH {
            return self.push(&s1, s2.t, mean);
        }
        if let Some((s, j1, j2)) = one_break(&s1, &s2) {
            let at = self.state(s1.t + s);
            if at.t > s1.t && at.t < s2.t && Self::holds(&s1, &at, j1) && Self::holds(&at, &s2, j2) {
                self.push(&s1, at.t, j1);
                return self.push(&at, s2.t, j2);
            }
        }
        let mid = self.state(s1.t + dt / 2.0);
        self.between(s1, mid, depth + 1);
        self.between(mid, s2, depth + 1);
    }
}

/// Where one change of jerk in the interval would be (s after its start)
/// and the jerks before and after it, from the misses of its end states.
fn one_break(s1: &Known, s2: &Known) -> Option<(f64, Vec3, Vec3)> {
    let dt = s2.t - s1.t;
    let big_a = s2.a - s1.a;
    let y = s2.v - s1.v - (s1.a + s2.a) * (dt / 2.0);
    let x = s2.p - s1.p - s1.v * dt - (2.0 * s1.a + s2.a) * (dt * dt / 6.0);
    let yy = y.dot(y);
    if yy <= 0.0 {
        return None;
    }
    let r = 3.0 * x.dot(y) / yy - dt;
    let s = dt - r;
    if !(s > 0.0 && r > 0.0) {
        return None;
    }
    let change = y * (2.0 / (s * r));
    let after = (big_a - change * s) / dt;
    Some((s, after + change, after))
}

/// The stretches of constant jerk of Ruckig's solution `traj` of `dofs`
/// degrees of freedom, from a first grid of `grid` intervals.
pub fn phases_of(traj: &Trajectory, dofs: usize, grid: usize) -> Phases {
    let duration = traj.get_duration();
    let mut finder = Finder { traj, dofs, out: Vec::with_capacity(32) };
    if duration <= 0.0 {
        let s = finder.state(0.0);
        let zero = Vec3::ZERO;
        return Phases { dofs, phases: vec![Phase { start: 0.0, end: 0.0, jerk: zero, p: s.p, v: s.v, a: s.a }] };
    }
    let mut last = finder.state(0.0);
    for k in 1..=grid {
        let t = if k == grid { duration } else { duration * k as f64 / grid as f64 };
        let next = finder.state(t);
        finder.between(last, next, 0);
        last = next;
    }
    Phases { dofs, phases: finder.out }
}
