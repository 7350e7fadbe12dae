//! Clustering of voxel centres into faces (`sarpath_core::clustering`).

use std::borrow::Cow;

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use sarpath_core::clustering::boxes as core_boxes;
use sarpath_core::clustering::{self as core, Clustering};

use crate::convert::value_error;

/// The points as `[x, y, z]` rows: borrowed from a C-contiguous array (no
/// copy of 10^5 points per call), copied otherwise.
fn points_in<'a>(a: &'a PyReadonlyArray2<f64>) -> PyResult<Cow<'a, [[f64; 3]]>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(value_error(format!("points must have shape (N, 3), got {:?}", v.shape())));
    }
    let pts: Cow<'a, [[f64; 3]]> = match a.as_slice() {
        Ok(flat) => Cow::Borrowed(flat.as_chunks::<3>().0),
        Err(_) => Cow::Owned(v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect()),
    };
    if pts.iter().flatten().any(|c| !c.is_finite()) {
        return Err(value_error("points must be finite"));
    }
    Ok(pts)
}

fn out<'py>(py: Python<'py>, c: Clustering) -> PyResult<Bound<'py, PyDict>> {
    let m = c.clusters.len();
    let d = PyDict::new(py);
    d.set_item("labels", Array1::from_vec(c.labels).into_pyarray(py))?;
    let v3 = |f: &dyn Fn(&core::ClusterBox) -> [f64; 3]| {
        Array2::from_shape_vec((m, 3), c.clusters.iter().flat_map(|b| f(b)).collect()).expect("m x 3")
    };
    d.set_item("sizes", Array1::from_vec(c.clusters.iter().map(|b| b.size as i64).collect()).into_pyarray(py))?;
    d.set_item("centroids", v3(&|b| b.centroid).into_pyarray(py))?;
    d.set_item("obb_centers", v3(&|b| b.obb_center).into_pyarray(py))?;
    d.set_item("obb_half_extents", v3(&|b| b.obb_half_extents).into_pyarray(py))?;
    let corners = |f: &dyn Fn(&core::ClusterBox) -> [[f64; 3]; 8]| {
        Array3::from_shape_vec((m, 8, 3), c.clusters.iter().flat_map(|b| f(b).into_iter().flatten()).collect())
            .expect("m x 8 x 3")
    };
    d.set_item("aabb_corners", corners(&|b| b.aabb_corners()).into_pyarray(py))?;
    d.set_item("obb_corners", corners(&|b| b.obb_corners()).into_pyarray(py))?;
    let axes = Array3::from_shape_vec((m, 3, 3), c.clusters.iter().flat_map(|b| b.obb_axes.into_iter().flatten()).collect())
        .expect("m x 3 x 3");
    d.set_item("obb_axes", axes.into_pyarray(py))?;
    Ok(d)
}

fn positive(name: &str, v: f64) -> PyResult<()> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(value_error(format!("{name} must be positive, got {v}")))
    }
}

fn face_angle(angle_thresh: f64) -> PyResult<()> {
    if angle_thresh > 0.0 && angle_thresh < 90.0 {
        Ok(())
    } else {
        Err(value_error(format!("angle_thresh must be in (0, 90) degrees, got {angle_thresh}")))
    }
}

/// The thesis' algorithms 2-3 on `points` in the given order.
#[pyfunction]
pub fn cluster_thesis<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<f64>,
    dist_thresh: f64,
    angle_thresh: f64,
    min_points: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let pts = points_in(&points)?;
    positive("dist_thresh", dist_thresh)?;
    face_angle(angle_thresh)?;
    let p = core::ThesisParams { dist_thresh, angle_thresh, min_points };
    let c = py.detach(|| core::thesis(&pts, p));
    out(py, c)
}

/// Connected components split into planar faces.
#[pyfunction]
pub fn cluster_components<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<f64>,
    voxel_size: f64,
    angle_thresh: f64,
    min_points: usize,
    normal_radius: i64,
) -> PyResult<Bound<'py, PyDict>> {
    let pts = points_in(&points)?;
    positive("voxel_size", voxel_size)?;
    face_angle(angle_thresh)?;
    let p = core::ComponentsParams { voxel_size, angle_thresh, min_points, normal_radius };
    let c = py.detach(|| core::components(&pts, p));
    out(py, c)
}

/// Indices of `points` in scan-line order of their voxel keys (z, then y, then x).
#[pyfunction]
pub fn scanline_order<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<f64>,
    voxel_size: f64,
) -> PyResult<Bound<'py, numpy::PyArray1<i64>>> {
    let pts = points_in(&points)?;
    positive("voxel_size", voxel_size)?;
    let idx = core::scanline_order(&pts, voxel_size);
    Ok(Array1::from_vec(idx.into_iter().map(|i| i as i64).collect()).into_pyarray(py))
}

/// Each cluster cut into rectangles of its face frame
/// (`sarpath_core::clustering::boxes::face_rectangles`): returns the boxes as
/// `(centers (M,3), half_extents (M,3), rotations (M,3,3))`, rotation
/// columns = the box axes.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn face_rectangles<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<f64>,
    labels: PyReadonlyArray1<i64>,
    axes: PyReadonlyArray3<f64>,
    cell: f64,
    bridge: i64,
    slack: i64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray3<f64>>)> {
    let pts = points_in(&points)?;
    let labels = labels.as_array().to_vec();
    let axes = axes.as_array();
    if labels.len() != pts.len() {
        return Err(value_error(format!("labels must have one entry per point: {} labels, {} points", labels.len(), pts.len())));
    }
    if axes.ndim() != 3 || axes.shape()[1..] != [3, 3] {
        return Err(value_error(format!("axes must have shape (M, 3, 3), got {:?}", axes.shape())));
    }
    let frames: Vec<[[f64; 3]; 3]> =
        axes.outer_iter().map(|f| [0, 1, 2].map(|r| [f[[r, 0]], f[[r, 1]], f[[r, 2]]])).collect();
    if let Some(&l) = labels.iter().find(|&&l| l >= frames.len() as i64) {
        return Err(value_error(format!("label {l} has no frame: {} frames given", frames.len())));
    }
    positive("cell", cell)?;
    if bridge < 0 || slack < 0 {
        return Err(value_error(format!("bridge and slack must be >= 0, got {bridge} and {slack}")));
    }
    let boxes = py.detach(|| core_boxes::face_rectangles(&pts, &labels, &frames, cell, bridge, slack));
    let m = boxes.len();
    let centers = Array2::from_shape_vec((m, 3), boxes.iter().flat_map(|b| b.center).collect()).expect("m x 3");
    let half = Array2::from_shape_vec((m, 3), boxes.iter().flat_map(|b| b.half_extents).collect()).expect("m x 3");
    // rotation columns = axes: element (i, j) = axes[j][i]
    let rot = Array3::from_shape_vec((m, 3, 3), boxes.iter().flat_map(|b| (0..9).map(move |k| b.axes[k % 3][k / 3])).collect())
        .expect("m x 3 x 3");
    Ok((centers.into_pyarray(py), half.into_pyarray(py), rot.into_pyarray(py)))
}
