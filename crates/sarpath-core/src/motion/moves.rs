//! The moves Ruckig times: `stop` (rest to rest along the segment, one
//! degree of freedom: the distance along it), `smooth` (state to state in
//! three, in the frame along the chord) and `brake` (to rest at once);
//! where each scans, the way it stops short, and the path the judge checks.

use std::sync::{Arc, OnceLock};

use ruckig::Ruckig;

use crate::Vec3;

use super::braked::Braked;
use super::chords::curve;
use super::frame::{frame_of, into_frame};
use super::limits::{shares, AxisLimits, Limits, Peaks, EVEN, FIRST, FLOOR};
use super::phases::Phases;
use super::placed::{Placed, Samples};
use super::solve::{brake_phases, brake_phases_by, rest_to_rest, state_to_state};
use super::MotionError;

/// Where the vehicle is and how it moves (m, m/s, m/s^2).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Moving {
    pub position: Vec3,
    pub velocity: Vec3,
    pub acceleration: Vec3,
}

impl Moving {
    pub fn new(position: Vec3, velocity: Vec3, acceleration: Vec3) -> Self {
        Self { position, velocity, acceleration }
    }

    pub fn at_rest(position: Vec3) -> Self {
        Self::new(position, Vec3::ZERO, Vec3::ZERO)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Stop,
    Smooth,
    Brake,
}

/// The per-axis acceleration and jerk limits of a smooth move starting at
/// the acceleration `a0` (in the move's frame): alike on every axis, each
/// at least what `a0` needs.
pub fn curve_shares(a0: Vec3, limits: &Limits) -> Result<(Vec3, Vec3), MotionError> {
    Ok((limits.accel * shares(&[a0 / limits.accel], EVEN)?, limits.jerk * shares(&[], EVEN)?))
}

/// A move from Ruckig, scanning every 1 / `rate_hz` s (no scans at 0),
/// with the per-axis limits it was solved under (`axis_limits`, in its
/// degrees of freedom), and braking under them where it stops short, at
/// most `reach` along them.
#[derive(Debug)]
pub struct Timed {
    pub kind: Kind,
    pub start: Vec3,
    pub end: Vec3,
    /// the velocity it arrives with (zero but for a smooth move)
    pub end_velocity: Vec3,
    /// the chord's length (0 for braking)
    pub length: f64,
    pub limits: Limits,
    pub rate_hz: f64,
    pub axis_limits: AxisLimits,
    pub reach: f64,
    pub placed: Placed,
    /// a smooth move's way to rest from its end, made when first asked for
    arrival: OnceLock<Vec<Vec3>>,
}

impl Timed {
    fn new(kind: Kind, start: Vec3, end: Vec3, limits: Limits, rate_hz: f64, axis_limits: AxisLimits,
           placed: Placed) -> Self {
        let length = if kind == Kind::Brake { 0.0 } else { (end - start).length() };
        let (end_velocity, reach) = (Vec3::ZERO, f64::INFINITY);
        Self { kind, start, end, end_velocity, length, limits, rate_hz, axis_limits, reach, placed,
               arrival: OnceLock::new() }
    }

    /// Rest to rest from `start` to `end` along the straight segment.
    pub fn stop(start: Vec3, end: Vec3, limits: Limits, rate_hz: f64) -> Result<Self, MotionError> {
        let length = (end - start).length();
        let direction = if length > 0.0 { (end - start) / length } else { Vec3::ZERO };
        let placed = Placed::new(start, [direction, Vec3::ZERO, Vec3::ZERO], rest_to_rest(length, &limits)?);
        // its own profile stops at the end from any of its states
        let mut out = Self::new(Kind::Stop, start, end, limits, rate_hz, AxisLimits::single(&limits), placed);
        out.reach = length;
        Ok(out)
    }

