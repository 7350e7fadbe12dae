//! Simulated range sensors: ray casting against the scene's true obstacles
//! and the laser models of the thesis (sec. 4.1: a Hokuyo UTM-30LX rigidly
//! fixed to the airframe, the vehicle pose from the autopilot).
//!
//! * [`RayScene`]: the obstacles of a scene under a bounding volume
//!   hierarchy (parry's `Bvh` over the obstacles' boxes); casts batches of
//!   rays, in parallel with rayon. Rays that leave the flight volume just
//!   continue: the volume is no obstacle for a laser.
//! * [`RangeSensorParams`] / [`RangeSensor`]: a beam pattern (azimuths x
//!   elevation channels in the sensor frame), range limits, Gaussian range
//!   noise, a rigid mount on the body and an optional noisy pose estimate.
//!   [`RangeSensorParams::hokuyo`] and [`RangeSensorParams::lidar3d`] are the
//!   two presets.
//! * [`Scan`]: one sweep, cast from the TRUE pose but expressed in the world
//!   frame as a mapper would compute it from the ESTIMATED pose.
//!
//! Frames: `{W}` world, `{B}` body, `{L}` laser. Angles are degrees;
//! `R(rpy) = Rz(yaw) Ry(pitch) Rx(roll)` maps body vectors to the world (the
//! convention of `sarpath.scenario.rpy_to_matrix`). In the laser frame a beam
//! of azimuth `a` and elevation `e` points along
//! `(cos e cos a, cos e sin a, sin e)`: the default mount looks along the
//! body x axis with the beams in the body x-y plane.

use std::sync::Arc;

use parry3d_f64::bounding_volume::Aabb as ParryAabb;
use parry3d_f64::math::Mat3;
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::query::Ray;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;

use crate::geometry::Vec3;
use crate::obstacles::ObstacleSet;
use crate::sampling::PlannerRng;

// ---------------------------------------------------------------------------
// ray scene
// ---------------------------------------------------------------------------

/// The obstacles of a scene, ready for ray casting.
pub struct RayScene {
    obstacles: Arc<ObstacleSet>,
    bvh: Bvh,
}

impl RayScene {
    pub fn new(obstacles: Arc<ObstacleSet>) -> Self {
        let leaves: Vec<ParryAabb> =
            obstacles.obstacles.iter().map(|o| ParryAabb::new(o.aabb.min, o.aabb.max)).collect();
        let bvh = if leaves.is_empty() {
            Bvh::new()
        } else {
            Bvh::from_leaves(BvhBuildStrategy::Binned, &leaves)
        };
        Self { obstacles, bvh }
    }

    pub fn obstacles(&self) -> &Arc<ObstacleSet> {
        &self.obstacles
    }

    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// Distance along the UNIT direction `dir` from `origin` to the first
    /// obstacle surface, if closer than `max_range`. A ray starting inside
    /// a solid obstacle hits at 0.
    pub fn cast_one(&self, origin: Vec3, dir: Vec3, max_range: f64) -> Option<f64> {
        if self.bvh.is_empty() || !(max_range > 0.0) {
            return None;
        }
        let ray = Ray::new(origin, dir);
        let inv = dir.recip();
        let obs = &self.obstacles.obstacles;
        self.bvh
            .cast_ray(&ray, max_range, |i, best| {
                let o = &obs[i as usize];
                if o.is_aabb {
                    aabb_ray(&o.aabb, origin, dir, inv, best)
                } else {
                    o.shape.cast_ray(&o.pose, &ray, best, true)
                }
            })
            .map(|(_, t)| t)
    }

    /// The same as [`cast_one`](Self::cast_one) by a loop over every
    /// obstacle (the reference for the tests).
    #[cfg(test)]
    pub fn cast_one_brute(&self, origin: Vec3, dir: Vec3, max_range: f64) -> Option<f64> {
        let ray = Ray::new(origin, dir);
        self.obstacles
            .obstacles
            .iter()
            .filter_map(|o| o.shape.cast_ray(&o.pose, &ray, max_range, true))
            .filter(|&t| t < max_range)
            .min_by(f64::total_cmp)
    }

