//! The boxes the planners check against when they plan on clusters.
//!
//! The thesis' reading is one box per cluster (its extreme points), inflated
//! by the vehicle radius. One box per face closes any opening inside the
//! face: a wall seen around a window is one face whose box spans the window.
//! [`face_rectangles`] is the option next to it: each cluster is cut, in its
//! own face frame, into rectangles that cover only its points, so a wall
//! with a window becomes the pieces around the window.

use super::{dot, P};

/// An oriented box: rows of `axes` are its unit axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceBox {
    pub center: P,
    pub half_extents: P,
    pub axes: [P; 3],
}

/// A rectangle of cells in one face frame, growing row by row.
#[derive(Clone, Copy, Debug)]
struct Rect {
    u0: i64,
    u1: i64,
    v0: i64,
    v1: i64,
    w_lo: f64,
    w_hi: f64,
}

/// Cover each cluster's points with boxes in the cluster's face frame (see
/// [`face_frame`]; `axes[c]` are the rows of its box's axes, the last its
/// normal). The points are
/// projected onto the face plane and binned into square cells of side
/// `cell` (a voxel, so cells and voxels coincide on lattice-aligned faces);
/// each row of cells (along the first axis) is cut into runs of occupied
/// cells, bridging gaps of at most `bridge` cells; a run extends the
/// rectangle of the previous row whose ends are within `slack` cells of its
/// own, else it starts a rectangle. Each rectangle becomes a box that covers
/// its cells and, along the normal, its points' span plus half a cell each
/// side. With `bridge = slack = 0` the boxes cover exactly the occupied
/// cells. Points with a negative label are ignored.
pub fn face_rectangles(pts: &[P], labels: &[i64], axes: &[[P; 3]], cell: f64, bridge: i64, slack: i64) -> Vec<FaceBox> {
    assert_eq!(pts.len(), labels.len(), "one label per point");
    let m = axes.len();
    let (start, members) = crate::clustering::members_by_label(labels, m);
    let mut out = Vec::new();
    let mut cells: Vec<(i64, i64, f64)> = Vec::new();
    for c in 0..m {
        let idx = &members[start[c]..start[c + 1]];
        if idx.is_empty() {
            continue;
        }
        let [a, b, n] = face_frame(axes[c]);
        let (mut u_min, mut v_min) = (f64::INFINITY, f64::INFINITY);
        for &i in idx {
            u_min = u_min.min(dot(pts[i], a));
            v_min = v_min.min(dot(pts[i], b));
        }
        // cells centred on the lowest point: lattice points fall on cell centres
        cells.clear();
        cells.extend(idx.iter().map(|&i| {
            let p = pts[i];
            (((dot(p, b) - v_min) / cell).round() as i64, ((dot(p, a) - u_min) / cell).round() as i64, dot(p, n))
        }));
        cells.sort_unstable_by(|x, y| (x.0, x.1).cmp(&(y.0, y.1)));
        let rects = merge_rows(&cells, bridge, slack);
        let (u_lo, v_lo) = (u_min - 0.5 * cell, v_min - 0.5 * cell);
        for r in rects {
            let cu = u_lo + 0.5 * (r.u0 + r.u1 + 1) as f64 * cell;
            let cv = v_lo + 0.5 * (r.v0 + r.v1 + 1) as f64 * cell;
            let cw = 0.5 * (r.w_lo + r.w_hi);
            out.push(FaceBox {
                center: [0, 1, 2].map(|k| cu * a[k] + cv * b[k] + cw * n[k]),
                half_extents: [
                    0.5 * (r.u1 - r.u0 + 1) as f64 * cell,
                    0.5 * (r.v1 - r.v0 + 1) as f64 * cell,
                    0.5 * (r.w_hi - r.w_lo) + 0.5 * cell,
                ],
                axes: [a, b, n],
            });
        }
    }
    out
}

/// The frame a cluster is cut in, from its box's axes (rows; the last is the
/// face normal). The rows of cells follow the layers of the map: a face that
/// is not horizontal is cut along its horizontal direction, then up the
/// face (its box's in-plane axes tilt whenever its points are uneven, e.g.
/// around a window); a horizontal face keeps its box's axes.
fn face_frame(axes: [P; 3]) -> [P; 3] {
    let n = axes[2];
    // z x n: horizontal, in the face plane
    let h = [-n[1], n[0], 0.0];
    let lh = dot(h, h).sqrt();
    if lh < 0.5 {
        return axes;
    }
    let u = h.map(|x| x / lh);
    let v = [n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]];
    [u, v, n]
}

