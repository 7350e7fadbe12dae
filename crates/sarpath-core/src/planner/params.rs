//! A planner's parameters, declared once: the [`parameters!`] macro writes
//! the struct, its defaults and its schema (range, unit, one line of
//! description) from one line per parameter. The schema checks every value
//! the registry builds a planner from, and crosses to Python, where the
//! parameter classes, `--set` and `sarpath planners` are built from it.

use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{Map, Value};

use super::ParamError;

/// What values one parameter takes.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Range {
    /// A whole number in `min..=max`.
    Count { min: u64, max: u64 },
    /// A finite number in `[min, max]`, or `(min, max]` when `above_min`.
    Real { min: f64, max: f64, above_min: bool },
    Flag,
    /// One of a few words.
    Choice { options: &'static [&'static str] },
    /// Cells along X and Y (`[n, m]`), at least one each, `max_cells` at most.
    Cells { max_cells: u64 },
}

/// One declared parameter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Param {
    pub name: &'static str,
    #[serde(flatten)]
    pub range: Range,
    /// `null` (Python's None) is allowed and means no limit.
    pub unlimited: bool,
    pub unit: &'static str,
    pub about: &'static str,
}

/// A parameter of whole numbers in `min..=max`.
pub const fn count(min: u64, max: u64) -> Param {
    declared(Range::Count { min, max })
}

/// A finite number in `[min, max]`.
pub const fn real(min: f64, max: f64) -> Param {
    declared(Range::Real { min, max, above_min: false })
}

/// A finite number in `(min, max]`.
pub const fn above(min: f64, max: f64) -> Param {
    declared(Range::Real { min, max, above_min: true })
}

pub const fn flag() -> Param {
    declared(Range::Flag)
}

pub const fn choice(options: &'static [&'static str]) -> Param {
    declared(Range::Choice { options })
}

pub const fn cells(max_cells: u64) -> Param {
    declared(Range::Cells { max_cells })
}

const fn declared(range: Range) -> Param {
    Param { name: "", range, unlimited: false, unit: "", about: "" }
}

impl Param {
    /// `null` is allowed too, meaning no limit (infinity in the struct).
    pub const fn unlimited(mut self) -> Self {
        self.unlimited = true;
        self
    }

    pub const fn unit(mut self, unit: &'static str) -> Self {
        self.unit = unit;
        self
    }

    pub const fn about(mut self, about: &'static str) -> Self {
        self.about = about;
        self
    }

    /// Whether `value` (as serde writes the struct) is within the range;
    /// the error says why not.
    fn check(&self, value: &Value) -> Result<(), ParamError> {
        let refuse = |reason: String| Err(ParamError { field: self.name.into(), value: value.to_string(), reason });
        match (&self.range, value) {
            (Range::Real { .. }, Value::Null) if self.unlimited => Ok(()),
            (Range::Count { min, max }, v) => match v.as_u64() {
                Some(n) if (*min..=*max).contains(&n) => Ok(()),
                _ => refuse(format!("must be a whole number in {min}..={max}")),
            },
            (&Range::Real { min, max, above_min }, v) => match v.as_f64() {
                Some(x) if (if above_min { x > min } else { x >= min }) && x <= max => Ok(()),
                _ if self.unlimited => refuse(format!("must be in {}{min}, {max}] or null (no limit)", open(above_min))),
                _ => refuse(format!("must be a finite number in {}{min}, {max}]", open(above_min))),
            },
            (Range::Flag, Value::Bool(_)) => Ok(()),
            (Range::Flag, _) => refuse("must be true or false".into()),
            (Range::Choice { options }, Value::String(s)) if options.contains(&s.as_str()) => Ok(()),
            (Range::Choice { options }, _) => refuse(format!("must be one of {}", options.join(", "))),
            (Range::Cells { max_cells }, v) => {
                let n: Vec<u64> = v.as_array().map(|a| a.iter().filter_map(Value::as_u64).collect()).unwrap_or_default();
                match n[..] {
                    [x, y] if x >= 1 && y >= 1 && x.saturating_mul(y) <= *max_cells => Ok(()),
                    _ => refuse(format!("needs [n, m] cells, at least one along X and Y and {max_cells} at most")),
                }
            }
        }
    }
}

fn open(above_min: bool) -> &'static str {
    if above_min {
        "("
    } else {
        "["
    }
}

/// A planner's parameter struct, as [`parameters!`] writes it.
pub trait Parameters: Default + Serialize + DeserializeOwned {
    /// Every parameter, in the order a user reads them.
    fn declared() -> Vec<Param>;

    /// Checks that join several parameters, beyond each one's range.
    fn joint(&self) -> Result<(), ParamError> {
        Ok(())
    }

    /// Whether the parameters can work in a flight volume of `extent` (m)
    /// for a vehicle of `radius` (m).
    fn fit(&self, _extent: [f64; 3], _radius: f64) -> Result<(), ParamError> {
        Ok(())
    }

    /// These parameters when every one is in its range and they fit
    /// together.
    fn validated(self) -> Result<Self, ParamError> {
        let written = serde_json::to_value(&self).expect("parameters serialise");
        within(&Self::declared(), &written)?;
        self.joint()?;
        Ok(self)
    }

