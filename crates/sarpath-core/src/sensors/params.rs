//! A range sensor's parameters, declared once ([`crate::params`]): what a
//! scene file's `sensor` entry may say, with its defaults and limits. The
//! scene's Python model is built from [`SensorParams::schemas`].

use serde_json::Value;

use crate::geometry::Vec3;
use crate::params::{above, block, group, real, require, vector, count, ParamError, Parameters};

/// The most beams one scan may cast, and per second of flight: beyond them
/// sensing alone takes longer than the flight it simulates.
pub const MAX_BEAMS: usize = 200_000;
pub const MAX_BEAMS_PER_SECOND: f64 = 5_000_000.0;

crate::parameters! {
    /// A rotating mount: the laser turns `rate_hz` times a second about
    /// `axis` (body frame, right hand) through its origin, starting from the
    /// static mount at time 0. A 2D laser spun about an axis in its scan
    /// plane sweeps 3D space over time (a Hokuyo turned about the forward
    /// axis, as on search-and-rescue multirotors).
    pub struct Spin {
        axis: [f64; 3] = [1.0, 0.0, 0.0] => vector().about("the axis the mount turns about, body frame (right hand)"),
        rate_hz: f64 = 1.0 => real(0.01, 200.0).required().unit("Hz").about("turns per second"),
    }
    joint |p| {
        require(Vec3::from_array(p.axis).length() > 1e-12, "axis", format!("{:?}", p.axis), "must be a non-zero vector")
    }
}

crate::parameters! {
    /// Where the laser sits on the body: the translation and roll, pitch,
    /// yaw of the laser frame in the body frame, rigid unless `spin` turns
    /// it. The default is level and forward, at the body origin.
    pub struct Mount {
        translation: [f64; 3] = [0.0; 3] => vector().unit("m").about("the laser's origin in the body frame"),
        rpy: [f64; 3] = [0.0; 3] => vector().unit("deg").about("roll, pitch, yaw of the laser frame in the body frame"),
        spin: Option<Spin> = None => group::<Spin>().optional().about("a rotating mount; none = rigid"),
    }
}

crate::parameters! {
    /// Errors of the pose estimate the mapper uses (GPS/IMU): standard
    /// deviations of the position (per axis) and of each attitude angle.
    /// Zero is the true pose.
    pub struct PoseNoise {
        position: f64 = 0.0 => real(0.0, 10.0).unit("m").about("standard deviation of each position coordinate"),
        attitude_deg: f64 = 0.0 => real(0.0, 10.0).unit("deg").about("standard deviation of each attitude angle"),
    }
}

crate::parameters! {
    /// What every range sensor has: range limits, scan rate, range noise,
    /// its mount and the pose estimate's noise. Each sensor flattens it
    /// into its own parameters with its own defaults.
    pub struct Ranging {
        min_range: f64 = 0.1 => real(0.0, 1000.0).unit("m").about("shorter returns say nothing"),
        max_range: f64 = 30.0 => real(0.001, 1000.0).unit("m").about("beams without a return end here"),
        rate_hz: f64 = 40.0 => real(0.01, 200.0).unit("Hz").about("scans per second"),
        noise: f64 = 0.01 => real(0.0, 10.0).unit("m").about("standard deviation of the range noise"),
        mount: Mount = Mount::default() => group::<Mount>().about("where the laser sits on the body"),
        pose_noise: PoseNoise = PoseNoise::default() => group::<PoseNoise>().about("errors of the pose estimate"),
    }
    joint |p| {
        require(p.max_range > p.min_range, "max_range", format!("{:?}", p.max_range), &format!(
            "must be greater than min_range ({:?})", p.min_range))
    }
}

crate::parameters! {
    /// Hokuyo UTM-30LX: `beams` over `fov_deg` (both ends included) in the
    /// laser x-y plane, centred on the laser x axis; 0.1-30 m, 40 Hz.
    pub struct Hokuyo {
        #[serde(flatten)]
        ranging: Ranging = Ranging::default() => block::<Ranging>(),
        fov_deg: f64 = 270.0 => above(0.0, 360.0).unit("deg").about("field of view"),
        beams: usize = 1081 => count(1, MAX_BEAMS as u64).about("beams per scan (0.25 deg apart by default)"),
    }
    joint |p| {
        p.ranging.joint()?;
        beam_budget(p.beams, p.ranging.rate_hz)
    }
}

