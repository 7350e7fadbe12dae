//! A move flown until some time, then braking to rest.

use std::sync::Arc;

use crate::Vec3;

use super::chords::curve;
use super::limits::Peaks;
use super::moves::{Kind, Timed};
use super::phases::Phases;
use super::placed::{Placed, Samples};

/// `flown` until `t`, then braking to rest (`braking`, in the move's
/// degrees of freedom), carried at most `reach` along them (a stop move's
/// own profile stops at its end from any of its states).
#[derive(Clone, Debug)]
pub struct Braked {
    pub flown: Arc<Timed>,
    pub t: f64,
    pub braking: Placed,
    pub end: Vec3,
}

impl Braked {
    pub fn new(flown: Arc<Timed>, t: f64, braking: Phases) -> Self {
        let placed = &flown.placed;
        let here = placed.phases.at(t).p;
        let rest = braking.at(braking.duration()).p;
        let held = (here + rest).min(Vec3::splat(flown.reach));
        let end = placed.origin + placed.spatial(held);
        let braking = Placed::new(placed.origin + placed.spatial(here), placed.basis, braking);
        Self { flown, t, braking, end }
    }

    pub fn duration(&self) -> f64 {
        self.t + self.braking.duration()
    }

    pub fn at(&self, t: &[f64]) -> Samples {
        let mut out = Samples::with_capacity(t.len());
        let d = self.duration();
        for &x in t {
            let x = x.clamp(0.0, d);
            let s = if x > self.t { self.braking.state(x - self.t) } else { self.flown.placed.state(x.min(self.t)) };
            out.push(x, s);
        }
        out
    }

    pub fn path(&self, t0: f64) -> (Vec<Vec3>, f64) {
        if self.flown.kind == Kind::Stop {
            return (vec![self.at(&[t0]).position[0], self.end], 0.0);
        }
        curve(t0, self.duration(), self.flown.limits.accel, |t| self.at(t).position)
    }

    pub fn peaks(&self) -> Peaks {
        Peaks::of(&[self.flown.placed.peaks(self.t), self.braking.peaks(f64::INFINITY)])
    }
}
