use super::lattice::*;
use super::searches::*;
use super::*;
use crate::world::CollisionWorld;
use crate::path::{polyline_length, tighten};
use crate::planner::testing::{box_world, boxes};
use proptest::prelude::*;

fn grid(dims: [usize; 3], occ: &[[usize; 3]]) -> VoxelGrid {
    VoxelGrid::from_voxels(dims, Vec3::ZERO, 1.0, occ).unwrap()
}

#[test]
fn straight_and_diagonal_costs() {
    let g = grid([10, 10, 10], &[]);
    assert!((astar(&g, [0, 0, 0], [9, 0, 0]).unwrap().cost - 9.0).abs() < 1e-12);
    assert!((astar(&g, [0, 0, 0], [3, 3, 3]).unwrap().cost - 3.0 * SQRT3).abs() < 1e-12);
    let c = astar(&g, [0, 0, 0], [5, 2, 1]).unwrap().cost;
    assert!((c - octile([0, 0, 0], [5, 2, 1])).abs() < 1e-12);
}

#[test]
fn no_corner_cutting() {
    // (0,0,0) -> (1,1,0) diagonally needs (1,0,0) and (0,1,0) free.
    let g = grid([2, 2, 1], &[[1, 0, 0]]);
    assert!((astar(&g, [0, 0, 0], [1, 1, 0]).unwrap().cost - 2.0).abs() < 1e-12);
    // Two blocked corners: the diagonal squeezes between them; not allowed.
    let g = grid([2, 2, 1], &[[1, 0, 0], [0, 1, 0]]);
    assert_eq!(astar(&g, [0, 0, 0], [1, 1, 0]).unwrap_err(), SearchError::NoPath);
    assert!(!connected(&g, [0, 0, 0], [1, 1, 0]).unwrap());
    // A 3-axis move needs all 6 mixed voxels.
    let g = grid([2, 2, 2], &[[0, 1, 1]]);
    let p = astar(&g, [0, 0, 0], [1, 1, 1]).unwrap();
    assert!((p.cost - (1.0 + SQRT2)).abs() < 1e-12, "{}", p.cost);
}

#[test]
fn wall_with_hole_and_shortening() {
    let mut occ = Vec::new();
    for z in 0..5 {
        for y in 0..20 {
            if !(15..18).contains(&y) {
                occ.push([10, y, z]);
            }
        }
    }
    let g = grid([20, 20, 5], &occ);
    let p = plan(&g, Vec3::new(2.5, 2.5, 2.5), Vec3::new(17.5, 2.5, 2.5)).unwrap();
    assert!(p.length <= p.astar_length + 1e-9);
    assert!(p.length < p.astar_length - 0.5, "{} vs {}", p.length, p.astar_length);
    for w in p.path.windows(2) {
        assert!(g.segment_free(w[0], w[1]));
    }
    assert!(p.path.len() >= 3);
    let walled: Vec<_> = (0..5).flat_map(|z| (0..20).map(move |y| [10, y, z])).collect();
    let g = grid([20, 20, 5], &walled);
    assert!(matches!(plan(&g, Vec3::new(2.5, 2.5, 2.5), Vec3::new(17.5, 2.5, 2.5)), Err(SearchError::NoPath)));
    assert!(!connected(&g, [2, 2, 2], [17, 2, 2]).unwrap());
    assert_eq!(component_size(&g, [2, 2, 2]).unwrap(), 10 * 20 * 5);
    let part = component(&g, [2, 2, 2]).unwrap();
    assert_eq!(part.iter().filter(|&&c| c).count(), 10 * 20 * 5);
    assert!(part[index([9, 19, 4], g.dims)] && !part[index([10, 0, 0], g.dims)] && !part[index([17, 2, 2], g.dims)]);
}

#[test]
fn endpoint_errors() {
    let g = grid([4, 4, 4], &[[1, 1, 1]]);
    assert!(matches!(astar(&g, [1, 1, 1], [0, 0, 0]), Err(SearchError::Occupied { what: "start", .. })));
    assert!(matches!(astar(&g, [0, 0, 0], [4, 0, 0]), Err(SearchError::OutsideGrid { what: "goal", .. })));
    assert!(matches!(plan(&g, Vec3::splat(0.5), Vec3::splat(9.0)), Err(SearchError::OutsideGrid { .. })));
}