    /// The parameters of the JSON object `json`: the ones it names over the
    /// defaults, every one checked; a name not declared is refused.
    fn parse(json: &str) -> Result<Self, ParamError> {
        let bad = |field: &str, value: &str, reason: String| ParamError { field: field.into(), value: value.into(), reason };
        let given: Map<String, Value> = match serde_json::from_str(json) {
            Ok(Value::Object(m)) => m,
            Ok(_) => return Err(bad("parameters", json, "must be a JSON object".into())),
            Err(e) => return Err(bad("parameters", json, e.to_string())),
        };
        let declared = Self::declared();
        if let Some(k) = given.keys().find(|k| !declared.iter().any(|p| p.name == k.as_str())) {
            let known: Vec<&str> = declared.iter().map(|p| p.name).collect();
            return Err(bad(k, &given[k].to_string(), format!("unknown parameter; known: {}", known.join(", "))));
        }
        let Value::Object(mut all) = serde_json::to_value(Self::default()).expect("parameters serialise") else {
            unreachable!("a parameter struct serialises to an object")
        };
        all.extend(given);
        let all = Value::Object(all);
        within(&declared, &all)?;
        let parsed: Self = serde_json::from_value(all).map_err(|e| bad("parameters", json, e.to_string()))?;
        parsed.joint()?;
        Ok(parsed)
    }

    /// The schema with each parameter's default, as JSON for Python.
    fn schema() -> Value {
        let defaults = serde_json::to_value(Self::default()).expect("parameters serialise");
        Value::Array(
            Self::declared()
                .iter()
                .map(|p| {
                    let mut v = serde_json::to_value(p).expect("a parameter serialises");
                    v["default"] = defaults[p.name].clone();
                    v
                })
                .collect(),
        )
    }
}

fn within(declared: &[Param], written: &Value) -> Result<(), ParamError> {
    declared.iter().try_for_each(|p| p.check(&written[p.name]))
}

/// The parameters of a block a struct flattens into its own (`reach`,
/// `shortening`): the block's parameters are the struct's.
pub fn block<B: Parameters>() -> Vec<Param> {
    B::declared()
}

impl From<Param> for Vec<Param> {
    fn from(p: Param) -> Self {
        vec![p]
    }
}

/// The most edges a roadmap may try per iteration (samples x neighbours):
/// beyond it one iteration takes minutes.
pub const MAX_ROADMAP_EDGES: usize = 2_000_000;

/// Whether `samples` nodes of `k` neighbours each stay within
/// [`MAX_ROADMAP_EDGES`]; `what` names the samples in the error.
pub fn roadmap_fits(samples: usize, k: usize, what: &str, value: impl ToString) -> Result<(), ParamError> {
    let edges = samples.saturating_mul(k);
    if edges <= MAX_ROADMAP_EDGES {
        return Ok(());
    }
    Err(ParamError {
        field: what.into(),
        value: value.to_string(),
        reason: format!("with k_neighbours {k} that is {edges} edges to try per iteration, over the limit of {MAX_ROADMAP_EDGES}"),
    })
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
        /// After shortcutting (`gridsearch::tighten`).
        tighten: bool = true => flag().about("then pull it taut: bends slide to the corners they turn around"),
    }
}

/// Declares a parameter struct: per field its type, default and
/// declaration ([`count`], [`real`], ... or [`block`] for a flattened
/// block), so a parameter is written once; then, optionally, the checks
/// that join parameters (`joint`) and the fit to a flight volume (`fit`):
///
/// ```ignore
/// parameters! {
///     pub struct PrmParams {
///         n_samples: usize = 50 => count(1, 100_000).about("uniform samples per iteration"),
///         #[serde(flatten)]
///         roadmap: Roadmap = Roadmap::default() => block::<Roadmap>(),
///     }
///     joint |p| { roadmap_fits(p.n_samples, p.roadmap.k_neighbours, "n_samples") }
/// }
/// ```
#[macro_export]
macro_rules! parameters {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $( $(#[$fmeta:meta])* $field:ident : $ty:ty = $default:expr => $decl:expr ),* $(,)?
        }
        $( joint |$jp:ident| $joint:block )?
        $( fit |$fp:ident, $extent:ident, $radius:ident| $fit:block )?
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $default, )* }
            }
        }

        impl $crate::planner::params::Parameters for $name {
            fn declared() -> Vec<$crate::planner::params::Param> {
                let mut all = Vec::new();
                $(
                    let declared: Vec<$crate::planner::params::Param> = ($decl).into();
                    let single = declared.len() == 1 && declared[0].name.is_empty();
                    all.extend(declared.into_iter().map(|mut p| {
                        if single {
                            p.name = stringify!($field);
                        }
                        p
                    }));
                )*
                all
            }

            $(
                fn joint(&self) -> Result<(), $crate::planner::ParamError> {
                    let $jp = self;
                    $joint
                }
            )?

            $(
                fn fit(&self, $extent: [f64; 3], $radius: f64) -> Result<(), $crate::planner::ParamError> {
                    let $fp = self;
                    $fit
                }
            )?
        }
    };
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
