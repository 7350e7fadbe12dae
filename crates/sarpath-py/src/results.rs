//! What the core answers with, as classes: one plan, and the cells of a
//! `.bt` file. The plan is the same class whether a core planner or one
//! written in Python made it, so the loop reads one type.

use numpy::{AllowTypeChange, PyArray2, PyArrayLike2};
use pyo3::prelude::*;

use sarpath_core::map::file::OccupiedCells;
use sarpath_core::planner::{PlanOutcome as CoreOutcome, PlanStats};

use crate::convert::{lattice_array, points_out, rows, value_error};

/// One plan: the path from the current position to the goal (`path[1]` is
/// the thesis' `P(2)`, where the vehicle flies next), or why there is none.
#[pyclass(frozen, get_all, module = "sarpath._core")]
pub struct PlanOutcome {
    ok: bool,
    /// (N, 3) from the start to the goal, when ok
    path: Option<Py<PyArray2<f64>>>,
    length: Option<f64>,
    reason: Option<String>,
    stats: PlanStats,
    /// what the planner adds to the iteration log (PPRM's particles, ...)
    details: Option<Py<PyAny>>,
}

#[pymethods]
impl PlanOutcome {
    /// A path found: (N, 3) points, N >= 2, start first and goal last.
    #[staticmethod]
    #[pyo3(signature = (path, stats=PlanStats::default(), details=None))]
    fn found(py: Python<'_>, path: PyArrayLike2<'_, f64, AllowTypeChange>, stats: PlanStats,
             details: Option<Py<PyAny>>) -> PyResult<Self> {
        let points = rows(&path.as_array(), "path")?;
        if points.len() < 2 || !points.iter().all(|p| p.is_finite()) {
            return Err(value_error(format!("a found path needs at least two finite points (start and goal), got {}",
                                           if points.len() < 2 { format!("{} point(s)", points.len()) }
                                           else { "a NaN or infinite coordinate".into() })));
        }
        let length = sarpath_core::path::polyline_length(&points);
        Ok(Self { ok: true, path: Some(points_out(py, &points).unbind()), length: Some(length), reason: None, stats,
                  details })
    }

    /// No path, and why.
    #[staticmethod]
    #[pyo3(signature = (reason, stats=PlanStats::default(), details=None))]
    fn failed(reason: String, stats: PlanStats, details: Option<Py<PyAny>>) -> Self {
        Self { ok: false, path: None, length: None, reason: Some(reason), stats, details }
    }

    fn __repr__(&self) -> String {
        match (&self.length, &self.reason) {
            (Some(length), _) => format!("PlanOutcome(ok=True, length={length:.3})"),
            (_, reason) => format!("PlanOutcome(ok=False, reason={:?})", reason.as_deref().unwrap_or("")),
        }
    }
}

impl PlanOutcome {
    pub fn of(py: Python<'_>, outcome: CoreOutcome, details: Option<Py<PyAny>>) -> Self {
        match outcome {
            Ok(plan) => Self { ok: true, path: Some(points_out(py, &plan.path).unbind()), length: Some(plan.length),
                               reason: None, stats: plan.stats, details },
            Err(f) => Self::failed(f.reason, f.stats, details),
        }
    }
}

/// The occupied cells of a `.bt` file, read without building a map.
#[pyclass(frozen, get_all, module = "sarpath._core")]
pub struct BtCells {
    /// edge of a full-depth cell (m)
    resolution: f64,
    /// lattice indices (key minus 32768) of every occupied full-depth cell,
    /// pruned leaves expanded: (N, 3) int64
    cells: Py<PyArray2<i64>>,
    occupied_leaves: u64,
    leaves: u64,
    /// extent of all leaves, free ones included (m; OctoMap's getMetricMin/Max)
    metric_min: [f64; 3],
    metric_max: [f64; 3],
}

impl BtCells {
    pub fn of(py: Python<'_>, c: OccupiedCells) -> Self {
        Self { resolution: c.resolution, cells: lattice_array(py, c.cells).unbind(), occupied_leaves: c.occupied_leaves,
               leaves: c.leaves, metric_min: c.metric_min, metric_max: c.metric_max }
    }
}
