//! Native planners behind one Python class, built by name.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;

use sarpath_core::world::CollisionWorld;
use sarpath_core::planner::{self, Planner as CorePlanner, REGISTRY};

use crate::convert::{json_to_py, points_out, value_error, vec3};
use crate::results::PlanOutcome;
use crate::nativemap::SensorMap;
use crate::world::VoxelGrid;

/// A stateful native planner; one instance per flight.
#[pyclass(module = "sarpath._core")]
pub struct Planner {
    inner: Box<dyn CorePlanner>,
}

#[pymethods]
impl Planner {
    /// The planner registered as `name`, with `params` a JSON object of its
    /// parameters (missing ones at their defaults, unknown ones refused).
    #[new]
    fn new(name: &str, params: &str, seed: u64) -> PyResult<Self> {
        Ok(Self { inner: planner::build(name, params, seed).map_err(value_error)? })
    }

    /// The names of the native planners.
    #[staticmethod]
    fn names() -> Vec<&'static str> {
        REGISTRY.iter().map(|e| e.name).collect()
    }

    /// Every native planner as JSON: a list of objects with `name`, `title`,
    /// `kind`, `summary`, `table` (row label, parameter) and `params` (each
    /// with `name`, `type`, its range, `unlimited`, `unit`, `about` and
    /// `default`).
    #[staticmethod]
    fn schemas() -> String {
        serde_json::Value::Array(REGISTRY.iter().map(|e| e.describe()).collect()).to_string()
    }

    /// Raise ValueError unless `params` (a JSON object) are planner `name`'s,
    /// each in its range and all fitting together.
    #[staticmethod]
    fn check(name: &str, params: &str) -> PyResult<()> {
        (planner::entry_of(name).map_err(value_error)?.check)(params).map_err(value_error)
    }

    /// Raise ValueError unless planner `name`'s `params` fit a flight
    /// volume of `extent` (m) for a vehicle of `radius` (m).
    #[staticmethod]
    fn check_fit(name: &str, params: &str, extent: [f64; 3], radius: f64) -> PyResult<()> {
        (planner::entry_of(name).map_err(value_error)?.fit)(params, extent, radius).map_err(value_error)
    }

    /// Plan from `start` to `goal` on a `VoxelGrid` or a `SensorMap`.
    fn plan<'py>(
        &mut self,
        py: Python<'py>,
        start: [f64; 3],
        goal: [f64; 3],
        world: &Bound<'py, PyAny>,
    ) -> PyResult<PlanOutcome> {
        if !(start.iter().chain(&goal).all(|v| v.is_finite())) {
            return Err(value_error(format!("start and goal must be finite, got {start:?} and {goal:?}")));
        }
        let fixed = world.cast::<VoxelGrid>().ok().map(|g| g.get().inner.clone());
        let sensed = world.cast::<SensorMap>().ok().map(|m| m.borrow());
        let world: &dyn CollisionWorld = match (&fixed, &sensed) {
            (Some(g), _) => g.as_ref(),
            (None, Some(m)) => &m.inner,
            _ => return Err(value_error("plan() needs a VoxelGrid or a SensorMap")),
        };
        let planner = &mut self.inner;
        let outcome = py.detach(|| planner.plan(vec3(start), vec3(goal), world));
        let details = self.inner.details().map(|v| json_to_py(py, &v).map(Bound::unbind)).transpose()?;
        Ok(PlanOutcome::of(py, outcome, details))
    }

    /// From now on keep each plan's roadmap for `take_roadmap` (a flight's
    /// recorder), or stop; planners without a roadmap keep none.
    fn keep_roadmap(&mut self, on: bool) {
        self.inner.keep_roadmap(on);
    }

    /// The last plan's roadmap, once: its nodes (N, 3) and its edges (M, 2)
    /// as pairs of node indices, each edge once; None when none was kept.
    #[allow(clippy::type_complexity)]
    fn take_roadmap<'py>(
        &mut self,
        py: Python<'py>,
    ) -> Option<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>)> {
        let roadmap = self.inner.take_roadmap()?;
        let edges: Vec<i64> = roadmap
            .adjacency
            .iter()
            .enumerate()
            .flat_map(|(i, near)| near.iter().filter(move |(j, _)| i < *j as usize).flat_map(move |(j, _)| [i as i64, *j as i64]))
            .collect();
        let n = edges.len() / 2;
        let edges = Array2::from_shape_vec((n, 2), edges).expect("n x 2").into_pyarray(py);
        Some((points_out(py, &roadmap.nodes), edges))
    }
}