    /// One ray per origin/direction pair (directions need not be unit:
    /// they are normalised; a zero or non-finite direction never hits).
    /// `parallel` spreads the rays over the current rayon pool.
    pub fn cast(&self, origins: &[Vec3], dirs: &[Vec3], max_range: f64, parallel: bool) -> Vec<Option<f64>> {
        assert_eq!(origins.len(), dirs.len(), "origins and directions differ in length");
        let one = |(&o, &d): (&Vec3, &Vec3)| match d.try_normalize() {
            Some(u) if o.is_finite() => self.cast_one(o, u, max_range),
            _ => None,
        };
        if parallel {
            origins.par_iter().zip(dirs.par_iter()).with_min_len(64).map(one).collect()
        } else {
            origins.iter().zip(dirs.iter()).map(one).collect()
        }
    }

    /// Rays from one origin along UNIT directions.
    pub fn cast_from(&self, origin: Vec3, dirs: &[Vec3], max_range: f64, parallel: bool) -> Vec<Option<f64>> {
        if parallel {
            // Chunks keep rayon's per-item overhead small next to a cast.
            dirs.par_chunks(64)
                .flat_map_iter(|c| c.iter().map(move |&d| self.cast_one(origin, d, max_range)))
                .collect()
        } else {
            dirs.iter().map(|&d| self.cast_one(origin, d, max_range)).collect()
        }
    }
}

/// First time of impact of the ray `origin + t dir` (t >= 0) with the solid
/// box `b` if below `max_t` (0 from inside): the slab method, exact for the
/// axis-aligned obstacles that make most of a scene's walls.
#[inline]
fn aabb_ray(b: &crate::geometry::Aabb, origin: Vec3, dir: Vec3, inv: Vec3, max_t: f64) -> Option<f64> {
    let (mut t0, mut t1) = (0.0_f64, max_t);
    for k in 0..3 {
        if dir[k] == 0.0 {
            if origin[k] < b.min[k] || origin[k] > b.max[k] {
                return None;
            }
            continue;
        }
        let (ta, tb) = ((b.min[k] - origin[k]) * inv[k], (b.max[k] - origin[k]) * inv[k]);
        let (lo, hi) = if ta <= tb { (ta, tb) } else { (tb, ta) };
        t0 = t0.max(lo);
        t1 = t1.min(hi);
        if t0 > t1 {
            return None;
        }
    }
    (t0 < max_t).then_some(t0)
}

// ---------------------------------------------------------------------------
// parameters
// ---------------------------------------------------------------------------

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensorError {
    #[error("{field} {requirement}, got {value}")]
    Bad { field: &'static str, requirement: &'static str, value: String },
}

fn bad(field: &'static str, requirement: &'static str, value: impl std::fmt::Debug) -> SensorError {
    SensorError::Bad { field, requirement, value: format!("{value:?}") }
}

/// Where the sensor sits on the body: translation (m) and roll/pitch/yaw
/// (degrees) of the laser frame in the body frame, and optionally a
/// continuous rotation of the whole mount about a body axis through the
/// laser origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Mount {
    pub translation: [f64; 3],
    pub rpy_deg: [f64; 3],
    pub spin: Spin,
}

/// A rotating mount: the laser frame turns at `rate_hz` turns per second
/// about `axis` (body frame, right hand), starting from the static mount at
/// time 0. A 2D laser spun about an axis lying in its scan plane sweeps 3D
/// space over time (e.g. a Hokuyo turned about the forward axis, as on
/// search-and-rescue multirotors). `rate_hz` 0 is a rigid mount.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Spin {
    pub axis: [f64; 3],
    pub rate_hz: f64,
}

/// Standard deviations of the pose estimate's errors (GPS/IMU): position
/// (m, per axis) and attitude (degrees, per roll/pitch/yaw angle).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PoseNoise {
    pub position: f64,
    pub attitude_deg: f64,
}

/// A scanning range sensor: `channels` elevations evenly from
/// `elevation_min_deg` to `elevation_max_deg` (one channel: their midpoint)
/// times `beams` azimuths over `fov_deg` centred on the laser x axis (a
/// field of view below 360 includes both ends; a full turn does not repeat
/// its first beam).
#[derive(Debug, Clone, PartialEq)]
pub struct RangeSensorParams {
    pub fov_deg: f64,
    pub beams: usize,
    pub channels: usize,
    pub elevation_min_deg: f64,
    pub elevation_max_deg: f64,
    pub min_range: f64,
    pub max_range: f64,
    pub rate_hz: f64,
    /// Standard deviation of the range noise (m).
    pub noise: f64,
    pub mount: Mount,
    pub pose_noise: PoseNoise,
}

/// Largest number of beams in one scan.
pub const MAX_BEAMS: usize = 10_000_000;

