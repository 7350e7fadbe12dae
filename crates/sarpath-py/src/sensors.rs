//! Simulated range sensors: ray casting against the true obstacles and the
//! Hokuyo / 3D lidar models of `sarpath_core::sensors`.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use numpy::{PyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use sarpath_core::sampling::{stream_rng, Consumer};
use sarpath_core::sensors::{RangeSensor, RayScene as CoreRayScene, Scan as CoreScan, SensorParams};

use crate::convert::{points_out, rows, value_error, vec3};
use crate::world::Obstacles;

/// Run `f` on `threads` threads: `None` or 0 the global rayon pool, 1 the
/// calling thread only (`parallel = false`), more a cached pool of that size.
fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce(bool) -> T + Send) -> PyResult<T> {
    match threads {
        None | Some(0) => Ok(f(true)),
        Some(1) => Ok(f(false)),
        Some(n) => {
            static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
            let pool = {
                let mut pools = POOLS.get_or_init(Default::default).lock().expect("pool cache");
                match pools.get(&n) {
                    Some(p) => p.clone(),
                    None => {
                        let p = Arc::new(
                            rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(value_error)?,
                        );
                        pools.insert(n, p.clone());
                        p
                    }
                }
            };
            Ok(pool.install(|| f(true)))
        }
    }
}

/// The true obstacles under a bounding volume hierarchy, for ray casting.
#[pyclass(frozen, module = "sarpath._core")]
pub struct RayScene {
    pub inner: Arc<CoreRayScene>,
}

#[pymethods]
impl RayScene {
    #[new]
    fn new(py: Python<'_>, obstacles: &Obstacles) -> Self {
        let set = obstacles.inner.clone();
        Self { inner: Arc::new(py.detach(|| CoreRayScene::new(set))) }
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// Per ray (origins (N,3), directions (N,3), normalised here): distance
    /// to the first obstacle surface, `inf` when nothing is hit closer than
    /// `max_range`. `threads`: None = all, 1 = this thread only.
    #[pyo3(signature = (origins, directions, max_range, threads = None))]
    fn cast<'py>(
        &self,
        py: Python<'py>,
        origins: PyReadonlyArray2<f64>,
        directions: PyReadonlyArray2<f64>,
        max_range: f64,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let o = rows(&origins.as_array(), "origins")?;
        let d = rows(&directions.as_array(), "directions")?;
        if o.len() != d.len() {
            return Err(value_error(format!("origins and directions differ in length: {} and {}", o.len(), d.len())));
        }
        if !(max_range > 0.0) {
            return Err(value_error(format!("max_range must be positive, got {max_range}")));
        }
        let scene = self.inner.clone();
        let out = py.detach(|| {
            with_threads(threads, |par| scene.cast(&o, &d, max_range, par))
        })?;
        Ok(PyArray1::from_vec(py, out.into_iter().map(|t| t.unwrap_or(f64::INFINITY)).collect()))
    }
}

/// A scanning range sensor: `Sensor(type, params)` with `type` hokuyo or
/// lidar3d and `params` a JSON object of its parameters (the core's
/// declaration, `Sensor.schemas()`; left out ones take their defaults).
#[pyclass(frozen, module = "sarpath._core")]
pub struct Sensor {
    pub inner: Arc<RangeSensor>,
}

#[pymethods]
impl Sensor {
    #[new]
    fn new(kind: &str, params: &str) -> PyResult<Self> {
        let p = SensorParams::parse(kind, params).map_err(value_error)?;
        Ok(Self { inner: Arc::new(RangeSensor::new(p).map_err(value_error)?) })
    }

    /// Each sensor type's parameters (name, range, unit, description,
    /// default; a nested block's own under `params`), as JSON.
    #[staticmethod]
    fn schemas() -> String {
        SensorParams::schemas().to_string()
    }

    /// Whether `params` (JSON) are a valid `kind` sensor: the error names
    /// the parameter and its value.
    #[staticmethod]
    fn check(kind: &str, params: &str) -> PyResult<()> {
        SensorParams::parse(kind, params).map(|_| ()).map_err(value_error)
    }

    #[getter]
    fn beam_count(&self) -> usize {
        self.inner.beam_count()
    }

    /// (channels, azimuth beams): the scan's points reshape to this.
    #[getter]
    fn shape(&self) -> (usize, usize) {
        self.inner.params.shape()
    }

