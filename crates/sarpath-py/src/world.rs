//! The scene's obstacles, the exact checker and the planners' voxel grid.

use std::sync::Arc;

use numpy::{Element, PyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;
use rayon::prelude::*;

use sarpath_core::world::exact::ExactChecker as CoreExact;
use sarpath_core::world::{CollisionWorld, GridError, VoxelGrid as CoreGrid};
use sarpath_core::world::obstacles::ObstacleSet;
use sarpath_core::Vec3;

use crate::convert::{aabb, clearance_of, pairs, rows, value_error};

/// The ground-truth obstacles of a scene.
#[pyclass(frozen, module = "sarpath._core")]
pub struct Obstacles {
    pub inner: Arc<ObstacleSet>,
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
pub struct ExactChecker {
    pub inner: CoreExact,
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
        per_segment(py, a, b, |a, b| self.inner.segment_distance(a, b))
    }

    /// Per segment: inside the flight volume and clear of every obstacle by
    /// more than the radius.
    fn segments_free<'py>(
        &self,
        py: Python<'py>,
        a: PyReadonlyArray2<f64>,
        b: PyReadonlyArray2<f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        per_segment(py, a, b, |a, b| self.inner.segment_free(a, b))
    }
}

/// A Python class that holds a planning grid.
pub trait HoldsGrid {
    fn planning_grid(&self) -> &CoreGrid;
}

/// The `#[pymethods]` of a class that holds a planning grid: its own
/// methods, then the queries every such class answers alike on its grid.
macro_rules! planning_grid_pymethods {
    (impl $class:ident { $($own:tt)* }) => {
        #[pymethods]
        impl $class {
            $($own)*

            #[getter]
            fn resolution(&self) -> f64 {
                $crate::world::HoldsGrid::planning_grid(self).resolution
            }

            #[getter]
            fn origin(&self) -> [f64; 3] {
                $crate::world::HoldsGrid::planning_grid(self).origin.to_array()
            }

            /// Voxel counts along x, y, z.
            #[getter]
            fn dims(&self) -> [usize; 3] {
                $crate::world::HoldsGrid::planning_grid(self).dims
            }

            /// The inflated planning occupancy as a uint8 array indexed `[z, y, x]`.
            fn occupancy<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray3<u8>> {
                use numpy::IntoPyArray;
                let grid = $crate::world::HoldsGrid::planning_grid(self);
                let [nx, ny, nz] = grid.dims;
                numpy::ndarray::Array3::from_shape_vec((nz, ny, nx), grid.occupancy_xyz())
                    .expect("grid dims")
                    .into_pyarray(py)
            }

            fn points_free<'py>(
                &self,
                py: Python<'py>,
                p: numpy::PyReadonlyArray2<f64>,
            ) -> PyResult<Bound<'py, numpy::PyArray1<bool>>> {
                use sarpath_core::world::CollisionWorld;
                let grid = $crate::world::HoldsGrid::planning_grid(self);
                let pts = $crate::convert::rows(&p.as_array(), "points")?;
                let out = $crate::world::batched(py, &pts, |&p| grid.point_free(p));
                Ok(numpy::PyArray1::from_vec(py, out))
            }

            fn segments_free<'py>(
                &self,
                py: Python<'py>,
                a: numpy::PyReadonlyArray2<f64>,
                b: numpy::PyReadonlyArray2<f64>,
            ) -> PyResult<Bound<'py, numpy::PyArray1<bool>>> {
                use sarpath_core::world::CollisionWorld;
                let grid = $crate::world::HoldsGrid::planning_grid(self);
                $crate::world::per_segment(py, a, b, |a, b| grid.segment_free(a, b))
            }

            /// Per segment, the fraction of it the vehicle can fly from its
            /// start before the grid blocks it (see `VoxelGrid::free_reach`).
            fn segments_reach<'py>(
                &self,
                py: Python<'py>,
                a: numpy::PyReadonlyArray2<f64>,
                b: numpy::PyReadonlyArray2<f64>,
            ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
                let grid = $crate::world::HoldsGrid::planning_grid(self);
                $crate::world::per_segment(py, a, b, |a, b| grid.free_reach(a, b))
            }
        }
    };
}
pub(crate) use planning_grid_pymethods;

