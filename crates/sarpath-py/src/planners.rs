//! Stateful planners behind one Python class.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use sarpath_core::grid::{CollisionWorld, VoxelGrid as CoreGrid};
use sarpath_core::planner::{
    Gprm, GprmParams, PlanOutcome, PlanStats, Planner as CorePlanner, Pprm, PprmParams, PprmStats, Prm, PrmParams,
};

use crate::convert::{points_out, value_error, vec3};
use crate::nativemap::SensorMap;
use crate::world::VoxelGrid;

fn stats_dict<'py>(py: Python<'py>, s: &PlanStats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("samples_drawn", s.samples_drawn)?;
    d.set_item("samples_kept", s.samples_kept)?;
    d.set_item("nodes", s.nodes)?;
    d.set_item("edges_tried", s.edges_tried)?;
    d.set_item("edges_kept", s.edges_kept)?;
    d.set_item("sampling_s", s.sampling_s)?;
    d.set_item("roadmap_s", s.roadmap_s)?;
    d.set_item("search_s", s.search_s)?;
    d.set_item("total_s", s.total_s)?;
    Ok(d)
}

fn pprm_dict<'py>(py: Python<'py>, s: &PprmStats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("particles_used", s.particles_used)?;
    d.set_item("paths_found", s.paths_found)?;
    d.set_item("weights", s.weights.clone())?;
    d.set_item("resampled", s.resampled)?;
    d.set_item("particles_carried", s.particles_carried)?;
    Ok(d)
}

/// A stateful planner; one instance per flight.
#[pyclass(module = "sarpath._core")]
pub struct Planner {
    inner: Box<dyn CorePlanner>,
}

#[pymethods]
impl Planner {
    #[staticmethod]
    #[pyo3(signature = (n_samples, k_neighbours, radius, area_margin, seed))]
    fn prm(n_samples: usize, k_neighbours: usize, radius: f64, area_margin: f64, seed: u64) -> PyResult<Self> {
        let params = PrmParams { n_samples, k_neighbours, radius, area_margin };
        Ok(Self { inner: Box::new(Prm::new(params, seed).map_err(value_error)?) })
    }

    #[staticmethod]
    #[pyo3(signature = (grid_cells, cell_size, samples_per_cell, k_neighbours, radius, area_margin, seed))]
    fn gprm(
        grid_cells: (usize, usize),
        cell_size: f64,
        samples_per_cell: usize,
        k_neighbours: usize,
        radius: f64,
        area_margin: f64,
        seed: u64,
    ) -> PyResult<Self> {
        let params = GprmParams { grid_cells, cell_size, samples_per_cell, k_neighbours, radius, area_margin };
        Ok(Self { inner: Box::new(Gprm::new(params, seed).map_err(value_error)?) })
    }

    #[staticmethod]
    #[pyo3(signature = (initial_samples, k_neighbours, n_paths, accept_probability, min_particles, jitter, radius, area_margin, seed))]
    fn pprm(
        initial_samples: usize,
        k_neighbours: usize,
        n_paths: usize,
        accept_probability: f64,
        min_particles: usize,
        jitter: f64,
        radius: f64,
        area_margin: f64,
        seed: u64,
    ) -> PyResult<Self> {
        let params = PprmParams {
            initial_samples,
            k_neighbours,
            n_paths,
            accept_probability,
            min_particles,
            jitter,
            radius,
            area_margin,
        };
        Ok(Self { inner: Box::new(Pprm::new(params, seed).map_err(value_error)?) })
    }

    /// Plan from `start` to `goal`: a dict with `ok`, `path` (N,3), `length`,
    /// `reason` (when not ok), `stats` and, for PPRM, `pprm`.
    fn plan<'py>(
        &mut self,
        py: Python<'py>,
        start: [f64; 3],
        goal: [f64; 3],
        world: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        if !(start.iter().chain(&goal).all(|v| v.is_finite())) {
            return Err(value_error(format!("start and goal must be finite, got {start:?} and {goal:?}")));
        }
        // A grid from the scene, or the one kept in step with OctoMap.
        let fixed = world.cast::<VoxelGrid>().ok().map(|g| g.get().inner.clone());
        let sensed = world.cast::<SensorMap>().ok().map(|m| m.borrow());
        let world: &CoreGrid = match (&fixed, &sensed) {
            (Some(g), _) => g,
            (None, Some(m)) => m.inner.grid(),
            _ => return Err(value_error("plan() needs a VoxelGrid or a SensorMap")),
        };
        let planner = &mut self.inner;
        let outcome: PlanOutcome = py.detach(|| planner.plan(vec3(start), vec3(goal), world as &dyn CollisionWorld));
        let d = PyDict::new(py);
        match outcome {
            Ok(plan) => {
                d.set_item("ok", true)?;
                d.set_item("path", points_out(py, &plan.path))?;
                d.set_item("length", plan.length)?;
                d.set_item("stats", stats_dict(py, &plan.stats)?)?;
            }
            Err(f) => {
                d.set_item("ok", false)?;
                d.set_item("reason", f.reason)?;
                d.set_item("stats", stats_dict(py, &f.stats)?)?;
            }
        }
        if let Some(p) = self.inner.pprm_stats() {
            d.set_item("pprm", pprm_dict(py, p)?)?;
        }
        Ok(d)
    }
}

