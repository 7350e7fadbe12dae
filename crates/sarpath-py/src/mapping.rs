//! The planning grid kept in step with OctoMap, scan by scan.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use sarpath_core::occupancy::{LogOdds, SensorGrid, Unknown};

use crate::convert::{aabb, value_error};
use crate::world;

#[pyclass(module = "sarpath._core")]
pub struct SensorMap {
    pub inner: SensorGrid,
}

#[pymethods]
impl SensorMap {
    /// `log_odds` = (hit, miss, clamp_min, clamp_max, occupied) as OctoMap's
    /// getters give them; `unknown_occupied` blocks unobserved space.
    #[new]
    fn new(
        bounds_min: [f64; 3],
        bounds_max: [f64; 3],
        resolution: f64,
        radius: f64,
        log_odds: (f32, f32, f32, f32, f32),
        unknown_occupied: bool,
    ) -> PyResult<Self> {
        let (hit, miss, clamp_min, clamp_max, occupied) = log_odds;
        let lo = LogOdds { hit, miss, clamp_min, clamp_max, occupied };
        let unknown = if unknown_occupied { Unknown::Occupied } else { Unknown::Free };
        let inner = SensorGrid::new(aabb(bounds_min, bounds_max), resolution, radius, lo, unknown)
            .map_err(value_error)?;
        Ok(Self { inner })
    }

    /// Apply one scan exactly as `OcTree.insertPointCloud(points, origin,
    /// maxrange)` does (points and origin are rounded to float32 as OctoMap
    /// stores them).
    fn insert<'py>(
        &mut self,
        py: Python<'py>,
        points: PyReadonlyArray2<f64>,
        origin: PyReadonlyArray1<f64>,
        max_range: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let pts = points.as_array();
        if pts.ncols() != 3 {
            return Err(value_error(format!("points must have shape (N, 3), got {:?}", pts.shape())));
        }
        let o = origin.as_array();
        if o.len() != 3 {
            return Err(value_error("origin must have 3 coordinates"));
        }
        let o = [o[0] as f32, o[1] as f32, o[2] as f32];
        let p: Vec<[f32; 3]> = pts.rows().into_iter().map(|r| [r[0] as f32, r[1] as f32, r[2] as f32]).collect();
        let grid = &mut self.inner;
        let u = py.detach(|| grid.insert(o, &p, max_range));
        let d = PyDict::new(py);
        d.set_item("free_updates", u.free_updates)?;
        d.set_item("occupied_updates", u.occupied_updates)?;
        d.set_item("became_occupied", u.became_occupied)?;
        d.set_item("became_free", u.became_free)?;
        Ok(d)
    }

    /// Integer lattice indices (OctoMap key minus 32768) of the occupied map
    /// voxels inside the flight volume's grid, (M, 3) int64.
    fn occupied_lattice<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        let keys = self.inner.occupied_lattice();
        let flat: Vec<i64> = keys.iter().flatten().copied().collect();
        Array2::from_shape_vec((keys.len(), 3), flat).expect("m x 3").into_pyarray(py)
    }

    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.grid.resolution
    }

    #[getter]
    fn origin(&self) -> [f64; 3] {
        self.inner.grid.origin.to_array()
    }

    #[getter]
    fn dims(&self) -> [usize; 3] {
        self.inner.grid.dims
    }

    /// The inflated planning occupancy as uint8 `[z, y, x]`.
    fn occupancy<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<u8>> {
        world::occupancy(py, &self.inner.grid)
    }

    fn points_free<'py>(&self, py: Python<'py>, p: PyReadonlyArray2<f64>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        world::points_free(py, &self.inner.grid, p)
    }

    fn segments_free<'py>(
        &self,
        py: Python<'py>,
        a: PyReadonlyArray2<f64>,
        b: PyReadonlyArray2<f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        world::segments_free(py, &self.inner.grid, a, b)
    }

    /// See `VoxelGrid.segments_reach`.
    fn segments_reach<'py>(
        &self,
        py: Python<'py>,
        a: PyReadonlyArray2<f64>,
        b: PyReadonlyArray2<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let grid = &self.inner.grid;
        world::per_segment(py, a, b, |a, b| grid.free_reach(a, b))
    }

    /// See `VoxelGrid.nearest_free`.
    fn nearest_free(&self, p: [f64; 3], max_distance: f64) -> Option<[f64; 3]> {
        world::nearest_free(&self.inner.grid, p, max_distance)
    }
}
