use super::*;
use crate::search;
use crate::map::key::point_key;
use proptest::prelude::*;

fn map(unknown: Unknown) -> PlanningMap {
    let b = Aabb::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(6.0, 6.0, 3.0));
    PlanningMap::new(b, 0.1, 0.3, LogOdds::octomap_default(), unknown).unwrap()
}

#[test]
fn the_inflation_is_the_radius_and_half_a_voxel_diagonal() {
    let reach = 0.3 + 0.05 * 3f64.sqrt();
    assert!((map(Unknown::Free).inflation() - reach).abs() < 1e-6);
    assert!(map(Unknown::Free).has_unseen() && !map(Unknown::Occupied).has_unseen());
}

#[test]
fn a_wall_scan_marks_the_wall_and_inflates_it() {
    let mut m = map(Unknown::Free);
    let origin = [1.0f32, 3.0, 1.5];
    let points: Vec<[f32; 3]> = (0..50).map(|i| [4.05f32, 2.0 + i as f32 * 0.04, 1.5]).collect();
    let u = m.insert(origin, &points, 30.0, false);
    assert!(u.became_occupied > 0 && u.free_updates > 0);
    let occ = m.occupied_lattice().unwrap();
    assert!(occ.iter().all(|k| k[0] == 40));
    // Inflated by 0.3 m: a point 0.25 m in front of the wall is blocked,
    // the sensor's own position is free.
    assert!(!m.point_free(Vec3::new(3.8, 3.0, 1.55)));
    assert!(m.point_free(Vec3::new(1.0, 3.0, 1.5)));
    // Beams along the same directions ending beyond the wall clear it.
    let through: Vec<[f32; 3]> = points
        .iter()
        .map(|p| [origin[0] + (p[0] - origin[0]) * 1.4, origin[1] + (p[1] - origin[1]) * 1.4, p[2]])
        .collect();
    for _ in 0..10 {
        m.insert(origin, &through, 30.0, false);
    }
    assert!(m.occupied_lattice().unwrap().iter().all(|k| k[0] == 52));
    assert!(m.point_free(Vec3::new(3.8, 3.0, 1.55)));
}

#[test]
fn only_a_map_that_takes_unknown_space_free_calls_a_voxel_unseen() {
    let voxel = |m: &PlanningMap, p: Vec3| m.grid().voxel_of(p).map(|c| c as usize);
    for unknown in [Unknown::Free, Unknown::Occupied] {
        let mut m = map(unknown);
        let (on_the_beam, far) = (voxel(&m, Vec3::new(2.05, 3.05, 1.55)), voxel(&m, Vec3::new(5.5, 5.5, 2.5)));
        let before = m.unseen(on_the_beam);
        m.insert([1.0, 3.0, 1.5], &[[4.05, 3.0, 1.5]], 30.0, false);
        let expected = unknown == Unknown::Free;
        assert_eq!((before, m.unseen(on_the_beam), m.unseen(far)), (expected, false, expected), "{unknown:?}");
    }
}

#[test]
fn the_grid_s_stamp_changes_with_every_scan_that_changes_it() {
    // Planners keep what they derived from the grid (a coarse map, the
    // last plan) while its stamp holds: a scan that blocks or clears
    // voxels must change it, one that changes nothing need not.
    let mut m = map(Unknown::Free);
    let origin = [1.0f32, 3.0, 1.5];
    let wall: Vec<[f32; 3]> = (0..50).map(|i| [4.05f32, 2.0 + i as f32 * 0.04, 1.5]).collect();
    let before = m.grid().stamp();
    m.insert(origin, &wall, 30.0, false);
    let marked = m.grid().stamp();
    assert_ne!(before, marked);
    let through: Vec<[f32; 3]> = wall.iter().map(|p| [p[0] + 2.0 * (p[0] - origin[0]) / 3.05, p[1], p[2]]).collect();
    let mut cleared = marked;
    for _ in 0..10 {
        m.insert(origin, &through, 30.0, false);
        if m.point_free(Vec3::new(3.8, 3.0, 1.55)) {
            cleared = m.grid().stamp();
            break;
        }
    }
    assert!(m.point_free(Vec3::new(3.8, 3.0, 1.55)));
    assert_ne!(cleared, marked);
}

