use super::*;
use crate::map::occupancy::tests::{cells_of, insert};
use proptest::prelude::*;

fn lo() -> LogOdds {
    LogOdds::octomap_default()
}

/// Max-likelihood state of every known cell.
fn states(map: &OccupancyMap) -> std::collections::BTreeMap<Key, bool> {
    cells_of(map).into_iter().map(|(k, v)| (k, map.log_odds.is_occupied(v))).collect()
}

fn scanned(res: f64) -> OccupancyMap {
    let mut m = OccupancyMap::new(res, lo()).unwrap();
    let wall: Vec<[f32; 3]> = (0..400)
        .map(|i| [3.0 + (i % 3) as f32 * 0.01, -2.0 + (i / 20) as f32 * 0.2, -1.0 + (i % 20) as f32 * 0.1])
        .collect();
    for y in [-0.3f32, 0.0, 0.4] {
        insert(&mut m, [0.0, y, 0.2], &wall, 4.0);
    }
    m
}

fn bt(header: &str, data: &[u8]) -> Vec<u8> {
    let mut b = header.as_bytes().to_vec();
    b.extend_from_slice(data);
    b
}

const HEADER: &str = "# Octomap OcTree binary file\n# comment\nid OcTree\nsize 2\nres 0.1\ndata\n";

#[test]
fn written_trees_read_back_in_their_max_likelihood_state() {
    for res in [0.1, 0.05, 0.2] {
        let m = scanned(res);
        let bytes = encode_bt(&m);
        let back = parse_tree(&bytes, lo(), Some(res)).unwrap();
        assert_eq!(states(&back), states(&m));
        assert!(cells_of(&back).values().all(|&v| v == lo().clamp_min || v == lo().clamp_max));
        // Pruned: some leaves are coarser than a cell.
        let (header, start) = parse_header(&bytes).unwrap();
        let mut coarse = 0;
        TreeWalk::walk(&bytes[start..], header.format, &mut |_, depth, _| coarse += (depth < TREE_DEPTH) as usize)
            .unwrap();
        assert!(coarse > 0 && header.nodes > 1);
        assert_eq!(encode_bt(&back), bytes);
    }
}

#[test]
fn pruned_leaves_read_as_one_leaf_and_write_back_whole() {
    // Root: child 0 an inner node whose child 7 is an occupied leaf of
    // 2^14 cells a side; child 1 a free leaf of 2^15 a side.
    let data = [0b0111, 0, 0, 0b1000_0000];
    let bytes = bt(&HEADER.replace("size 2", "size 4"), &data);
    let m = parse_tree(&bytes, lo(), None).unwrap();
    let leaves: Vec<Leaf> = m.leaves().collect();
    assert_eq!(leaves.len(), 2);
    assert!(leaves.contains(&Leaf { key: [16384, 16384, 16384], depth: 2, value: lo().clamp_max }));
    assert!(leaves.contains(&Leaf { key: [32768, 0, 0], depth: 1, value: lo().clamp_min }));
    assert!(encode_bt(&m).ends_with(b"size 4\nres 0.1\ndata\n\x07\0\0\x80"));
    // 2^42 occupied cells are refused, not allocated.
    assert!(matches!(parse_occupied_cells(&bytes), Err(Problem::TooLarge(_))));
    // A depth-14 occupied leaf (4^3 cells) in an otherwise unknown tree.
    let mut chain = [3u8, 0].repeat(13);
    chain.extend([2, 0]);
    let bytes = bt(&HEADER.replace("size 2", "size 15"), &chain);
    let cells = parse_occupied_cells(&bytes).unwrap();
    assert_eq!((cells.occupied_leaves, cells.leaves, cells.cells.len()), (1, 1, 64));
    assert_eq!(cells.cells[0], [-32768; 3]);
    assert_eq!(cells.metric_min, [-3276.8; 3]);
    assert!((cells.metric_max[0] + 3276.4).abs() < 1e-9);
    let m = parse_tree(&bytes, lo(), None).unwrap();
    assert_eq!(m.storage(), (1, 0));
    assert_eq!(
        encode_bt(&m),
        bt(
            &HEADER
                .replace(
                    "# comment\n",
                    "# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
                )
                .replace("size 2", "size 15"),
            &chain
        )
    );
}

#[test]
fn the_empty_map_is_a_tree_of_no_nodes() {
    let m = OccupancyMap::new(0.1, lo()).unwrap();
    let bytes = encode_bt(&m);
    assert!(String::from_utf8_lossy(&bytes).ends_with("size 0\nres 0.1\ndata\n"));
    assert_eq!(parse_tree(&bytes, lo(), None).unwrap().leaves().count(), 0);
}

#[test]
fn resolutions_print_as_cpp_streams_do() {
    assert_eq!(format_g(0.1), "0.1");
    assert_eq!(format_g(0.05), "0.05");
    assert_eq!(format_g(1.0), "1");
    assert_eq!(format_g(0.123456789), "0.123457");
    assert_eq!(format_g(0.00001), "1e-05");
    assert_eq!(format_g(2500000.0), "2.5e+06");
}

