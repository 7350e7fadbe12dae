//! The thesis' planners (sec. 3): PRM, GPRM and PPRM as it defines them.

pub mod gprm;
pub mod pprm;
pub mod prm;
