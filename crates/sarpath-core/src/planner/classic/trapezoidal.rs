//! Trapezoidal cell decomposition, as the thesis draws it (sec. 3.1.3,
//! figs. 3.4-3.5, after its refs. [40], [41]; the method of J.-C. Latombe,
//! "Robot Motion Planning", Kluwer 1991, ch. 5, and H. Choset et al.,
//! "Principles of Robot Motion", MIT Press 2005, sec. 6.1): the free space
//! of a plane is cut into trapezoidal cells by a line swept along x, a new
//! cell beginning wherever the line meets an obstacle vertex; the cells'
//! adjacency graph is searched breadth first (the thesis' BFS) from the
//! start's cell to the goal's, and the path runs through the cells'
//! midpoints and the midpoints of the boundaries between them.
//!
//! The plane is the horizontal slice of the inflated grid at the vehicle's
//! altitude (its voxel layer), swept column by column: the free runs of a
//! column are the sweep line's free intervals. An interval continues the
//! cell of the previous column's interval when the two overlap each other
//! only (no split, no merge), and neither boundary jumps by more than a
//! voxel nor turns back (a vertex: there the trapezoid's side would bend);
//! otherwise a new cell begins, adjacent to every cell it overlaps. A
//! cell's midpoint is the middle of its middle column's interval, a
//! boundary's the middle of the overlap, on the face between the columns.
//! Every leg is checked with the world's `segment_free` and dropped from
//! the graph when blocked (a cell of a staircase boundary is not quite
//! convex). The goal's own altitude is reached by a last leg from its point
//! over the slice.

use std::collections::VecDeque;
use std::time::Instant;

use serde::Serialize;

use crate::planner::grid::gridplan::{endpoints_or_failure, failure};
use crate::planner::params::flag;
use crate::planner::{checked, reports_last, secs, PlanOutcome, PlanStats, Planner};
use crate::geometry::Vec3;
use crate::world::CollisionWorld;
use crate::search::Lattice;
use crate::path::shorten;

crate::parameters! {
    pub struct TrapezoidalParams {
        shorten: bool = false => flag().about("string-pull the path through the midpoints before it is returned"),
    }
}

/// What one plan did, beyond the common statistics.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TrapezoidalStats {
    /// Altitude (m) of the slice and its cells.
    pub slice_z: f64,
    pub cells: usize,
    /// Cells the path crosses.
    pub cells_crossed: usize,
}

/// One free interval of a column: voxels `lo..=hi` along y, in cell `cell`.
#[derive(Clone, Copy)]
struct Interval {
    lo: usize,
    hi: usize,
    cell: usize,
}

impl Interval {
    fn overlaps(&self, o: &Interval) -> bool {
        self.lo <= o.hi && o.lo <= self.hi
    }
}

/// A cell: its first column, one interval per column, and the last step of
/// each boundary (-1, 0, +1) for the vertex test.
struct Cell {
    x0: usize,
    rows: Vec<(usize, usize)>,
    turn: [i64; 2],
}

/// The decomposition of one slice.
struct Decomposition {
    /// Intervals of column `x` are `intervals[starts[x]..starts[x + 1]]`.
    starts: Vec<usize>,
    intervals: Vec<Interval>,
    cells: Vec<Cell>,
    /// Adjacent cells `(left, right)` and the boundary's overlap along y.
    boundaries: Vec<(usize, usize, usize, usize, usize)>,
}

impl Decomposition {
    /// The sweep along x over layer `z` of the lattice.
    fn sweep(lattice: &Lattice, z: usize) -> Self {
        let [nx, ny, _] = lattice.dims;
        let mut d = Self { starts: vec![0], intervals: Vec::new(), cells: Vec::new(), boundaries: Vec::new() };
        for x in 0..nx {
            let prev = d.starts[x.saturating_sub(1)]..d.starts[x];
            let here = d.intervals.len();
            let mut y = 0;
            while y < ny {
                if !lattice.free([x, y, z]) {
                    y += 1;
                    continue;
                }
                let lo = y;
                while y + 1 < ny && lattice.free([x, y + 1, z]) {
                    y += 1;
                }
                d.intervals.push(Interval { lo, hi: y, cell: usize::MAX });
                y += 1;
            }
            let cur = here..d.intervals.len();
            for i in cur.clone() {
                let iv = d.intervals[i];
                let touching: Vec<usize> = if x == 0 { Vec::new() } else { prev.clone().filter(|&p| d.intervals[p].overlaps(&iv)).collect() };
                let continues = match touching[..] {
                    [p] => {
                        let pv = d.intervals[p];
                        let alone = cur.clone().filter(|&c| pv.overlaps(&d.intervals[c])).count() == 1;
                        alone && d.smooth(pv, iv)
                    }
                    _ => false,
                };
                let cell = if continues {
                    let c = d.intervals[touching[0]].cell;
                    let (plo, phi) = *d.cells[c].rows.last().expect("a cell has a column");
                    let steps = [iv.lo as i64 - plo as i64, iv.hi as i64 - phi as i64];
                    let cellref = &mut d.cells[c];
                    for k in 0..2 {
                        if steps[k] != 0 {
                            cellref.turn[k] = steps[k].signum();
                        }
                    }
                    cellref.rows.push((iv.lo, iv.hi));
                    c
                } else {
                    d.cells.push(Cell { x0: x, rows: vec![(iv.lo, iv.hi)], turn: [0, 0] });
                    let c = d.cells.len() - 1;
                    for &p in &touching {
                        let pv = d.intervals[p];
                        d.boundaries.push((pv.cell, c, x, pv.lo.max(iv.lo), pv.hi.min(iv.hi)));
                    }
                    c
                };
                d.intervals[i].cell = cell;
            }
            d.starts.push(d.intervals.len());
        }
        d
    }