crate::parameters! {
    /// A VLP-16-like 3D lidar: `channels` elevations evenly from
    /// `elevation_min_deg` to `elevation_max_deg` (one channel: their
    /// midpoint) times `azimuth_steps` over `fov_deg` (a full turn does not
    /// repeat its first beam); 0.5-100 m, 10 Hz.
    pub struct Lidar3d {
        #[serde(flatten)]
        ranging: Ranging = Ranging { min_range: 0.5, max_range: 100.0, rate_hz: 10.0, ..Ranging::default() }
            => block::<Ranging>(),
        channels: usize = 16 => count(1, MAX_BEAMS as u64).about("elevation channels"),
        elevation_min_deg: f64 = -15.0 => real(-90.0, 90.0).unit("deg").about("lowest channel"),
        elevation_max_deg: f64 = 15.0 => real(-90.0, 90.0).unit("deg").about("highest channel"),
        azimuth_steps: usize = 1800 => count(1, MAX_BEAMS as u64).about("beams per channel (0.2 deg apart by default)"),
        fov_deg: f64 = 360.0 => above(0.0, 360.0).unit("deg").about("azimuth field of view"),
    }
    joint |p| {
        p.ranging.joint()?;
        require(p.elevation_max_deg >= p.elevation_min_deg, "elevation_max_deg", format!("{:?}", p.elevation_max_deg),
            &format!("must not be below elevation_min_deg ({:?})", p.elevation_min_deg))?;
        beam_budget(p.channels.saturating_mul(p.azimuth_steps), p.ranging.rate_hz)
    }
}

/// Whether a scan of `beams` at `rate_hz` stays within the beam limits.
fn beam_budget(beams: usize, rate_hz: f64) -> Result<(), ParamError> {
    require(beams <= MAX_BEAMS, "beams", beams, &format!("a scan may have at most {MAX_BEAMS} beams"))?;
    let per_second = beams as f64 * rate_hz;
    require(per_second <= MAX_BEAMS_PER_SECOND, "rate_hz", format!("{rate_hz:?}"), &format!(
        "with {beams} beams a scan that is {per_second:.0} beams per second, over the limit of {MAX_BEAMS_PER_SECOND:.0}"))
}

/// The sensors a scene file names by its `type`.
#[derive(Clone, Debug, PartialEq)]
pub enum SensorParams {
    Hokuyo(Hokuyo),
    Lidar3d(Lidar3d),
}

impl From<Hokuyo> for SensorParams {
    fn from(p: Hokuyo) -> Self {
        Self::Hokuyo(p)
    }
}

impl From<Lidar3d> for SensorParams {
    fn from(p: Lidar3d) -> Self {
        Self::Lidar3d(p)
    }
}