/// The room of `map`'s bounds seen from (1, 3, 1.5): beams every 5 cm
/// to every wall but the one at y = 6, which leaves a pyramid of space
/// unseen.
fn room_view(m: &mut PlanningMap) {
    let face = |n: usize, k: usize, at: &dyn Fn(f32, f32) -> [f32; 3]| {
        (0..=n).flat_map(|i| (0..=k).map(move |j| (i as f32 * 0.05, j as f32 * 0.05))).map(|(u, w)| at(u, w)).collect::<Vec<_>>()
    };
    let mut points = Vec::new();
    points.extend(face(119, 59, &|u, w| [0.05, u + 0.025, w + 0.025]));
    points.extend(face(119, 59, &|u, w| [5.95, u + 0.025, w + 0.025]));
    points.extend(face(119, 59, &|u, w| [u + 0.025, 0.05, w + 0.025]));
    points.extend(face(119, 119, &|u, w| [u + 0.025, w + 0.025, 0.05]));
    points.extend(face(119, 119, &|u, w| [u + 0.025, w + 0.025, 2.95]));
    points.retain(|p| p[1] < 5.99);
    m.insert([1.0, 3.0, 1.5], &points, 30.0, false);
}

/// A map where unknown space blocks, cleared around a start and seen from
/// it all round (`room_view`).
fn seen_from_the_start() -> (PlanningMap, Vec3) {
    let mut m = map(Unknown::Occupied);
    let start = Vec3::new(1.05, 3.05, 1.55);
    m.seen_free_around(start);
    room_view(&mut m);
    (m, start)
}

#[test]
fn the_frontier_toward_the_goal_borders_unknown_space() {
    let (m, start) = seen_from_the_start();
    let goal = Vec3::new(5.5, 5.5, 1.5);
    let q = m.frontier_toward(start, goal, ToGoal::Straight).expect("a frontier");
    assert!(m.point_free(q));
    // a voxel on the rim of the unseen pyramid, towards the goal
    assert!(q.y > 3.5 && q.x > 1.5, "{q:?}");
    assert_eq!(map(Unknown::Free).frontier_toward(Vec3::new(1.0, 3.0, 1.5), goal, ToGoal::Round), None);
}

#[test]
fn the_frontier_by_the_way_round_seen_walls_is_not_a_dead_end_near_the_goal() {
    // The half x < 3 of the room seen from (1, 3, 1.5): its walls, floor
    // and ceiling, and a wall across x = 3 but for a gap at y > 4.5, with
    // beams through the gap to the far wall; the goal behind the wall. A
    // patch of floor by the wall (x 1.6-2.4, y < 1) is left unseen: by the
    // straight line the frontier above it is the nearest to the goal, but
    // it leads nowhere, and the way round the walls goes through the gap.
    let mut m = map(Unknown::Occupied);
    let start = Vec3::new(1.05, 3.05, 1.55);
    m.seen_free_around(start);
    let grid = |n: usize, k: usize| (0..n).flat_map(move |i| (0..k).map(move |j| (0.05 + i as f32 * 0.05, 0.05 + j as f32 * 0.05)));
    let pocket = |x: f32, y: f32| (1.6..2.4).contains(&x) && y < 1.0;
    let mut points: Vec<[f32; 3]> = Vec::new();
    for z in [0.05f32, 2.95] {
        points.extend(grid(60, 119).filter(|&(x, y)| z > 1.0 || !pocket(x, y)).map(|(x, y)| [x, y, z]));
    }
    points.extend(grid(119, 59).map(|(y, z)| [0.05, y, z]));
    points.extend(grid(60, 59).flat_map(|(x, z)| [[x, 0.05, z], [x, 5.95, z]]));
    points.extend(grid(90, 59).map(|(y, z)| [3.05, y, z]));
    points.extend(grid(28, 59).map(|(y, z)| [5.95, 4.6 + y, z]));
    m.insert([1.05, 3.05, 1.55], &points, 30.0, false);
    let goal = Vec3::new(5.0, 1.0, 1.5);
    let straight = m.frontier_toward(start, goal, ToGoal::Straight).expect("a frontier");
    let round = m.frontier_toward(start, goal, ToGoal::Round).expect("a frontier");
    // by the patch (voxels within a body's reach of it are blocked)
    assert!((1.2..2.8).contains(&straight.x) && straight.y < 2.0 && straight.z < 1.2, "{straight:?}");
    assert!(round.y > 4.0, "{round:?}");
    // the ways kept for the unchanged coarse grid, and those of a copy
    // found anew, give the same frontier
    assert_eq!(m.frontier_toward(start, goal, ToGoal::Round), Some(round));
    assert_eq!(m.clone().frontier_toward(start, goal, ToGoal::Round), Some(round));
    for q in [straight, round] {
        assert!(m.point_free(q) && m.borders_unseen(m.grid().voxel_of(q).map(|c| c as usize)), "{q:?}");
    }
    // a scan that closes the gap changes the coarse grid: the ways are
    // found again (as a copy, which keeps none, finds them)
    let gap: Vec<[f32; 3]> = grid(30, 59).map(|(y, z)| [3.05, 4.5 + y, z]).collect();
    m.insert([1.05, 3.05, 1.55], &gap, 30.0, false);
    let closed = m.frontier_toward(start, goal, ToGoal::Round);
    assert_ne!(closed, Some(round));
    assert_eq!(closed, m.clone().frontier_toward(start, goal, ToGoal::Round));
    // the walls now shut the goal off: no frontier has a way round, and
    // the straight line decides
    assert!(closed.is_some());
    assert_eq!(closed, m.frontier_toward(start, goal, ToGoal::Straight));
    // Where the goal's own coarse voxel is blocked there is no way round:
    // the straight line decides.
    let walled = Vec3::new(3.05, 2.0, 1.5);
    assert_eq!(m.frontier_toward(start, walled, ToGoal::Round), m.frontier_toward(start, walled, ToGoal::Straight));
}

