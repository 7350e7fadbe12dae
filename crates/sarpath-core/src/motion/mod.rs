//! Timed motion: the vehicle's moves from Ruckig (the `ruckig` crate, the
//! official C++ library behind a cxx bridge), under its speed, acceleration
//! and jerk limits. One file a job:
//!
//! - `limits`: the limits, their per-axis shares, peaks, stopping distance;
//! - `frame`: the frame a move is solved in;
//! - `solve`: the Ruckig calls (rest to rest, state to state, braking);
//! - `recover`: Ruckig's solution as stretches of constant jerk (its Rust
//!   wrapper gives states, not phases), exact to rounding;
//! - `phases`, `cubic`: those stretches, their states and exact peaks;
//! - `placed`: a solved motion placed in space, sampled at many times;
//! - `moves`, `braked`, `chords`: the moves, braking short, the path as chords;
//! - `choice`: the smooth arrival at `P(2)`.

pub mod braked;
pub mod choice;
pub mod chords;
mod cubic;
pub mod frame;
pub mod limits;
pub mod moves;
pub mod phases;
pub mod placed;
pub mod recover;
pub mod solve;
#[cfg(test)]
mod tests;

pub use braked::Braked;
pub use choice::{toward, TURN_ROOM};
pub use chords::CHORD_ERROR;
pub use limits::{stopping_distance, stopping_speed, Limits, Peaks};
pub use moves::{Kind, Moving, Timed};
pub use placed::Samples;

/// Why a move could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// Ruckig refused the input or found no motion.
    #[error("{0}")]
    Refused(String),
    /// States that do not fit one limit together.
    #[error("{0}")]
    NoFit(String),
}