impl RangeSensorParams {
    /// Hokuyo UTM-30LX: 270 deg, 1081 beams (0.25 deg), 0.1-30 m, 40 Hz.
    pub fn hokuyo() -> Self {
        Self {
            fov_deg: 270.0,
            beams: 1081,
            channels: 1,
            elevation_min_deg: 0.0,
            elevation_max_deg: 0.0,
            min_range: 0.1,
            max_range: 30.0,
            rate_hz: 40.0,
            noise: 0.01,
            mount: Mount::default(),
            pose_noise: PoseNoise::default(),
        }
    }

    /// A VLP-16-like 3D lidar: 16 channels from -15 to +15 deg, 1800
    /// azimuths over 360 deg (0.2 deg), 0.5-100 m, 10 Hz.
    pub fn lidar3d() -> Self {
        Self {
            fov_deg: 360.0,
            beams: 1800,
            channels: 16,
            elevation_min_deg: -15.0,
            elevation_max_deg: 15.0,
            min_range: 0.5,
            max_range: 100.0,
            rate_hz: 10.0,
            ..Self::hokuyo()
        }
    }

    pub fn validate(&self) -> Result<(), SensorError> {
        let finite = |f: &'static str, v: f64| if v.is_finite() { Ok(()) } else { Err(bad(f, "must be finite", v)) };
        finite("fov_deg", self.fov_deg)?;
        if !(self.fov_deg > 0.0 && self.fov_deg <= 360.0) {
            return Err(bad("fov_deg", "must be in (0, 360]", self.fov_deg));
        }
        if self.beams == 0 {
            return Err(bad("beams", "must be at least 1", self.beams));
        }
        if self.channels == 0 {
            return Err(bad("channels", "must be at least 1", self.channels));
        }
        if self.beams.saturating_mul(self.channels) > MAX_BEAMS {
            return Err(bad("beams", "times channels must be at most 10,000,000", self.beams * self.channels));
        }
        for (f, v) in [("elevation_min_deg", self.elevation_min_deg), ("elevation_max_deg", self.elevation_max_deg)] {
            finite(f, v)?;
            if v.abs() > 90.0 {
                return Err(bad(f, "must be in [-90, 90]", v));
            }
        }
        if self.elevation_min_deg > self.elevation_max_deg {
            return Err(bad("elevation_max_deg", "must not be below elevation_min_deg", self.elevation_max_deg));
        }
        finite("min_range", self.min_range)?;
        if self.min_range < 0.0 {
            return Err(bad("min_range", "must not be negative", self.min_range));
        }
        finite("max_range", self.max_range)?;
        if !(self.max_range > self.min_range) {
            return Err(bad("max_range", "must be greater than min_range", self.max_range));
        }
        finite("rate_hz", self.rate_hz)?;
        if !(self.rate_hz > 0.0) {
            return Err(bad("rate_hz", "must be positive", self.rate_hz));
        }
        for (f, v) in [
            ("noise", self.noise),
            ("pose_noise.position", self.pose_noise.position),
            ("pose_noise.attitude_deg", self.pose_noise.attitude_deg),
        ] {
            finite(f, v)?;
            if v < 0.0 {
                return Err(bad(f, "must not be negative", v));
            }
        }
        for (f, v) in [("mount.translation", self.mount.translation), ("mount.rpy", self.mount.rpy_deg)] {
            if !v.iter().all(|x| x.is_finite()) {
                return Err(bad(f, "must be finite", v));
            }
        }
        let spin = self.mount.spin;
        finite("mount.spin.rate_hz", spin.rate_hz)?;
        if spin.rate_hz != 0.0 {
            let axis = Vec3::from_array(spin.axis);
            if !(axis.is_finite() && axis.length() > 1e-12) {
                return Err(bad("mount.spin.axis", "must be a finite non-zero vector", spin.axis));
            }
        }
        Ok(())
    }

    /// Beam azimuths (degrees), in scan order.
    pub fn azimuths_deg(&self) -> Vec<f64> {
        let n = self.beams;
        if n == 1 {
            return vec![0.0];
        }
        let full = self.fov_deg >= 360.0;
        let step = if full { self.fov_deg / n as f64 } else { self.fov_deg / (n - 1) as f64 };
        (0..n).map(|i| -0.5 * self.fov_deg + i as f64 * step).collect()
    }

    /// Channel elevations (degrees), lowest first.
    pub fn elevations_deg(&self) -> Vec<f64> {
        let (lo, hi, n) = (self.elevation_min_deg, self.elevation_max_deg, self.channels);
        if n == 1 {
            return vec![0.5 * (lo + hi)];
        }
        (0..n).map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64).collect()
    }
}

