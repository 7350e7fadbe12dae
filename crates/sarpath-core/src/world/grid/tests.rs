use super::*;
use crate::world::exact::ExactChecker;
use proptest::prelude::*;

pub(crate) const I: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub(crate) fn bounds() -> Aabb {
    Aabb::new(Vec3::ZERO, Vec3::new(10.0, 10.0, 4.0))
}

#[test]
fn inflation_is_euclidean_not_a_cube() {
    let mut set = ObstacleSet::new();
    set.add_box(Vec3::new(5.0, 5.0, 2.0), Vec3::splat(0.5), I).unwrap();
    let g = VoxelGrid::from_obstacles(&set, bounds(), 0.1, 1.0).unwrap();
    // Beside a face, within the radius: blocked.
    assert!(!g.point_free(Vec3::new(6.4, 5.0, 2.0)));
    // Diagonally off a corner: the cube inflation would block it, the
    // Euclidean one does not (distance to the corner ~1.27 m).
    assert!(g.point_free(Vec3::new(6.25, 6.25, 2.0 + 0.5 + 0.3)));
    assert!(g.point_free(Vec3::new(7.0, 5.0, 2.0)));
}

#[test]
fn segment_through_wall_is_blocked_and_beside_is_free() {
    let mut set = ObstacleSet::new();
    set.add_box(Vec3::new(5.0, 5.0, 2.0), Vec3::new(0.1, 5.0, 2.0), I).unwrap();
    let g = VoxelGrid::from_obstacles(&set, bounds(), 0.1, 0.3).unwrap();
    assert!(!g.segment_free(Vec3::new(1.0, 5.0, 2.0), Vec3::new(9.0, 5.0, 2.0)));
    assert!(g.segment_free(Vec3::new(1.0, 1.0, 2.0), Vec3::new(4.0, 9.0, 1.0)));
    // Obstacles outside the area are ignored.
    let area = Aabb::new(Vec3::ZERO, Vec3::new(3.0, 10.0, 4.0));
    assert!(g.segment_free_within(Vec3::new(1.0, 5.0, 2.0), Vec3::new(9.0, 5.0, 2.0), &area));
    let area = Aabb::new(Vec3::ZERO, Vec3::new(6.0, 10.0, 4.0));
    assert!(!g.segment_free_within(Vec3::new(1.0, 5.0, 2.0), Vec3::new(9.0, 5.0, 2.0), &area));
}

#[test]
fn free_reach_stops_before_the_wall_and_inside_the_volume() {
    let mut set = ObstacleSet::new();
    set.add_box(Vec3::new(5.0, 5.0, 2.0), Vec3::new(0.1, 5.0, 2.0), I).unwrap();
    let g = VoxelGrid::from_obstacles(&set, bounds(), 0.1, 0.3).unwrap();
    let (a, b) = (Vec3::new(1.0, 5.0, 2.0), Vec3::new(9.0, 5.0, 2.0));
    let t = g.free_reach(a, b);
    // The inflated wall starts at x = 4.6, within a voxel's half diagonal.
    let x = a.x + t * 8.0;
    assert!(x > 4.4 && x < 4.61, "{x}");
    assert!(g.segment_free(a, a + (b - a) * t));
    assert_eq!(g.free_reach(a, Vec3::new(3.0, 1.0, 1.0)), 1.0);
    assert_eq!(g.free_reach(Vec3::new(5.0, 5.0, 2.0), a), 0.0);
    // Towards a point outside the volume: stops at its edge.
    let t = g.free_reach(a, Vec3::new(1.0, 5.0, 10.0));
    assert!((2.0 + t * 8.0 - 4.0).abs() < 0.01 && t < 0.25, "{t}");
}

#[test]
fn nearest_free_leaves_the_inflated_wall_by_the_short_way() {
    let mut set = ObstacleSet::new();
    set.add_box(Vec3::new(5.0, 5.0, 2.0), Vec3::new(0.1, 5.0, 2.0), I).unwrap();
    let g = VoxelGrid::from_obstacles(&set, bounds(), 0.1, 0.3).unwrap();
    let q = g.nearest_free(Vec3::new(4.75, 5.0, 2.0), 2.0).unwrap();
    assert!(g.point_free(q) && q.x < 4.6 && q.x > 4.4, "{q:?}");
    assert_eq!(g.nearest_free(Vec3::new(5.0, 5.0, 2.0), 0.2), None);
    let here = Vec3::new(1.05, 1.05, 1.05);
    assert_eq!(g.nearest_free(here, 1.0), Some(here));
}

