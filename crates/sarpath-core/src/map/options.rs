//! How a map is built in flight, declared once ([`crate::params`]): OctoMap's
//! sensor model, how the planners see unknown space, which backend keeps
//! the map, the longest beam inserted. A scene file's `mapping` entry is
//! built from [`Mapping`]'s schema.

use serde::{Deserialize, Serialize};

use super::occupancy::LogOdds;
use crate::params::{above, between, choice, require};

/// How the planners see space no scan has reached. It crosses to Python
/// and scene files as its name (`free`, `occupied`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Unknown {
    /// The thesis' optimism.
    #[default]
    Free,
    /// Conservative: the vehicle's whole body stays in space seen free, as
    /// an unknown cell within reach blocks a voxel as an occupied one does.
    Occupied,
}

impl Unknown {
    pub const NAMES: &'static [&'static str] = &["free", "occupied"];
}

/// What keeps the map built in flight: sarpath's own sparse map with
/// OctoMap's update rule, or beside it the real OctoMap tree (the reference
/// the native map is tested against; the Python side keeps it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    #[default]
    Native,
    Octomap,
}

crate::parameters! {
    /// OctoMap's sensor model for maps built in flight, with OctoMap's own
    /// defaults (its clamping is 0.1192 / 0.971).
    pub struct Mapping {
        prob_hit: f64 = 0.7 => between(0.0, 1.0).about("probability that a return's cell is occupied (OctoMap's hit)"),
        prob_miss: f64 = 0.4 => between(0.0, 1.0).about("probability that a cell a beam crosses is occupied (miss)"),
        clamp_min: f64 = 0.1192 => between(0.0, 1.0).about("lowest occupancy probability a cell keeps"),
        clamp_max: f64 = 0.971 => between(0.0, 1.0).about("highest occupancy probability a cell keeps"),
        occupancy_threshold: f64 = 0.5 => between(0.0, 1.0).about("a cell at or above it is occupied"),
        unknown: Unknown = Unknown::Free
            => choice(Unknown::NAMES).about("how the planners see unobserved space: free (the thesis) or occupied"),
        backend: Backend = Backend::Native
            => choice(&["native", "octomap"]).about("what keeps the map: native, or the real OctoMap tree beside it"),
        max_range: Option<f64> = None
            => above(0.0, f64::INFINITY).unlimited().unit("m").about("longest beam inserted (OctoMap's maxrange); none = the sensor's range"),
    }
    joint |p| {
        require(p.prob_miss < 0.5 && 0.5 < p.prob_hit, "prob_hit", format!("{:?}", p.prob_hit),
            &format!("mapping needs prob_miss < 0.5 < prob_hit (prob_miss is {:?})", p.prob_miss))?;
        require(p.clamp_min < p.occupancy_threshold && p.occupancy_threshold < p.clamp_max, "occupancy_threshold",
            format!("{:?}", p.occupancy_threshold),
            &format!("mapping needs clamp_min < occupancy_threshold < clamp_max ({:?} and {:?})", p.clamp_min, p.clamp_max))
    }
}

impl Mapping {
    /// The log-odds the map updates with, as OctoMap converts them.
    pub fn log_odds(&self) -> LogOdds {
        LogOdds::from_probabilities(self.prob_hit, self.prob_miss, self.clamp_min, self.clamp_max, self.occupancy_threshold)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Parameters;

    #[test]
    fn defaults_are_octomap_s_and_the_policy_crosses_as_its_name() {
        assert_eq!(Mapping::default().log_odds(), LogOdds::octomap_default());
        let m = Mapping::parse(r#"{"unknown": "occupied", "max_range": 8}"#).unwrap();
        assert_eq!((m.unknown, m.max_range), (Unknown::Occupied, Some(8.0)));
        assert_eq!(Mapping::schema()[5]["default"], "free");
        assert_eq!(Mapping::parse(r#"{"unknown": "maybe"}"#).unwrap_err().field, "unknown");
        assert_eq!(Mapping::parse(r#"{"prob_hit": 0.45}"#).unwrap_err().field, "prob_hit");
        assert_eq!(Mapping::parse(r#"{"occupancy_threshold": 0.99}"#).unwrap_err().field, "occupancy_threshold");
    }
}