/// `R = Rz(yaw) Ry(pitch) Rx(roll)` from roll, pitch, yaw in degrees.
pub fn rpy_matrix(rpy_deg: [f64; 3]) -> Mat3 {
    let [r, p, y] = rpy_deg.map(f64::to_radians);
    Mat3::from_rotation_z(y) * Mat3::from_rotation_y(p) * Mat3::from_rotation_x(r)
}

// ---------------------------------------------------------------------------
// sensor and scan
// ---------------------------------------------------------------------------

/// One sweep of a sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct Scan {
    /// The sensor origin in the world as computed from the estimated pose
    /// (the origin of every beam in `points`).
    pub origin: Vec3,
    /// The true sensor origin.
    pub true_origin: Vec3,
    /// Per beam, in the world frame from the estimated pose: the hit point;
    /// for a no-return beam the end point at `max_range`; for an invalid
    /// beam (an obstacle closer than `min_range`) the origin.
    pub points: Vec<Vec3>,
    /// Measured ranges: noisy for hits, `max_range` for no-return beams, 0
    /// for invalid ones.
    pub ranges: Vec<f64>,
    /// The beam hit an obstacle within range.
    pub hit: Vec<bool>,
    /// False for beams blocked closer than `min_range`: they say nothing,
    /// a mapper skips them. No-return beams are valid (they clear space).
    pub valid: Vec<bool>,
    pub max_range: f64,
    /// The pose estimate: position and roll/pitch/yaw (degrees).
    pub est_position: Vec3,
    pub est_rpy_deg: [f64; 3],
}

/// A sensor ready to scan: parameters plus its beam directions in the laser
/// frame, channel-major (beam `c * beams + a` is channel `c`, azimuth `a`).
#[derive(Debug, Clone)]
pub struct RangeSensor {
    pub params: RangeSensorParams,
    dirs: Vec<Vec3>,
    mount_rot: Mat3,
    mount_t: Vec3,
    /// Unit spin axis in the body frame (unused when the mount is rigid).
    spin_axis: Vec3,
}

impl RangeSensor {
    pub fn new(params: RangeSensorParams) -> Result<Self, SensorError> {
        params.validate()?;
        let az = params.azimuths_deg();
        let el = params.elevations_deg();
        let mut dirs = Vec::with_capacity(az.len() * el.len());
        for &e in &el {
            let (se, ce) = e.to_radians().sin_cos();
            for &a in &az {
                let (sa, ca) = a.to_radians().sin_cos();
                dirs.push(Vec3::new(ce * ca, ce * sa, se));
            }
        }
        let mount_rot = rpy_matrix(params.mount.rpy_deg);
        let mount_t = Vec3::from_array(params.mount.translation);
        let spin_axis = Vec3::from_array(params.mount.spin.axis).try_normalize().unwrap_or(Vec3::X);
        Ok(Self { params, dirs, mount_rot, mount_t, spin_axis })
    }

    pub fn hokuyo() -> Self {
        Self::new(RangeSensorParams::hokuyo()).expect("valid preset")
    }

    pub fn lidar3d() -> Self {
        Self::new(RangeSensorParams::lidar3d()).expect("valid preset")
    }

    pub fn beam_count(&self) -> usize {
        self.dirs.len()
    }

    /// Unit beam directions in the laser frame.
    pub fn directions(&self) -> &[Vec3] {
        &self.dirs
    }

    /// Rotation of the laser frame in the body frame at time `time_s` (s):
    /// the static mount, turned by the spin.
    pub fn mount_rotation(&self, time_s: f64) -> Mat3 {
        let turns = self.params.mount.spin.rate_hz * time_s;
        if turns == 0.0 {
            return self.mount_rot;
        }
        // The fraction of a turn keeps the angle accurate over long flights.
        let angle = turns.rem_euclid(1.0) * std::f64::consts::TAU;
        Mat3::from_axis_angle(self.spin_axis, angle) * self.mount_rot
    }

    /// The laser's origin and rotation in the world for a body pose at time
    /// `time_s` (the spinning mount's angle).
    pub fn sensor_pose(&self, position: Vec3, rpy_deg: [f64; 3], time_s: f64) -> (Vec3, Mat3) {
        let body = rpy_matrix(rpy_deg);
        (position + body * self.mount_t, body * self.mount_rotation(time_s))
    }

