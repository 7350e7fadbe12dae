//! OctoMap's tree files: `.bt` read and written, `.ot` read.
//!
//! Both start with a text header (first line `# Octomap OcTree binary
//! file` or `# Octomap OcTree file`, then `id`, `size` = node count, `res`,
//! `data`) and hold the tree depth first. A `.bt` node
//! (`AbstractOccupancyOcTree::writeBinary`) is two bytes, two bits per
//! child (child `i` at bits `2 (i % 4)` of byte `i / 4`, as numbers): 1
//! free leaf, 2 occupied leaf, 3 inner node, 0 unknown; the children's own
//! bytes follow in child order. A written tree is made max-likelihood and
//! pruned first, so leaves can be coarser than a cell. A `.ot` node
//! (`OcTreeBaseImpl::writeData`) is its float log-odds (and, in a
//! ColorOcTree, three colour bytes), then one byte with a bit per existing
//! child, then the children.
//!
//! Every bad file is an error naming it and the problem; nothing the file
//! says is allocated before the structure it describes has been read.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::bricks::{self, Cursor, CELLS};
use super::key::{Key, TREE_DEPTH};
use super::occupancy::{Leaf, LogOdds, OccupancyMap, BRICK_DEPTH};

const BINARY_HEADER: &str = "# Octomap OcTree binary file";
/// A child's two-bit code in the binary format.
const UNKNOWN: u8 = 0b00;
const FREE: u8 = 0b01;
const OCCUPIED: u8 = 0b10;
const INNER: u8 = 0b11;
const FULL_HEADER: &str = "# Octomap OcTree file";

/// What is wrong with a map file.
#[derive(Debug, thiserror::Error)]
pub enum Problem {
    #[error("cannot read it: {0}")]
    Io(#[from] std::io::Error),
    #[error("cannot write it: {0}")]
    Write(std::io::Error),
    #[error("the file is empty")]
    Empty,
    #[error("not an OctoMap tree: the first line is neither `{BINARY_HEADER}` nor `{FULL_HEADER}`")]
    NotATree,
    #[error("bad header: {0}")]
    Header(String),
    #[error("tree type `{0}` is not an occupancy octree (OcTree or ColorOcTree)")]
    TreeType(String),
    #[error("truncated: the tree data ends after {data_bytes} bytes with the tree unfinished")]
    Truncated { data_bytes: usize },
    #[error("a node at depth {TREE_DEPTH} has children: the tree is deeper than OctoMap's {TREE_DEPTH} levels")]
    TooDeep,
    #[error("a leaf's log-odds is {0}")]
    BadValue(f32),
    #[error("the header says {header} nodes, the data holds {read}")]
    SizeMismatch { header: u64, read: u64 },
    #[error("resolution {file} m, expected {expected} m")]
    Resolution { file: f64, expected: f64 },
    #[error("too large to hold in memory: {0}")]
    TooLarge(String),
}

#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct MapFileError {
    pub path: PathBuf,
    pub problem: Problem,
}

/// How a file stores its nodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.bt`: occupancy bits only.
    Binary,
    /// `.ot`: every node's log-odds, and `extra` bytes (colour) per node.
    Full { extra: usize },
}

/// The header of a tree file.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    pub format: Format,
    pub id: String,
    pub nodes: u64,
    pub resolution: f64,
}

