//! Thin PyO3 front of sarpath-core: numpy arrays in, numpy arrays out, the
//! GIL released around every batch.

use std::sync::Arc;

use numpy::ndarray::{Array2, ArrayView2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use sarpath_core::exact::ExactChecker as CoreExact;
use sarpath_core::grid::{CollisionWorld, VoxelGrid as CoreGrid};
use sarpath_core::obstacles::ObstacleSet;
use sarpath_core::planner::{PlanOutcome, PlanStats, Planner as CorePlanner, Prm, PrmParams};
use sarpath_core::{Aabb, Vec3};

fn value_error(e: impl ToString) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn vec3(v: [f64; 3]) -> Vec3 {
    Vec3::from_array(v)
}

fn rows(a: &ArrayView2<f64>, what: &str) -> PyResult<Vec<Vec3>> {
    if a.ncols() != 3 {
        return Err(value_error(format!("{what} must have shape (N, 3), got {:?}", a.shape())));
    }
    Ok(a.rows().into_iter().map(|r| Vec3::new(r[0], r[1], r[2])).collect())
}

fn pairs(a: PyReadonlyArray2<f64>, b: PyReadonlyArray2<f64>) -> PyResult<Vec<(Vec3, Vec3)>> {
    let (a, b) = (rows(&a.as_array(), "a")?, rows(&b.as_array(), "b")?);
    if a.len() != b.len() {
        return Err(value_error(format!("a and b differ in length: {} and {}", a.len(), b.len())));
    }
    Ok(a.into_iter().zip(b).collect())
}

fn aabb(min: [f64; 3], max: [f64; 3]) -> Aabb {
    Aabb::new(vec3(min), vec3(max))
}

fn points_out<'py>(py: Python<'py>, pts: &[Vec3]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = pts.iter().flat_map(|p| p.to_array()).collect();
    Array2::from_shape_vec((pts.len(), 3), flat).expect("n x 3").into_pyarray(py)
}

/// The ground-truth obstacles of a scene.
#[pyclass(frozen, module = "sarpath._core")]
struct Obstacles {
    inner: Arc<ObstacleSet>,
}

#[pymethods]
impl Obstacles {
    /// Boxes as centres (N,3), half extents (N,3) and rotation matrices
    /// (N,3,3); meshes as lists of world-frame vertices (V,3), triangles
    /// (F,3) and whether each is closed (solid).
    #[new]
    fn new(
        box_centers: PyReadonlyArray2<f64>,
        box_half_extents: PyReadonlyArray2<f64>,
        box_rotations: PyReadonlyArray3<f64>,
        mesh_vertices: Vec<PyReadonlyArray2<f64>>,
        mesh_triangles: Vec<PyReadonlyArray2<u32>>,
        mesh_solid: Vec<bool>,
    ) -> PyResult<Self> {
        let centers = rows(&box_centers.as_array(), "box_centers")?;
        let halves = rows(&box_half_extents.as_array(), "box_half_extents")?;
        let rots = box_rotations.as_array();
        if halves.len() != centers.len() || rots.shape() != [centers.len(), 3, 3] {
            return Err(value_error("box arrays differ in length or rotations are not (N,3,3)"));
        }
        if mesh_vertices.len() != mesh_triangles.len() || mesh_solid.len() != mesh_vertices.len() {
            return Err(value_error("mesh lists differ in length"));
        }
        let mut set = ObstacleSet::new();
        for (i, (c, h)) in centers.into_iter().zip(halves).enumerate() {
            let mut r = [[0.0; 3]; 3];
            for (row, out) in r.iter_mut().enumerate() {
                for (col, v) in out.iter_mut().enumerate() {
                    *v = rots[[i, row, col]];
                }
            }
            set.add_box(c, h, r).map_err(value_error)?;
        }
        for ((v, t), solid) in mesh_vertices.iter().zip(&mesh_triangles).zip(mesh_solid) {
            let verts = rows(&v.as_array(), "mesh vertices")?;
            let t = t.as_array();
            if t.ncols() != 3 {
                return Err(value_error("mesh triangles must have shape (F, 3)"));
            }
            let tris = t.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
            set.add_mesh(verts, tris, solid).map_err(value_error)?;
        }
        Ok(Self { inner: Arc::new(set) })
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }
}

/// The independent exact checker (true shapes, vehicle radius).
#[pyclass(frozen, module = "sarpath._core")]
struct ExactChecker {
    inner: CoreExact,
}

