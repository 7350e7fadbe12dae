use super::*;
use proptest::prelude::*;
use std::collections::{BTreeMap, BTreeSet};

/// OctoMap's `computeUpdate` and `updateNode`, written as OctoMap
/// writes them: two key sets, occupied ones removed from the free set,
/// then one update per key, into a plain map of cells.
pub fn reference_insert(
    cells: &mut BTreeMap<Key, f32>,
    lo: LogOdds,
    res: f64,
    origin: [f32; 3],
    points: &[[f32; 3]],
    max_range: f64,
) {
    let (mut free, mut occupied) = (BTreeSet::new(), BTreeSet::new());
    for &p in points {
        let within = key::within_range(origin, p, max_range);
        let end = if within { p } else { cut_at_range(origin, p, max_range) };
        if let Some((first, rest)) = ray_cells(origin, end, res) {
            free.extend(std::iter::once(first).chain(rest).map(unpack));
        }
        if let Some(k) = point_key(p, 1.0 / res).filter(|_| within) {
            occupied.insert(k);
        }
    }
    for k in free.difference(&occupied) {
        let v = cells.get(k).copied().unwrap_or(f32::NAN);
        cells.insert(*k, lo.updated(v, lo.miss));
    }
    for k in &occupied {
        let v = cells.get(k).copied().unwrap_or(f32::NAN);
        cells.insert(*k, lo.updated(v, lo.hit));
    }
}

pub fn cells_of(map: &OccupancyMap) -> BTreeMap<Key, f32> {
    let (keys, values) = map.full_depth_cells().unwrap();
    keys.into_iter().map(|k| k.map(|a| (a + 32768) as u16)).zip(values).collect()
}

pub fn insert(map: &mut OccupancyMap, origin: [f32; 3], points: &[[f32; 3]], max_range: f64) -> ScanUpdate {
    map.insert_scan(origin, points, max_range, false, false, &mut Vec::new())
}

#[test]
fn octomap_defaults_match_its_getters() {
    let lo = LogOdds::octomap_default();
    // octomap-python 1.10's getters of a new OcTree.
    assert_eq!((lo.hit, lo.miss, lo.occupied), (0.847_297_85, -0.405_465_1, 0.0));
    assert_eq!((lo.clamp_min, lo.clamp_max), (-2.000_027_9, 3.511_030_7));
}

#[test]
fn an_end_cell_is_occupied_and_never_also_cleared() {
    let mut m = OccupancyMap::new(0.1, LogOdds::octomap_default()).unwrap();
    // The second beam runs through the first one's end cell.
    let u = insert(&mut m, [0.05, 0.05, 0.05], &[[0.55, 0.05, 0.05], [1.05, 0.05, 0.05]], -1.0);
    assert_eq!(u, ScanUpdate { free_updates: 9, occupied_updates: 2, became_occupied: 2, became_free: 0 });
    let k = |x: u16| [32768 + x, 32768, 32768];
    assert_eq!(m.value(k(5)), m.log_odds.hit);
    assert_eq!(m.value(k(10)), m.log_odds.hit);
    assert_eq!(m.value(k(4)), m.log_odds.miss);
    assert!(m.value(k(11)).is_nan());
}

#[test]
fn a_beam_past_max_range_clears_to_the_range_and_marks_nothing() {
    let mut m = OccupancyMap::new(0.1, LogOdds::octomap_default()).unwrap();
    let u = insert(&mut m, [0.05, 0.05, 0.05], &[[5.05, 0.05, 0.05]], 1.0);
    assert_eq!((u.occupied_updates, u.free_updates), (0, 10));
    assert!(cells_of(&m).values().all(|&v| v == m.log_odds.miss));
}

#[test]
fn a_cell_is_updated_once_per_scan_and_clamped() {
    let mut m = OccupancyMap::new(0.1, LogOdds::octomap_default()).unwrap();
    let lo = m.log_odds;
    let end = [[0.55f32, 0.05, 0.05]; 5];
    insert(&mut m, [0.05, 0.05, 0.05], &end, -1.0);
    let k = [32773, 32768, 32768];
    assert_eq!(m.value(k), lo.hit);
    for _ in 0..10 {
        insert(&mut m, [0.05, 0.05, 0.05], &end, -1.0);
    }
    assert_eq!(m.value(k), lo.clamp_max);
    for _ in 0..20 {
        insert(&mut m, [0.05, 0.05, 0.05], &[[0.95, 0.05, 0.05]], -1.0);
    }
    assert_eq!(m.value(k), lo.clamp_min);
}