impl SensorParams {
    /// The `type` names, as scene files write them.
    pub const TYPES: [&'static str; 2] = ["hokuyo", "lidar3d"];

    /// The sensor `kind` of the parameters in the JSON object `json`, over
    /// its defaults, every one checked.
    pub fn parse(kind: &str, json: &str) -> Result<Self, ParamError> {
        match kind {
            "hokuyo" => Ok(Hokuyo::parse(json)?.into()),
            "lidar3d" => Ok(Lidar3d::parse(json)?.into()),
            _ => Err(ParamError::new("type", kind, format!("unknown sensor; known: {}", Self::TYPES.join(", ")))),
        }
    }

    /// Each sensor's parameters with their defaults, by `type`.
    pub fn schemas() -> Value {
        serde_json::json!({ "hokuyo": Hokuyo::schema(), "lidar3d": Lidar3d::schema() })
    }

    pub fn validated(self) -> Result<Self, ParamError> {
        Ok(match self {
            Self::Hokuyo(p) => Self::Hokuyo(p.validated()?),
            Self::Lidar3d(p) => Self::Lidar3d(p.validated()?),
        })
    }

    pub fn ranging(&self) -> &Ranging {
        match self {
            Self::Hokuyo(p) => &p.ranging,
            Self::Lidar3d(p) => &p.ranging,
        }
    }

    /// (channels, azimuth beams): the scan's beams, channel-major.
    pub fn shape(&self) -> (usize, usize) {
        match self {
            Self::Hokuyo(p) => (1, p.beams),
            Self::Lidar3d(p) => (p.channels, p.azimuth_steps),
        }
    }

    fn fov_deg(&self) -> f64 {
        match self {
            Self::Hokuyo(p) => p.fov_deg,
            Self::Lidar3d(p) => p.fov_deg,
        }
    }

    /// Beam azimuths (degrees), in scan order: a field of view below 360
    /// includes both ends; a full turn does not repeat its first beam.
    pub fn azimuths_deg(&self) -> Vec<f64> {
        let (n, fov) = (self.shape().1, self.fov_deg());
        if n == 1 {
            return vec![0.0];
        }
        let step = if fov >= 360.0 { fov / n as f64 } else { fov / (n - 1) as f64 };
        (0..n).map(|i| -0.5 * fov + i as f64 * step).collect()
    }

    /// Channel elevations (degrees), lowest first; a Hokuyo's one line is
    /// level.
    pub fn elevations_deg(&self) -> Vec<f64> {
        let Self::Lidar3d(p) = self else { return vec![0.0] };
        let (lo, hi, n) = (p.elevation_min_deg, p.elevation_max_deg, p.channels);
        if n == 1 {
            return vec![0.5 * (lo + hi)];
        }
        (0..n).map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_block_given_merges_over_the_defaults_and_names_what_it_refuses() {
        let p = SensorParams::parse("hokuyo", r#"{"mount": {"rpy": [90, 0, 0]}, "noise": 0}"#).unwrap();
        let SensorParams::Hokuyo(h) = &p else { panic!() };
        assert_eq!((h.ranging.mount.rpy, h.ranging.noise, h.beams), ([90.0, 0.0, 0.0], 0.0, 1081));
        let e = SensorParams::parse("hokuyo", r#"{"mount": {"spin": {"axis": [0, 1, 0]}}}"#).unwrap_err();
        assert_eq!((e.field.as_str(), e.reason.as_str()), ("mount.spin.rate_hz", "is required"));
        let e = SensorParams::parse("hokuyo", r#"{"mount": {"spin": {"rate_hz": 1, "axis": [0, 0, 0]}}}"#).unwrap_err();
        assert_eq!(e.field, "mount.spin.axis");
        let e = SensorParams::parse("lidar3d", r#"{"pose_noise": {"attitude": 1}}"#).unwrap_err();
        assert!(e.field == "pose_noise.attitude" && e.reason.contains("unknown"), "{e}");
        let e = SensorParams::parse("lidar3d", r#"{"elevation_min_deg": 20}"#).unwrap_err();
        assert_eq!(e.field, "elevation_max_deg");
        let e = SensorParams::parse("hokuyo", r#"{"beams": 200000}"#).unwrap_err();
        assert_eq!(e.field, "rate_hz");
        let e = SensorParams::parse("sonar", "{}").unwrap_err();
        assert_eq!(e.field, "type");
    }

    #[test]
    fn the_schema_nests_the_blocks_with_their_defaults() {
        let s = SensorParams::schemas();
        let lidar: Vec<&str> = s["lidar3d"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
        assert_eq!(lidar[..6], ["min_range", "max_range", "rate_hz", "noise", "mount", "pose_noise"]);
        assert_eq!(s["lidar3d"][1]["default"], 100.0);
        let spin = &s["hokuyo"][4]["params"][2];
        assert_eq!((spin["name"].as_str(), spin["optional"].as_bool()), (Some("spin"), Some(true)));
        assert_eq!(spin["params"][1]["required"], true);
    }
}