/// The moves out of voxel index `i` with their costs in u64 nano-voxels,
/// for the `pathfinding` crate's searches.
fn successors(cells: &[u8], dims: [usize; 3], mv: &[Move], i: usize) -> Vec<(usize, u64)> {
    let v = coords(i, dims);
    mv.iter()
        .filter_map(|m| can_move(cells, dims, v, i, m).map(|j| (j, (m.cost * 1e9).round() as u64)))
        .collect()
}

/// Dijkstra of the `pathfinding` crate over the same move model, in
/// integer-free f64 costs scaled to u64 nano-voxels.
fn oracle(g: &VoxelGrid, s: [usize; 3], t: [usize; 3]) -> Option<f64> {
    let mv = moves(g.dims);
    let dims = g.dims;
    let cells = g.occupancy_xyz();
    pathfinding::directed::dijkstra::dijkstra(
        &index(s, dims),
        |&i| successors(&cells, dims, &mv, i),
        |&i| i == index(t, dims),
    )
    .map(|(_, c)| c as f64 / 1e9)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn neighbours_read_by_the_word_are_those_read_one_by_one(
        extent in prop::array::uniform3(0.3f64..2.6),
        shift in prop::array::uniform3(-0.09f64..0.09),
        occupied in prop::collection::vec(prop::array::uniform3(0usize..27), 0..400),
    ) {
        let mut g = crate::world::grid::tests::off_lattice(shift, extent);
        let dims = g.dims;
        for v in occupied.iter().filter(|v| (0..3).all(|a| v[a] < dims[a])) {
            g.set_occupied(*v, true);
        }
        let lattice = Lattice::new(&g).unwrap();
        for z in 0..dims[2] {
            for y in 0..dims[1] {
                for x in 0..dims[0] {
                    let v = [x, y, z];
                    if lattice.free(v) {
                        let interior = (0..3).all(|a| v[a] > lattice.lo[a] && v[a] + 1 < lattice.hi[a]);
                        prop_assert_eq!(lattice.free_neighbours(v), lattice.free_neighbours_one_by_one(v, interior));
                    }
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(150))]
    #[test]
    fn astar_optimal_shortening_safe(
        b in boxes(),
        s in prop::array::uniform3(0usize..16),
        t in prop::array::uniform3(0usize..16),
        frac in prop::array::uniform3(0.01f64..0.99),
    ) {
        let (s, t) = ([s[0], s[1], s[2] % 8], [t[0], t[1], t[2] % 8]);
        let g = box_world(&b);
        let free = |v: [usize; 3]| !g.occupied(v);
        prop_assume!(free(s) && free(t));
        let found = astar(&g, s, t);
        let reach = connected(&g, s, t).unwrap();
        let best = oracle(&g, s, t);
        prop_assert_eq!(found.is_ok(), reach);
        prop_assert_eq!(component(&g, s).unwrap()[index(t, g.dims)], reach);
        prop_assert_eq!(best.is_some(), reach);
        if let Ok(p) = found {
            prop_assert!((p.cost - best.unwrap()).abs() < 1e-6, "{} vs {:?}", p.cost, best);
            // Points anywhere inside the endpoint voxels.
            let pa = g.center(s) + (Vec3::from_array(frac) - Vec3::splat(0.5));
            let pb = g.center(t) - (Vec3::from_array(frac) - Vec3::splat(0.5));
            let pl = plan(&g, pa, pb).unwrap();
            prop_assert!(pl.length <= pl.astar_length + 1e-9);
            prop_assert!((pl.astar_cost - p.cost).abs() < 1e-9);
            prop_assert_eq!(pl.path[0], pa);
            prop_assert_eq!(*pl.path.last().unwrap(), pb);
            for w in pl.astar_path.windows(2) {
                prop_assert!(g.segment_free(w[0], w[1]));
            }
            for w in pl.path.windows(2) {
                prop_assert!(g.segment_free(w[0], w[1]));
            }
            let taut = tighten(&g, &pl.astar_path);
            prop_assert!(polyline_length(&taut) <= pl.length + 1e-9);
            prop_assert_eq!((taut[0], *taut.last().unwrap()), (pa, pb));
            for w in taut.windows(2) {
                prop_assert!(g.segment_free(w[0], w[1]));
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// `least_score` against every reached voxel scored from `distances`,
    /// in index order, the first of least score kept.
    #[test]
    fn the_least_score_is_that_of_the_whole_component(
        b in boxes(),
        s in prop::array::uniform3(0usize..16),
        target in prop::array::uniform3(-4.0f64..20.0),
        weight in prop::sample::select(vec![0.25f64, 0.5, 1.0, 2.0]),
        taken in 1u64..u64::MAX,
        detours in any::<u64>(),
        slack in prop::sample::select(vec![0.0f64, 0.3, 2.0]),
    ) {
        let g = box_world(&b);
        let s = [s[0], s[1], s[2] % 8];
        prop_assume!(!g.occupied(s));
        let target = Vec3::from_array(target);
        // A scattered set of acceptable voxels, many of them not reached.
        let accept = |v: [usize; 3]| (taken >> ((v[0] * 7 + v[1] * 3 + v[2] * 5) % 64)) & 1 == 1;
        // A way round to the target: the straight line, a detour from it,
        // one as short as the rule allows, or none (not a candidate).
        let least = (0.9 * weight).min(1.0);
        let to_go = |v: [usize; 3]| {
            let line = g.center(v).distance(target);
            match (detours >> ((v[0] * 5 + v[1] * 11 + v[2] * 3) % 62)) & 3 {
                0 => line,
                1 => 1.5 * line + 0.7,
                2 => (least * line - slack).max(0.0),
                _ => f64::INFINITY,
            }
        };
        let way = distances(&g, s).unwrap();
        let mut best: Option<(f64, usize)> = None;
        for (i, &w) in way.iter().enumerate().filter(|(_, &w)| w != u32::MAX) {
            let v = coords(i, g.dims);
            let score = weight * (w as f64 * 0.1 * g.resolution) + to_go(v);
            if score.is_finite() && accept(v) && best.is_none_or(|(b, _)| score < b) {
                best = Some((score, i));
            }
        }
        let mut asked = 0;
        let found = least_score(&g, s, target, weight, (to_go, slack), |v| { asked += 1; accept(v) }).unwrap();
        prop_assert_eq!(found, best.map(|(_, i)| coords(i, g.dims)));
        prop_assert!(asked <= way.iter().filter(|&&w| w != u32::MAX).count());
    }
}

#[test]
fn distances_follow_the_walls_within_two_percent() {
    let occ: Vec<_> = (0..5).flat_map(|z| (0..15).map(move |y| [10, y, z])).collect();
    let g = grid([20, 20, 5], &occ);
    let d = distances(&g, [2, 2, 2]).unwrap();
    for t in [[17, 2, 2], [9, 0, 0], [19, 19, 4], [2, 2, 2]] {
        let exact = astar(&g, [2, 2, 2], t).unwrap().cost;
        let got = d[index(t, g.dims)] as f64 / 10.0;
        assert!(got <= exact + 1e-9 && got >= exact * 0.98, "{t:?}: {got} vs {exact}");
    }
    assert_eq!(d[index([10, 0, 0], g.dims)], u32::MAX);
}

#[test]
fn tightening_slides_a_bend_to_the_corner() {
    // Around the end of a wall (x = 10, y < 15): the string-pulled path
    // bends at voxel centres near the wall's end, the taut one near its
    // corners: within 1 % of the true shortest length (the string-pulled
    // path is over 3 % longer).
    let occ: Vec<_> = (0..5).flat_map(|z| (0..15).map(move |y| [10, y, z])).collect();
    let g = grid([20, 20, 5], &occ);
    let (a, b) = (Vec3::new(2.3, 2.6, 2.5), Vec3::new(17.6, 3.3, 2.5));
    let pulled = plan(&g, a, b).unwrap().path;
    let taut = tighten(&g, &pulled);
    // The wall is a voxel thick: the taut string turns at both its corners.
    let (c1, c2) = (Vec3::new(10.0, 15.0, 2.5), Vec3::new(11.0, 15.0, 2.5));
    let best = (c1 - a).length() + 1.0 + (b - c2).length();
    assert!(polyline_length(&taut) <= polyline_length(&pulled));
    assert!(polyline_length(&pulled) > 1.03 * best, "{}", polyline_length(&pulled) / best);
    assert!(polyline_length(&taut) < 1.01 * best, "{} vs {}", polyline_length(&taut), best);
    assert!(taut.windows(2).all(|w| g.segment_free(w[0], w[1])));
}
