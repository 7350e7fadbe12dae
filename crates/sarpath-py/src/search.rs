//! Grid search (A*, shortening, connectivity) and box-map helpers.
//!
//! Module-level functions rather than methods of `VoxelGrid`, whose class
//! lives in `world.rs`.

use std::sync::Arc;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyArray3, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use sarpath_core::world::VoxelGrid as CoreGrid;
use sarpath_core::search::{self, SearchError};
use sarpath_core::world::boxes;

use crate::convert::{points_out, value_error, vec3};
use crate::world::VoxelGrid;

fn voxels_in(a: &PyReadonlyArray2<i64>, what: &str) -> PyResult<Vec<[i64; 3]>> {
    let a = a.as_array();
    if a.ncols() != 3 {
        return Err(value_error(format!("{what} must have shape (N, 3), got {:?}", a.shape())));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

fn voxels_out<'py>(py: Python<'py>, v: &[[i64; 3]]) -> Bound<'py, PyArray2<i64>> {
    let flat: Vec<i64> = v.iter().flatten().copied().collect();
    Array2::from_shape_vec((v.len(), 3), flat).expect("n x 3").into_pyarray(py)
}

fn unsigned(v: [i64; 3], what: &str) -> PyResult<[usize; 3]> {
    if v.iter().any(|&c| c < 0) {
        return Err(value_error(format!("{what} voxel {v:?} has a negative index")));
    }
    Ok(v.map(|c| c as usize))
}

/// A search's dict: `ok` true and what `fill` puts in for a path, `ok`
/// false and `reason` when there is none; other errors raise ValueError.
fn search_result<'py, T>(
    py: Python<'py>,
    result: Result<T, SearchError>,
    fill: impl FnOnce(&Bound<'py, PyDict>, T) -> PyResult<()>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match result {
        Ok(p) => {
            d.set_item("ok", true)?;
            fill(&d, p)?;
        }
        Err(SearchError::NoPath) => {
            d.set_item("ok", false)?;
            d.set_item("reason", SearchError::NoPath.to_string())?;
        }
        Err(e) => return Err(value_error(e)),
    }
    Ok(d)
}

/// A grid (resolution `resolution`, minimum corner `origin`, `dims` voxels)
/// whose occupied voxels are exactly `voxels` (an (N,3) int64 array of
/// x, y, z indices); the flight volume is the whole grid.
#[pyfunction]
pub fn grid_from_voxels(
    py: Python<'_>,
    dims: [usize; 3],
    origin: [f64; 3],
    resolution: f64,
    voxels: PyReadonlyArray2<i64>,
) -> PyResult<VoxelGrid> {
    let v = voxels_in(&voxels, "voxels")?;
    let v: Vec<[usize; 3]> = v.into_iter().map(|c| unsigned(c, "occupied")).collect::<PyResult<_>>()?;
    let grid = py
        .detach(|| CoreGrid::from_voxels(dims, vec3(origin), resolution, &v))
        .map_err(value_error)?;
    Ok(VoxelGrid { inner: Arc::new(grid) })
}

/// Optimal 26-connected A* (no corner cutting) between two voxels: a dict
/// with `ok`, and `cost` (metres), `voxels` (N,3) int64 and `expanded` when
/// ok, else `reason`. Raises ValueError if an endpoint is occupied or
/// outside the grid.
#[pyfunction]
pub fn grid_astar<'py>(py: Python<'py>, grid: &VoxelGrid, start: [i64; 3], goal: [i64; 3]) -> PyResult<Bound<'py, PyDict>> {
    let (s, t) = (unsigned(start, "start")?, unsigned(goal, "goal")?);
    let g: &CoreGrid = &grid.inner;
    search_result(py, py.detach(|| search::astar(g, s, t)), |d, p| {
        d.set_item("cost", p.cost)?;
        let v: Vec<[i64; 3]> = p.voxels.iter().map(|v| v.map(|c| c as i64)).collect();
        d.set_item("voxels", voxels_out(py, &v))?;
        d.set_item("expanded", p.expanded)
    })
}