/// The planners' collision world: an inflated voxel grid.
#[pyclass(frozen, module = "sarpath._core")]
pub struct VoxelGrid {
    pub inner: Arc<CoreGrid>,
}

impl VoxelGrid {
    /// The grid `build` makes of the obstacles, with the GIL released.
    pub fn build(
        py: Python<'_>,
        obstacles: &Obstacles,
        build: impl FnOnce(&ObstacleSet) -> Result<CoreGrid, GridError> + Send,
    ) -> PyResult<Self> {
        let set = obstacles.inner.clone();
        let grid = py.detach(|| build(&set)).map_err(value_error)?;
        Ok(Self { inner: Arc::new(grid) })
    }
}

impl HoldsGrid for VoxelGrid {
    fn planning_grid(&self) -> &CoreGrid {
        &self.inner
    }
}

planning_grid_pymethods! {
impl VoxelGrid {
    /// `clearance`: "centre" marks a voxel whose centre is within
    /// radius + half diagonal of an obstacle, "exact" one with a point
    /// within the radius.
    #[staticmethod]
    #[pyo3(signature = (obstacles, bounds_min, bounds_max, resolution, radius, clearance="centre"))]
    fn from_obstacles(
        py: Python<'_>,
        obstacles: &Obstacles,
        bounds_min: [f64; 3],
        bounds_max: [f64; 3],
        resolution: f64,
        radius: f64,
        clearance: &str,
    ) -> PyResult<Self> {
        let rule = clearance_of(clearance)?;
        Self::build(py, obstacles, |set| {
            CoreGrid::from_obstacles_with(set, aabb(bounds_min, bounds_max), resolution, radius, rule)
        })
    }

    fn occupied_count(&self) -> usize {
        self.inner.occupied_count()
    }

    /// The centre of the free voxel nearest to `p` within `max_distance`, or None.
    fn nearest_free(&self, p: [f64; 3], max_distance: f64) -> Option<[f64; 3]> {
        nearest_by(p, max_distance, self.inner.resolution, |p, d| self.inner.nearest_free(p, d))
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
        let area = aabb(area_min, area_max);
        per_segment(py, a, b, |a, b| self.inner.segment_free_within(a, b, &area))
    }
}
}

/// `find(p, max_distance)` for a point and distance from Python: `None` for
/// non-finite input, the distance capped at 1000 voxels of `resolution`.
pub fn nearest_by(p: [f64; 3], max_distance: f64, resolution: f64,
                  find: impl FnOnce(Vec3, f64) -> Option<Vec3>) -> Option<[f64; 3]> {
    if !(p.iter().all(|v| v.is_finite()) && max_distance.is_finite()) {
        return None;
    }
    find(Vec3::from_array(p), max_distance.min(1000.0 * resolution)).map(|q| q.to_array())
}

/// Below this many queries a batch is answered on the calling thread: a
/// hand-off to rayon's pool wakes its workers, which costs 10-30 us on a
/// shared two-core machine, the work of a few hundred short segments
/// (about 0.15 us each), and the loop asks batches of a few dozen at every
/// scan (docs/performance.md, "Motion").
const PARALLEL_FROM: usize = 256;

/// `f` of every item, in parallel with the GIL released when there are
/// enough of them to pay for it.
pub fn batched<I: Sync, T: Send>(py: Python<'_>, items: &[I], f: impl Fn(&I) -> T + Sync + Send) -> Vec<T> {
    if items.len() < PARALLEL_FROM {
        return items.iter().map(f).collect();
    }
    py.detach(|| items.par_iter().map(f).collect())
}

/// `f` of every segment from a row of `a` to the same row of `b`
/// (`batched`).
pub fn per_segment<'py, T: Element + Send>(
    py: Python<'py>,
    a: PyReadonlyArray2<f64>,
    b: PyReadonlyArray2<f64>,
    f: impl Fn(Vec3, Vec3) -> T + Sync,
) -> PyResult<Bound<'py, PyArray1<T>>> {
    let segs = pairs(a, b)?;
    Ok(PyArray1::from_vec(py, batched(py, &segs, |&(a, b)| f(a, b))))
}