/// `AbstractOcTree::readHeader` after the first line: `#` comments, `id`,
/// `size`, `res` in any order up to `data`; unknown keywords skip their
/// line. Returns the header and where the tree data starts.
fn parse_header(bytes: &[u8]) -> Result<(Header, usize), Problem> {
    if bytes.is_empty() {
        return Err(Problem::Empty);
    }
    let first_end = bytes.iter().position(|&b| b == b'\n').unwrap_or(bytes.len());
    let first = &bytes[..first_end];
    let binary = if first.starts_with(BINARY_HEADER.as_bytes()) {
        true
    } else if first.starts_with(FULL_HEADER.as_bytes()) {
        false
    } else {
        return Err(Problem::NotATree);
    };
    let mut pos = (first_end + 1).min(bytes.len());
    let token = |pos: &mut usize| -> Option<&[u8]> {
        while *pos < bytes.len() && bytes[*pos].is_ascii_whitespace() {
            *pos += 1;
        }
        let start = *pos;
        while *pos < bytes.len() && !bytes[*pos].is_ascii_whitespace() {
            *pos += 1;
        }
        (start < *pos).then(|| &bytes[start..*pos])
    };
    let skip_line = |pos: &mut usize| {
        *pos = bytes[*pos..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |i| *pos + i + 1);
    };
    let value = |pos: &mut usize, name: &str| -> Result<String, Problem> {
        let t = token(pos).ok_or_else(|| Problem::Header(format!("`{name}` has no value")))?;
        Ok(String::from_utf8_lossy(t).into_owned())
    };
    let (mut id, mut nodes, mut resolution) = (None, 0u64, 0.0f64);
    loop {
        let Some(t) = token(&mut pos) else {
            return Err(Problem::Header("no `data` line".into()));
        };
        match t {
            b"data" => {
                skip_line(&mut pos);
                break;
            }
            b"id" => id = Some(value(&mut pos, "id")?),
            b"size" => {
                let v = value(&mut pos, "size")?;
                nodes = v.parse().map_err(|_| Problem::Header(format!("size `{v}` is not a node count")))?;
            }
            b"res" => {
                let v = value(&mut pos, "res")?;
                resolution = v.parse().map_err(|_| Problem::Header(format!("res `{v}` is not a number")))?;
            }
            _ => skip_line(&mut pos),
        }
    }
    let id = id.ok_or_else(|| Problem::Header("no `id`".into()))?;
    if !(resolution.is_finite() && resolution > 0.0) {
        return Err(Problem::Header(format!("resolution {resolution} is not positive")));
    }
    // OctoMap's deprecated id of an OcTree.
    let id = if id == "1" { "OcTree".to_string() } else { id };
    let format = match (binary, id.as_str()) {
        (true, "OcTree" | "ColorOcTree") => Format::Binary,
        (false, "OcTree") => Format::Full { extra: 0 },
        (false, "ColorOcTree") => Format::Full { extra: 3 },
        _ => return Err(Problem::TreeType(id)),
    };
    Ok((Header { format, id, nodes, resolution }, pos))
}

/// A leaf as a file stores it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stored {
    Free,
    Occupied,
    LogOdds(f32),
}

impl Stored {
    /// As OctoMap reads it: binary leaves at the clamping bounds.
    fn value(self, lo: &LogOdds) -> f32 {
        match self {
            Stored::Free => lo.clamp_min,
            Stored::Occupied => lo.clamp_max,
            Stored::LogOdds(v) => v,
        }
    }
}

/// A walk of a file's tree data, calling `visit(key, depth, leaf)` for
/// each leaf (`key` its lowest cell).
struct TreeWalk<'a> {
    data: &'a [u8],
    format: Format,
    pos: usize,
    nodes: u64,
    /// Inner nodes at brick depth: the bricks the tree needs.
    brick_nodes: u64,
}

type Visit<'v> = &'v mut dyn FnMut(Key, u32, Stored);

impl<'a> TreeWalk<'a> {
    fn walk(data: &'a [u8], format: Format, visit: Visit) -> Result<Self, Problem> {
        let mut tree = Self { data, format, pos: 0, nodes: 1, brick_nodes: 0 };
        match format {
            Format::Binary => {
                if !tree.binary_node([0; 3], 0, visit)? {
                    // OctoMap leaves a childless root at its initial value,
                    // `clamping_thres_max`: the whole tree is one occupied leaf.
                    visit([0; 3], 0, Stored::Occupied);
                }
            }
            Format::Full { .. } => tree.full_node([0; 3], 0, visit)?,
        }
        Ok(tree)
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], Problem> {
        let bytes = self.data.get(self.pos..self.pos + n).ok_or(Problem::Truncated { data_bytes: self.data.len() })?;
        self.pos += n;
        Ok(bytes)
    }