    /// From the state `from` to `end` arriving with `vf` at zero
    /// acceleration, in the frame along the chord and towards `vf`'s part
    /// across it. Acceleration and jerk are shared alike to every axis (the
    /// velocity across the chord turns as fast as along it and the curve
    /// stays near the chord). First the whole speed along the chord and
    /// across it only what the ends need; where that overshoots the limit on
    /// the vehicle's speed, shares that cannot.
    pub fn smooth(from: Moving, end: Vec3, vf: Vec3, limits: Limits, rate_hz: f64) -> Result<Self, MotionError> {
        let (start, v0, a0) = (from.position, from.velocity, from.acceleration);
        let chord = end - start;
        let frame = frame_of(chord, vf);
        let (v0, a0, vf_f) = (into_frame(&frame, v0), into_frame(&frame, a0), into_frame(&frame, vf));
        let (accel, jerk) = curve_shares(a0, &limits)?;
        let target = into_frame(&frame, chord);
        let e = |x: f64| (x * 1e3).round() / 1e3;
        let what = format!("a move to {:?}", end.to_array().map(e));
        let across = (v0.abs().max(vf_f.abs()) * (1.0 + 1e-9)).max(Vec3::splat(FLOOR.sqrt() * limits.speed));
        let mut axis = AxisLimits::of(Vec3::new(limits.speed, across.y, across.z), accel, jerk);
        let mut phases = state_to_state(v0, a0, target, vf_f, &axis, &what)?;
        if phases.peaks(f64::INFINITY).speed > limits.speed * (1.0 + 1e-9) {
            let speed = limits.speed * shares(&[v0 / limits.speed, vf_f / limits.speed], FIRST)?;
            axis = AxisLimits::of(speed, accel, jerk);
            phases = state_to_state(v0, a0, target, vf_f, &axis, &what)?;
        }
        let placed = Placed::new(start, frame, phases);
        let mut out = Self::new(Kind::Smooth, start, end, limits, rate_hz, axis, placed);
        out.end_velocity = vf;
        Ok(out)
    }

    /// From a moving state to rest at once, under the limits shared out
    /// along its velocity (in phase: on a straight line when the
    /// acceleration lies along the velocity, as at the end of a move).
    pub fn brake(from: Moving, limits: Limits, rate_hz: f64) -> Result<Self, MotionError> {
        let (position, velocity, acceleration) = (from.position, from.velocity, from.acceleration);
        let frame = frame_of(velocity, acceleration);
        let (v, a) = (into_frame(&frame, velocity), into_frame(&frame, acceleration));
        // accelerating across the velocity (left on a curve), the axis across
        // must shed it as fast as the one along: a floor's share would drift for seconds
        let rest = if a.y.abs() > 1e-9 * (1.0 + a.length()) { EVEN } else { FIRST };
        let axis = AxisLimits::of(limits.speed * shares(&[v / limits.speed], FIRST)?,
                                  limits.accel * shares(&[a / limits.accel], rest)?,
                                  limits.jerk * shares(&[], rest)?);
        let placed = Placed::new(position, frame, brake_phases(v, a, 3, &axis)?);
        let end = placed.state(placed.duration()).p;
        Ok(Self::new(Kind::Brake, position, end, limits, rate_hz, axis, placed))
    }

    pub fn duration(&self) -> f64 {
        self.placed.duration()
    }

    pub fn at(&self, t: &[f64]) -> Samples {
        self.placed.at(t)
    }

    pub fn peaks(&self, until: f64) -> Peaks {
        self.placed.peaks(until)
    }

    /// Where it scans: every 1 / `rate_hz` s, the start left out.
    pub fn scans(&self) -> Vec<Vec3> {
        if self.rate_hz == 0.0 {
            return Vec::new();
        }
        let n = (self.duration() * self.rate_hz) as usize;
        let t: Vec<f64> = (1..=n).map(|k| k as f64 / self.rate_hz).collect();
        self.at(&t).position
    }

