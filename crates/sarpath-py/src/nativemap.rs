//! The native occupancy map and the planning grid kept in step with it;
//! OctoMap `.bt` files read and written.

use std::path::PathBuf;

use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyMemoryError, PyValueError};
use pyo3::prelude::*;
use sarpath_core::Vec3;

use sarpath_core::map::key::lattice;
use sarpath_core::map::{self, Mapping, PlanningMap, ReturnBound, ScanUpdate, ToGoal};
use sarpath_core::params::Parameters;

use crate::convert::{aabb, clearance_of, lattice_array, value_error};
use crate::results::BtCells;
use crate::sensors::Scan;

/// The mapping options of the JSON object `json` (the scene's `mapping`
/// entry; left out ones take OctoMap's defaults).
fn mapping_of(json: &str) -> PyResult<Mapping> {
    Mapping::parse(json).map_err(value_error)
}

fn too_large(what: &str) -> PyErr {
    PyMemoryError::new_err(format!("the map's {what} do not fit in memory"))
}

#[pyclass(module = "sarpath._core")]
pub struct SensorMap {
    pub inner: PlanningMap,
}

impl crate::world::HoldsGrid for SensorMap {
    fn planning_grid(&self) -> &sarpath_core::world::VoxelGrid {
        self.inner.grid()
    }
}