    /// The lowest cell of child `i` of the node at `depth` from `key`.
    fn child_key(key: Key, depth: u32, i: usize) -> Key {
        let half = 1u16 << (TREE_DEPTH - depth - 1);
        [key[0] + (i & 1) as u16 * half, key[1] + ((i >> 1) & 1) as u16 * half, key[2] + (i >> 2) as u16 * half]
    }

    /// Reads the `.bt` node at `depth` whose lowest cell is `key`; false
    /// when it has no children.
    fn binary_node(&mut self, key: Key, depth: u32, visit: Visit) -> Result<bool, Problem> {
        let b = self.take(2)?;
        let codes: [u8; 8] = std::array::from_fn(|i| (b[i / 4] >> (2 * (i % 4))) & 3);
        for (i, &code) in codes.iter().enumerate() {
            match code {
                FREE => visit(Self::child_key(key, depth, i), depth + 1, Stored::Free),
                OCCUPIED => visit(Self::child_key(key, depth, i), depth + 1, Stored::Occupied),
                INNER if depth + 1 == TREE_DEPTH => return Err(Problem::TooDeep),
                _ => {}
            }
            self.nodes += (code != UNKNOWN) as u64;
        }
        for i in (0..8).filter(|&i| codes[i] == INNER) {
            self.brick_nodes += (depth + 1 == BRICK_DEPTH) as u64;
            if !self.binary_node(Self::child_key(key, depth, i), depth + 1, visit)? {
                // An inner node without children: OctoMap sets it to the
                // maximum of no children, `-FLT_MAX`, a free leaf.
                visit(Self::child_key(key, depth, i), depth + 1, Stored::Free);
            }
        }
        Ok(codes.iter().any(|&c| c != UNKNOWN))
    }

    /// Reads the `.ot` node at `depth` whose lowest cell is `key`.
    fn full_node(&mut self, key: Key, depth: u32, visit: Visit) -> Result<(), Problem> {
        let Format::Full { extra } = self.format else { unreachable!("full_node walks .ot data") };
        let value = f32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes"));
        self.take(extra)?;
        let children = self.take(1)?[0];
        if children == 0 {
            if !value.is_finite() {
                return Err(Problem::BadValue(value));
            }
            visit(key, depth, Stored::LogOdds(value));
            return Ok(());
        }
        if depth == TREE_DEPTH {
            return Err(Problem::TooDeep);
        }
        self.brick_nodes += (depth == BRICK_DEPTH) as u64;
        for i in (0..8).filter(|i| children >> i & 1 == 1) {
            self.nodes += 1;
            self.full_node(Self::child_key(key, depth, i), depth + 1, visit)?;
        }
        Ok(())
    }
}

/// A parsed tree file: the header and the tree's shape, checked.
struct TreeFile<'a> {
    header: Header,
    data: &'a [u8],
    brick_nodes: u64,
}

impl<'a> TreeFile<'a> {
    /// Reads the header and walks the tree once with `visit`, checking it.
    fn check(bytes: &'a [u8], visit: Visit) -> Result<Self, Problem> {
        let (header, data_start) = parse_header(bytes)?;
        let data = &bytes[data_start..];
        if header.nodes == 0 {
            return Ok(Self { header, data, brick_nodes: 0 });
        }
        let tree = TreeWalk::walk(data, header.format, visit)?;
        if tree.nodes != header.nodes {
            return Err(Problem::SizeMismatch { header: header.nodes, read: tree.nodes });
        }
        Ok(Self { header, data, brick_nodes: tree.brick_nodes })
    }

    /// Walks the (checked) tree again.
    fn walk(&self, visit: Visit) -> Result<(), Problem> {
        if self.header.nodes > 0 {
            TreeWalk::walk(self.data, self.header.format, visit)?;
        }
        Ok(())
    }
}