    /// Braking from the state of the `k`-th scan (or the end) to rest
    /// under the same axis limits (Ruckig's velocity interface, in phase
    /// where the state allows it: on a straight line).
    pub fn stopped(self: &Arc<Self>, k: usize) -> Result<Braked, MotionError> {
        self.stopped_by(&mut Ruckig::new_direct_and_offline(self.placed.phases.dofs), k)
    }

    /// Flown until the `k`-th scan, not braking: where the loop plans
    /// again on the move, the next move starting from the state there.
    pub fn until(self: &Arc<Self>, k: usize) -> Braked {
        Braked::new(self.clone(), self.scan_time(k), Phases::rest(self.placed.phases.dofs))
    }

    /// When its `k`-th scan is (0: the start), at most its end.
    fn scan_time(&self, k: usize) -> f64 {
        if k > 0 { (k as f64 / self.rate_hz).min(self.duration()) } else { 0.0 }
    }

    fn stopped_by(self: &Arc<Self>, solver: &mut Ruckig, k: usize) -> Result<Braked, MotionError> {
        let t = self.scan_time(k);
        let s = self.placed.phases.at(t);
        let braking = brake_phases_by(solver, s.v, s.a, self.placed.phases.dofs, &self.axis_limits)?;
        Ok(Braked::new(self.clone(), t, braking))
    }

    /// Ways to rest it can take once flying: braking from its first scan,
    /// every `every`-th scan after it and its last, as the chords (starts,
    /// ends) of the braking paths, so that one check tells whether the
    /// vehicle may stop short along it inside what the map shows free.
    /// With `every` 1 that is every way; a sparser set costs less and
    /// still foresees most stops, since the brakes of nearby scans nearly
    /// coincide (the fly loop checks the next scan's braking at each scan
    /// whatever was foreseen).
    pub fn brakes(self: &Arc<Self>, every: usize) -> Result<(Vec<Vec3>, Vec<Vec3>), MotionError> {
        let n = if self.rate_hz > 0.0 { (self.duration() * self.rate_hz) as usize } else { 0 };
        let (mut starts, mut ends) = (Vec::new(), Vec::new());
        let mut solver = Ruckig::new_direct_and_offline(self.placed.phases.dofs);
        for k in braking_scans(n, every) {
            let braked = self.stopped_by(&mut solver, k)?;
            let (points, _) = braked.path(braked.t);
            starts.extend_from_slice(&points[..points.len() - 1]);
            ends.extend_from_slice(&points[1..]);
        }
        Ok((starts, ends))
    }

    /// Where it goes from `t0` on: points whose chords stay within the
    /// bound returned (m) of it.
    pub fn path(&self, t0: f64) -> (Vec<Vec3>, f64) {
        match self.kind {
            // it runs along the segment and never back: the straight piece from where it is holds all of it
            Kind::Stop => (vec![self.placed.state(t0).p, self.end], 0.0),
            Kind::Smooth | Kind::Brake => curve(t0, self.duration(), self.limits.accel, |t| self.at(t).position),
        }
    }

    /// Where it goes from `t` if it flies the rest and then stops as soon as
    /// it can: a smooth move brakes from its end velocity, the others end at
    /// rest.
    pub fn ahead(&self, t: f64) -> Result<Vec<Vec3>, MotionError> {
        let mut out = self.path(t).0;
        if self.kind == Kind::Smooth {
            let arrival = match self.arrival.get() {
                Some(a) => a,
                None => {
                    let brake = Timed::brake(Moving::new(self.end, self.end_velocity, Vec3::ZERO), self.limits, 0.0)?;
                    self.arrival.get_or_init(|| brake.path(0.0).0)
                }
            };
            out.extend_from_slice(&arrival[1..]);
        }
        Ok(out)
    }
}

/// The scans 1..=`n` whose braking `Timed::brakes` gives: the first, every
/// `every`-th after it (0 counts as 1) and the last.
pub fn braking_scans(n: usize, every: usize) -> impl Iterator<Item = usize> {
    let every = every.max(1);
    (1..=n).filter(move |k| (k - 1) % every == 0 || *k == n)
}
