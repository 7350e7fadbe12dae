//! A solved Ruckig motion placed in space: `origin` plus its degrees of
//! freedom along the orthonormal rows of `basis` (one row: a distance along
//! a segment; three: a frame's x, y, z), sampled at many times at once.

use crate::Vec3;

use super::limits::Peaks;
use super::phases::{Phases, State4};

/// A motion sampled in time: the times (s) and the position, velocity,
/// acceleration and jerk at each.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Samples {
    pub t: Vec<f64>,
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub acceleration: Vec<Vec3>,
    pub jerk: Vec<Vec3>,
}

impl Samples {
    pub fn with_capacity(n: usize) -> Self {
        Self {
            t: Vec::with_capacity(n),
            position: Vec::with_capacity(n),
            velocity: Vec::with_capacity(n),
            acceleration: Vec::with_capacity(n),
            jerk: Vec::with_capacity(n),
        }
    }

    pub fn push(&mut self, t: f64, s: State4) {
        self.t.push(t);
        self.position.push(s.p);
        self.velocity.push(s.v);
        self.acceleration.push(s.a);
        self.jerk.push(s.j);
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Placed {
    pub origin: Vec3,
    /// the first `phases.dofs` rows are used
    pub basis: [Vec3; 3],
    pub phases: Phases,
}

impl Placed {
    pub fn new(origin: Vec3, basis: [Vec3; 3], phases: Phases) -> Self {
        Self { origin, basis, phases }
    }

    pub fn duration(&self) -> f64 {
        self.phases.duration()
    }

    /// A vector in the degrees of freedom, in space.
    pub fn spatial(&self, x: Vec3) -> Vec3 {
        (0..self.phases.dofs).fold(Vec3::ZERO, |s, i| s + x[i] * self.basis[i])
    }

    /// The state at `t` (s, clamped to the motion) in space.
    pub fn state(&self, t: f64) -> State4 {
        let s = self.phases.at(t.clamp(0.0, self.duration()));
        State4 { p: self.origin + self.spatial(s.p), v: self.spatial(s.v), a: self.spatial(s.a), j: self.spatial(s.j) }
    }

    /// The states at times `t` (s, clamped to the motion).
    pub fn at(&self, t: &[f64]) -> Samples {
        let mut out = Samples::with_capacity(t.len());
        let d = self.duration();
        for &x in t {
            let x = x.clamp(0.0, d);
            out.push(x, self.state(x));
        }
        out
    }

    /// The basis is orthonormal: sizes in it are sizes in space.
    pub fn peaks(&self, until: f64) -> Peaks {
        self.phases.peaks(until)
    }
}
