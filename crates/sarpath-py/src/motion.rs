//! Timed motion (`sarpath_core::motion`): Ruckig's stop, smooth and brake
//! moves and braking short, their samples, scans, paths and peaks; points
//! as 3-sequences in, numpy arrays out.

use std::cell::RefCell;
use std::sync::Arc;

use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use sarpath_core::motion::{self as core, Braked, Kind, Limits, MotionError, Moving, Samples, Timed};
use sarpath_core::Vec3;

use crate::convert::points_out;

type Arrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

fn motion_error(e: MotionError) -> PyErr {
    match e {
        MotionError::Refused(m) => PyRuntimeError::new_err(m),
        MotionError::NoFit(m) => PyValueError::new_err(m),
    }
}

fn point(p: [f64; 3], what: &str) -> PyResult<Vec3> {
    if !p.iter().all(|x| x.is_finite()) {
        return Err(PyValueError::new_err(format!("{what} must be finite, got {p:?}")));
    }
    Ok(Vec3::from_array(p))
}

fn limits((speed, accel, jerk): (f64, f64, f64)) -> Limits {
    Limits::new(speed, accel, jerk)
}

fn samples_out(py: Python<'_>, s: Samples) -> Arrays<'_> {
    (Array1::from(s.t).into_pyarray(py), points_out(py, &s.position), points_out(py, &s.velocity),
     points_out(py, &s.acceleration), points_out(py, &s.jerk))
}

fn vec3_out(py: Python<'_>, v: Vec3) -> Bound<'_, PyArray1<f64>> {
    Array1::from(v.to_array().to_vec()).into_pyarray(py)
}

fn path_out(py: Python<'_>, (points, chord): (Vec<Vec3>, f64)) -> (Bound<'_, PyArray2<f64>>, f64) {
    (points_out(py, &points), chord)
}

/// A move Ruckig timed: `stop`, `smooth` or `brake`.
#[pyclass(frozen, module = "sarpath._core")]
pub struct TimedMove {
    inner: Arc<Timed>,
}

fn made(m: Result<Timed, MotionError>) -> PyResult<TimedMove> {
    m.map(|inner| TimedMove { inner: Arc::new(inner) }).map_err(motion_error)
}

#[pymethods]
impl TimedMove {
    /// Rest to rest from `start` to `end` along the segment.
    #[staticmethod]
    fn stop(start: [f64; 3], end: [f64; 3], limit: (f64, f64, f64), rate_hz: f64) -> PyResult<Self> {
        let (a, b) = (point(start, "a move's start")?, point(end, "a move's end")?);
        made(Timed::stop(a, b, limits(limit), rate_hz))
    }

    /// From the state to `end`, arriving with `end_velocity`.
    #[staticmethod]
    fn smooth(start: [f64; 3], velocity: [f64; 3], acceleration: [f64; 3], end: [f64; 3], end_velocity: [f64; 3],
              limit: (f64, f64, f64), rate_hz: f64) -> PyResult<Self> {
        let (a, b) = (point(start, "a move's start")?, point(end, "a move's end")?);
        let (v, acc) = (point(velocity, "the velocity")?, point(acceleration, "the acceleration")?);
        let vf = point(end_velocity, "the end velocity")?;
        made(Timed::smooth(Moving::new(a, v, acc), b, vf, limits(limit), rate_hz))
    }

    /// From a moving state to rest at once.
    #[staticmethod]
    fn brake(position: [f64; 3], velocity: [f64; 3], acceleration: [f64; 3], limit: (f64, f64, f64),
             rate_hz: f64) -> PyResult<Self> {
        let (p, v, a) = (point(position, "a position")?, point(velocity, "the velocity")?,
                         point(acceleration, "the acceleration")?);
        made(Timed::brake(Moving::new(p, v, a), limits(limit), rate_hz))
    }

    /// The smooth move to `end` arriving along the corner's bisector
    /// towards `after`; `room(end, direction)` (m, called once) caps the
    /// arrival speed to what it can stop from.
    #[staticmethod]
    #[pyo3(signature = (position, velocity, acceleration, end, after, room, limit, rate_hz))]
    #[allow(clippy::too_many_arguments)]
    fn toward(py: Python<'_>, position: [f64; 3], velocity: [f64; 3], acceleration: [f64; 3], end: [f64; 3],
              after: Option<[f64; 3]>, room: Option<Bound<'_, PyAny>>, limit: (f64, f64, f64), rate_hz: f64)
        -> PyResult<Self> {
        let (p, b) = (point(position, "a move's start")?, point(end, "a move's end")?);
        let (v, a) = (point(velocity, "the velocity")?, point(acceleration, "the acceleration")?);
        let after = after.map(|x| point(x, "the next point")).transpose()?;
        let failed: RefCell<Option<PyErr>> = RefCell::new(None);
        let mut ask = |at: Vec3, d: Vec3| -> f64 {
            let call = room.as_ref().expect("asked only with a room").call1((vec3_out(py, at), vec3_out(py, d)));
            match call.and_then(|x| x.extract::<f64>()) {
                Ok(x) => x,
                Err(e) => {
                    failed.borrow_mut().get_or_insert(e);
                    0.0
                }
            }
        };
        let asked: Option<&mut dyn FnMut(Vec3, Vec3) -> f64> = if room.is_some() { Some(&mut ask) } else { None };
        let out = core::toward(Moving::new(p, v, a), b, after, asked, limits(limit), rate_hz);
        if let Some(e) = failed.into_inner() {
            return Err(e);
        }
        made(out)
    }

    /// `stop`, `smooth` or `brake`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner.kind {
            Kind::Stop => "stop",
            Kind::Smooth => "smooth",
            Kind::Brake => "brake",
        }
    }

    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec3_out(py, self.inner.start)
    }

    #[getter]
    fn end<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec3_out(py, self.inner.end)
    }

    #[getter]
    fn end_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec3_out(py, self.inner.end_velocity)
    }

    /// The rows its degrees of freedom run along in space, (1 or 3, 3): the
    /// segment's direction, or the frame along the chord (the velocity).
    #[getter]
    fn basis<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let placed = &self.inner.placed;
        points_out(py, &placed.basis[..placed.phases.dofs])
    }

    /// The chord's length (m; 0 for braking).
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length
    }

    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    /// The per-axis limits it was solved under (speed, acceleration, jerk), in its degrees of freedom.
    #[getter]
    fn axis_limits(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let a = &self.inner.axis_limits;
        (a.speed.clone(), a.accel.clone(), a.jerk.clone())
    }

    /// (t, position, velocity, acceleration, jerk) at times `t` (clamped to the move).
    fn at<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>) -> PyResult<Arrays<'py>> {
        Ok(samples_out(py, self.inner.at(t.as_slice()?)))
    }

    fn scans<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_out(py, &self.inner.scans())
    }

    #[pyo3(signature = (t0 = 0.0))]
    fn path<'py>(&self, py: Python<'py>, t0: f64) -> (Bound<'py, PyArray2<f64>>, f64) {
        path_out(py, self.inner.path(t0))
    }

    fn ahead<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(points_out(py, &self.inner.ahead(t).map_err(motion_error)?))
    }

    /// Braking from the `k`-th scan (0: the start) to rest.
    fn stopped(&self, k: usize) -> PyResult<BrakedMove> {
        Ok(BrakedMove { inner: self.inner.stopped(k).map_err(motion_error)? })
    }

    /// Flown until the `k`-th scan, not braking (its state there moving).
    fn until(&self, k: usize) -> BrakedMove {
        BrakedMove { inner: self.inner.until(k) }
    }

    /// The chords (starts, ends) of braking to rest from its first scan,
    /// every `every`-th after it and its last.
    #[pyo3(signature = (every = 1))]
    fn brakes<'py>(&self, py: Python<'py>, every: usize)
        -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        let (starts, ends) = self.inner.brakes(every).map_err(motion_error)?;
        Ok((points_out(py, &starts), points_out(py, &ends)))
    }

    /// (speed, acceleration, jerk) peaks up to `until` s.
    #[pyo3(signature = (until = f64::INFINITY))]
    fn peaks(&self, until: f64) -> (f64, f64, f64) {
        let p = self.inner.peaks(until);
        (p.speed, p.accel, p.jerk)
    }
}

