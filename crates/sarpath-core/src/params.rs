//! Parameters declared once: the [`parameters!`] macro writes a parameter
//! struct, its defaults and its schema (range, unit, one line of
//! description) from one line per parameter. The schema checks every value
//! a planner, a sensor or a map is built from, and crosses to Python, where
//! the parameter classes, `--set` and `sarpath planners` are built from it.

use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{Map, Value};

/// A parameter refused: which one, its value, and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {reason}, got {value}")]
pub struct ParamError {
    pub field: String,
    pub value: String,
    pub reason: String,
}

impl ParamError {
    pub fn new(field: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> Self {
        Self { field: field.into(), value: value.to_string(), reason: reason.into() }
    }

    /// The same error for the parameter `name` of which this one's field
    /// is a part (`mount` and `spin.rate_hz` make `mount.spin.rate_hz`).
    fn under(mut self, name: &str) -> Self {
        self.field = format!("{name}.{}", self.field);
        self
    }
}

pub(crate) fn require(ok: bool, field: &str, value: impl ToString, reason: &str) -> Result<(), ParamError> {
    if ok {
        Ok(())
    } else {
        Err(ParamError::new(field, value, reason))
    }
}

/// What values one parameter takes.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Range {
    /// A whole number in `min..=max`.
    Count { min: u64, max: u64 },
    /// A finite number from `min` to `max`, each end excluded when
    /// `above_min` / `below_max`.
    Real { min: f64, max: f64, above_min: bool, below_max: bool },
    Flag,
    /// One of a few words.
    Choice { options: &'static [&'static str] },
    /// Cells along X and Y (`[n, m]`), at least one each, `max_cells` at most.
    Cells { max_cells: u64 },
    /// Three finite numbers: a point, a direction, or roll, pitch and yaw.
    Vector,
    /// A block of its own parameters, nested under this one's name
    /// (`mount: {rpy: [90, 0, 0]}`); `null` when `optional` and not given.
    Group {
        optional: bool,
        #[serde(skip)]
        of: GroupOf,
    },
}

/// What a nested block's declaration gives its parent: its parameters, its
/// defaults, its own checks and its schema.
#[derive(Clone, Copy, Debug)]
pub struct GroupOf {
    declared: fn() -> Vec<Param>,
    default: fn() -> Value,
    check: fn(&Value) -> Result<(), ParamError>,
    schema: fn() -> Value,
}

/// One declared parameter.
#[derive(Clone, Debug, Serialize)]
pub struct Param {
    pub name: &'static str,
    #[serde(flatten)]
    pub range: Range,
    /// `null` (Python's None) is allowed: no limit, or whatever `about` says.
    pub unlimited: bool,
    /// A block given where there was none must name this parameter.
    pub required: bool,
    pub unit: &'static str,
    pub about: &'static str,
}

/// A parameter of whole numbers in `min..=max`.
pub const fn count(min: u64, max: u64) -> Param {
    declared(Range::Count { min, max })
}

/// A finite number in `[min, max]`.
pub const fn real(min: f64, max: f64) -> Param {
    declared(Range::Real { min, max, above_min: false, below_max: false })
}

/// A finite number in `(min, max]`.
pub const fn above(min: f64, max: f64) -> Param {
    declared(Range::Real { min, max, above_min: true, below_max: false })
}