#[test]
fn the_frontier_is_the_first_reachable_border_voxel_of_least_score() {
    // The rim of the unseen pyramid: many free voxels next to unseen
    // space, at many scores.
    let (m, start) = seen_from_the_start();
    // Goals all round, so that the way's length and the distance to
    // the goal trade against each other.
    for goal in (0..12).map(|k| {
        let a = k as f64 * std::f64::consts::PI / 6.0;
        Vec3::new(1.0 + 6.0 * a.cos(), 3.0 + 2.5 * a.sin(), 1.5)
    }) {
        assert_eq!(m.frontier_toward(start, goal, ToGoal::Straight), best_frontier(&m, start, goal), "goal {goal:?}");
    }
}

/// The rule of `frontier_toward`, scored independently: every reached
/// voxel next to an unseen one, the first of least score.
fn best_frontier(m: &PlanningMap, start: Vec3, goal: Vec3) -> Option<Vec3> {
    let grid = m.grid();
    let way = search::distances(grid, search::voxel_at(grid, start, "start").unwrap()).unwrap();
    let [nx, ny, _] = grid.dims;
    let mut best: Option<(f64, Vec3)> = None;
    for (i, &w) in way.iter().enumerate().filter(|(_, &w)| w != u32::MAX) {
        let v = [i % nx, (i / nx) % ny, i / (nx * ny)];
        let borders = [[1i64, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]].iter().any(|o| {
            let n = [v[0] as i64 + o[0], v[1] as i64 + o[1], v[2] as i64 + o[2]];
            grid.in_grid(n) && {
                let n = n.map(|c| c as usize);
                blocked_by_unknown(m, n) && !near_occupied(m, n)
            }
        });
        let q = grid.center(v);
        let d = 0.5 * (w as f64 * 0.1 * grid.resolution) + q.distance(goal);
        if borders && best.is_none_or(|(b, _)| d < b) {
            best = Some((d, q));
        }
    }
    best.map(|(_, q)| q)
}

#[test]
fn a_closed_in_vehicle_is_sent_to_space_seen_free() {
    let mut m = map(Unknown::Free);
    m.insert([1.0, 3.0, 1.5], &[[5.0, 3.0, 1.5]], 30.0, false);
    let p = Vec3::new(2.05, 3.45, 1.55);
    // Unknown space counts as free: the vehicle's own voxel is nearest...
    assert!((m.grid().nearest_free(p, 1.0).unwrap() - p).length() < 0.1);
    // ...but only the beam's voxels were seen free.
    let q = m.nearest_seen_free(p, 1.0).expect("the beam is within reach");
    assert!((q.y - 3.0).abs() < 0.1 && m.point_free(q), "{q:?}");
    assert_eq!(m.nearest_seen_free(Vec3::new(2.05, 5.0, 1.55), 1.0), None);
}