    /// One sweep from the body pose `position`, `rpy_deg` (the TRUE pose)
    /// at time `time_s` (which sets a spinning mount's angle; a sweep is
    /// taken as instantaneous). Random draws, in order: the pose errors (3 position, 3 attitude,
    /// when their sigma is positive), then one range error per beam (when
    /// `noise` is positive), so a scan depends only on the generator state.
    pub fn scan(
        &self,
        scene: &RayScene,
        position: Vec3,
        rpy_deg: [f64; 3],
        time_s: f64,
        rng: &mut PlannerRng,
        parallel: bool,
    ) -> Scan {
        let p = &self.params;
        let (true_origin, true_rot) = self.sensor_pose(position, rpy_deg, time_s);
        let world_dirs: Vec<Vec3> = self.dirs.iter().map(|&d| true_rot * d).collect();
        let toi = scene.cast_from(true_origin, &world_dirs, p.max_range, parallel);

        let mut est_position = position;
        let mut est_rpy_deg = rpy_deg;
        if p.pose_noise.position > 0.0 {
            let n = Normal::new(0.0, p.pose_noise.position).expect("validated sigma");
            for k in 0..3 {
                est_position[k] += n.sample(rng);
            }
        }
        if p.pose_noise.attitude_deg > 0.0 {
            let n = Normal::new(0.0, p.pose_noise.attitude_deg).expect("validated sigma");
            for a in est_rpy_deg.iter_mut() {
                *a += n.sample(rng);
            }
        }
        let (origin, est_rot) = self.sensor_pose(est_position, est_rpy_deg, time_s);
        let range_noise = (p.noise > 0.0).then(|| Normal::new(0.0, p.noise).expect("validated sigma"));

        let n = self.dirs.len();
        let (mut points, mut ranges) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let (mut hit, mut valid) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for (d, t) in self.dirs.iter().zip(toi) {
            let err = range_noise.as_ref().map_or(0.0, |g| g.sample(rng));
            let (r, h, v) = match t {
                Some(t) if t < p.min_range => (0.0, false, false),
                Some(t) => ((t + err).clamp(p.min_range, p.max_range), true, true),
                None => (p.max_range, false, true),
            };
            points.push(origin + est_rot * (*d * r));
            ranges.push(r);
            hit.push(h);
            valid.push(v);
        }
        Scan { origin, true_origin, points, ranges, hit, valid, max_range: p.max_range, est_position, est_rpy_deg }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::seeded;
    use rand::RngExt;

    fn scene() -> RayScene {
        // A room 10 x 8 x 4 (walls 0.2 thick), an oriented box and a mesh
        // tetrahedron inside.
        let mut s = ObstacleSet::new();
        s.add_aabb(Vec3::new(-0.2, -0.2, -0.2), Vec3::new(10.2, 8.2, 0.0)).unwrap(); // floor
        s.add_aabb(Vec3::new(-0.2, -0.2, 4.0), Vec3::new(10.2, 8.2, 4.2)).unwrap(); // ceiling
        s.add_aabb(Vec3::new(-0.2, -0.2, 0.0), Vec3::new(0.0, 8.2, 4.0)).unwrap();
        s.add_aabb(Vec3::new(10.0, -0.2, 0.0), Vec3::new(10.2, 8.2, 4.0)).unwrap();
        s.add_aabb(Vec3::new(0.0, -0.2, 0.0), Vec3::new(10.0, 0.0, 4.0)).unwrap();
        s.add_aabb(Vec3::new(0.0, 8.0, 0.0), Vec3::new(10.0, 8.2, 4.0)).unwrap();
        let (c, sn) = (45f64.to_radians().cos(), 45f64.to_radians().sin());
        s.add_box(Vec3::new(7.0, 2.0, 1.0), Vec3::new(0.5, 0.3, 1.0), [[c, -sn, 0.0], [sn, c, 0.0], [0.0, 0.0, 1.0]])
            .unwrap();
        let v = vec![
            Vec3::new(2.0, 6.0, 0.0),
            Vec3::new(3.0, 6.0, 0.0),
            Vec3::new(2.5, 7.0, 0.0),
            Vec3::new(2.5, 6.5, 2.0),
        ];
        s.add_mesh(v, vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]], true).unwrap();
        RayScene::new(Arc::new(s))
    }

    fn random_scene(seed: u64, n: usize) -> RayScene {
        let mut rng = seeded(seed);
        let mut s = ObstacleSet::new();
        for _ in 0..n {
            let c = Vec3::new(rng.random::<f64>() * 20.0, rng.random::<f64>() * 20.0, rng.random::<f64>() * 5.0);
            let h = Vec3::new(0.1, 0.1, 0.1) + Vec3::new(rng.random::<f64>(), rng.random::<f64>(), rng.random::<f64>());
            if rng.random::<f64>() < 0.5 {
                s.add_aabb(c - h, c + h).unwrap();
            } else {
                let rpy = [rng.random::<f64>() * 90.0, rng.random::<f64>() * 90.0, rng.random::<f64>() * 180.0];
                let m = rpy_matrix(rpy);
                let r = [
                    [m.x_axis.x, m.y_axis.x, m.z_axis.x],
                    [m.x_axis.y, m.y_axis.y, m.z_axis.y],
                    [m.x_axis.z, m.y_axis.z, m.z_axis.z],
                ];
                s.add_box(c, h, r).unwrap();
            }
        }
        // one mesh: a tetrahedron
        let v = vec![
            Vec3::new(10.0, 10.0, 0.0),
            Vec3::new(12.0, 10.0, 0.0),
            Vec3::new(11.0, 12.0, 0.0),
            Vec3::new(11.0, 11.0, 3.0),
        ];
        s.add_mesh(v, vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]], true).unwrap();
        RayScene::new(Arc::new(s))
    }

    #[test]
    fn bvh_matches_brute_force() {
        for seed in 0..4 {
            let scene = random_scene(seed, 60);
            let mut rng = seeded(100 + seed);
            let mut hits = 0;
            for _ in 0..3000 {
                let o = Vec3::new(rng.random::<f64>() * 24.0 - 2.0, rng.random::<f64>() * 24.0 - 2.0, rng.random::<f64>() * 7.0 - 1.0);
                let mut d = Vec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5);
                // a third of the rays lie in a coordinate plane or on an axis
                // (zero direction components, as in a level scan)
                match rng.random_range(0..6) {
                    0 => d.z = 0.0,
                    1 => d = Vec3::new(0.0, 0.0, d.z.signum()),
                    _ => {}
                }
                let d = d.normalize();
                let max = 1.0 + rng.random::<f64>() * 30.0;
                let (a, b) = (scene.cast_one(o, d, max), scene.cast_one_brute(o, d, max));
                match (a, b) {
                    (Some(a), Some(b)) => {
                        assert!((a - b).abs() < 1e-9, "seed {seed}: {a} vs {b} from {o:?} along {d:?}");
                        hits += 1;
                    }
                    (None, None) => {}
                    _ => panic!("seed {seed}: {a:?} vs {b:?} from {o:?} along {d:?} (max {max})"),
                }
            }
            assert!(hits > 300, "too few hits to be a test: {hits}");
        }
    }

    #[test]
    fn batched_parallel_equals_serial() {
        let scene = random_scene(7, 80);
        let mut rng = seeded(1);
        let o: Vec<Vec3> = (0..2000).map(|_| Vec3::new(rng.random::<f64>() * 20.0, rng.random::<f64>() * 20.0, 2.0)).collect();
        let d: Vec<Vec3> =
            (0..2000).map(|_| Vec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, 0.1)).collect();
        assert_eq!(scene.cast(&o, &d, 25.0, true), scene.cast(&o, &d, 25.0, false));
    }

    #[test]
    fn empty_scene_and_bad_rays_miss() {
        let scene = RayScene::new(Arc::new(ObstacleSet::new()));
        assert_eq!(scene.cast_one(Vec3::ZERO, Vec3::X, 10.0), None);
        let s = self::scene();
        assert_eq!(s.cast(&[Vec3::new(5.0, 4.0, 2.0)], &[Vec3::ZERO], 10.0, false), vec![None]);
        // non-unit directions are normalised
        let t = s.cast(&[Vec3::new(5.0, 4.0, 2.0)], &[Vec3::new(0.0, 0.0, -7.0)], 10.0, false)[0].unwrap();
        assert!((t - 2.0).abs() < 1e-12);
    }

    #[test]
    fn hokuyo_pattern_and_wall_ranges() {
        let s = RangeSensor::new(RangeSensorParams { noise: 0.0, ..RangeSensorParams::hokuyo() }).unwrap();
        assert_eq!(s.beam_count(), 1081);
        let az = s.params.azimuths_deg();
        assert!((az[0] + 135.0).abs() < 1e-12 && (az[1080] - 135.0).abs() < 1e-12);
        let scene = scene();
        // At (5, 4, 3), heading +x: the wall x = 10 is 5 m ahead.
        let scan = s.scan(&scene, Vec3::new(5.0, 4.0, 3.0), [0.0, 0.0, 0.0], 0.0, &mut seeded(0), false);
        let mid = 540;
        assert!(scan.hit[mid] && (scan.ranges[mid] - 5.0).abs() < 1e-9);
        assert!((scan.points[mid] - Vec3::new(10.0, 4.0, 3.0)).length() < 1e-9);
        // beam at +90 deg (index 900) hits y = 8 at 4 m
        assert!((az[900] - 90.0).abs() < 1e-12 && (scan.ranges[900] - 4.0).abs() < 1e-9);
    }

    #[test]
    fn lidar3d_pattern() {
        let s = RangeSensor::lidar3d();
        assert_eq!(s.beam_count(), 16 * 1800);
        let el = s.params.elevations_deg();
        assert_eq!((el[0], el[15]), (-15.0, 15.0));
        let az = s.params.azimuths_deg();
        assert!((az[1] - az[0] - 0.2).abs() < 1e-12 && (az[1799] - 179.8).abs() < 1e-9);
    }

    #[test]
    fn vertical_mount_sees_floor_and_ceiling() {
        let p = RangeSensorParams {
            noise: 0.0,
            mount: Mount { rpy_deg: [90.0, 0.0, 0.0], ..Mount::default() },
            ..RangeSensorParams::hokuyo()
        };
        let s = RangeSensor::new(p).unwrap();
        let scan = s.scan(&scene(), Vec3::new(5.0, 4.0, 1.5), [0.0, 0.0, 0.0], 0.0, &mut seeded(0), true);
        // +90 deg azimuth is body +z after the roll: the ceiling at 2.5 m,
        // -90 deg the floor at 1.5 m
        assert!((scan.ranges[900] - 2.5).abs() < 1e-9, "{}", scan.ranges[900]);
        assert!((scan.ranges[180] - 1.5).abs() < 1e-9, "{}", scan.ranges[180]);
    }

    #[test]
    fn spinning_mount_turns_the_scan_plane_over_time() {
        let spin = Spin { axis: [2.0, 0.0, 0.0], rate_hz: 1.0 }; // axis need not be unit
        let spinning = RangeSensor::new(RangeSensorParams {
            noise: 0.0,
            mount: Mount { spin, ..Mount::default() },
            ..RangeSensorParams::hokuyo()
        })
        .unwrap();
        let vertical = RangeSensor::new(RangeSensorParams {
            noise: 0.0,
            mount: Mount { rpy_deg: [90.0, 0.0, 0.0], ..Mount::default() },
            ..RangeSensorParams::hokuyo()
        })
        .unwrap();
        let level = RangeSensor::new(RangeSensorParams { noise: 0.0, ..RangeSensorParams::hokuyo() }).unwrap();
        let (scene, pos) = (scene(), Vec3::new(5.0, 4.0, 1.5));
        let at = |s: &RangeSensor, t: f64| s.scan(&scene, pos, [0.0, 0.0, 0.0], t, &mut seeded(0), false).ranges;
        // A quarter turn about x is the vertical mount, a full turn is back level.
        let (quarter, vert) = (at(&spinning, 0.25), at(&vertical, 0.0));
        assert!(quarter.iter().zip(&vert).all(|(a, b)| (a - b).abs() < 1e-9));
        let (full, flat) = (at(&spinning, 1.0), at(&level, 0.0));
        assert!(full.iter().zip(&flat).all(|(a, b)| (a - b).abs() < 1e-9));
        // Over half a turn at 40 Hz the beams cover every direction but the
        // cone behind the laser (azimuths beyond 135 deg): every forward
        // direction is within 5 deg of a beam. The level laser's beams stay
        // in one plane.
        let beams = |s: &RangeSensor| -> Vec<Vec3> {
            (0..20).flat_map(|k| {
                let rot = s.mount_rotation(k as f64 / 40.0);
                s.directions().iter().map(move |&d| rot * d).collect::<Vec<_>>()
            }).collect()
        };
        let (swept, fixed) = (beams(&spinning), beams(&level));
        let mut rng = seeded(3);
        for _ in 0..200 {
            let d = Vec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5).normalize();
            if d.x < -0.6 {
                continue; // in or near the blind cone behind (x < cos 135 deg)
            }
            let nearest = |b: &[Vec3]| b.iter().map(|&u| u.dot(d)).fold(-1.0, f64::max).min(1.0).acos().to_degrees();
            assert!(nearest(&swept) < 5.0, "{d:?} is {} deg from the spinning laser's beams", nearest(&swept));
            if d.z.abs() > 0.2 {
                assert!(nearest(&fixed) > 10.0);
            }
        }
    }

    #[test]
    fn oriented_box_and_mesh_are_hit() {
        let scene = scene();
        // oriented box at (7, 2, 1), yaw 45, half extents 0.5 x 0.3: the
        // world y axis through its centre runs along local (1, 1)/sqrt2 and
        // leaves the box through the short side at 0.3 sqrt2.
        let t = scene.cast_one(Vec3::new(7.0, 4.0, 1.0), -Vec3::Y, 10.0).unwrap();
        let expect = 2.0 - 0.3 * 2f64.sqrt();
        assert!((t - expect).abs() < 1e-9, "{t} vs {expect}");
        // tetrahedron: from above its apex (2.5, 6.5, 2) looking down
        let t = scene.cast_one(Vec3::new(2.5, 6.5, 3.5), -Vec3::Z, 10.0).unwrap();
        assert!((t - 1.5).abs() < 1e-9, "{t}");
    }

    #[test]
    fn too_close_is_invalid_and_open_space_no_return() {
        let mut set = ObstacleSet::new();
        set.add_aabb(Vec3::new(0.05, -1.0, -1.0), Vec3::new(0.2, 1.0, 1.0)).unwrap();
        let scene = RayScene::new(Arc::new(set));
        let s = RangeSensor::new(RangeSensorParams { noise: 0.0, ..RangeSensorParams::hokuyo() }).unwrap();
        let scan = s.scan(&scene, Vec3::ZERO, [0.0; 3], 0.0, &mut seeded(0), false);
        assert!(!scan.valid[540] && !scan.hit[540]);
        // backwards (beam 0 at -135 deg) is open: no return at max range
        assert!(scan.valid[0] && !scan.hit[0] && scan.ranges[0] == 30.0);
        assert!(((scan.points[0] - scan.origin).length() - 30.0).abs() < 1e-9);
    }

    #[test]
    fn noise_and_pose_estimate_are_seeded() {
        let p = RangeSensorParams {
            noise: 0.05,
            pose_noise: PoseNoise { position: 0.2, attitude_deg: 1.0 },
            ..RangeSensorParams::hokuyo()
        };
        let s = RangeSensor::new(p).unwrap();
        let scene = scene();
        let pos = Vec3::new(5.0, 4.0, 2.0);
        let a = s.scan(&scene, pos, [0.0, 0.0, 30.0], 0.0, &mut seeded(5), true);
        let b = s.scan(&scene, pos, [0.0, 0.0, 30.0], 0.0, &mut seeded(5), false);
        assert_eq!(a, b);
        let c = s.scan(&scene, pos, [0.0, 0.0, 30.0], 0.0, &mut seeded(6), true);
        assert_ne!(a.ranges, c.ranges);
        assert!((a.est_position - pos).length() > 0.0);
        // points are origin + R_est * range * dir
        let rot = rpy_matrix(a.est_rpy_deg);
        for i in (0..s.beam_count()).step_by(97) {
            let q = a.origin + rot * (s.directions()[i] * a.ranges[i]);
            assert!((q - a.points[i]).length() < 1e-9);
        }
    }

    #[test]
    fn validation_names_fields() {
        let e = RangeSensor::new(RangeSensorParams { beams: 0, ..RangeSensorParams::hokuyo() }).unwrap_err();
        assert!(e.to_string().starts_with("beams"), "{e}");
        let e = RangeSensor::new(RangeSensorParams { fov_deg: 400.0, ..RangeSensorParams::hokuyo() }).unwrap_err();
        assert!(e.to_string().contains("fov_deg") && e.to_string().contains("400"), "{e}");
        let e = RangeSensor::new(RangeSensorParams { noise: f64::NAN, ..RangeSensorParams::hokuyo() }).unwrap_err();
        assert!(e.to_string().contains("noise"), "{e}");
        let e = RangeSensor::new(RangeSensorParams { max_range: 0.05, ..RangeSensorParams::hokuyo() }).unwrap_err();
        assert!(e.to_string().contains("max_range"), "{e}");
        let spin = Spin { axis: [0.0; 3], rate_hz: 1.0 };
        let e = RangeSensor::new(RangeSensorParams { mount: Mount { spin, ..Mount::default() }, ..RangeSensorParams::hokuyo() })
            .unwrap_err();
        assert!(e.to_string().contains("mount.spin.axis"), "{e}");
    }
}
