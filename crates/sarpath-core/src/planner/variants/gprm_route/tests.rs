use super::*;
use crate::planner::FromParams;
use crate::planner::testing::obstacle_world;
use crate::planner::tests::narrow_passage;

#[test]
fn route_guides_the_cells_through_the_narrow_passage() {
    let (world, s, g) = narrow_passage();
    let mut p = GprmRoute::new(GprmRouteParams::default(), 3).unwrap();
    let plan = p.plan(s, g, &world).unwrap();
    assert!(plan.path.windows(2).all(|w| world.segment_free(w[0], w[1])));
    // Through the gap (y 16.7-17.3 for the centre) of the wall at x = 10.
    assert!(plan.path.iter().any(|q| q.y > 15.0));
    assert!(plan.stats.expanded > 0);
    // On the same map, from its P(2), the plan is the rest of the last one.
    let next = p.plan(plan.path[1], g, &world).unwrap();
    assert_eq!(next.path, plan.path[1..].to_vec());
    assert_eq!(p.details().unwrap()["reused"], true);
    // Elsewhere it plans anew.
    p.plan(s, g, &world).unwrap();
    assert_eq!(p.details().unwrap()["reused"], false);
}

#[test]
fn keep_holds_the_last_plan_on_a_changed_map_while_its_legs_are_free() {
    let (mut world, s, g) = narrow_passage();
    let planner = |keep| GprmRoute::new(GprmRouteParams { keep, ..GprmRouteParams::default() }, 3).unwrap();
    let (mut kept, mut anew) = (planner(true), planner(false));
    let first = kept.plan(s, g, &world).unwrap();
    assert_eq!(anew.plan(s, g, &world).unwrap().path, first.path);
    // A voxel far from the path changes the map.
    world.set_occupied([1, 190, 5], true);
    let next = kept.plan(first.path[1], g, &world).unwrap();
    assert_eq!(next.path, first.path[1..].to_vec());
    assert_eq!(kept.details().unwrap()["reused"], true);
    anew.plan(first.path[1], g, &world).unwrap();
    assert_eq!(anew.details().unwrap()["reused"], false);
    // A leg of what is left blocked: planned anew, round it.
    assert!(next.path.len() > 2, "{:?}", next.path);
    let (a, b) = (next.path[1], next.path[2]);
    let v = world.voxel_of((a + b) * 0.5).map(|c| c as usize);
    world.set_occupied(v, true);
    let again = kept.plan(a, g, &world).unwrap();
    assert_eq!(kept.details().unwrap()["reused"], false);
    assert!(again.path.windows(2).all(|w| world.segment_free(w[0], w[1])));
}

#[test]
fn hold_flies_on_along_the_last_plan_rather_than_refine() {
    // A wall 0.2 m thick at x = 10 with a way round at y > 18: the 0.5 m
    // coarse map opens it (its voxels there hold free fine ones), so the
    // first coarse size's roadmap fails and the map is refined.
    let mut world = VoxelGrid::empty(Aabb::new(Vec3::ZERO, Vec3::new(20.0, 20.0, 4.0)), 0.1).unwrap();
    for x in 100..102 {
        for y in 0..180 {
            for z in 0..40 {
                world.set_occupied([x, y, z], true);
            }
        }
    }
    let (s, g) = (Vec3::new(5.0, 10.0, 2.0), Vec3::new(15.0, 10.0, 2.0));
    // The rest of a plan made on another map: from s along the wall's near side.
    let last = vec![Vec3::new(3.0, 10.0, 2.0), s, Vec3::new(5.0, 15.0, 2.0), Vec3::new(5.0, 15.0, 3.0)];
    let planner = |hold, last: &[Vec3]| {
        let mut p = GprmRoute::new(GprmRouteParams { hold, ..GprmRouteParams::default() }, 3).unwrap();
        p.last = Some(((u64::MAX, 0), last.to_vec()));
        p
    };
    let mut refined = planner(false, &last);
    let anew = refined.plan(s, g, &world).unwrap();
    assert!(refined.details().unwrap()["rounds"].as_u64().unwrap() >= 2);
    assert_eq!(refined.details().unwrap()["held"], false);
    assert!(anew.path.windows(2).all(|w| world.segment_free(w[0], w[1])));
    assert_eq!(*anew.path.last().unwrap(), g);
    // Held: one round, then the rest of the last plan, whatever its goal.
    let mut held = planner(true, &last);
    assert_eq!(held.plan(s, g, &world).unwrap().path, last[1..].to_vec());
    assert_eq!((held.details().unwrap()["held"].clone(), held.details().unwrap()["rounds"].clone()),
               (serde_json::json!(true), serde_json::json!(1)));
    // A rest with a leg through the wall is no fallback: refined.
    let through = vec![last[0], s, Vec3::new(12.0, 10.0, 2.0), g];
    let mut blocked = planner(true, &through);
    assert_eq!(blocked.plan(s, g, &world).unwrap().path, anew.path);
    assert_eq!(blocked.details().unwrap()["held"], false);
}

#[test]
fn a_goal_in_the_start_s_coarse_voxel_is_planned() {
    // A frontier sub-goal can lie within a coarse voxel of the vehicle.
    let (world, s, _) = narrow_passage();
    let g = s + Vec3::new(0.1, 0.05, 0.0);
    let plan = GprmRoute::new(GprmRouteParams::default(), 3).unwrap().plan(s, g, &world).unwrap();
    assert_eq!((plan.path[0], *plan.path.last().unwrap()), (s, g));
}

/// A grid whose voxels in `unseen` no scan has reached, as a map built
/// in flight with unknown space free says.
struct PartlySeen {
    grid: VoxelGrid,
    unseen: Aabb,
    /// The grid's inflation (radius plus half diagonal).
    reach: f64,
}

