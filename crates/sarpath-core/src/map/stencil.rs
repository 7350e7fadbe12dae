//! Which planning voxels an occupied map cell blocks: a precomputed
//! stencil for a whole cell, and the exact runs for a box inside a cell
//! (`Clearance::Exact`, the box of the returns that fell in it).
//!
//! Both come as runs along x, one per `(dy, dz)` row, so that a caller
//! updates one run of counts and one word of the grid's bits at a time.

use crate::geometry::Vec3;
use crate::world::Clearance;

use super::bricks::SIDE;
use super::MapError;

/// Slack against rounding in the exact test (voxel units squared).
const EPS: f64 = 1e-9;

/// The cells within reach of a voxel centre: for each row `(dy, dz)`, the
/// half width of its run about `dx = 0`.
#[derive(Clone, Debug)]
pub(super) struct Stencil {
    /// `-1` where the row is empty; `(2 margin + 1)^2` rows, dy fastest.
    pub half_widths: Vec<i32>,
    pub margin: i32,
    /// Cells in the whole stencil.
    pub cells: u16,
    /// `Clearance::Exact`: the squared radius in voxels (`exact_radius2`),
    /// for the runs of boxes inside cells.
    pub exact_r2: Option<f64>,
}

impl Stencil {
    /// `Clearance::Centre`: the cells within `reach` of the voxel centre.
    /// `Clearance::Exact`: the cells within `radius` of some point of the
    /// voxel (the runs `exact_run` gives a whole cell).
    pub fn new(clearance: Clearance, reach: f64, resolution: f64, radius: f64) -> Result<Self, MapError> {
        let exact_r2 = (clearance == Clearance::Exact).then(|| exact_radius2(radius, resolution));
        let margin = match clearance {
            Clearance::Centre => (reach / resolution + 0.5).ceil() as i32,
            Clearance::Exact => (radius / resolution).ceil() as i32 + 1,
        };
        let side = 2 * margin + 1;
        let mut half_widths = vec![-1; (side * side) as usize];
        let mut cells = 0u64;
        let within = |x: i32, y: i32, z: i32| {
            let gap = Vec3::new(x as f64, y as f64, z as f64).abs() - Vec3::splat(0.5);
            gap.max(Vec3::ZERO).length() * resolution <= reach
        };
        for dz in -margin..=margin {
            for dy in -margin..=margin {
                let w = match clearance {
                    // The gap grows with |dx|: the row is one run about dx = 0.
                    Clearance::Centre => (0..=margin).take_while(|&dx| within(dx, dy, dz)).last().map_or(-1, |w| w),
                    // A whole cell's run is symmetric: ceil(-1 - w) = -floor(1 + w).
                    Clearance::Exact => exact_run(WHOLE, exact_r2.unwrap_or_default(), dy, dz).map_or(-1, |(_, hi)| hi),
                };
                half_widths[((dz + margin) * side + dy + margin) as usize] = w;
                cells += (2 * w + 1).max(0) as u64;
            }
        }
        // A count never exceeds the stencil's size.
        let cells = u16::try_from(cells).map_err(|_| MapError::StencilTooLarge { radius, resolution, cells })?;
        Ok(Self { half_widths, margin, cells, exact_r2 })
    }

    /// The voxels within reach of cell `c` (voxel coordinates; it may lie
    /// outside the grid), as runs along x each inside one brick of counts:
    /// `row(first voxel, length)`.
    pub fn rows(&self, c: [i32; 3], dims: [usize; 3], row: impl FnMut([usize; 3], usize)) {
        let (m, side) = (self.margin, 2 * self.margin + 1);
        let run = |dy: i32, dz: i32| {
            let w = self.half_widths[((dz + m) * side + dy + m) as usize];
            [(w >= 0).then_some((-w, w)), None]
        };
        for_runs(c, m, dims, run, row);
    }
}

/// A whole cell as a box in its own cell units.
pub(super) const WHOLE: ([f64; 3], [f64; 3]) = ([0.0; 3], [1.0; 3]);

/// `(radius / resolution)^2` with the exact test's slack.
fn exact_radius2(radius: f64, resolution: f64) -> f64 {
    (radius / resolution).powi(2) + EPS
}

/// The run of voxels `dx` (offsets from the cell) of row `(dy, dz)` that
/// have a point within `sqrt(r2)` (voxel units) of the box `(lo, hi)`, in
/// units of the cell with its minimum corner at 0: voxel `d` spans
/// `[d, d + 1]` on each axis. `None` for an empty row.
pub(super) fn exact_run((lo, hi): ([f64; 3], [f64; 3]), r2: f64, dy: i32, dz: i32) -> Option<(i32, i32)> {
    let gap = |a: usize, d: i32| (lo[a] - (d as f64 + 1.0)).max(d as f64 - hi[a]).max(0.0);
    let rest = r2 - gap(1, dy).powi(2) - gap(2, dz).powi(2);
    if rest < 0.0 {
        return None;
    }
    let w = rest.sqrt();
    Some(((lo[0] - 1.0 - w).ceil() as i32, (hi[0] + w).floor() as i32))
}

