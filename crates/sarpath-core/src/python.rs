//! The Python face of the core's own result types (the `python` feature,
//! which only the binding crate turns on). A result declared here is one
//! type in both languages, not a Rust struct and a Python class kept in step.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::map::ScanUpdate;
use crate::planner::PlanStats;

#[pymethods]
impl PlanStats {
    /// Counts and phase times of one plan; a planner written in Python
    /// fills what it measured and leaves the rest at zero.
    #[new]
    #[pyo3(signature = (samples_drawn=0, samples_kept=0, nodes=0, edges_tried=0, edges_kept=0, expanded=0,
                        sampling_s=0.0, roadmap_s=0.0, search_s=0.0, total_s=0.0))]
    #[allow(clippy::too_many_arguments)]
    fn py_new(samples_drawn: usize, samples_kept: usize, nodes: usize, edges_tried: usize, edges_kept: usize,
              expanded: usize, sampling_s: f64, roadmap_s: f64, search_s: f64, total_s: f64) -> Self {
        Self { samples_drawn, samples_kept, nodes, edges_tried, edges_kept, expanded, sampling_s, roadmap_s,
               search_s, total_s }
    }

    /// The arguments that rebuild it: pickling and `copy.deepcopy` go
    /// through `__new__` with them.
    #[allow(clippy::type_complexity)]
    fn __getnewargs__(&self) -> (usize, usize, usize, usize, usize, usize, f64, f64, f64, f64) {
        (self.samples_drawn, self.samples_kept, self.nodes, self.edges_tried, self.edges_kept, self.expanded,
         self.sampling_s, self.roadmap_s, self.search_s, self.total_s)
    }

    /// The statistics by name in their declared order, as a run's JSON
    /// keeps them.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let json = serde_json::to_string(self).expect("plain numbers");
        Ok(py.import("json")?.call_method1("loads", (json,))?.cast_into::<PyDict>()?)
    }

    fn __repr__(&self) -> String {
        format!("{self:?}")
    }
}

#[pymethods]
impl ScanUpdate {
    fn __repr__(&self) -> String {
        format!("{self:?}")
    }
}
