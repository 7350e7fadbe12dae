//! One sweep of a range sensor: cast from the TRUE pose, expressed in the
//! world frame as a mapper would compute it from the ESTIMATED pose.

use parry3d_f64::math::Mat3;
use rand_distr::{Distribution, Normal};

use super::params::{Hokuyo, Lidar3d, SensorParams};
use super::rays::RayScene;
use crate::geometry::Vec3;
use crate::params::ParamError;
use crate::sampling::PlannerRng;

/// `R = Rz(yaw) Ry(pitch) Rx(roll)` from roll, pitch, yaw in degrees.
pub fn rpy_matrix(rpy_deg: [f64; 3]) -> Mat3 {
    let [r, p, y] = rpy_deg.map(f64::to_radians);
    Mat3::from_rotation_z(y) * Mat3::from_rotation_y(p) * Mat3::from_rotation_x(r)
}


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

impl Scan {
    /// How far past its end a no-return beam is drawn for the map: far
    /// enough that the map's `max_range` cuts it, so it clears free space
    /// without marking its end occupied, as OctoMap's `maxrange` does.
    pub const PAST_RANGE: f64 = 1.05;

    /// The points a mapper inserts: the returns as measured, the no-return
    /// beams pushed `PAST_RANGE` past their end, the invalid beams left out.
    pub fn map_points(&self) -> Vec<Vec3> {
        let beams = self.points.iter().zip(&self.hit).zip(&self.valid);
        beams
            .filter(|(_, &valid)| valid)
            .map(|((&p, &hit), _)| if hit { p } else { self.origin + (p - self.origin) * Self::PAST_RANGE })
            .collect()
    }
}

/// A sensor ready to scan: parameters plus its beam directions in the laser
/// frame, channel-major (beam `c * beams + a` is channel `c`, azimuth `a`).
#[derive(Debug, Clone)]
pub struct RangeSensor {
    pub params: SensorParams,
    dirs: Vec<Vec3>,
    mount_rot: Mat3,
    mount_t: Vec3,
    /// Unit spin axis in the body frame (unused when the mount is rigid).
    spin_axis: Vec3,
}

impl RangeSensor {
    pub fn new(params: impl Into<SensorParams>) -> Result<Self, ParamError> {
        let params = params.into().validated()?;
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
        let mount = &params.ranging().mount;
        let (mount_rot, mount_t) = (rpy_matrix(mount.rpy), Vec3::from_array(mount.translation));
        let spin_axis = mount.spin.as_ref().map_or(Vec3::X, |s| Vec3::from_array(s.axis).normalize());
        Ok(Self { params, dirs, mount_rot, mount_t, spin_axis })
    }

    pub fn hokuyo() -> Self {
        Self::new(Hokuyo::default()).expect("valid preset")
    }

    pub fn lidar3d() -> Self {
        Self::new(Lidar3d::default()).expect("valid preset")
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
        let turns = self.params.ranging().mount.spin.as_ref().map_or(0.0, |s| s.rate_hz) * time_s;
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
        let p = self.params.ranging();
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
    use std::sync::Arc;

    use super::*;
    use crate::world::obstacles::ObstacleSet;
    use crate::sampling::seeded;
    use crate::sensors::params::{Mount, PoseNoise, Spin};
    use crate::sensors::rays::tests::room as scene;
    use rand::RngExt;

    /// The Hokuyo preset with `edit` applied.
    fn hokuyo(edit: impl FnOnce(&mut Hokuyo)) -> Hokuyo {
        let mut p = Hokuyo::default();
        edit(&mut p);
        p
    }

    #[test]
    fn hokuyo_pattern_and_wall_ranges() {
        let s = RangeSensor::new(hokuyo(|p| p.ranging.noise = 0.0)).unwrap();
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
        let p = hokuyo(|p| {
            p.ranging.noise = 0.0;
            p.ranging.mount = Mount { rpy: [90.0, 0.0, 0.0], ..Mount::default() };
        });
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
        let spinning = RangeSensor::new(hokuyo(|p| {
            p.ranging.noise = 0.0;
            p.ranging.mount.spin = Some(spin);
        }))
        .unwrap();
        let vertical = RangeSensor::new(hokuyo(|p| {
            p.ranging.noise = 0.0;
            p.ranging.mount.rpy = [90.0, 0.0, 0.0];
        }))
        .unwrap();
        let level = RangeSensor::new(hokuyo(|p| p.ranging.noise = 0.0)).unwrap();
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
    fn too_close_is_invalid_and_open_space_no_return() {
        let mut set = ObstacleSet::new();
        set.add_aabb(Vec3::new(0.05, -1.0, -1.0), Vec3::new(0.2, 1.0, 1.0)).unwrap();
        let scene = RayScene::new(Arc::new(set));
        let s = RangeSensor::new(hokuyo(|p| p.ranging.noise = 0.0)).unwrap();
        let scan = s.scan(&scene, Vec3::ZERO, [0.0; 3], 0.0, &mut seeded(0), false);
        assert!(!scan.valid[540] && !scan.hit[540]);
        // backwards (beam 0 at -135 deg) is open: no return at max range
        assert!(scan.valid[0] && !scan.hit[0] && scan.ranges[0] == 30.0);
        assert!(((scan.points[0] - scan.origin).length() - 30.0).abs() < 1e-9);
    }

    #[test]
    fn noise_and_pose_estimate_are_seeded() {
        let p = hokuyo(|p| {
            p.ranging.noise = 0.05;
            p.ranging.pose_noise = PoseNoise { position: 0.2, attitude_deg: 1.0 };
        });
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
        let e = RangeSensor::new(hokuyo(|p| p.beams = 0)).unwrap_err();
        assert!(e.to_string().starts_with("beams"), "{e}");
        let e = RangeSensor::new(hokuyo(|p| p.fov_deg = 400.0)).unwrap_err();
        assert!(e.to_string().contains("fov_deg") && e.to_string().contains("400"), "{e}");
        let e = RangeSensor::new(hokuyo(|p| p.ranging.noise = f64::NAN)).unwrap_err();
        assert!(e.to_string().contains("noise"), "{e}");
        let e = RangeSensor::new(hokuyo(|p| p.ranging.max_range = 0.05)).unwrap_err();
        assert!(e.to_string().contains("max_range"), "{e}");
        let spin = Spin { axis: [0.0; 3], rate_hz: 1.0 };
        let e = RangeSensor::new(hokuyo(|p| p.ranging.mount.spin = Some(spin))).unwrap_err();
        assert!(e.to_string().contains("mount.spin.axis"), "{e}");
    }
}