/// Rectangles of the cells `(row, column, normal coordinate)`, sorted by
/// row then column.
fn merge_rows(cells: &[(i64, i64, f64)], bridge: i64, slack: i64) -> Vec<Rect> {
    let mut done: Vec<Rect> = Vec::new();
    // rectangles that reached the previous row, and those reaching this one
    let mut open: Vec<Rect> = Vec::new();
    let mut grown: Vec<Rect> = Vec::new();
    let mut k = 0;
    while k < cells.len() {
        let row = cells[k].0;
        // this row's runs
        while k < cells.len() && cells[k].0 == row {
            let (u0, mut u1) = (cells[k].1, cells[k].1);
            let (mut w_lo, mut w_hi) = (cells[k].2, cells[k].2);
            k += 1;
            while k < cells.len() && cells[k].0 == row && cells[k].1 - u1 <= bridge + 1 {
                u1 = cells[k].1;
                w_lo = w_lo.min(cells[k].2);
                w_hi = w_hi.max(cells[k].2);
                k += 1;
            }
            let fits = open
                .iter()
                .position(|r| r.v1 == row - 1 && (r.u0 - u0).abs() <= slack && (r.u1 - u1).abs() <= slack);
            let rect = match fits {
                Some(j) => {
                    let r = open.swap_remove(j);
                    Rect { u0: r.u0.min(u0), u1: r.u1.max(u1), v0: r.v0, v1: row, w_lo: r.w_lo.min(w_lo), w_hi: r.w_hi.max(w_hi) }
                }
                None => Rect { u0, u1, v0: row, v1: row, w_lo, w_hi },
            };
            grown.push(rect);
        }
        // rectangles no run of this row continued are finished
        done.append(&mut open);
        std::mem::swap(&mut open, &mut grown);
    }
    done.append(&mut open);
    done
}

#[cfg(test)]
mod tests {
    use super::*;

    const AXES: [P; 3] = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]];

    /// Voxel centres (0.1 m) of a wall in the plane y = 0.05, x and z cells
    /// 0..nx, 0..nz, minus the window cells.
    fn wall(nx: i64, nz: i64, window: impl Fn(i64, i64) -> bool) -> Vec<P> {
        let mut p = Vec::new();
        for z in 0..nz {
            for x in 0..nx {
                if !window(x, z) {
                    p.push([(x as f64 + 0.5) * 0.1, 0.05, (z as f64 + 0.5) * 0.1]);
                }
            }
        }
        p
    }

    fn covers(b: &FaceBox, p: P) -> bool {
        let d = [0, 1, 2].map(|k| p[k] - b.center[k]);
        (0..3).all(|a| dot(d, b.axes[a]).abs() <= b.half_extents[a] + 1e-9)
    }

    #[test]
    fn full_wall_is_one_box_covering_its_voxels() {
        let p = wall(20, 10, |_, _| false);
        let b = face_rectangles(&p, &vec![0; p.len()], &[AXES], 0.1, 0, 0);
        assert_eq!(b.len(), 1);
        let h = b[0].half_extents;
        assert!((h[0] - 1.0).abs() < 1e-9 && (h[1] - 0.5).abs() < 1e-9 && (h[2] - 0.05).abs() < 1e-9, "{h:?}");
        assert!((b[0].center[0] - 1.0).abs() < 1e-9 && (b[0].center[2] - 0.5).abs() < 1e-9);
    }

    #[test]
    fn window_stays_open() {
        let hole = |x: i64, z: i64| (8..12).contains(&x) && (3..7).contains(&z);
        let p = wall(20, 10, hole);
        let b = face_rectangles(&p, &vec![0; p.len()], &[AXES], 0.1, 0, 0);
        // below, left, right, above the window
        assert_eq!(b.len(), 4);
        for &q in &p {
            assert!(b.iter().any(|bx| covers(bx, q)), "{q:?} uncovered");
        }
        for x in 8..12 {
            for z in 3..7 {
                let q = [(x as f64 + 0.5) * 0.1, 0.05, (z as f64 + 0.5) * 0.1];
                assert!(!b.iter().any(|bx| covers(bx, q)), "window cell {x},{z} covered");
            }
        }
    }

    #[test]
    fn tilted_box_axes_cut_along_the_layers() {
        // in-plane axes 20 degrees off, as PCA gives for a wall with an
        // off-centre window: the cut still follows the layers
        let (c, s) = (20f64.to_radians().cos(), 20f64.to_radians().sin());
        let tilted = [[c, 0.0, s], [-s, 0.0, c], [0.0, -1.0, 0.0]];
        let hole = |x: i64, z: i64| (8..12).contains(&x) && (3..7).contains(&z);
        let p = wall(20, 10, hole);
        let b = face_rectangles(&p, &vec![0; p.len()], &[tilted], 0.1, 0, 0);
        assert_eq!(b.len(), 4);
        assert!(b.iter().all(|bx| bx.axes[0] == [1.0, 0.0, 0.0]), "{b:?}");
    }

    #[test]
    fn bridge_and_slack_close_small_gaps() {
        // a one-cell hole, and a row one cell shorter
        let p = wall(20, 10, |x, z| (x == 5 && z == 2) || (x == 19 && z == 7));
        let exact = face_rectangles(&p, &vec![0; p.len()], &[AXES], 0.1, 0, 0);
        assert!(exact.len() > 1);
        let merged = face_rectangles(&p, &vec![0; p.len()], &[AXES], 0.1, 1, 1);
        assert_eq!(merged.len(), 1);
    }

    #[test]
    fn clusters_are_boxed_apart_and_dropped_points_ignored() {
        let mut p = wall(10, 3, |_, _| false);
        let n = p.len();
        p.extend(wall(10, 3, |_, _| false).iter().map(|q| [q[0] + 5.0, q[1], q[2]]));
        p.push([50.0, 50.0, 50.0]);
        let mut labels = vec![0; n];
        labels.extend(vec![1; n]);
        labels.push(-1);
        let b = face_rectangles(&p, &labels, &[AXES, AXES], 0.1, 0, 0);
        assert_eq!(b.len(), 2);
        assert!(!b.iter().any(|bx| covers(bx, [50.0, 50.0, 50.0])));
    }
}