fn read_file(path: &Path) -> Result<Vec<u8>, MapFileError> {
    std::fs::read(path).map_err(|e| MapFileError { path: path.to_path_buf(), problem: Problem::Io(e) })
}

/// A tree file's bytes as a map: `.bt` occupied leaves at `clamp_max`,
/// free ones at `clamp_min` (as OctoMap reads them), `.ot` leaves at their
/// log-odds; pruned leaves kept whole. With `expected_resolution`, a file
/// at another resolution is an error.
pub fn parse_tree(bytes: &[u8], log_odds: LogOdds, expected_resolution: Option<f64>) -> Result<OccupancyMap, Problem> {
    let file = TreeFile::check(bytes, &mut |_, _, _| {})?;
    let resolution = file.header.resolution;
    if let Some(expected) = expected_resolution {
        if (resolution - expected).abs() > 1e-9 * expected.abs() {
            return Err(Problem::Resolution { file: resolution, expected });
        }
    }
    let mut map = OccupancyMap::new(resolution, log_odds).map_err(|e| Problem::Header(e.to_string()))?;
    if !map.reserve_bricks(file.brick_nodes as usize) {
        return Err(Problem::TooLarge(format!("{} bricks of 8^3 cells", file.brick_nodes)));
    }
    let mut cursor = Cursor::default();
    file.walk(&mut |key, depth, stored| {
        map.set_leaf(Leaf { key, depth, value: stored.value(&log_odds) }, &mut cursor)
    })?;
    Ok(map)
}

/// `parse_tree` of the file at `path`.
pub fn read_tree(
    path: &Path,
    log_odds: LogOdds,
    expected_resolution: Option<f64>,
) -> Result<OccupancyMap, MapFileError> {
    let bytes = read_file(path)?;
    parse_tree(&bytes, log_odds, expected_resolution)
        .map_err(|problem| MapFileError { path: path.to_path_buf(), problem })
}

/// The occupied volume of a tree file, for scenes built on it.
#[derive(Clone, Debug, PartialEq)]
pub struct OccupiedCells {
    pub resolution: f64,
    /// Lattice indices (key minus 32768) of every occupied full-depth
    /// cell, pruned leaves expanded.
    pub cells: Vec<[i64; 3]>,
    pub occupied_leaves: u64,
    pub leaves: u64,
    /// Extent of all leaves, free ones included (`getMetricMin/Max`).
    pub metric_min: [f64; 3],
    pub metric_max: [f64; 3],
}

pub fn occupied_cells(path: &Path) -> Result<OccupiedCells, MapFileError> {
    let bytes = read_file(path)?;
    parse_occupied_cells(&bytes).map_err(|problem| MapFileError { path: path.to_path_buf(), problem })
}

fn parse_occupied_cells(bytes: &[u8]) -> Result<OccupiedCells, Problem> {
    // `.ot` leaves are occupied at a new tree's threshold, as OctoMap reads them.
    let lo = LogOdds::octomap_default();
    let occupied = |s: Stored| lo.is_occupied(s.value(&lo));
    let (mut cells, mut occupied_leaves, mut leaves) = (0u64, 0u64, 0u64);
    let (mut min, mut max) = ([i64::MAX; 3], [i64::MIN; 3]);
    let file = TreeFile::check(bytes, &mut |key, depth, stored| {
        let side = 1i64 << (TREE_DEPTH - depth);
        leaves += 1;
        for a in 0..3 {
            min[a] = min[a].min(key[a] as i64);
            max[a] = max[a].max(key[a] as i64 + side);
        }
        if occupied(stored) {
            occupied_leaves += 1;
            cells += (side * side * side) as u64;
        }
    })?;
    let resolution = file.header.resolution;
    let mut out = Vec::new();
    usize::try_from(cells)
        .ok()
        .and_then(|n| out.try_reserve_exact(n).ok())
        .ok_or_else(|| Problem::TooLarge(format!("{cells} occupied cells")))?;
    file.walk(&mut |key, depth, stored| {
        if occupied(stored) {
            let side = 1i64 << (TREE_DEPTH - depth);
            let k = super::key::lattice(key);
            for z in 0..side {
                for y in 0..side {
                    out.extend((0..side).map(|x| [k[0] + x, k[1] + y, k[2] + z]));
                }
            }
        }
    })?;
    let metric = |k: [i64; 3]| {
        k.map(|k| if leaves == 0 { 0.0 } else { (k - super::key::TREE_MAX_VAL as i64) as f64 * resolution })
    };
    Ok(OccupiedCells {
        resolution,
        cells: out,
        occupied_leaves,
        leaves,
        metric_min: metric(min),
        metric_max: metric(max),
    })
}

