//! Conversions between numpy arrays and core types.

use numpy::ndarray::{Array2, ArrayView2};
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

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

pub fn aabb(min: [f64; 3], max: [f64; 3]) -> Aabb {
    Aabb::new(vec3(min), vec3(max))
}

pub fn points_out<'py>(py: Python<'py>, pts: &[Vec3]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = pts.iter().flat_map(|p| p.to_array()).collect();
    Array2::from_shape_vec((pts.len(), 3), flat).expect("n x 3").into_pyarray(py)
}