/// An empty 0.1 m grid on the world lattice over a volume from `shift`
/// (off the lattice: some edge voxels' centres lie outside it) of
/// `extent` metres.
pub(crate) fn off_lattice(shift: [f64; 3], extent: [f64; 3]) -> VoxelGrid {
    let min = Vec3::from_array(shift);
    VoxelGrid::aligned(Aabb::new(min, min + Vec3::from_array(extent)), 0.1).unwrap()
}

proptest! {
    #[test]
    fn changes_are_found_word_by_word(
        before in prop::collection::vec(prop::array::uniform3(0usize..19), 0..60),
        after in prop::collection::vec(prop::array::uniform3(0usize..19), 0..60),
    ) {
        let mut g = VoxelGrid::empty(Aabb::new(Vec3::ZERO, Vec3::new(1.9, 1.7, 1.1)), 0.1).unwrap();
        let inside = |v: &&[usize; 3]| v[1] < 17 && v[2] < 11;
        for v in before.iter().filter(inside) {
            g.set_occupied(*v, true);
        }
        let old = g.occupancy_words().to_vec();
        let mut want = std::collections::BTreeMap::new();
        for v in before.iter().filter(inside) {
            g.set_occupied(*v, false);
        }
        for v in after.iter().filter(inside) {
            g.set_occupied(*v, true);
        }
        for v in before.iter().chain(&after).filter(inside) {
            let was = before.contains(v);
            if was != g.occupied(*v) {
                want.insert(*v, g.occupied(*v));
            }
        }
        let mut got = std::collections::BTreeMap::new();
        g.for_each_change(&old, |v, occ| { got.insert(v, occ); });
        prop_assert_eq!(got, want);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn free_reach_is_free_and_maximal_to_a_voxel(
        c in prop::array::uniform3(1.0f64..9.0),
        h in prop::array::uniform3(0.1f64..2.0),
        a in prop::array::uniform3(0.0f64..1.0),
        b in prop::array::uniform3(-0.2f64..1.2),
    ) {
        let mut set = ObstacleSet::new();
        set.add_box(Vec3::new(c[0], c[1], c[2].min(3.0)), Vec3::from_array(h), I).unwrap();
        let g = VoxelGrid::from_obstacles(&set, bounds(), 0.2, 0.3).unwrap();
        let pa = Vec3::new(a[0] * 10.0, a[1] * 10.0, a[2] * 4.0);
        let pb = Vec3::new(b[0] * 10.0, b[1] * 10.0, b[2] * 4.0);
        let t = g.free_reach(pa, pb);
        prop_assert!((0.0..=1.0).contains(&t));
        if t > 0.0 {
            prop_assert!(g.segment_free(pa, pa + (pb - pa) * t));
        }
        // A voxel further on is blocked (or outside), unless the whole segment is free.
        let len = (pb - pa).length();
        if t < 1.0 && len > 0.0 {
            let further = (t + 0.2 * 3f64.sqrt() / len).min(1.0);
            prop_assert!(!g.segment_free(pa, pa + (pb - pa) * further));
        }
    }

    #[test]
    fn grid_is_never_optimistic(
        c in prop::array::uniform3(1.0f64..9.0),
        h in prop::array::uniform3(0.05f64..2.0),
        yaw in -3.2f64..3.2,
        a in prop::array::uniform3(0.0f64..4.0),
        b in prop::array::uniform3(0.0f64..4.0),
        radius in 0.0f64..0.8,
    ) {
        let (s, co) = yaw.sin_cos();
        let rot = [[co, -s, 0.0], [s, co, 0.0], [0.0, 0.0, 1.0]];
        let mut set = ObstacleSet::new();
        set.add_box(Vec3::new(c[0], c[1], c[2].min(3.0)), Vec3::from_array(h), rot).unwrap();
        let bnd = bounds();
        let g = VoxelGrid::from_obstacles(&set, bnd, 0.2, radius).unwrap();
        let exact = ExactChecker::new(std::sync::Arc::new(set), bnd, radius);
        let pa = Vec3::new(a[0] * 2.5, a[1] * 2.5, a[2]);
        let pb = Vec3::new(b[0] * 2.5, b[1] * 2.5, b[2]);
        if g.segment_free(pa, pb) {
            prop_assert!(exact.segment_free(pa, pb));
        }
    }
}
