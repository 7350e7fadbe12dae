//! The thesis' ideas with one weakness each addressed, options beside the faithful planners.

pub mod gprm_route;
pub mod pprm_carry;
pub mod prm_grow;
pub mod prm_star;
