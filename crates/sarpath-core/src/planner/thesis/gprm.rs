//! GPRM, the thesis' algorithms 5-6: samples spread over a grid of `n x m`
//! cells centred on the vehicle (each cell a column over the flight area's
//! height), obstacles counted only inside the grid area `eG`, the goal always
//! a node, Dijkstra.

use std::time::Instant;

use crate::planner::thesis::prm::connect_and_search;
use crate::planner::params::{above, block, cells, count, flag, roadmap_fits, Reach, NEIGHBOURS};
use crate::planner::{
    environment_area, keeps_roadmap, require, secs, KeptRoadmap, PlanOutcome, PlanStats, Planner,
};
use crate::geometry::{Aabb, Vec3};
use crate::world::CollisionWorld;
use crate::sampling::{seeded, uniform_in, PlannerRng};

crate::parameters! {
    pub struct GprmParams {
        /// Cells along X and along Y (the thesis' `numG = (n, m)`).
        grid_cells: (usize, usize) = (12, 24) => cells(100_000).about("cells along X and Y, e.g. 12x24"),
        /// Side of a cell (`sizeG`).
        cell_size: f64 = 1.0 => above(0.0, 1000.0).unit("m").about("side of a cell in m"),
        samples_per_cell: usize = 1 => count(1, 1000).about("samples drawn in each cell"),
        k_neighbours: usize = 15 => NEIGHBOURS,
        #[serde(flatten)]
        reach: Reach = Reach::default() => block::<Reach>(),
        /// Keep the grid inside the flight area `eA`: shifted into it (clipped
        /// where it is wider), so every cell's samples can be valid. The
        /// thesis' reading (off) centres it on the vehicle whatever the area.
        clip_to_area: bool = false => flag().about(
            "keep the grid inside the flight area eA (shifted into it, clipped where wider); the thesis' reading \
             centres it on the vehicle whatever the area"),
    }
    joint |p| {
        let (n, m) = p.grid_cells;
        roadmap_fits(n * m * p.samples_per_cell, p.k_neighbours, "grid_cells", format!("{n}x{m} cells x samples_per_cell {}", p.samples_per_cell))
    }
    fit |p, extent, radius| {
        let (n, m) = p.grid_cells;
        let size = p.cell_size;
        let cells = format!("{n}x{m} of {size} m");
        let width = n.min(m) as f64 * size;
        require(width >= 2.0 * radius, "grid_cells", &cells, &format!(
            "is {width} m across, narrower than the vehicle ({} m): the grid does not fit the vehicle", 2.0 * radius))?;
        let (x, y) = (n as f64 * size, m as f64 * size);
        require(x <= 10.0 * extent[0] && y <= 10.0 * extent[1], "grid_cells", &cells, &format!(
            "spans {x} x {y} m, over ten times the flight volume ({} x {} m)", extent[0], extent[1]))
    }
}

crate::planner! {
    pub struct Gprm |seed| {
        pub params: GprmParams,
        rng: PlannerRng = seeded(seed),
        kept: KeptRoadmap,
    }
    "gprm", "GPRM", Thesis,
    "samples per cell of an n x m grid centred on the vehicle, obstacles counted inside the grid only (thesis alg. 5-6)",
    &[
        ("Samples per cell", "samples_per_cell"),
        ("Neighbours", "k_neighbours"),
        ("Grid (X*Y cells)", "grid_cells"),
        ("Cell size (m)", "cell_size"),
    ]
}

impl Gprm {
    /// The grid area `eG`: `n x m` cells centred on `centre` in X-Y, over
    /// the height of the flight area.
    pub fn grid_area(&self, centre: Vec3, flight_area: &Aabb) -> Aabb {
        let (n, m) = self.params.grid_cells;
        let half = Vec3::new(n as f64, m as f64, 0.0) * (0.5 * self.params.cell_size);
        let mut c = centre;
        if self.params.clip_to_area {
            for a in 0..2 {
                let (lo, hi) = (flight_area.min[a] + half[a], flight_area.max[a] - half[a]);
                c[a] = if lo <= hi { c[a].clamp(lo, hi) } else { 0.5 * (flight_area.min[a] + flight_area.max[a]) };
            }
        }
        Aabb::new(
            Vec3::new(c.x - half.x, c.y - half.y, flight_area.min.z),
            Vec3::new(c.x + half.x, c.y + half.y, flight_area.max.z),
        )
    }

    /// Cell `(i, j)` of grid area `eg`, as a column (clipped to the flight
    /// area with `clip_to_area`).
    fn cell(&self, eg: &Aabb, i: usize, j: usize, flight_area: &Aabb) -> Aabb {
        let s = self.params.cell_size;
        let lo = Vec3::new(eg.min.x + i as f64 * s, eg.min.y + j as f64 * s, eg.min.z);
        let cell = Aabb::new(lo, Vec3::new(lo.x + s, lo.y + s, eg.max.z));
        if self.params.clip_to_area { cell.intersection(flight_area) } else { cell }
    }
}