/// Interleaves three 13-bit brick indices, x lowest: bricks in the order
/// of a depth-first walk of the tree, each subtree one run.
fn morton(brick: u64) -> u64 {
    let spread = |mut v: u64| {
        let mut out = 0u64;
        for b in 0..13 {
            out |= (v & 1) << (3 * b);
            v >>= 1;
        }
        out
    };
    let b = bricks::brick_origin(brick).map(|k| (k >> bricks::SHIFT) as u64);
    spread(b[0]) | spread(b[1]) << 1 | spread(b[2]) << 2
}

/// A run of brick-depth nodes in the written tree.
#[derive(Clone, Copy)]
enum Part<'a> {
    /// Known throughout and of one state after max likelihood.
    Uniform {
        occupied: bool,
    },
    Cells(&'a [f32; CELLS]),
}

struct Item<'a> {
    /// Morton index of the first brick-depth node, and how many it covers.
    start: u64,
    span: u64,
    part: Part<'a>,
}

/// The writer's view of the map: brick-depth runs in tree order, with
/// running totals of uniform free and occupied nodes to tell a subtree
/// that prunes to one leaf in constant time.
struct Tree<'a> {
    items: Vec<Item<'a>>,
    free: Vec<u64>,
    occupied: Vec<u64>,
    log_odds: LogOdds,
    out: Vec<u8>,
    nodes: u64,
}

impl<'a> Tree<'a> {
    fn new(map: &'a OccupancyMap) -> Self {
        let lo = map.log_odds;
        let mut items: Vec<Item> = map
            .bricks()
            .map(|(b, values)| {
                let first = values[0];
                let uniform = !first.is_nan()
                    && values.iter().all(|&v| !v.is_nan() && lo.is_occupied(v) == lo.is_occupied(first));
                let part =
                    if uniform { Part::Uniform { occupied: lo.is_occupied(first) } } else { Part::Cells(values) };
                Item { start: morton(b), span: 1, part }
            })
            .collect();
        items.extend(map.leaves().filter(|l| l.depth <= BRICK_DEPTH).map(|l| Item {
            start: morton(bricks::brick_of(l.key)),
            span: 1 << (3 * (BRICK_DEPTH - l.depth)),
            part: Part::Uniform { occupied: lo.is_occupied(l.value) },
        }));
        items.sort_unstable_by_key(|i| i.start);
        let running = |occupied: bool| {
            let mut sum = 0;
            let mut out = vec![0];
            out.extend(items.iter().map(|i| {
                sum += match i.part {
                    Part::Uniform { occupied: o } if o == occupied => i.span,
                    _ => 0,
                };
                sum
            }));
            out
        };
        let (free, occupied) = (running(false), running(true));
        Self { items, free, occupied, log_odds: lo, out: Vec::new(), nodes: 0 }
    }