fn problem(bytes: &[u8]) -> Problem {
    parse_tree(bytes, lo(), None).unwrap_err()
}

#[test]
fn bad_files_are_errors_that_say_why() {
    assert!(matches!(problem(b""), Problem::Empty));
    assert!(matches!(problem(b"\x89PNG\r\n\x1a\n garbage"), Problem::NotATree));
    assert!(matches!(problem(b"# Octomap OcTree file\nid OcTree\n"), Problem::Header(_)));
    assert!(matches!(problem(b"# Octomap OcTree binary file\nid OcTree\nres 0.1\n"), Problem::Header(_)));
    assert!(matches!(
        problem(&bt("# Octomap OcTree binary file\nsize 2\nres 0.1\ndata\n", &[2, 0])),
        Problem::Header(_)
    ));
    assert!(matches!(problem(&bt(&HEADER.replace("0.1", "-1"), &[2, 0])), Problem::Header(_)));
    assert!(matches!(problem(&bt(&HEADER.replace("0.1", "abc"), &[2, 0])), Problem::Header(_)));
    assert!(matches!(problem(&bt(&HEADER.replace("OcTree\n", "OcTreeStamped\n"), &[2, 0])), Problem::TreeType(_)));
    assert!(matches!(problem(&bt(HEADER, &[3])), Problem::Truncated { .. }));
    assert!(matches!(problem(&bt(HEADER, &[3, 0])), Problem::Truncated { .. }));
    assert!(matches!(problem(&bt(HEADER, &[2, 2])), Problem::SizeMismatch { header: 2, read: 3 }));
    // A chain of inner nodes one level too deep.
    let chain = [3u8, 0].repeat(16);
    assert!(matches!(problem(&bt(&HEADER.replace("size 2", "size 17"), &chain)), Problem::TooDeep));
    let ok = bt(HEADER, &[2, 0]);
    assert!(parse_tree(&ok, lo(), Some(0.1)).is_ok());
    assert!(matches!(parse_tree(&ok, lo(), Some(0.2)), Err(Problem::Resolution { .. })));
    // ColorOcTree and the deprecated id "1" are occupancy trees.
    assert!(parse_tree(&bt(&HEADER.replace("OcTree\n", "ColorOcTree\n"), &[2, 0]), lo(), None).is_ok());
    assert!(parse_tree(&bt(&HEADER.replace("OcTree\n", "1\n"), &[2, 0]), lo(), None).is_ok());
}

/// A `.ot` file: a chain of inner nodes from the root to depth 15,
/// whose node has two full-depth leaves (children 0 and 7).
fn full_tree(id: &str, extra: usize) -> Vec<u8> {
    let mut data = Vec::new();
    let node = |data: &mut Vec<u8>, value: f32, children: u8| {
        data.extend(value.to_le_bytes());
        data.extend(std::iter::repeat_n(7u8, extra));
        data.push(children);
    };
    for depth in 0..16 {
        node(&mut data, 0.5, if depth == 15 { 0b1000_0001 } else { 1 });
    }
    node(&mut data, 1.5, 0);
    node(&mut data, -0.5, 0);
    bt(&format!("# Octomap OcTree file\nid {id}\nsize 18\nres 0.05\ndata\n"), &data)
}

#[test]
fn full_trees_read_with_their_log_odds() {
    for (id, extra) in [("OcTree", 0), ("ColorOcTree", 3)] {
        let bytes = full_tree(id, extra);
        let m = parse_tree(&bytes, lo(), Some(0.05)).unwrap();
        assert_eq!(cells_of(&m).into_iter().collect::<Vec<_>>(), vec![([0, 0, 0], 1.5), ([1, 1, 1], -0.5)]);
        let cells = parse_occupied_cells(&bytes).unwrap();
        assert_eq!((cells.cells, cells.leaves), (vec![[-32768; 3]], 2));
        assert!(matches!(problem(&bytes[..bytes.len() - 1]), Problem::Truncated { .. }));
    }
    let mut nan = full_tree("OcTree", 0);
    let n = nan.len();
    nan[n - 5..n - 1].copy_from_slice(&f32::NAN.to_le_bytes());
    assert!(matches!(problem(&nan), Problem::BadValue(_)));
    assert!(matches!(problem(&full_tree("OcTreeStamped", 4)), Problem::TreeType(_)));
}

#[test]
fn errors_name_the_file() {
    let e = read_tree(Path::new("/no/such/map.bt"), lo(), None).unwrap_err();
    assert!(e.to_string().starts_with("/no/such/map.bt: cannot read it"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn truncated_or_corrupted_files_never_panic(cut in 0usize..4000, flips in prop::collection::vec((0usize..4000, any::<u8>()), 0..4)) {
        let mut bytes = encode_bt(&scanned(0.1));
        for (at, b) in flips {
            let n = bytes.len();
            bytes[at % n] ^= b;
        }
        bytes.truncate(cut.min(bytes.len()));
        let _ = parse_tree(&bytes, lo(), None);
        let _ = parse_occupied_cells(&bytes);
    }
}