impl Planner for Gprm {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let started = Instant::now();
        let p = self.params.clone();
        let ea = environment_area(start, goal, p.reach.area_margin, &world.bounds());
        let eg = self.grid_area(start, &ea);
        let (n, m) = p.grid_cells;
        let mut nodes = Vec::with_capacity(n * m * p.samples_per_cell + 2);
        nodes.push(start);
        nodes.push(goal);
        let mut drawn = 0;
        for i in 0..n {
            for j in 0..m {
                let cell = self.cell(&eg, i, j, &ea);
                if cell.is_empty() {
                    continue;
                }
                let samples = uniform_in(&mut self.rng, &cell, p.samples_per_cell);
                drawn += samples.len();
                nodes.extend(samples.into_iter().filter(|&s| world.point_free(s)));
            }
        }
        let stats = PlanStats {
            samples_drawn: drawn,
            samples_kept: nodes.len() - 2,
            sampling_s: secs(started),
            ..PlanStats::default()
        };
        let edge_free = |a, b| world.segment_free_within(a, b, &eg);
        let (roadmap, outcome) = connect_and_search(nodes, p.k_neighbours, p.reach.radius, edge_free, stats, started);
        self.kept.keep(roadmap);
        outcome
    }

    keeps_roadmap!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::testing::obstacle_world;
    use crate::planner::FromParams;
    use crate::world::VoxelGrid;

    fn world(boxes: &[(Vec3, Vec3)]) -> VoxelGrid {
        obstacle_world(boxes, Vec3::new(40.0, 40.0, 4.0), 0.5)
    }

    #[test]
    fn grid_is_centred_on_the_vehicle_and_spans_the_area_height() {
        let g = Gprm::new(GprmParams { grid_cells: (6, 8), ..GprmParams::default() }, 0).unwrap();
        let ea = Aabb::new(Vec3::ZERO, Vec3::new(40.0, 40.0, 4.0));
        let eg = g.grid_area(Vec3::new(10.0, 20.0, 2.0), &ea);
        assert_eq!(eg, Aabb::new(Vec3::new(7.0, 16.0, 0.0), Vec3::new(13.0, 24.0, 4.0)));
        assert_eq!(g.cell(&eg, 5, 7, &ea), Aabb::new(Vec3::new(12.0, 23.0, 0.0), Vec3::new(13.0, 24.0, 4.0)));
    }

    #[test]
    fn clip_to_area_keeps_the_grid_inside_the_flight_area() {
        let params = GprmParams { grid_cells: (8, 24), ..GprmParams::default() };
        let ea = Aabb::new(Vec3::ZERO, Vec3::new(36.0, 11.0, 2.0));
        let centre = Vec3::new(2.0, 5.5, 1.0);
        let faithful = Gprm::new(params.clone(), 0).unwrap().grid_area(centre, &ea);
        assert_eq!((faithful.min.x, faithful.min.y), (-2.0, -6.5));
        let g = Gprm::new(GprmParams { clip_to_area: true, ..params }, 0).unwrap();
        let eg = g.grid_area(centre, &ea);
        // Shifted into x 0-8; along y it is wider than the area: centred, cells clipped.
        assert_eq!((eg.min.x, eg.max.x), (0.0, 8.0));
        assert_eq!(g.cell(&eg, 0, 0, &ea).is_empty(), true);
        let w = world(&[]);
        let mut g = g;
        let plan = g.plan(Vec3::new(2.0, 5.5, 1.0), Vec3::new(30.0, 5.5, 1.0), &w).unwrap();
        assert_eq!(plan.stats.samples_kept, plan.stats.samples_drawn);
    }

    #[test]
    fn samples_per_cell_and_goal_outside_the_grid() {
        let w = world(&[]);
        let params = GprmParams { grid_cells: (4, 5), samples_per_cell: 3, k_neighbours: 8, ..GprmParams::default() };
        let mut g = Gprm::new(params, 1).unwrap();
        let (s, goal) = (Vec3::new(5.0, 5.0, 2.0), Vec3::new(35.0, 35.0, 2.0));
        let plan = g.plan(s, goal, &w).unwrap();
        assert_eq!(plan.stats.samples_drawn, 60);
        assert_eq!(plan.stats.samples_kept, 60);
        assert_eq!(plan.path.last(), Some(&goal));
        // Every waypoint but the goal lies in the grid area around the start.
        let eg = g.grid_area(s, &w.bounds());
        assert!(plan.path[..plan.path.len() - 1].iter().all(|&p| eg.contains(p)));
    }

    #[test]
    fn obstacle_outside_the_grid_is_ignored_inside_it_respected() {
        let (s, goal) = (Vec3::new(5.0, 5.0, 2.0), Vec3::new(5.0, 35.0, 2.0));
        let params = GprmParams { grid_cells: (6, 8), samples_per_cell: 2, k_neighbours: 10, ..GprmParams::default() };
        // A full wall across Y = 20: outside the 8 m grid around the start.
        let far_wall = world(&[(Vec3::new(20.0, 20.0, 2.0), Vec3::new(20.0, 0.2, 2.0))]);
        assert!(Gprm::new(params.clone(), 2).unwrap().plan(s, goal, &far_wall).is_ok());
        // The same wall at Y = 7, inside the grid, blocks every way out.
        let near_wall = world(&[(Vec3::new(20.0, 7.0, 2.0), Vec3::new(20.0, 0.2, 2.0))]);
        assert!(Gprm::new(params, 2).unwrap().plan(s, goal, &near_wall).is_err());
    }

    #[test]
    fn bad_grid_names_the_field() {
        let e = Gprm::new(GprmParams { grid_cells: (0, 3), ..GprmParams::default() }, 0).err().unwrap();
        assert!(e.to_string().starts_with("grid_cells: needs [n, m] cells"), "{e}");
    }
}
