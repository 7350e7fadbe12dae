//! The smooth arrival: with what velocity a smooth move arrives at `P(2)`.

use crate::Vec3;

use super::frame::{frame_of, into_frame};
use super::limits::{stopping_speed, Limits, FLOOR};
use super::moves::{curve_shares, Moving, Timed};
use super::MotionError;

/// Of the shares of the speed limit the axes get (their squares, of one),
/// what a smooth move's arrival velocity leaves to the next move's turn.
pub const TURN_ROOM: f64 = 0.25;

/// How far behind its start a smooth move may reach along its chord, of its
/// length (rounding), and the arrival speeds tried, in turn, where it does.
const BACK_UP: f64 = 1e-9;
const BACK_UP_RETRIES: [f64; 4] = [0.5, 0.25, 0.125, 0.0];

/// The direction a move from `position` to `end` arrives along when the
/// plan goes on to `after`: the bisector of the corner at `end` (None where
/// there is no corner to take: no next point, no move, or straight back).
pub fn bisector(position: Vec3, end: Vec3, after: Option<Vec3>) -> Option<(Vec3, Vec3)> {
    let after = after?;
    let chord = end - position;
    let length = chord.length();
    if (after - end).length() <= 0.0 || length <= 0.0 {
        return None;
    }
    let out = (after - end) / (after - end).length();
    let half = chord / length + out;
    (half.length() > 1e-9).then(|| (half / half.length(), out))
}

/// The smooth move from the state `from` to `end`:
/// arriving moving along the bisector of the corner `end` makes towards
/// `after`, no faster than the turn there allows (all of the speed limit
/// straight on, none turning back), than the move's length lets it gain,
/// than it can stop from within `room(end, direction)` metres, and than
/// leaves the next move TURN_ROOM; at rest where there is no corner (from
/// rest, the `stop` move).
pub fn toward(from: Moving, end: Vec3, after: Option<Vec3>, room: Option<&mut dyn FnMut(Vec3, Vec3) -> f64>,
              limits: Limits, rate_hz: f64) -> Result<Timed, MotionError> {
    let (position, velocity) = (from.position, from.velocity);
    let chord = end - position;
    let mut arrive = Vec3::ZERO;
    if let Some((u, out)) = bisector(position, end, after) {
        let length = chord.length();
        let cos = chord.dot(out) / length;
        let mut speed = limits.speed * (1.0 + cos) / 2.0;
        // in the frame the move will have: along the chord, then towards the arrival
        let frame = frame_of(chord, u);
        // a short move gains no more than it could lose again on its length under the
        // share of the limits the chord's axis gets (more, and Ruckig backs up to gain it)
        let (accel, jerk) = curve_shares(into_frame(&frame, from.acceleration), &limits)?;
        let chord_axis = Limits::new(limits.speed, accel.x, jerk.x);
        speed = speed.min(velocity.length().max(stopping_speed(length, &chord_axis)));
        if let Some(room) = room {
            speed = speed.min(stopping_speed(room(end, u), &limits.along()));
        }
        let fit = fitting(into_frame(&frame, velocity) / limits.speed, into_frame(&frame, u), speed / limits.speed);
        arrive = fit * limits.speed * u;
    }
    if arrive == Vec3::ZERO && velocity == Vec3::ZERO && from.acceleration == Vec3::ZERO {
        // rest to rest is straight: one degree of freedom under the whole
        // limits, where three under their shares would take a fifth longer
        return Timed::stop(position, end, limits, rate_hz);
    }
    let mut out = Timed::smooth(from, end, arrive, limits, rate_hz)?;
    // Synchronised to a long turn across the chord, Ruckig may reach its speed
    // along it by first backing up; a move not already backing up arrives slower
    let (along, length) = (chord.dot(velocity).min(chord.dot(from.acceleration)), chord.length());
    for slower in BACK_UP_RETRIES {
        if along < 0.0 || out.placed.phases.lowest(0) >= -BACK_UP * length.max(1.0) {
            break;
        }
        out = Timed::smooth(from, end, slower * arrive, limits, rate_hz)?;
    }
    Ok(out)
}

/// The largest c <= `most` for which the start's velocity `v0` and an
/// arrival of c `u` (fractions of the speed limit) fit one limit with
/// TURN_ROOM to spare: sum over the axes of max(v0^2, (c u)^2, floor) at
/// most 1 - TURN_ROOM. It is piecewise linear in c^2 and rising, so it is
/// solved between the axes' breakpoints.
pub fn fitting(v0: Vec3, u: Vec3, most: f64) -> f64 {
    let budget = 1.0 - TURN_ROOM;
    let base = (v0 * v0).max(Vec3::splat(FLOOR));
    let u2 = u * u;
    let x = most * most;
    if base.max(x * u2).element_sum() <= budget {
        return most;
    }
    let mut breaks: Vec<f64> = (0..3).filter(|&i| u2[i] > 0.0).map(|i| base[i] / u2[i]).collect();
    breaks.sort_by(f64::total_cmp);
    let los = std::iter::once(0.0).chain(breaks.iter().copied());
    let his = breaks.iter().copied().chain(std::iter::once(f64::INFINITY));
    for (lo, hi) in los.zip(his) {
        let (mut slope, mut fixed) = (0.0, 0.0);
        for i in 0..3 {
            let over = if hi.is_finite() { u2[i] * (lo + hi) / 2.0 > base[i] } else { u2[i] > 0.0 };
            if over {
                slope += u2[i];
            } else {
                fixed += base[i];
            }
        }
        let c2 = if slope > 0.0 { (budget - fixed) / slope } else { f64::INFINITY };
        if lo <= c2 && c2 <= hi {
            return c2.max(0.0).min(x).sqrt();
        }
    }
    0.0
}