    /// Writes the inner node at `depth` (< brick depth) covering brick-depth
    /// nodes from `start`, whose items are `items[first..last]`.
    fn node(&mut self, depth: u32, start: u64, first: usize, last: usize) {
        let span = 1u64 << (3 * (BRICK_DEPTH - depth - 1));
        let mut bounds = [first; 9];
        for c in 0..8 {
            let end = start + (c as u64 + 1) * span;
            bounds[c + 1] = bounds[c] + self.items[bounds[c]..last].partition_point(|i| i.start < end);
        }
        let codes: [u8; 8] = std::array::from_fn(|c| {
            let (a, b) = (bounds[c], bounds[c + 1]);
            if a == b {
                UNKNOWN
            } else if self.free[b] - self.free[a] == span {
                FREE
            } else if self.occupied[b] - self.occupied[a] == span {
                OCCUPIED
            } else {
                INNER
            }
        });
        self.emit(&codes);
        for c in (0..8).filter(|&c| codes[c] == INNER) {
            if depth + 1 < BRICK_DEPTH {
                self.node(depth + 1, start + c as u64 * span, bounds[c], bounds[c + 1]);
            } else if let Part::Cells(values) = self.items[bounds[c]].part {
                self.cells(values);
            }
        }
    }

    /// Writes the inner node of `cells.len()` cells in a brick (an octant
    /// is a run of cells in Morton order).
    fn cells(&mut self, cells: &[f32]) {
        let lo = self.log_odds;
        let n = cells.len() / 8;
        let codes: [u8; 8] = std::array::from_fn(|c| {
            let octant = &cells[c * n..(c + 1) * n];
            let known = octant.iter().filter(|v| !v.is_nan()).count();
            let occupied = octant.iter().filter(|&&v| lo.is_occupied(v)).count();
            match (known, occupied) {
                (0, _) => UNKNOWN,
                (k, 0) if k == n => FREE,
                (k, o) if k == n && o == n => OCCUPIED,
                _ => INNER,
            }
        });
        self.emit(&codes);
        for c in (0..8).filter(|&c| codes[c] == INNER) {
            self.cells(&cells[c * n..(c + 1) * n]);
        }
    }

    fn emit(&mut self, codes: &[u8; 8]) {
        let byte = |cs: &[u8]| cs.iter().enumerate().fold(0u8, |b, (i, &c)| b | c << (2 * i));
        self.out.extend([byte(&codes[..4]), byte(&codes[4..])]);
        self.nodes += codes.iter().filter(|&&c| c != UNKNOWN).count() as u64;
    }
}

/// C++ `ostream << double` at its default precision (`%g`, 6 digits).
fn format_g(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let exponent = format!("{v:.5e}").split_once('e').map_or(0, |(_, e)| e.parse::<i32>().unwrap_or(0));
    let trim = |s: String| if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if (-4..6).contains(&exponent) {
        trim(format!("{v:.*}", (5 - exponent) as usize))
    } else {
        let s = format!("{v:.5e}");
        let (mantissa, e) = s.split_once('e').unwrap_or((&s, "0"));
        let e: i32 = e.parse().unwrap_or(0);
        format!("{}e{}{:02}", trim(mantissa.to_string()), if e < 0 { '-' } else { '+' }, e.abs())
    }
}

/// The map as OctoMap's `writeBinary` writes a tree: max likelihood,
/// pruned (a subtree known throughout in one state becomes one leaf; the
/// root stays a node).
pub fn encode_bt(map: &OccupancyMap) -> Vec<u8> {
    let mut tree = Tree::new(map);
    if !tree.items.is_empty() {
        tree.nodes = 1;
        let n = tree.items.len();
        tree.node(0, 0, 0, n);
    }
    let mut out = format!(
        "{BINARY_HEADER}\n# (feel free to add / change comments, but leave the first line as it is!)\n#\nid OcTree\nsize {}\nres {}\ndata\n",
        tree.nodes,
        format_g(map.resolution())
    )
    .into_bytes();
    out.extend_from_slice(&tree.out);
    out
}

pub fn write_bt(map: &OccupancyMap, path: &Path) -> Result<(), MapFileError> {
    let err = |e| MapFileError { path: path.to_path_buf(), problem: Problem::Write(e) };
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(err)?);
    f.write_all(&encode_bt(map)).and_then(|_| f.flush()).map_err(err)
}

#[cfg(test)]
mod tests;
