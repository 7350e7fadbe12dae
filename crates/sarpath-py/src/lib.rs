//! Thin PyO3 front of sarpath-core: numpy arrays in, numpy arrays out, the
//! GIL released around every batch. One file per layer; classes are
//! registered here.

use pyo3::prelude::*;

mod clustering;
mod convert;
mod motion;
mod nativemap;
mod planners;
mod results;
mod search;
mod sensors;
mod world;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<world::Obstacles>()?;
    m.add_class::<world::ExactChecker>()?;
    m.add_class::<world::VoxelGrid>()?;
    m.add_class::<planners::Planner>()?;
    m.add_class::<results::PlanOutcome>()?;
    m.add_class::<sarpath_core::planner::PlanStats>()?;
    m.add_class::<results::BtCells>()?;
    m.add_class::<sarpath_core::map::ScanUpdate>()?;
    m.add_class::<nativemap::SensorMap>()?;
    m.add_class::<sensors::RayScene>()?;
    m.add_class::<sensors::Sensor>()?;
    m.add_class::<sensors::Scan>()?;
    m.add_class::<motion::TimedMove>()?;
    m.add_class::<motion::BrakedMove>()?;
    m.add_function(wrap_pyfunction!(motion::stopping_distance, m)?)?;
    m.add_function(wrap_pyfunction!(motion::stopping_speed, m)?)?;
    m.add_function(wrap_pyfunction!(search::grid_from_voxels, m)?)?;
    m.add_function(wrap_pyfunction!(search::grid_astar, m)?)?;
    m.add_function(wrap_pyfunction!(search::grid_plan, m)?)?;
    m.add_function(wrap_pyfunction!(search::grid_connected, m)?)?;
    m.add_function(wrap_pyfunction!(search::grid_component, m)?)?;
    m.add_function(wrap_pyfunction!(search::grid_shorten, m)?)?;
    m.add_function(wrap_pyfunction!(search::merge_voxel_cells, m)?)?;
    m.add_function(wrap_pyfunction!(clustering::cluster_thesis, m)?)?;
    m.add_function(wrap_pyfunction!(clustering::cluster_components, m)?)?;
    m.add_function(wrap_pyfunction!(clustering::scanline_order, m)?)?;
    m.add_function(wrap_pyfunction!(clustering::face_rectangles, m)?)?;
    m.add_function(wrap_pyfunction!(nativemap::bt_occupied_cells, m)?)?;
    m.add("CHORD_ERROR", sarpath_core::motion::CHORD_ERROR)?;
    m.add("TURN_ROOM", sarpath_core::motion::TURN_ROOM)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