#[test]
fn unknown_space_within_the_radius_blocks_the_vehicle() {
    let mut m = map(Unknown::Occupied);
    assert!(!m.point_free(Vec3::new(2.0, 3.0, 1.5)));
    // One beam makes its own cells known, not the space around them: a
    // vehicle centred on it would reach into space nobody has seen.
    m.insert([1.0, 3.0, 1.5], &[[3.0, 3.0, 1.5]], 30.0, false);
    assert!(m.map().is_known(point_key([2.05, 3.05, 1.55], 10.0).unwrap()));
    assert!(!m.point_free(Vec3::new(2.05, 3.05, 1.55)));
    // Seen all round, it opens; space next to the unseen pyramid stays shut.
    room_view(&mut m);
    assert!(m.point_free(Vec3::new(2.05, 3.05, 1.55)));
    assert!(!m.point_free(Vec3::new(3.05, 5.0, 1.55)));
}

#[test]
fn the_start_is_seen_free_to_the_inflation_s_reach_and_no_further() {
    let mut m = map(Unknown::Occupied);
    let start = Vec3::new(3.05, 3.05, 1.55);
    let marked = m.seen_free_around(start).len();
    assert_eq!(marked, m.inflation.stencil.cells as usize);
    assert!(m.point_free(start));
    let [nx, ny, nz] = m.grid().dims;
    let free = (0..nz).flat_map(|z| (0..ny).flat_map(move |y| (0..nx).map(move |x| [x, y, z])))
        .filter(|&v| !m.grid().occupied(v))
        .count();
    assert_eq!(free, 1, "only the start's own voxel opens");
    // Cells already known are left as they are.
    assert!(m.seen_free_around(start).is_empty());
    assert!(map(Unknown::Free).seen_free_around(Vec3::new(-1.0, 3.0, 1.5)).is_empty());
}

#[test]
fn cells_outside_the_flight_volume_are_mapped_but_not_planned_on() {
    let mut m = map(Unknown::Free);
    m.insert([1.0, 3.0, 1.5], &[[9.05, 3.05, 1.55]], -1.0, false);
    assert!(m.map().is_occupied(point_key([9.05, 3.05, 1.55], 10.0).unwrap()));
    assert!(m.occupied_lattice().unwrap().is_empty());
    assert_eq!(m.grid().occupied_count(), 0);
}

#[test]
fn bad_settings_are_errors() {
    let b = Aabb::new(Vec3::ZERO, Vec3::splat(2.0));
    let lo = LogOdds::octomap_default();
    assert!(matches!(PlanningMap::new(b, 0.0, 0.3, lo, Unknown::Free), Err(MapError::BadResolution(_))));
    assert!(matches!(PlanningMap::new(b, 0.1, -1.0, lo, Unknown::Free), Err(MapError::BadRadius(_))));
    assert!(matches!(PlanningMap::new(b, 0.01, 1.0, lo, Unknown::Free), Err(MapError::StencilTooLarge { .. })));
    let far = Aabb::new(Vec3::new(3270.0, 0.0, 0.0), Vec3::new(3280.0, 1.0, 1.0));
    assert!(matches!(PlanningMap::new(far, 0.1, 0.3, lo, Unknown::Free), Err(MapError::OutsideTree { .. })));
}

#[test]
fn a_large_volume_costs_memory_only_where_it_is_observed() {
    // 160 x 250 x 32 m at 0.2 m: 160 M voxels, 20 MB of grid bits.
    let b = Aabb::new(Vec3::ZERO, Vec3::new(160.0, 250.0, 32.0));
    let mut m = PlanningMap::new(b, 0.2, 0.5, LogOdds::octomap_default(), Unknown::Free).unwrap();
    let points: Vec<[f32; 3]> =
        (0..1000).map(|i| [20.0 + (i % 40) as f32 * 0.2, 30.0, 1.0 + (i / 40) as f32 * 0.2]).collect();
    m.insert([24.0, 20.0, 3.0], &points, -1.0, false);
    assert!(m.inflation.counts.len() < 200, "{} count bricks", m.inflation.counts.len());
}

/// The map cells whose boxes lie within `radius + half diagonal` of the
/// centre of voxel `v`, found by brute force.
fn cells_within_reach(m: &PlanningMap, v: [usize; 3], reach: f64) -> Vec<Key> {
    let g = m.grid();
    let lattice0 = (g.origin / g.resolution).round();
    let c = [lattice0.x as i64 + v[0] as i64, lattice0.y as i64 + v[1] as i64, lattice0.z as i64 + v[2] as i64];
    let n = (reach / g.resolution).ceil() as i64 + 1;
    let mut out = Vec::new();
    for dz in -n..=n {
        for dy in -n..=n {
            for dx in -n..=n {
                let gap = (Vec3::new(dx as f64, dy as f64, dz as f64).abs() - Vec3::splat(0.5)).max(Vec3::ZERO);
                if gap.length() * g.resolution <= reach {
                    out.push([c[0] + dx, c[1] + dy, c[2] + dz].map(|a| (a + TREE_MAX_VAL as i64) as u16));
                }
            }
        }
    }
    out
}