impl CollisionWorld for PartlySeen {
    fn bounds(&self) -> Aabb {
        self.grid.bounds()
    }
    fn point_free(&self, p: Vec3) -> bool {
        self.grid.point_free(p)
    }
    fn segment_free(&self, a: Vec3, b: Vec3) -> bool {
        self.grid.segment_free(a, b)
    }
    fn segment_free_within(&self, a: Vec3, b: Vec3, area: &Aabb) -> bool {
        self.grid.segment_free_within(a, b, area)
    }
    fn voxels(&self) -> &VoxelGrid {
        &self.grid
    }
    fn unseen(&self, v: [usize; 3]) -> bool {
        self.unseen.contains(self.grid.center(v))
    }
    fn has_unseen(&self) -> bool {
        true
    }
    fn inflation(&self) -> f64 {
        self.reach
    }
}

#[test]
fn an_unseen_gap_is_taken_only_while_the_detour_costs_more() {
    // A wall at x = 10 with a gap at y < 4 (the short way from start to
    // goal, ~14 m) and one at y > 16 (~40 m round); the 4 m of the
    // short way through the wall's band were never seen.
    let grid = obstacle_world(&[(Vec3::new(10.0, 10.0, 2.0), Vec3::new(0.2, 6.0, 2.0))], Vec3::new(20.0, 20.0, 4.0), 0.5);
    let unseen = Aabb::new(Vec3::new(8.0, 0.0, 0.0), Vec3::new(12.0, 4.5, 4.0));
    let world = PartlySeen { grid, unseen, reach: 0.0 };
    let (s, g) = (Vec3::new(3.0, 3.0, 2.0), Vec3::new(17.0, 3.0, 2.0));
    let highest = |unseen_cost: f64| {
        let params = GprmRouteParams { unseen_cost, ..GprmRouteParams::default() };
        let plan = GprmRoute::new(params, 3).unwrap().plan(s, g, &world).unwrap();
        assert!(plan.path.windows(2).all(|w| world.segment_free(w[0], w[1])));
        plan.path.iter().map(|q| q.y).fold(f64::MIN, f64::max)
    };
    // By length alone, and at a cost of 3 (4 m of gamble cost 8 m more,
    // less than the 26 m detour): the short way.
    assert!(highest(1.0) < 4.5);
    assert!(highest(3.0) < 4.5);
    // At 10 the gamble costs 36 m more: round by the seen gap.
    assert!(highest(10.0) > 16.0);
}

#[test]
fn a_sealed_slot_is_no_way_through_unless_it_is_the_only_one() {
    // A wall at x = 10 with an unseen 1 m slot at y 2-3 (the short way,
    // 14 m; 0.2 m of free voxels for a 0.3 m vehicle) and a seen gap at
    // y > 16 (~31 m round); `closed` also walls the gap off.
    let highest = |seal: f64, closed: bool| {
        let far = if closed { 20.0 } else { 16.0 };
        let walls = [
            (Vec3::new(10.0, 1.0, 2.0), Vec3::new(0.2, 1.0, 2.0)),
            (Vec3::new(10.0, 0.5 * (3.0 + far), 2.0), Vec3::new(0.2, 0.5 * (far - 3.0), 2.0)),
        ];
        let grid = obstacle_world(&walls, Vec3::new(20.0, 20.0, 4.0), 0.3);
        let unseen = Aabb::new(Vec3::new(8.0, 0.0, 0.0), Vec3::new(12.0, 4.5, 4.0));
        let world = PartlySeen { reach: 0.3 + grid.half_diagonal(), grid, unseen };
        let params = GprmRouteParams { seal, ..GprmRouteParams::default() };
        let mut planner = GprmRoute::new(params, 3).unwrap();
        let plan = planner.plan(Vec3::new(3.0, 2.5, 2.0), Vec3::new(17.0, 2.5, 2.0), &world).unwrap();
        assert!(plan.path.windows(2).all(|w| world.segment_free(w[0], w[1])));
        (plan.path.iter().map(|q| q.y).fold(f64::MIN, f64::max), planner.details().unwrap()["sealed"] == true)
    };
    // Less 2 x 0.39 m of inflation, the slot is 0.2 m of free voxels, in
    // two coarse voxels of 0.5 m: a seal of 1.8 m shuts it on both maps.
    assert!(highest(0.0, false).0 < 4.5);
    assert!(highest(0.8, false).0 < 4.5, "a seal narrower than the slot");
    let (y, sealed) = highest(1.8, false);
    assert!(y > 16.0 && sealed);
    let (y, sealed) = highest(1.8, true);
    assert!(y < 4.5 && !sealed, "the slot, the only way");
}

#[test]
fn unseen_cost_below_one_and_a_negative_seal_are_refused() {
    let e = GprmRoute::new(GprmRouteParams { unseen_cost: 0.5, ..GprmRouteParams::default() }, 0).err().unwrap();
    assert_eq!(e.to_string(), "unseen_cost: must be a finite number in [1, 1000], got 0.5");
    let e = GprmRoute::new(GprmRouteParams { seal: -1.0, ..GprmRouteParams::default() }, 0).err().unwrap();
    assert_eq!(e.to_string(), "seal: must be a finite number in [0, 10], got -1.0");
}

#[test]
fn no_route_is_a_failure_with_a_reason() {
    let (world, s, _) = narrow_passage();
    let e = GprmRoute::new(GprmRouteParams::default(), 3).unwrap().plan(s, Vec3::new(9.5, 9.5, 2.0), &world);
    assert_eq!(e.unwrap_err().reason, "no route to the goal on the coarse map");
}