crate::world::planning_grid_pymethods! {
impl SensorMap {
    /// An empty map at `resolution` and its planning grid over the bounds,
    /// built as `mapping` (JSON: OctoMap's sensor model and how unknown
    /// space is seen, `SensorMap.options()`) says. `clearance` "exact"
    /// inflates the box of the returns in each cell, each return grown by
    /// `return_bound` (metres along its beam; metres, and metres per metre
    /// of range, any way).
    #[new]
    #[pyo3(signature = (bounds_min, bounds_max, resolution, radius, mapping="{}", clearance="centre", return_bound=(0.0, 0.0, 0.0)))]
    fn new(
        bounds_min: [f64; 3],
        bounds_max: [f64; 3],
        resolution: f64,
        radius: f64,
        mapping: &str,
        clearance: &str,
        return_bound: (f64, f64, f64),
    ) -> PyResult<Self> {
        let bounds = aabb(bounds_min, bounds_max);
        let options = mapping_of(mapping)?;
        let bound = ReturnBound { range: return_bound.0, metres: return_bound.1, per_metre: return_bound.2 };
        let m = map::OccupancyMap::new(resolution, options.log_odds()).map_err(value_error)?;
        let inner = PlanningMap::with_clearance(m, bounds, radius, options.unknown, clearance_of(clearance)?, bound)
            .map_err(value_error)?;
        Ok(Self { inner })
    }

    /// The mapping options' declaration (name, range, description,
    /// default), as JSON.
    #[staticmethod]
    fn options() -> String {
        Mapping::schema().to_string()
    }

    /// Whether `mapping` (JSON) are valid mapping options: the error names
    /// the option and its value.
    #[staticmethod]
    fn check_options(mapping: &str) -> PyResult<()> {
        mapping_of(mapping).map(|_| ())
    }

    /// The map of a `.bt` file (occupied leaves at `clamp_max`, free at
    /// `clamp_min`, of `mapping`) and its planning grid over the bounds.
    /// With `resolution`, a file at another resolution is a ValueError.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (path, bounds_min, bounds_max, radius, mapping="{}", resolution=None, clearance="centre"))]
    fn from_bt(
        py: Python<'_>,
        path: PathBuf,
        bounds_min: [f64; 3],
        bounds_max: [f64; 3],
        radius: f64,
        mapping: &str,
        resolution: Option<f64>,
        clearance: &str,
    ) -> PyResult<Self> {
        let bounds = aabb(bounds_min, bounds_max);
        let (options, rule) = (mapping_of(mapping)?, clearance_of(clearance)?);
        let inner = py.detach(|| {
            let m = map::read_tree(&path, options.log_odds(), resolution).map_err(value_error)?;
            PlanningMap::with_clearance(m, bounds, radius, options.unknown, rule, ReturnBound::default())
                .map_err(|e| value_error(format!("{}: {e}", path.display())))
        })?;
        Ok(Self { inner })
    }

    /// Insert `scan` (`Sensor.scan`) as `insert` inserts its `map_points()`
    /// from its origin, without the scan leaving the core.
    #[pyo3(signature = (scan, max_range, discretize=false))]
    fn insert_scan<'py>(
        &mut self,
        py: Python<'py>,
        scan: &Scan,
        max_range: f64,
        discretize: bool,
    ) -> ScanUpdate {
        let (inner, scan) = (&mut self.inner, scan.inner.clone());
        py.detach(|| {
            let o = scan.origin.to_array().map(|c| c as f32);
            let p: Vec<[f32; 3]> = scan.map_points().iter().map(|q| q.to_array().map(|c| c as f32)).collect();
            inner.insert(o, &p, max_range, discretize)
        })
    }

    /// Apply one scan exactly as `OcTree.insertPointCloud(points, origin,
    /// maxrange, discretize=discretize)` does (points and origin are
    /// rounded to float32 as OctoMap stores them), and update the planning
    /// grid. A negative `max_range` is no limit.
    #[pyo3(signature = (points, origin, max_range, discretize=false))]
    fn insert<'py>(
        &mut self,
        py: Python<'py>,
        points: PyReadonlyArray2<f64>,
        origin: PyReadonlyArray1<f64>,
        max_range: f64,
        discretize: bool,
    ) -> PyResult<ScanUpdate> {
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
        let inner = &mut self.inner;
        Ok(py.detach(|| inner.insert(o, &p, max_range, discretize)))
    }

    /// Whether each cell (lattice indices, (N, 3) int64) has been observed.
    fn known<'py>(&self, py: Python<'py>, cells: PyReadonlyArray2<i64>) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let c = cells.as_array();
        if c.ncols() != 3 {
            return Err(value_error(format!("cells must have shape (N, 3), got {:?}", c.shape())));
        }
        let map = self.inner.map();
        let out: Vec<bool> = c
            .rows()
            .into_iter()
            .map(|r| map::key::lattice_key([r[0], r[1], r[2]]).is_some_and(|k| map.is_known(k)))
            .collect();
        Ok(out.into_pyarray(py))
    }

    /// Marks every unknown cell within the inflation's reach of `p`'s voxel
    /// as seen free (one free update each): the start, checked free of the
    /// true obstacles to that reach, is where a vehicle may plan from when
    /// unknown space blocks. Returns the lattice indices of the cells it
    /// marked, (N, 3) int64.
    fn seen_free_around<'py>(&mut self, py: Python<'py>, p: [f64; 3]) -> PyResult<Bound<'py, PyArray2<i64>>> {
        if !p.iter().all(|v| v.is_finite()) {
            return Err(value_error(format!("the point must be finite, got {p:?}")));
        }
        let keys = self.inner.seen_free_around(Vec3::from_array(p));
        Ok(lattice_array(py, keys.into_iter().map(map::key::lattice).collect()))
    }

    /// Integer lattice indices (OctoMap key minus 32768) of the occupied map
    /// cells inside the flight volume's grid, (M, 3) int64, z slowest.
    fn occupied_lattice<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let inner = &self.inner;
        let keys = py.detach(|| inner.occupied_lattice()).ok_or_else(|| too_large("occupied cells"))?;
        Ok(lattice_array(py, keys))
    }

    /// From now on keep (`on`) or drop the journal of the cells whose
    /// occupancy flips, for `take_changes` (a flight's recorder).
    fn keep_changes(&mut self, on: bool) {
        self.inner.keep_journal(on);
    }

    /// The cells whose occupancy flipped since the last call, oldest
    /// first: lattice indices (N, 3) int64, and (N,) whether each became
    /// occupied (else free). A cell may appear more than once.
    fn take_changes<'py>(&mut self, py: Python<'py>) -> (Bound<'py, PyArray2<i64>>, Bound<'py, PyArray1<bool>>) {
        let (keys, occupied): (Vec<[i64; 3]>, Vec<bool>) =
            self.inner.take_journal().into_iter().map(|(k, o)| (lattice(k), o)).unzip();
        (lattice_array(py, keys), occupied.into_pyarray(py))
    }

    /// Every known full-depth cell of the map, inside the flight volume or
    /// not: lattice indices (N, 3) int64 and log-odds (N,) float32.
    #[allow(clippy::type_complexity)]
    fn leaves<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyArray2<i64>>, Bound<'py, PyArray1<f32>>)> {
        let m = self.inner.map();
        let (keys, values) = py.detach(|| m.full_depth_cells()).ok_or_else(|| too_large("cells"))?;
        Ok((lattice_array(py, keys), values.into_pyarray(py)))
    }

    /// Write the map as OctoMap's `writeBinary` would (max likelihood, pruned).
    fn write_bt(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let m = self.inner.map();
        py.detach(|| map::write_bt(m, &path)).map_err(value_error)
    }

    /// (hit, miss, clamp_min, clamp_max, occupied) log-odds, as OctoMap's
    /// getters give them.
    #[getter]
    fn log_odds(&self) -> (f32, f32, f32, f32, f32) {
        let l = self.inner.map().log_odds;
        (l.hit, l.miss, l.clamp_min, l.clamp_max, l.occupied)
    }

    /// See `VoxelGrid.nearest_free`; here only among voxels seen free.
    fn nearest_free(&self, p: [f64; 3], max_distance: f64) -> Option<[f64; 3]> {
        let map = &self.inner;
        crate::world::nearest_by(p, max_distance, map.grid().resolution, |p, d| map.nearest_seen_free(p, d))
    }

    /// Where unknown space blocks: the reachable free voxel bordering it
    /// nearest to `goal` (`to_go`: by the straight line, or by the way
    /// round what the map has seen occupied), or None.
    #[pyo3(signature = (start, goal, to_go = "straight"))]
    fn frontier_toward(&self, py: Python<'_>, start: [f64; 3], goal: [f64; 3], to_go: &str)
                       -> PyResult<Option<[f64; 3]>> {
        let to_go = match to_go {
            "straight" => ToGoal::Straight,
            "round" => ToGoal::Round,
            other => return Err(PyValueError::new_err(format!("to_go must be straight or round, got {other:?}"))),
        };
        if !start.iter().chain(&goal).all(|v| v.is_finite()) {
            return Ok(None);
        }
        let map = &self.inner;
        Ok(py.detach(|| map.frontier_toward(Vec3::from_array(start), Vec3::from_array(goal), to_go).map(|q| q.to_array())))
    }
}
}

/// The occupied cells of a `.bt` file, read without building a map.
#[pyfunction]
pub fn bt_occupied_cells(py: Python<'_>, path: PathBuf) -> PyResult<BtCells> {
    let c = py.detach(|| map::file::occupied_cells(&path)).map_err(value_error)?;
    Ok(BtCells::of(py, c))
}