fn near_occupied(m: &PlanningMap, v: [usize; 3]) -> bool {
    cells_within_reach(m, v, m.inflation()).iter().any(|&k| m.map().is_occupied(k))
}

fn blocked_by_unknown(m: &PlanningMap, v: [usize; 3]) -> bool {
    m.unknown() == Unknown::Occupied && cells_within_reach(m, v, m.inflation()).iter().any(|&k| !m.map().is_known(k))
}

/// Whether planning voxel `v` is blocked, straight from the rule: an
/// occupied cell within `radius + half diagonal` of its centre (or,
/// when unknown blocks, an unknown one).
fn blocked_by_rule(m: &PlanningMap, v: [usize; 3], radius: f64) -> bool {
    let unknown_blocks = m.unknown() == Unknown::Occupied;
    let reach = radius + m.grid().half_diagonal() + 1e-9;
    cells_within_reach(m, v, reach).iter().any(|&k| m.map().is_occupied(k) || (unknown_blocks && !m.map().is_known(k)))
}

/// `Clearance::Exact`'s rule, by the distance between boxes: some point
/// of voxel `v` lies within `radius` of the box of returns of an
/// occupied cell (or, when unknown blocks, of an unknown cell).
fn blocked_exactly(m: &PlanningMap, v: [usize; 3], radius: f64) -> bool {
    let g = m.grid();
    let res = g.resolution;
    let lattice0 = (g.origin / res).round();
    let c = [lattice0.x as i64 + v[0] as i64, lattice0.y as i64 + v[1] as i64, lattice0.z as i64 + v[2] as i64];
    let n = (radius / res).ceil() as i64 + 2;
    let returns = m.returns.as_ref().expect("exact");
    let touches = |b: CellBox, d: [i64; 3]| {
        // voxel [c, c + 1] against the box [d + lo, d + hi] (cell units)
        let (lo, hi) = b.units();
        let gap: f64 = (0..3)
            .map(|a| ((d[a] as f64 + lo[a]) - 1.0).max(-(d[a] as f64 + hi[a])).max(0.0).powi(2))
            .sum();
        gap.sqrt() * res <= radius + 1e-9
    };
    (-n..=n).any(|dz| {
        (-n..=n).any(|dy| {
            (-n..=n).any(|dx| {
                let k = [c[0] + dx, c[1] + dy, c[2] + dz].map(|a| (a + TREE_MAX_VAL as i64) as u16);
                (m.map().is_occupied(k) && touches(returns.of(k), [dx, dy, dz]))
                    || (m.unknown() == Unknown::Occupied && !m.map().is_known(k) && touches(CellBox::WHOLE, [dx, dy, dz]))
            })
        })
    })
}

