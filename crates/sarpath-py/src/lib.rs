//! Thin PyO3 front of sarpath-core: numpy arrays in, numpy arrays out, the
//! GIL released around every batch. One file per layer; classes are
//! registered here.

use pyo3::prelude::*;

mod convert;
mod planners;
mod world;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<world::Obstacles>()?;
    m.add_class::<world::ExactChecker>()?;
    m.add_class::<world::VoxelGrid>()?;
    m.add_class::<planners::Planner>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