/// A finite number in `(min, max)`.
pub const fn between(min: f64, max: f64) -> Param {
    declared(Range::Real { min, max, above_min: true, below_max: true })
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

pub const fn vector() -> Param {
    declared(Range::Vector)
}

/// A block of parameters nested under one name, e.g. a sensor's `mount`.
pub fn group<B: Parameters>() -> Param {
    declared(Range::Group {
        optional: false,
        of: GroupOf {
            declared: B::declared,
            default: || serde_json::to_value(B::default()).expect("parameters serialise"),
            check: check_block::<B>,
            schema: B::schema,
        },
    })
}

/// The parameters of a block a struct flattens into its own (`reach`,
/// `shortening`, a sensor's `ranging`): the block's parameters are the
/// struct's.
pub fn block<B: Parameters>() -> Vec<Param> {
    B::declared()
}

fn check_block<B: Parameters>(value: &Value) -> Result<(), ParamError> {
    within(&B::declared(), value)?;
    let block: B = serde_json::from_value(value.clone()).map_err(|e| ParamError::new("", value, e.to_string()))?;
    block.joint()
}

const fn declared(range: Range) -> Param {
    Param { name: "", range, unlimited: false, required: false, unit: "", about: "" }
}

impl Param {
    /// `null` is allowed too: no limit (infinity in the struct), or none.
    pub const fn unlimited(mut self) -> Self {
        self.unlimited = true;
        self
    }

    /// A nested block that may be left out (`null`).
    pub const fn optional(mut self) -> Self {
        if let Range::Group { ref mut optional, .. } = self.range {
            *optional = true;
        }
        self
    }

    /// Has no default a user may rely on: a block given must name it.
    pub const fn required(mut self) -> Self {
        self.required = true;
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
        let refuse = |reason: String| Err(ParamError::new(self.name, value, reason));
        match (&self.range, value) {
            (Range::Real { .. }, Value::Null) if self.unlimited => Ok(()),
            (Range::Count { min, max }, v) => match v.as_u64() {
                Some(n) if (*min..=*max).contains(&n) => Ok(()),
                _ => refuse(format!("must be a whole number in {min}..={max}")),
            },
            (&Range::Real { min, max, above_min, below_max }, v) => {
                let lower = |x: f64| if above_min { x > min } else { x >= min };
                let upper = |x: f64| if below_max { x < max } else { x <= max };
                let (open, close) = (if above_min { "(" } else { "[" }, if below_max { ")" } else { "]" });
                match v.as_f64() {
                    Some(x) if lower(x) && upper(x) => Ok(()),
                    _ if self.unlimited => refuse(format!("must be in {open}{min}, {max}{close} or null")),
                    _ => refuse(format!("must be a finite number in {open}{min}, {max}{close}")),
                }
            }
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
            // serde writes a non-finite number as null, so finite is all there is to check
            (Range::Vector, Value::Array(a)) if a.len() == 3 && a.iter().all(Value::is_number) => Ok(()),
            (Range::Vector, _) => refuse("must be 3 finite numbers".into()),
            (Range::Group { optional: true, .. }, Value::Null) => Ok(()),
            (Range::Group { of, .. }, Value::Object(_)) => (of.check)(value).map_err(|e| e.under(self.name)),
            (Range::Group { .. }, _) => refuse("must be a mapping".into()),
        }
    }
}

/// A parameter struct, as [`parameters!`] writes it.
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
    /// defaults (a nested block's too), every one checked; a name not
    /// declared is refused.
    fn parse(json: &str) -> Result<Self, ParamError> {
        let given: Map<String, Value> = match serde_json::from_str(json) {
            Ok(Value::Object(m)) => m,
            Ok(_) => return Err(ParamError::new("parameters", json, "must be a JSON object")),
            Err(e) => return Err(ParamError::new("parameters", json, e.to_string())),
        };
        let defaults = serde_json::to_value(Self::default()).expect("parameters serialise");
        let declared = Self::declared();
        let all = Value::Object(over(&declared, defaults, &given, false)?);
        within(&declared, &all)?;
        let parsed: Self = serde_json::from_value(all).map_err(|e| ParamError::new("parameters", json, e.to_string()))?;
        parsed.joint()?;
        Ok(parsed)
    }

    /// The schema with each parameter's default (a nested block's own
    /// parameters under `params`), as JSON for Python.
    fn schema() -> Value {
        let defaults = serde_json::to_value(Self::default()).expect("parameters serialise");
        Value::Array(
            Self::declared()
                .iter()
                .map(|p| {
                    let mut v = serde_json::to_value(p).expect("a parameter serialises");
                    v["default"] = defaults[p.name].clone();
                    if let Range::Group { of, .. } = &p.range {
                        v["params"] = (of.schema)();
                    }
                    v
                })
                .collect(),
        )
    }
}

/// `given` written over `defaults`, nested blocks merged key by key; a
/// block given where the defaults have none (`fresh`) starts from its own
/// defaults and must name its required parameters.
fn over(declared: &[Param], defaults: Value, given: &Map<String, Value>, fresh: bool) -> Result<Map<String, Value>, ParamError> {
    if let Some(k) = given.keys().find(|k| !declared.iter().any(|p| p.name == k.as_str())) {
        let known: Vec<&str> = declared.iter().map(|p| p.name).collect();
        return Err(ParamError::new(k.as_str(), &given[k], format!("unknown parameter; known: {}", known.join(", "))));
    }
    let Value::Object(mut all) = defaults else { unreachable!("a parameter struct serialises to an object") };
    for p in declared {
        match (given.get(p.name), &p.range) {
            (None, _) if fresh && p.required => {
                return Err(ParamError::new(p.name, "nothing", "is required"));
            }
            (None, _) => {}
            (Some(Value::Object(inner)), Range::Group { of, .. }) => {
                let (base, fresh) = match all.remove(p.name) {
                    Some(v @ Value::Object(_)) => (v, false),
                    _ => ((of.default)(), true),
                };
                let merged = over(&(of.declared)(), base, inner, fresh).map_err(|e| e.under(p.name))?;
                all.insert(p.name.into(), Value::Object(merged));
            }
            (Some(v), _) => {
                all.insert(p.name.into(), v.clone());
            }
        }
    }
    Ok(all)
}

fn within(declared: &[Param], written: &Value) -> Result<(), ParamError> {
    declared.iter().try_for_each(|p| p.check(&written[p.name]))
}

impl From<Param> for Vec<Param> {
    fn from(p: Param) -> Self {
        vec![p]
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

        impl $crate::params::Parameters for $name {
            fn declared() -> Vec<$crate::params::Param> {
                let mut all = Vec::new();
                $(
                    let declared: Vec<$crate::params::Param> = ($decl).into();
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
                fn joint(&self) -> Result<(), $crate::params::ParamError> {
                    let $jp = self;
                    $joint
                }
            )?

            $(
                fn fit(&self, $extent: [f64; 3], $radius: f64) -> Result<(), $crate::params::ParamError> {
                    let $fp = self;
                    $fit
                }
            )?
        }
    };
}