#[test]
fn an_exact_map_keeps_open_a_corridor_the_centre_rule_closes() {
    // Walls 0.88 m apart, their faces on cell boundaries, seen through
    // noise that puts each face's returns in two cells: the centre rule
    // over whole cells leaves no voxel for a 0.3 m vehicle, the exact
    // rule over the returns' boxes one (the true corridor fits centres
    // within 0.28 m).
    let b = Aabb::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(4.0, 4.0, 2.0));
    let mut free = Vec::new();
    for clearance in [Clearance::Centre, Clearance::Exact] {
        let map = OccupancyMap::new(0.08, LogOdds::octomap_default()).unwrap();
        let bound = ReturnBound { range: 0.03, metres: 0.0, per_metre: 0.0 };
        let mut m = PlanningMap::with_clearance(map, b, 0.3, Unknown::Free, clearance, bound).unwrap();
        let points: Vec<[f32; 3]> = (0..200)
            .flat_map(|i| {
                let (y, side) = (1.0 + i as f32 * 0.01, if i % 2 == 0 { -0.005f32 } else { 0.005 });
                [[1.6 + side, y, 1.0], [2.48 + side, y, 1.0]]
            })
            .collect();
        m.insert([2.04, 2.0, 1.0], &points, 30.0, false);
        assert!(m.map().is_occupied(point_key([1.595, 2.0, 1.0], 12.5).unwrap()));
        assert!(m.map().is_occupied(point_key([1.605, 2.0, 1.0], 12.5).unwrap()));
        free.push((0..m.grid().dims[0]).filter(|&x| !m.grid().occupied([x, 25, 12])).map(|x| x as f64 * 0.08).collect::<Vec<_>>());
    }
    assert!(free[0].iter().all(|&x| !(1.6..2.48).contains(&x)), "whole cells close it: {free:?}");
    assert_eq!(free[1].iter().filter(|&&x| (1.6..2.48).contains(&x)).count(), 1, "{free:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn the_grid_follows_the_map_through_flips(
        scans in prop::collection::vec(
            (prop::array::uniform3(0.5f32..2.5), prop::collection::vec(prop::array::uniform3(-0.5f32..3.5), 1..300)),
            1..8),
        radius in 0.0f64..0.35,
        unknown_blocks in any::<bool>(),
        exact in any::<bool>(),
        noise in 0.0f64..0.05,
    ) {
        let b = Aabb::new(Vec3::ZERO, Vec3::new(3.0, 3.0, 2.0));
        let unknown = if unknown_blocks { Unknown::Occupied } else { Unknown::Free };
        let clearance = if exact { Clearance::Exact } else { Clearance::Centre };
        let bound = ReturnBound { range: noise, metres: noise / 2.0, per_metre: noise / 10.0 };
        let map = OccupancyMap::new(0.1, LogOdds::octomap_default()).unwrap();
        let mut m = PlanningMap::with_clearance(map, b, radius, unknown, clearance, bound).unwrap();
        let o = scans[0].0;
        m.seen_free_around(Vec3::new(o[0] as f64, o[1] as f64, o[2] as f64));
        for (origin, points) in &scans {
            m.insert(*origin, points, 2.0, false);
            // Then the same beams cut short, so cells flip back to free.
            let short: Vec<[f32; 3]> = points.iter().map(|p| [0, 1, 2].map(|a| origin[a] + (p[a] - origin[a]) * 0.5)).collect();
            m.insert(*origin, &short, 2.0, false);
        }
        let [nx, ny, nz] = m.grid().dims;
        let rebuilt = PlanningMap::with_clearance(m.map().clone(), b, radius, unknown, clearance, bound).unwrap();
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let v = [x, y, z];
                    let rule = if exact { blocked_exactly(&m, v, radius) } else { blocked_by_rule(&m, v, radius) };
                    prop_assert_eq!(m.grid().occupied(v), rule, "voxel {:?}", v);
                    // Whole cells block all their returns' boxes block, and the
                    // exact rule no more than the centre rule.
                    prop_assert!(!m.grid().occupied(v) || rebuilt.grid().occupied(v), "voxel {:?}", v);
                    prop_assert!(!exact || !m.grid().occupied(v) || blocked_by_rule(&m, v, radius), "voxel {:?}", v);
                }
            }
        }
        if !exact {
            prop_assert_eq!(rebuilt.grid().occupancy_xyz(), m.grid().occupancy_xyz());
        }
    }
}

#[test]
fn the_journal_replays_to_the_occupied_cells() {
    let mut m = map(Unknown::Free);
    let origin = [1.0f32, 3.0, 1.5];
    let wall: Vec<[f32; 3]> = (0..50).map(|i| [4.05f32, 2.0 + i as f32 * 0.04, 1.5]).collect();
    m.insert(origin, &wall, 30.0, false);
    assert!(m.take_journal().is_empty(), "no journal is kept until asked");
    m.keep_journal(true);
    m.insert(origin, &wall, 30.0, false);
    let beyond: Vec<[f32; 3]> = wall.iter().map(|p| [5.25, p[1], p[2]]).collect();
    let mut replayed: std::collections::BTreeSet<[i64; 3]> =
        m.occupied_lattice().unwrap().into_iter().collect();
    let mut flips = [0; 2];
    for _ in 0..10 {
        m.insert(origin, &beyond, 30.0, false);
        for (key, occupied) in m.take_journal() {
            flips[occupied as usize] += 1;
            if occupied {
                assert!(replayed.insert(lattice(key)), "a cell became occupied twice");
            } else {
                assert!(replayed.remove(&lattice(key)), "a cell not occupied became free");
            }
        }
    }
    let now: std::collections::BTreeSet<[i64; 3]> = m.occupied_lattice().unwrap().into_iter().collect();
    assert_eq!(replayed, now);
    assert!(flips[0] > 0 && flips[1] > 0, "cells both cleared and marked: {flips:?}");
    m.keep_journal(false);
    m.insert(origin, &wall, 30.0, false);
    assert!(m.take_journal().is_empty());
}
