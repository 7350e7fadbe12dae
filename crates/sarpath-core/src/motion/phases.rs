//! A Ruckig motion of one to three degrees of freedom as stretches in
//! which every one has constant jerk (`recover` finds them from Ruckig's
//! solution), its state at any time and its exact peaks.

use crate::Vec3;

use super::cubic::real_roots;
use super::limits::Peaks;

/// A stretch of constant jerk: when it starts and ends (s), its jerk, and
/// the state at its start (the unused degrees of freedom zero).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phase {
    pub start: f64,
    pub end: f64,
    pub jerk: Vec3,
    pub p: Vec3,
    pub v: Vec3,
    pub a: Vec3,
}

/// One state: position, velocity, acceleration and jerk.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State4 {
    pub p: Vec3,
    pub v: Vec3,
    pub a: Vec3,
    pub j: Vec3,
}

impl Phase {
    /// The state `dt` s after its start.
    pub fn after(&self, dt: f64) -> State4 {
        let (j, a0, v0, p0) = (self.jerk, self.a, self.v, self.p);
        State4 {
            p: p0 + v0 * dt + a0 * (dt * dt / 2.0) + j * (dt * dt * dt / 6.0),
            v: v0 + a0 * dt + j * (dt * dt / 2.0),
            a: a0 + j * dt,
            j,
        }
    }
}

/// Stretches in order, the first starting at 0, each ending where the next
/// starts; `dofs` of the three components are used.
#[derive(Clone, Debug, PartialEq)]
pub struct Phases {
    pub dofs: usize,
    pub phases: Vec<Phase>,
}

impl Phases {
    /// At rest at the origin for no time.
    pub fn rest(dofs: usize) -> Self {
        let zero = Vec3::ZERO;
        Self { dofs, phases: vec![Phase { start: 0.0, end: 0.0, jerk: zero, p: zero, v: zero, a: zero }] }
    }

    pub fn duration(&self) -> f64 {
        self.phases.last().map_or(0.0, |p| p.end)
    }

    /// The state at time `t` (not clamped: past the end, the last stretch on).
    pub fn at(&self, t: f64) -> State4 {
        // the first stretch ending after t, the last one past the end
        let k = self.phases.partition_point(|p| p.end <= t).min(self.phases.len() - 1);
        let phase = &self.phases[k];
        phase.after(t - phase.start)
    }

    /// Exact: the lowest position of degree of freedom `dof`, at a
    /// stretch's end or where its velocity, a quadratic, is zero inside.
    pub fn lowest(&self, dof: usize) -> f64 {
        let mut out = self.phases[0].p[dof];
        for ph in &self.phases {
            let span = ph.end - ph.start;
            let (j, a, v) = (ph.jerk[dof], ph.a[dof], ph.v[dof]);
            let inside = real_roots([0.0, j / 2.0, a, v]).into_iter().flatten().filter(|&t| t > 0.0 && t < span);
            for t in inside.chain(std::iter::once(span.max(0.0))) {
                out = out.min(ph.after(t).p[dof]);
            }
        }
        out
    }

    /// Exact: the acceleration is linear in each stretch, so its largest
    /// size is at a stretch's ends; the speed's square is a quartic, largest
    /// at an end or where its slope, v . a, a cubic, is zero inside. Up to
    /// `until` s.
    pub fn peaks(&self, until: f64) -> Peaks {
        let mut out = Peaks::REST;
        let mut live = false;
        for ph in &self.phases {
            let span = (ph.end.min(until) - ph.start).max(0.0);
            if span <= 0.0 {
                continue;
            }
            live = true;
            let (j, a0, v0) = (ph.jerk, ph.a, ph.v);
            let end = ph.after(span);
            let mut speed = v0.length().max(end.v.length());
            let c = [j.dot(j) / 2.0, 1.5 * a0.dot(j), v0.dot(j) + a0.dot(a0), v0.dot(a0)];
            for tz in real_roots(c).into_iter().flatten() {
                if tz > 0.0 && tz < span {
                    speed = speed.max((v0 + a0 * tz + j * (tz * tz / 2.0)).length());
                }
            }
            out.speed = out.speed.max(speed);
            out.accel = out.accel.max(a0.length()).max(end.a.length());
            out.jerk = out.jerk.max(j.length());
        }
        if !live {
            let first = &self.phases[0];
            return Peaks { speed: first.v.length(), accel: first.a.length(), jerk: 0.0 };
        }
        out
    }
}