#[pymethods]
impl ExactChecker {
    #[new]
    fn new(obstacles: &Obstacles, bounds_min: [f64; 3], bounds_max: [f64; 3], radius: f64) -> Self {
        Self { inner: CoreExact::new(obstacles.inner.clone(), aabb(bounds_min, bounds_max), radius) }
    }

    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius
    }

    /// Per segment: distance from the vehicle centre's path to the nearest
    /// obstacle surface (inf with no obstacles).
    fn segments_distance<'py>(
        &self,
        py: Python<'py>,
        a: PyReadonlyArray2<f64>,
        b: PyReadonlyArray2<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let segs = pairs(a, b)?;
        let out: Vec<f64> =
            py.detach(|| segs.par_iter().map(|&(a, b)| self.inner.segment_distance(a, b)).collect());
        Ok(PyArray1::from_vec(py, out))
    }

    /// Per segment: inside the flight volume and clear of every obstacle by
    /// more than the radius.
    fn segments_free<'py>(
        &self,
        py: Python<'py>,
        a: PyReadonlyArray2<f64>,
        b: PyReadonlyArray2<f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let segs = pairs(a, b)?;
        let out: Vec<bool> =
            py.detach(|| segs.par_iter().map(|&(a, b)| self.inner.segment_free(a, b)).collect());
        Ok(PyArray1::from_vec(py, out))
    }
}

/// The planners' collision world: an inflated voxel grid.
#[pyclass(frozen, module = "sarpath._core")]
struct VoxelGrid {
    inner: Arc<CoreGrid>,
}

#[pymethods]
impl VoxelGrid {
    #[staticmethod]
    fn from_obstacles(
        py: Python<'_>,
        obstacles: &Obstacles,
        bounds_min: [f64; 3],
        bounds_max: [f64; 3],
        resolution: f64,
        radius: f64,
    ) -> PyResult<Self> {
        let set = obstacles.inner.clone();
        let grid = py
            .detach(|| CoreGrid::from_obstacles(&set, aabb(bounds_min, bounds_max), resolution, radius))
            .map_err(value_error)?;
        Ok(Self { inner: Arc::new(grid) })
    }

    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.resolution
    }

    #[getter]
    fn origin(&self) -> [f64; 3] {
        self.inner.origin.to_array()
    }

    /// Voxel counts along x, y, z.
    #[getter]
    fn dims(&self) -> [usize; 3] {
        self.inner.dims
    }

    fn occupied_count(&self) -> usize {
        self.inner.occupied_count()
    }

    /// Occupancy as a uint8 array indexed `[z, y, x]`.
    fn occupancy<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<u8>> {
        let [nx, ny, nz] = self.inner.dims;
        numpy::ndarray::Array3::from_shape_vec((nz, ny, nx), self.inner.cells().to_vec())
            .expect("grid dims")
            .into_pyarray(py)
    }

    fn points_free<'py>(&self, py: Python<'py>, p: PyReadonlyArray2<f64>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let pts = rows(&p.as_array(), "points")?;
        let out: Vec<bool> = py.detach(|| pts.par_iter().map(|&p| self.inner.point_free(p)).collect());
        Ok(PyArray1::from_vec(py, out))
    }

    fn segments_free<'py>(
        &self,
        py: Python<'py>,
        a: PyReadonlyArray2<f64>,
        b: PyReadonlyArray2<f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let segs = pairs(a, b)?;
        let out: Vec<bool> =
            py.detach(|| segs.par_iter().map(|&(a, b)| self.inner.segment_free(a, b)).collect());
        Ok(PyArray1::from_vec(py, out))
    }

    /// Segments checked only over their part inside the box `area`.
    fn segments_free_within<'py>(
        &self,
        py: Python<'py>,
        a: PyReadonlyArray2<f64>,
        b: PyReadonlyArray2<f64>,
        area_min: [f64; 3],
        area_max: [f64; 3],
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let segs = pairs(a, b)?;
        let area = aabb(area_min, area_max);
        let out: Vec<bool> = py.detach(|| {
            segs.par_iter().map(|&(a, b)| self.inner.segment_free_within(a, b, &area)).collect()
        });
        Ok(PyArray1::from_vec(py, out))
    }
}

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

/// A stateful planner; one instance per flight.
#[pyclass(module = "sarpath._core")]
struct Planner {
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

    /// Plan from `start` to `goal`: a dict with `ok`, `path` (N,3), `length`,
    /// `reason` (when not ok) and `stats`.
    fn plan<'py>(
        &mut self,
        py: Python<'py>,
        start: [f64; 3],
        goal: [f64; 3],
        grid: &VoxelGrid,
    ) -> PyResult<Bound<'py, PyDict>> {
        if !(start.iter().chain(&goal).all(|v| v.is_finite())) {
            return Err(value_error(format!("start and goal must be finite, got {start:?} and {goal:?}")));
        }
        let world: &CoreGrid = &grid.inner;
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
        Ok(d)
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Obstacles>()?;
    m.add_class::<ExactChecker>()?;
    m.add_class::<VoxelGrid>()?;
    m.add_class::<Planner>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