    #[getter]
    fn rate_hz(&self) -> f64 {
        self.inner.params.ranging().rate_hz
    }

    #[getter]
    fn min_range(&self) -> f64 {
        self.inner.params.ranging().min_range
    }

    #[getter]
    fn max_range(&self) -> f64 {
        self.inner.params.ranging().max_range
    }

    #[getter]
    fn noise(&self) -> f64 {
        self.inner.params.ranging().noise
    }

    /// Beam azimuths in degrees (one per azimuth step).
    fn azimuths_deg(&self) -> Vec<f64> {
        self.inner.params.azimuths_deg()
    }

    /// Channel elevations in degrees, lowest first.
    fn elevations_deg(&self) -> Vec<f64> {
        self.inner.params.elevations_deg()
    }

    /// Unit beam directions in the laser frame, (N, 3), channel-major.
    fn directions<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        points_out(py, self.inner.directions())
    }

    /// One sweep from the TRUE body pose (`position`, `rpy_deg` = roll,
    /// pitch, yaw in degrees) at time `time_s` (a spinning mount's angle).
    /// The noise generator is the sensor's ChaCha8 stream `stream` (the scan
    /// number) of `seed`, apart from the planner's. The scan stays in the
    /// core (`SensorMap.insert_scan` takes it as it is); its arrays are read
    /// on demand.
    #[pyo3(signature = (scene, position, rpy_deg = [0.0, 0.0, 0.0], seed = 0, stream = 0, threads = None, time_s = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn scan(
        &self,
        py: Python<'_>,
        scene: &RayScene,
        position: [f64; 3],
        rpy_deg: [f64; 3],
        seed: u64,
        stream: u64,
        threads: Option<usize>,
        time_s: f64,
    ) -> PyResult<Scan> {
        if !position.iter().chain(&rpy_deg).all(|x| x.is_finite()) {
            return Err(value_error(format!(
                "position and rpy_deg must be finite, got {position:?} and {rpy_deg:?}"
            )));
        }
        if !time_s.is_finite() {
            return Err(value_error(format!("time_s must be finite, got {time_s}")));
        }
        if stream >= 1 << 48 {
            return Err(value_error(format!("stream must be below 2^48, got {stream}")));
        }
        let (sensor, rs) = (self.inner.clone(), scene.inner.clone());
        let scan = py.detach(|| {
            with_threads(threads, |par| {
                let mut rng = stream_rng(seed, Consumer::Sensor, stream);
                sensor.scan(&rs, vec3(position), rpy_deg, time_s, &mut rng, par)
            })
        })?;
        Ok(Scan { inner: Arc::new(scan) })
    }
}

/// One sweep, in the world frame as a mapper computes it from the estimated
/// pose: `points` (N, 3) (a hit's point; a no-return beam's end at
/// `max_range`; an invalid beam's origin), `ranges`, `hit`, `valid` (false:
/// blocked closer than min_range) per beam, the `origin` of every beam, the
/// `true_origin`, and the pose estimate `est_position`, `est_rpy` (degrees).
#[pyclass(frozen, module = "sarpath._core")]
pub struct Scan {
    pub inner: Arc<CoreScan>,
}

#[pymethods]
impl Scan {
    #[getter]
    fn origin<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.origin.to_array().to_vec())
    }

    #[getter]
    fn true_origin<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.true_origin.to_array().to_vec())
    }

    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        points_out(py, &self.inner.points)
    }

    #[getter]
    fn ranges<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.ranges)
    }

    #[getter]
    fn hit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_slice(py, &self.inner.hit)
    }

    #[getter]
    fn valid<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_slice(py, &self.inner.valid)
    }

    #[getter]
    fn max_range(&self) -> f64 {
        self.inner.max_range
    }

    #[getter]
    fn est_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.est_position.to_array().to_vec())
    }

    #[getter]
    fn est_rpy<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.est_rpy_deg.to_vec())
    }

    /// (M, 3): what a mapper inserts, the returns as measured, the
    /// no-return beams pushed 5 % past their end (so the map's max range
    /// cuts them: they clear space without marking their end), the invalid
    /// beams left out (`SensorMap.insert_scan` uses the same points).
    fn map_points<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        points_out(py, &self.inner.map_points())
    }
}
