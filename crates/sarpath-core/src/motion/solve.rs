//! Ruckig's motions sarpath asks for (the `ruckig` crate, Ruckig's own C++
//! through its cxx bridge): rest to rest along a segment, state to state,
//! and braking to rest; each as its stretches of constant jerk.

use ruckig::{ControlInterface, InputParameter, Result as Outcome, Ruckig, Synchronization, Trajectory};

use crate::Vec3;

use super::limits::{AxisLimits, Limits};
use super::phases::Phases;
use super::recover::{phases_of, BRAKE_GRID, GRID};
use super::MotionError;

fn dof_values(v: Vec3, dofs: usize) -> Vec<f64> {
    v.to_array()[..dofs].to_vec()
}

/// Solve `input` under `limits`; `what` names the move in an error.
fn solved(input: InputParameter, limits: &AxisLimits, what: &str) -> Result<Phases, MotionError> {
    let dofs = input.degrees_of_freedom;
    solved_by(&mut Ruckig::new_direct_and_offline(dofs), input, limits, what, GRID)
}

/// `solved` by `solver`. Each move gets a fresh Ruckig, since one used
/// again can differ from a fresh one in the last digits (a rounding on an
/// axis that hardly moves); but making one costs more than a solve (it
/// builds Ruckig's never-called cloud client), so the brakes made for one
/// check share one. Its stretches are found from a first grid of `grid`
/// intervals (`phases_of`).
fn solved_by(solver: &mut Ruckig, mut input: InputParameter, limits: &AxisLimits, what: &str, grid: usize)
    -> Result<Phases, MotionError> {
    let dofs = input.degrees_of_freedom;
    input.max_velocity.clone_from(&limits.speed);
    input.max_acceleration.clone_from(&limits.accel);
    input.max_jerk.clone_from(&limits.jerk);
    let mut trajectory = Trajectory::new_direct(dofs);
    match solver.calculate(&mut input, &mut trajectory) {
        Outcome::Working => Ok(within_jerk(phases_of(&trajectory, dofs, grid), limits)),
        Outcome::ErrorInvalidInput => {
            Err(MotionError::Refused(format!("Ruckig refused {what} under {limits}: the input is invalid")))
        }
        other => Err(MotionError::Refused(format!("Ruckig found no motion for {what} under {limits}: {other:?}"))),
    }
}

/// Ruckig keeps each axis' jerk within its limit; a stretch of a few
/// microseconds, where Ruckig's states barely differ, can be found a few
/// millionths over it. Its states are Ruckig's, so clamping moves it by
/// the excess times its length cubed.
fn within_jerk(mut phases: Phases, limits: &AxisLimits) -> Phases {
    for phase in &mut phases.phases {
        for (i, most) in limits.jerk.iter().enumerate() {
            phase.jerk[i] = phase.jerk[i].clamp(-most, *most);
        }
    }
    phases
}

/// From rest at 0 to rest at `length` in one degree of freedom.
pub fn rest_to_rest(length: f64, limits: &Limits) -> Result<Phases, MotionError> {
    if length == 0.0 {
        return Ok(Phases::rest(1));
    }
    let mut input = InputParameter::new(1);
    input.target_position = vec![length];
    solved(input, &AxisLimits::single(limits), &format!("a move of {length} m"))
}

/// From the state (0, `v`, `a`) to `target` at `target_velocity` and no
/// acceleration, time-synchronised, in three degrees of freedom.
pub fn state_to_state(v: Vec3, a: Vec3, target: Vec3, target_velocity: Vec3, limits: &AxisLimits, what: &str)
    -> Result<Phases, MotionError> {
    let mut input = InputParameter::new(3);
    input.current_velocity = v.to_array().to_vec();
    input.current_acceleration = a.to_array().to_vec();
    input.target_position = target.to_array().to_vec();
    input.target_velocity = target_velocity.to_array().to_vec();
    solved(input, limits, what)
}

/// From velocity `v` and acceleration `a` (the first `dofs` components) to
/// rest, the distance left free (position 0 at the start): in phase, so on
/// a straight line, where the state allows it.
pub fn brake_phases(v: Vec3, a: Vec3, dofs: usize, limits: &AxisLimits) -> Result<Phases, MotionError> {
    brake_phases_by(&mut Ruckig::new_direct_and_offline(dofs), v, a, dofs, limits)
}

/// `brake_phases` by `solver`. Where Ruckig's synchronisation fails (it
/// can, on an axis barely moving and not accelerating), the axes brake
/// time-synchronised, else each on its own: any way to rest will do, since
/// its path is checked as it comes.
pub fn brake_phases_by(solver: &mut Ruckig, v: Vec3, a: Vec3, dofs: usize, limits: &AxisLimits)
    -> Result<Phases, MotionError> {
    let shown: Vec<f64> = dof_values(v, dofs).iter().map(|x| (x * 1e3).round() / 1e3).collect();
    let what = format!("braking from {shown:?} m/s");
    let mut tried = Err(MotionError::Refused(String::new()));
    for synchronization in [Synchronization::Phase, Synchronization::Time, Synchronization::None] {
        let mut input = InputParameter::new(dofs);
        input.control_interface = ControlInterface::Velocity;
        input.synchronization = synchronization;
        input.current_velocity = dof_values(v, dofs);
        input.current_acceleration = dof_values(a, dofs);
        tried = solved_by(solver, input, limits, &what, BRAKE_GRID);
        if tried.is_ok() {
            break;
        }
    }
    tried
}