/// A move flown until `t`, then braking to rest.
#[pyclass(frozen, module = "sarpath._core")]
pub struct BrakedMove {
    inner: Braked,
}

#[pymethods]
impl BrakedMove {
    #[getter]
    fn end<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec3_out(py, self.inner.end)
    }

    /// When it starts braking (s into the move).
    #[getter]
    fn t(&self) -> f64 {
        self.inner.t
    }

    fn at<'py>(&self, py: Python<'py>, t: PyReadonlyArray1<'py, f64>) -> PyResult<Arrays<'py>> {
        Ok(samples_out(py, self.inner.at(t.as_slice()?)))
    }

    /// Its time (s): the move's until `t`, then the braking's.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    #[pyo3(signature = (t0 = 0.0))]
    fn path<'py>(&self, py: Python<'py>, t0: f64) -> (Bound<'py, PyArray2<f64>>, f64) {
        path_out(py, self.inner.path(t0))
    }

    fn peaks(&self) -> (f64, f64, f64) {
        let p = self.inner.peaks();
        (p.speed, p.accel, p.jerk)
    }
}

/// How far braking from `speed` at no acceleration goes in a straight line.
#[pyfunction]
pub fn stopping_distance(speed: f64, limit: (f64, f64, f64)) -> f64 {
    core::stopping_distance(speed, &limits(limit))
}

/// The largest speed that stops within `distance`.
#[pyfunction]
pub fn stopping_speed(distance: f64, limit: (f64, f64, f64)) -> f64 {
    core::stopping_speed(distance, &limits(limit))
}
