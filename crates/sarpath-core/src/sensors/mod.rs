//! Simulated range sensors: ray casting against the scene's true obstacles
//! and the laser models of the thesis (sec. 4.1: a Hokuyo UTM-30LX rigidly
//! fixed to the airframe, the vehicle pose from the autopilot).
//!
//! * [`RayScene`] (`rays`): the obstacles of a scene under a bounding
//!   volume hierarchy (parry's `Bvh` over the obstacles' boxes); casts
//!   batches of rays, in parallel with rayon. Rays that leave the flight
//!   volume just continue: the volume is no obstacle for a laser.
//! * [`SensorParams`] (`params`): a Hokuyo or a 3D lidar, their parameters
//!   declared once, with the mount and the pose-estimate noise.
//! * [`RangeSensor`] / [`Scan`] (`scan`): a beam pattern (azimuths x
//!   elevation channels in the sensor frame), range limits, Gaussian range
//!   noise, a mount on the body (rigid or spinning) and an optional noisy
//!   pose estimate; one sweep cast from the TRUE pose but expressed in the
//!   world frame as a mapper would compute it from the ESTIMATED pose.
//!
//! Frames: `{W}` world, `{B}` body, `{L}` laser. Angles are degrees;
//! `R(rpy) = Rz(yaw) Ry(pitch) Rx(roll)` maps body vectors to the world (the
//! convention of `sarpath.scenario.rpy_to_matrix`). In the laser frame a beam
//! of azimuth `a` and elevation `e` points along
//! `(cos e cos a, cos e sin a, sin e)`: the default mount looks along the
//! body x axis with the beams in the body x-y plane.

pub mod params;
mod rays;
mod scan;

pub use params::{Hokuyo, Lidar3d, Mount, PoseNoise, Ranging, SensorParams, Spin};
pub use rays::RayScene;
pub use scan::{rpy_matrix, RangeSensor, Scan};