#[test]
fn discretized_scans_send_one_beam_per_end_cell_to_its_centre() {
    let lo = LogOdds::octomap_default();
    let mut m = OccupancyMap::new(0.1, lo).unwrap();
    let origin = [0.05f32, 0.05, 0.05];
    let points = [[1.01f32, 0.32, 0.05], [1.09, 0.38, 0.02], [0.3, 1.2, 0.1]];
    m.insert_scan(origin, &points, -1.0, true, false, &mut Vec::new());
    let mut reference = BTreeMap::new();
    let centres = [[1.05f32, 0.35, 0.05], [0.35, 1.25, 0.15]];
    reference_insert(&mut reference, lo, 0.1, origin, &centres, -1.0);
    assert_eq!(cells_of(&m), reference);
}

#[test]
fn changes_report_flips_and_first_sightings() {
    let mut m = OccupancyMap::new(0.1, LogOdds::octomap_default()).unwrap();
    let mut changes = Vec::new();
    m.insert_scan([0.05, 0.05, 0.05], &[[0.35, 0.05, 0.05]], -1.0, false, true, &mut changes);
    assert_eq!(changes.len(), 4);
    assert_eq!(changes.iter().filter(|c| c.occupied).count(), 1);
    m.insert_scan([0.05, 0.05, 0.05], &[[0.35, 0.05, 0.05]], -1.0, false, true, &mut changes);
    assert!(changes.is_empty());
    // Two hits, then four misses leave it occupied, the fifth frees it.
    for _ in 0..4 {
        m.insert_scan([0.05, 0.05, 0.05], &[[0.55, 0.05, 0.05]], -1.0, false, false, &mut changes);
    }
    assert_eq!(changes, vec![]);
    m.insert_scan([0.05, 0.05, 0.05], &[[0.55, 0.05, 0.05]], -1.0, false, false, &mut changes);
    assert_eq!(
        changes,
        vec![CellChange { key: [32771, 32768, 32768], was_known: true, was_occupied: true, occupied: false }]
    );
}

#[test]
fn a_scan_into_a_coarse_leaf_splits_it_as_octomap_expands_nodes() {
    let lo = LogOdds::octomap_default();
    let mut m = OccupancyMap::new(0.1, lo).unwrap();
    // A free leaf of 32^3 cells (depth 11) at the origin's corner.
    m.set_leaf(Leaf { key: [32768, 32768, 32768], depth: 11, value: lo.clamp_min }, &mut Cursor::default());
    let mut reference = cells_of(&m);
    let (origin, points) = ([0.05f32, 0.05, 0.05], [[2.0f32, 1.0, 0.5], [4.0, 0.1, 0.1]]);
    insert(&mut m, origin, &points, -1.0);
    reference_insert(&mut reference, lo, 0.1, origin, &points, -1.0);
    assert_eq!(cells_of(&m), reference);
    // Split down to the touched bricks only: 8 per level (3 levels) plus bricks.
    let (bricks, coarse) = m.storage();
    assert!(bricks < 20 && coarse < 3 * 8, "{bricks} bricks, {coarse} coarse leaves");
}

fn beam() -> impl Strategy<Value = [f32; 3]> {
    prop::array::uniform3(-3.0f32..3.0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn sparse_map_equals_octomaps_rules_on_a_plain_map(
        scans in prop::collection::vec((prop::array::uniform3(-0.5f32..0.5), prop::collection::vec(beam(), 1..40)), 1..6),
        max_range in prop_oneof![Just(-1.0f64), 0.5f64..4.0],
        res in prop_oneof![Just(0.1f64), Just(0.05), Just(0.2)],
    ) {
        let lo = LogOdds::octomap_default();
        let mut m = OccupancyMap::new(res, lo).unwrap();
        let mut reference = BTreeMap::new();
        for (origin, points) in &scans {
            insert(&mut m, *origin, points, max_range);
            reference_insert(&mut reference, lo, res, *origin, points, max_range);
        }
        prop_assert_eq!(cells_of(&m), reference);
    }
}