    /// Whether interval `iv` can continue the cell of `pv` in the next
    /// column: each boundary moves by at most one voxel and not against its
    /// last move.
    fn smooth(&self, pv: Interval, iv: Interval) -> bool {
        let turn = self.cells[pv.cell].turn;
        let steps = [iv.lo as i64 - pv.lo as i64, iv.hi as i64 - pv.hi as i64];
        (0..2).all(|k| steps[k].abs() <= 1 && (steps[k] == 0 || turn[k] == 0 || steps[k] == turn[k]))
    }

    /// The cell holding voxel column `x`, row `y`, if free.
    fn cell_at(&self, x: usize, y: usize) -> Option<usize> {
        self.intervals[self.starts[x]..self.starts[x + 1]].iter().find(|iv| iv.lo <= y && y <= iv.hi).map(|iv| iv.cell)
    }

    /// The legs of the graph: each cell's midpoint (node `mid_of + cell`)
    /// to the midpoints of its boundaries (`bound_of + k`), the start (0)
    /// and the goal over the slice (1) to the boundaries and midpoint of
    /// their cells `cs`, `cg`, and to each other in one cell.
    fn legs(&self, cs: usize, cg: usize, mid_of: usize, bound_of: usize) -> Vec<(usize, usize)> {
        let mut legs: Vec<(usize, usize)> = Vec::new();
        for (k, &(a, b, ..)) in self.boundaries.iter().enumerate() {
            legs.push((mid_of + a, bound_of + k));
            legs.push((bound_of + k, mid_of + b));
            for (node, cell) in [(0, cs), (1, cg)] {
                if cell == a || cell == b {
                    legs.push((node, bound_of + k));
                }
            }
        }
        legs.push((0, mid_of + cs));
        legs.push((1, mid_of + cg));
        if cs == cg {
            legs.push((0, 1));
        }
        legs
    }
}

crate::planner! {
    pub struct Trapezoidal |_seed| {
        pub params: TrapezoidalParams,
        last: TrapezoidalStats,
    }
    "trapezoidal", "Trapezoidal", Baseline,
    "cells of the horizontal slice at the vehicle's altitude swept along x, BFS over their \
     adjacency, path through cell and boundary midpoints (thesis sec. 3.1.3)",
    &[("Shorten", "shorten")]
}

/// The thesis' BFS over the adjacency graph from node 0 (the start) to
/// node 1 (the goal over the slice): the nodes of the route, or None.
fn breadth_first(adjacency: &[Vec<usize>], stats: &mut PlanStats) -> Option<Vec<usize>> {
    let mut parent = vec![usize::MAX; adjacency.len()];
    parent[0] = 0;
    let mut queue = VecDeque::from([0usize]);
    while let Some(u) = queue.pop_front() {
        stats.expanded += 1;
        if u == 1 {
            break;
        }
        for &v in &adjacency[u] {
            if parent[v] == usize::MAX {
                parent[v] = u;
                queue.push_back(v);
            }
        }
    }
    if parent[1] == usize::MAX {
        return None;
    }
    let mut nodes = vec![1];
    while *nodes.last().expect("the goal") != 0 {
        nodes.push(parent[*nodes.last().expect("a node")]);
    }
    nodes.reverse();
    Some(nodes)
}

