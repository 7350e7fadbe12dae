//! The planners' shared declarations: the blocks a roadmap planner
//! flattens into its parameters (`Reach`, `Shortening`), the neighbours per
//! node, and the roadmap's edge budget. The declaring itself is
//! [`crate::params`].

pub use crate::params::*;

/// The most edges a roadmap may try per iteration (samples x neighbours):
/// beyond it one iteration takes minutes.
pub const MAX_ROADMAP_EDGES: usize = 2_000_000;

/// Whether `samples` nodes of `k` neighbours each stay within
/// [`MAX_ROADMAP_EDGES`]; `what` names the samples in the error.
pub fn roadmap_fits(samples: usize, k: usize, what: &str, value: impl ToString) -> Result<(), ParamError> {
    let edges = samples.saturating_mul(k);
    let why = format!("with k_neighbours {k} that is {edges} edges to try per iteration, over the limit of {MAX_ROADMAP_EDGES}");
    require(edges <= MAX_ROADMAP_EDGES, what, value, &why)
}

/// A roadmap's neighbours per node (each planner its own default).
pub const NEIGHBOURS: Param = count(1, 1000).about("nearest neighbours tried per node");

crate::parameters! {
    /// How far a roadmap reaches: its longest edge, and the growth of the
    /// start-goal box it samples.
    pub struct Reach {
        /// Longest edge considered; infinity for none.
        #[serde(deserialize_with = "super::null_is_infinite")]
        radius: f64 = f64::INFINITY
            => above(0.0, f64::INFINITY).unlimited().unit("m").about("longest edge in m; none = no limit"),
        /// Growth of the start-goal box; infinity covers the volume.
        #[serde(deserialize_with = "super::null_is_infinite")]
        area_margin: f64 = f64::INFINITY
            => real(0.0, f64::INFINITY).unlimited().unit("m").about("growth of the start-goal box in m; none = whole volume"),
    }
}

crate::parameters! {
    /// What is done to a path found on the planner's map before it is
    /// returned.
    pub struct Shortening {
        shortcut: bool = true => flag().about("shortcut the path found on the planner's map"),
        /// After shortcutting (`path::tighten`).
        tighten: bool = true => flag().about("then pull it taut: bends slide to the corners they turn around"),
    }
}

#[cfg(test)]
mod tests {
    use crate::planner::REGISTRY;

    #[test]
    fn every_planner_default_is_within_its_declared_ranges() {
        for entry in REGISTRY {
            let schema = (entry.schema)();
            let names: Vec<&str> = schema.as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
            assert!(names.iter().all(|n| !n.is_empty()), "{}: a parameter without a name", entry.name);
            (entry.build)("{}", 0).unwrap_or_else(|e| panic!("{}'s defaults are refused: {e}", entry.name));
        }
    }

    #[test]
    fn a_value_out_of_its_range_or_undeclared_is_refused_by_name() {
        let e = crate::planner::build("prm", r#"{"k_neighbours": 0}"#, 0).err().unwrap();
        assert_eq!(e.field, "k_neighbours");
        let e = crate::planner::build("prm", r#"{"radius": -1}"#, 0).err().unwrap();
        assert_eq!(e.field, "radius");
        let e = crate::planner::build("prm", r#"{"neighbours": 3}"#, 0).err().unwrap();
        assert!(e.field == "neighbours" && e.reason.contains("unknown"), "{e}");
        assert!(crate::planner::build("prm", r#"{"radius": null}"#, 0).is_ok());
        let e = crate::planner::build("gprm", r#"{"grid_cells": [0, 4]}"#, 0).err().unwrap();
        assert_eq!(e.field, "grid_cells");
    }
}