/// The voxels a box inside a cell blocks that a smaller one `old` in it
/// does not, row `(dy, dz)`: up to two runs, either side of `old`'s.
pub(super) fn grown_runs(old: Option<(i32, i32)>, new: Option<(i32, i32)>) -> [Option<(i32, i32)>; 2] {
    match (old, new) {
        (_, None) => [None, None],
        (None, new) => [new, None],
        (Some((a0, a1)), Some((b0, b1))) => [(b0 < a0).then_some((b0, a0 - 1)), (a1 < b1).then_some((a1 + 1, b1))],
    }
}

/// The runs `run(dy, dz)` (x offsets, inclusive; up to two a row) about
/// cell `c` within `margin` rows of it, clipped to the grid and split at
/// the bricks of counts: `row(first voxel, length)`, brick by brick, so
/// that consecutive rows share a brick.
pub(super) fn for_runs(
    c: [i32; 3],
    margin: i32,
    dims: [usize; 3],
    run: impl Fn(i32, i32) -> [Option<(i32, i32)>; 2],
    mut row: impl FnMut([usize; 3], usize),
) {
    let dims = dims.map(|d| d as i32);
    let lo = [0, 1, 2].map(|a| (c[a] - margin).max(0));
    let hi = [0, 1, 2].map(|a| (c[a] + margin).min(dims[a] - 1));
    if (0..3).any(|a| lo[a] > hi[a]) {
        return;
    }
    let b = SIDE as i32;
    for bz in (lo[2] / b)..=(hi[2] / b) {
        for by in (lo[1] / b)..=(hi[1] / b) {
            for bx in (lo[0] / b)..=(hi[0] / b) {
                let (x_lo, x_hi) = (lo[0].max(bx * b), hi[0].min(bx * b + b - 1));
                for z in lo[2].max(bz * b)..=hi[2].min(bz * b + b - 1) {
                    for y in lo[1].max(by * b)..=hi[1].min(by * b + b - 1) {
                        for (r0, r1) in run(y - c[1], z - c[2]).into_iter().flatten() {
                            let (x0, x1) = (x_lo.max(c[0] + r0), x_hi.min(c[0] + r1));
                            if x0 <= x1 {
                                row([x0 as usize, y as usize, z as usize], (x1 - x0 + 1) as usize);
                            }
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Whether voxel `d` (offsets from the cell) has a point within
    /// `radius` of the box, by the distance between the two boxes.
    fn touches(b: ([f64; 3], [f64; 3]), d: [i32; 3], radius: f64) -> bool {
        let gap: f64 = (0..3)
            .map(|a| (b.0[a] - (d[a] as f64 + 1.0)).max(d[a] as f64 - b.1[a]).max(0.0).powi(2))
            .sum();
        gap.sqrt() <= radius + 1e-9
    }

    #[test]
    fn the_exact_stencil_is_the_cells_a_voxel_s_points_come_within_the_radius_of() {
        for (radius, res) in [(0.3, 0.08), (0.3, 0.1), (0.5, 0.1), (0.0, 0.1), (0.25, 0.05)] {
            let s = Stencil::new(Clearance::Exact, 0.0, res, radius).unwrap();
            let (m, side) = (s.margin, 2 * s.margin + 1);
            let mut count = 0;
            for dz in -m - 1..=m + 1 {
                for dy in -m - 1..=m + 1 {
                    for dx in -m - 1..=m + 1 {
                        let inside = dz.abs() <= m && dy.abs() <= m && {
                            let w = s.half_widths[((dz + m) * side + dy + m) as usize];
                            dx.abs() <= w
                        };
                        assert_eq!(inside, touches(WHOLE, [dx, dy, dz], radius / res), "{radius} {res} {dx} {dy} {dz}");
                        count += inside as u32;
                    }
                }
            }
            assert_eq!(count, s.cells as u32);
        }
    }

    #[test]
    fn exact_blocks_less_than_the_centre_rule_and_more_than_the_radius() {
        // A wall face: the centre rule blocks voxels whose centre is within
        // radius + half diagonal; the exact one those with a point within
        // the radius.
        let (radius, res) = (0.3, 0.08);
        let reach = radius + 0.5 * res * 3f64.sqrt();
        let centre = Stencil::new(Clearance::Centre, reach, res, radius).unwrap();
        let exact = Stencil::new(Clearance::Exact, 0.0, res, radius).unwrap();
        let w = |s: &Stencil| s.half_widths[((s.margin) * (2 * s.margin + 1) + s.margin) as usize];
        assert_eq!((w(&centre), w(&exact)), (5, 4));
        assert!(exact.cells < centre.cells);
    }

    proptest! {
        #[test]
        fn a_box_s_runs_are_the_voxels_within_the_radius_of_it(
            lo in prop::array::uniform3(0u8..=16), size in prop::array::uniform3(0u8..=16),
            radius in 0.0f64..4.0,
        ) {
            let lo_f = lo.map(|q| q as f64 / 16.0);
            let hi_f = [0, 1, 2].map(|a| (lo[a] + size[a]).min(16) as f64 / 16.0);
            let b = (lo_f, hi_f);
            let r2 = radius * radius + 1e-9;
            let m = radius.ceil() as i32 + 1;
            for dz in -m - 1..=m + 1 {
                for dy in -m - 1..=m + 1 {
                    let run = exact_run(b, r2, dy, dz);
                    for dx in -m - 1..=m + 1 {
                        let inside = run.is_some_and(|(a, z)| (a..=z).contains(&dx));
                        prop_assert_eq!(inside, touches(b, [dx, dy, dz], radius), "{:?}", [dx, dy, dz]);
                    }
                }
            }
        }
    }
}