impl Planner for Trapezoidal {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let started = Instant::now();
        let mut stats = PlanStats::default();
        self.last = TrapezoidalStats::default();
        let (lattice, s, t) = endpoints_or_failure(world, start, goal, started)?;
        let grid = lattice.grid;
        let (sv, tv) = (lattice.coords(s), lattice.coords(t));
        let z = sv[2];
        // The goal's point over the slice, at the vehicle's altitude.
        let above = Vec3::new(goal.x, goal.y, start.z);
        let d = Decomposition::sweep(&lattice, z);
        self.last.slice_z = start.z;
        self.last.cells = d.cells.len();
        stats.sampling_s = secs(started);
        let (Some(cs), Some(cg)) = (d.cell_at(sv[0], sv[1]), d.cell_at(tv[0], tv[1])) else {
            let reason = format!("the goal's column is blocked in the slice at the vehicle's altitude ({:.2} m)", start.z);
            return Err(failure(reason, stats, started));
        };
        // Graph nodes: start, goal over the slice, cell midpoints, boundary midpoints.
        let res = grid.resolution;
        let at = |x: f64, y: f64| Vec3::new(grid.origin.x + x * res, grid.origin.y + y * res, start.z);
        let mut points = vec![start, above];
        let mid_of = points.len();
        points.extend(d.cells.iter().map(|c| {
            let (lo, hi) = c.rows[c.rows.len() / 2];
            at((c.x0 + c.rows.len() / 2) as f64 + 0.5, (lo + hi + 1) as f64 / 2.0)
        }));
        let bound_of = points.len();
        points.extend(d.boundaries.iter().map(|&(_, _, x, lo, hi)| at(x as f64, (lo + hi + 1) as f64 / 2.0)));
        let mut adjacency = vec![Vec::new(); points.len()];
        for (a, b) in d.legs(cs, cg, mid_of, bound_of) {
            stats.edges_tried += 1;
            if world.segment_free(points[a], points[b]) {
                stats.edges_kept += 1;
                adjacency[a].push(b);
                adjacency[b].push(a);
            }
        }
        stats.nodes = points.len();
        let route = breadth_first(&adjacency, &mut stats);
        stats.search_s = secs(started) - stats.sampling_s;
        let Some(nodes) = route else {
            return Err(failure("no way through the cells at the vehicle's altitude", stats, started));
        };
        self.last.cells_crossed = 1 + nodes.iter().filter(|&&n| n >= bound_of).count();
        let mut path: Vec<Vec3> = nodes.iter().map(|&n| points[n]).collect();
        // A vehicle standing on a boundary midpoint is that node too: a
        // zero-length first leg would make P(2) the vehicle's own position.
        path.dedup();
        if above != goal || path.len() == 1 {
            path.push(goal);
        }
        let path = if self.params.shorten { shorten(world, &path) } else { path };
        checked(world, path, stats, started)
    }

    reports_last!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::FromParams;
    use crate::planner::testing::box_world;

    #[test]
    fn a_box_in_the_open_makes_four_cells() {
        let world = box_world(&[([6, 6, 0], [4, 4, 8])]);
        let lattice = Lattice::new(&world).unwrap();
        let d = Decomposition::sweep(&lattice, 3);
        assert_eq!(d.cells.len(), 4);
        let pairs: Vec<(usize, usize)> = d.boundaries.iter().map(|b| (b.0, b.1)).collect();
        assert_eq!(pairs, vec![(0, 1), (0, 2), (1, 3), (2, 3)]);
        let mut p = Trapezoidal::new(TrapezoidalParams::default(), 0).unwrap();
        let (s, g) = (Vec3::new(1.5, 8.0, 3.5), Vec3::new(14.5, 8.0, 2.2));
        let plan = p.plan(s, g, &world).unwrap();
        // start, boundary, cell midpoint, boundary, goal over the slice, goal.
        assert_eq!(plan.path.len(), 6, "{:?}", plan.path);
        assert_eq!(p.last.cells_crossed, 3);
        assert!(plan.path[..5].iter().all(|q| q.z == 3.5));
        assert_eq!(*plan.path.last().unwrap(), g);
    }

    #[test]
    fn a_wall_without_a_gap_at_this_altitude_is_a_clean_failure() {
        // A full wall across x = 8 but for a hole high up (z 6-7).
        let world = box_world(&[([8, 0, 0], [1, 16, 6])]);
        let mut p = Trapezoidal::new(TrapezoidalParams::default(), 0).unwrap();
        let e = p.plan(Vec3::new(2.5, 8.5, 2.5), Vec3::new(13.5, 8.5, 2.5), &world).unwrap_err();
        assert_eq!(e.reason, "no way through the cells at the vehicle's altitude");
        assert!(p.plan(Vec3::new(2.5, 8.5, 6.5), Vec3::new(13.5, 8.5, 2.5), &world).is_ok());
    }
}
