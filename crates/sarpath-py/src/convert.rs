//! Conversions between numpy arrays and core types.

use numpy::ndarray::{Array2, ArrayView2};
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use sarpath_core::world::Clearance;
use sarpath_core::{Aabb, Vec3};

pub fn value_error(e: impl ToString) -> PyErr {
    PyValueError::new_err(e.to_string())
}

pub fn vec3(v: [f64; 3]) -> Vec3 {
    Vec3::from_array(v)
}

pub fn rows(a: &ArrayView2<f64>, what: &str) -> PyResult<Vec<Vec3>> {
    if a.ncols() != 3 {
        return Err(value_error(format!("{what} must have shape (N, 3), got {:?}", a.shape())));
    }
    Ok(a.rows().into_iter().map(|r| Vec3::new(r[0], r[1], r[2])).collect())
}

pub fn pairs(a: PyReadonlyArray2<f64>, b: PyReadonlyArray2<f64>) -> PyResult<Vec<(Vec3, Vec3)>> {
    let (a, b) = (rows(&a.as_array(), "a")?, rows(&b.as_array(), "b")?);
    if a.len() != b.len() {
        return Err(value_error(format!("a and b differ in length: {} and {}", a.len(), b.len())));
    }
    Ok(a.into_iter().zip(b).collect())
}

/// The grid's marking rule by its name in the scene file (`grid.clearance`).
pub fn clearance_of(name: &str) -> PyResult<Clearance> {
    match name {
        "centre" => Ok(Clearance::Centre),
        "exact" => Ok(Clearance::Exact),
        _ => Err(PyValueError::new_err(format!("clearance must be 'centre' or 'exact', got {name:?}"))),
    }
}

pub fn aabb(min: [f64; 3], max: [f64; 3]) -> Aabb {
    Aabb::new(vec3(min), vec3(max))
}

/// Lattice indices as an (N, 3) int64 array.
pub fn lattice_array<'py>(py: Python<'py>, keys: Vec<[i64; 3]>) -> Bound<'py, PyArray2<i64>> {
    let n = keys.len();
    Array2::from_shape_vec((n, 3), keys.into_iter().flatten().collect()).expect("n x 3").into_pyarray(py)
}

pub fn points_out<'py>(py: Python<'py>, pts: &[Vec3]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = pts.iter().flat_map(|p| p.to_array()).collect();
    Array2::from_shape_vec((pts.len(), 3), flat).expect("n x 3").into_pyarray(py)
}

/// A JSON value as the Python object `json.loads` would give.
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::types::{PyList, PyNone};
    use serde_json::Value;
    Ok(match v {
        Value::Null => PyNone::get(py).to_owned().into_any(),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let out = PyList::empty(py);
            for x in items {
                out.append(json_to_py(py, x)?)?;
            }
            out.into_any()
        }
        Value::Object(map) => {
            let out = pyo3::types::PyDict::new(py);
            for (k, x) in map {
                out.set_item(k, json_to_py(py, x)?)?;
            }
            out.into_any()
        }
    })
}
