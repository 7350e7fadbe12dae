//! Planners on the voxel lattice: the searches the thesis names (Dijkstra, A*, D* Lite, wavefront) and the any-angle ones (Theta*, Lazy Theta*), over `gridplan`'s shared endpoints and voxel paths.

pub mod astar;
pub mod dijkstra;
pub mod dstar_lite;
pub mod gridplan;
pub mod lazy_theta_star;
pub mod theta_star;
pub mod wavefront;