/// A* between the voxels of points `start` and `goal`, then any-angle
/// shortening: a dict with `ok`; when ok `path` (N,3), `length`,
/// `astar_path`, `astar_length` (start point, voxel centres, goal point),
/// `astar_cost` (between the voxel centres), `expanded`, `search_s`,
/// `shorten_s`; else `reason`. Raises ValueError if an endpoint is
/// occupied or outside the grid.
#[pyfunction]
pub fn grid_plan<'py>(py: Python<'py>, grid: &VoxelGrid, start: [f64; 3], goal: [f64; 3]) -> PyResult<Bound<'py, PyDict>> {
    let g: &CoreGrid = &grid.inner;
    search_result(py, py.detach(|| search::plan(g, vec3(start), vec3(goal))), |d, p| {
        d.set_item("path", points_out(py, &p.path))?;
        d.set_item("length", p.length)?;
        d.set_item("astar_path", points_out(py, &p.astar_path))?;
        d.set_item("astar_length", p.astar_length)?;
        d.set_item("astar_cost", p.astar_cost)?;
        d.set_item("expanded", p.expanded)?;
        d.set_item("search_s", p.search_s)?;
        d.set_item("shorten_s", p.shorten_s)
    })
}

/// Whether the voxels of points `start` and `goal` are joined by
/// 26-connected moves without corner cutting (flood fill). Raises
/// ValueError if an endpoint is occupied or outside the grid.
#[pyfunction]
pub fn grid_connected(py: Python<'_>, grid: &VoxelGrid, start: [f64; 3], goal: [f64; 3]) -> PyResult<bool> {
    let g: &CoreGrid = &grid.inner;
    py.detach(|| {
        let s = search::voxel_at(g, vec3(start), "start")?;
        let t = search::voxel_at(g, vec3(goal), "goal")?;
        search::connected(g, s, t)
    })
    .map_err(value_error)
}

/// The free voxels joined to the voxel of point `start` by the A* model's
/// moves (its connected component): a uint8 array shaped like
/// `VoxelGrid.occupancy()`, [z, y, x], 1 where joined. Raises ValueError if
/// the start is occupied or outside the grid.
#[pyfunction]
pub fn grid_component<'py>(py: Python<'py>, grid: &VoxelGrid, start: [f64; 3]) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let g: &CoreGrid = &grid.inner;
    let part = py
        .detach(|| search::voxel_at(g, vec3(start), "start").and_then(|s| search::component(g, s)))
        .map_err(value_error)?;
    let [nx, ny, nz] = g.dims;
    let flags: Vec<u8> = part.into_iter().map(u8::from).collect();
    Ok(numpy::ndarray::Array3::from_shape_vec((nz, ny, nx), flags).expect("grid dims").into_pyarray(py))
}

/// Greedy string pulling of a polyline (N,3) on the grid.
#[pyfunction]
pub fn grid_shorten<'py>(py: Python<'py>, grid: &VoxelGrid, path: PyReadonlyArray2<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let pts = crate::convert::rows(&path.as_array(), "path")?;
    let g: &CoreGrid = &grid.inner;
    let out = py.detach(|| sarpath_core::path::shorten(g, &pts));
    Ok(points_out(py, &out))
}

/// Merge unit cells ((N,3) int64, duplicates allowed) into disjoint boxes
/// covering exactly those cells: `(min, max)` int64 arrays (M,3), max
/// exclusive.
#[pyfunction]
pub fn merge_voxel_cells<'py>(
    py: Python<'py>,
    cells: PyReadonlyArray2<i64>,
) -> PyResult<(Bound<'py, PyArray2<i64>>, Bound<'py, PyArray2<i64>>)> {
    let c = voxels_in(&cells, "cells")?;
    let boxes = py.detach(|| boxes::merge_cells(&c));
    let (lo, hi): (Vec<[i64; 3]>, Vec<[i64; 3]>) = boxes.into_iter().unzip();
    Ok((voxels_out(py, &lo), voxels_out(py, &hi)))
}
