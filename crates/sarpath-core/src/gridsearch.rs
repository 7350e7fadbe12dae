//! Graph search on the voxel grid: the reference paths of a scene.
//!
//! * [`astar`]: 26-connected A* over voxels, step costs 1 / sqrt 2 / sqrt 3
//!   (times the resolution), no corner cutting: a move needs every voxel of
//!   its bounding box free (the target plus the "mixed" voxels), exactly the
//!   movement model of the Moving AI 3D benchmark (HOG2
//!   `VoxelGrid::CanMove`). Occupied voxels and everything outside the grid
//!   are blocked. The heuristic is the 3-D octile distance, which is the
//!   exact cost in free space, so it is admissible and consistent.
//! * [`shorten`]: any-angle shortening of a polyline by greedy string
//!   pulling, each shortcut checked with the grid's `segment_free`.
//! * [`connected`]: whether two voxels are joined by moves of the same model
//!   (flood fill with a bitset, no costs, no heap); [`component`]: every
//!   voxel joined to one.
//! * [`plan`]: start and goal points to a shortened path.
//!
//! What the native grid planners (`planner::{dijkstra, astar, theta_star,
//! ...}`) build on: `Lattice` (the free voxels as a graph, read straight
//! from the grid's bitset), `SearchNodes` (per-voxel search state kept
//! between searches, reset by stamps), and `best_first` (the A* / Dijkstra
//! loop) are crate-internal; [`astar`] is that loop with a fresh state.
//!
//! Why a hand-written A* rather than the `pathfinding` crate's `astar`:
//! the crate keeps parents and costs in an `IndexMap` keyed by node, which
//! on grids of 10^7 voxels is no faster (measured once on a 10.8 M voxel
//! grid: 0.59 s vs 0.43 s at 2.8e5 expansions, 8.2 s vs 8.8 s at 3.4e6 expansions
//! with `SARPATH_BENCH_WALL=1`; both are bound by the binary heap), while
//! ours needs no hashing, gives the expansion count, and shares the
//! neighbourhood-mask move test with the flood fill. The crate's `dijkstra`
//! serves the tests as an independent oracle. The flood fill (bitset of
//! visited voxels, explicit stack) covers a 8.4 M voxel component in 0.5 s.

use std::time::Instant;

use crate::geometry::Vec3;
use crate::grid::{bit, CollisionWorld, VoxelGrid};

const SQRT2: f64 = std::f64::consts::SQRT_2;
const SQRT3: f64 = 1.732_050_807_568_877_2;

/// One of the 26 moves with its cost (in voxels) and the linear offsets of
/// the voxels that must be free besides the target.
#[derive(Clone, Debug)]
#[cfg_attr(not(test), allow(dead_code))] // `mixed` serves the tests' oracle
pub(crate) struct Move {
    pub(crate) d: [i64; 3],
    pub(crate) offset: i64,
    pub(crate) cost: f64,
    /// Offsets of the mixed voxels (0, 2 or 6 of them).
    mixed: Vec<i64>,
    /// Bits (see `bit`) of the target and the mixed voxels: the move is
    /// allowed when all are set in the node's neighbourhood mask.
    pub(crate) need: u32,
}

fn moves(dims: [usize; 3]) -> Vec<Move> {
    let lin = |d: [i64; 3]| d[0] + dims[0] as i64 * (d[1] + dims[1] as i64 * d[2]);
    let mut out = Vec::with_capacity(26);
    for dz in -1i64..=1 {
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                let d = [dx, dy, dz];
                let axes = d.iter().filter(|&&c| c != 0).count();
                if axes == 0 {
                    continue;
                }
                // Every proper, non-empty subset of the changed axes.
                let changed: Vec<usize> = (0..3).filter(|&a| d[a] != 0).collect();
                let mut mixed = Vec::new();
                let mut need = bit(d);
                for mask in 1..(1u32 << changed.len()) - 1 {
                    let mut m = [0i64; 3];
                    for (b, &a) in changed.iter().enumerate() {
                        if mask & (1 << b) != 0 {
                            m[a] = d[a];
                        }
                    }
                    mixed.push(lin(m));
                    need |= bit(m);
                }
                let cost = [0.0, 1.0, SQRT2, SQRT3][axes];
                out.push(Move { d, offset: lin(d), cost, mixed, need });
            }
        }
    }
    out
}

/// 3-D octile distance in voxels: the cost of the cheapest free-space path.
pub fn octile(a: [usize; 3], b: [usize; 3]) -> f64 {
    let d = [0, 1, 2].map(|i| a[i].abs_diff(b[i]) as f64);
    let lo = d[0].min(d[1]).min(d[2]);
    let hi = d[0].max(d[1]).max(d[2]);
    let mid = d[0] + d[1] + d[2] - lo - hi;
    (SQRT3 - SQRT2) * lo + (SQRT2 - 1.0) * mid + hi
}

/// Straight-line distance between voxel centres, in voxels.
pub fn euclidean(a: [usize; 3], b: [usize; 3]) -> f64 {
    let d = [0, 1, 2].map(|i| a[i].abs_diff(b[i]) as f64);
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

#[derive(Clone, Debug, PartialEq)]
pub struct GridPath {
    /// Voxels from start to goal, both included.
    pub voxels: Vec<[usize; 3]>,
    /// Path cost in metres (voxel cost times the resolution).
    pub cost: f64,
    /// Nodes taken off the open list.
    pub expanded: usize,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SearchError {
    #[error("{what} voxel {voxel:?} is outside the grid of {dims:?} voxels")]
    OutsideGrid { what: &'static str, voxel: [i64; 3], dims: [usize; 3] },
    #[error("the centre of the {what} voxel {voxel:?} lies outside the flight volume")]
    CentreOutside { what: &'static str, voxel: [usize; 3] },
    #[error("{what} {point:?} lies in an occupied voxel {voxel:?}")]
    Occupied { what: &'static str, point: [f64; 3], voxel: [usize; 3] },
    #[error("no path: the goal voxel cannot be reached from the start voxel")]
    NoPath,
    #[error("the grid has {0} voxels; the search indexes them with u32 (at most 4294967295)")]
    TooLarge(usize),
}

/// An open-list entry. `h` breaks ties in full precision, so that the
/// reference paths (`plan`) stay the paths stored scene lengths came from.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Open {
    pub(crate) f: f64,
    pub(crate) h: f64,
    pub(crate) idx: u32,
}

impl Open {
    pub(crate) fn new(g: f64, h: f64, idx: usize) -> Self {
        Self { f: g + h, h, idx: idx as u32 }
    }

    /// The smallest f first; ties go to the node nearest the goal (smallest
    /// h), which keeps A* from fanning out on plateaus, then to the index.
    #[inline]
    fn before(&self, o: &Self) -> bool {
        self.f < o.f || (self.f == o.f && (self.h < o.h || (self.h == o.h && self.idx < o.idx)))
    }
}

/// The open list: a 4-ary min-heap holding each node once, moved up when
/// its g falls (the searches' lists reach 10^5-10^6 entries, beyond the
/// caches, where a pop costs a cache miss per level: four children per
/// level halve a binary heap's levels, and no stale duplicates are popped).
/// A node's place in the heap is kept in `SearchNodes`.
pub(crate) struct OpenList {
    items: Vec<Open>,
}

impl OpenList {
    /// The list of a search begun on `nodes`, holding its start `s`.
    pub(crate) fn start(s: usize, h: f64, nodes: &mut SearchNodes) -> Self {
        nodes.set(s, 0.0, s);
        nodes.pos[s] = 0;
        Self { items: vec![Open::new(0.0, h, s)] }
    }

    /// Node `j` reached at cost `g` from `parent`, `h` its heuristic: queued
    /// (again, if it was closed), or moved up if it is queued (its g only
    /// falls while it is open).
    pub(crate) fn reach(&mut self, nodes: &mut SearchNodes, j: usize, g: f64, parent: usize, h: f64) {
        let k = if nodes.seen(j) {
            nodes.pos[j] as usize
        } else {
            self.items.push(Open::new(g, h, j));
            self.items.len() - 1
        };
        nodes.set(j, g, parent);
        self.sift_up(k, Open::new(g, h, j), nodes);
    }

    fn sift_up(&mut self, mut i: usize, e: Open, nodes: &mut SearchNodes) {
        while i > 0 {
            let p = (i - 1) / 4;
            if !e.before(&self.items[p]) {
                break;
            }
            self.items[i] = self.items[p];
            nodes.pos[self.items[i].idx as usize] = i as u32;
            i = p;
        }
        self.items[i] = e;
        nodes.pos[e.idx as usize] = i as u32;
    }

    /// The node of least f, off the list (still to be closed by the caller).
    pub(crate) fn pop(&mut self, nodes: &mut SearchNodes) -> Option<usize> {
        let last = self.items.pop()?;
        let n = self.items.len();
        if n == 0 {
            return Some(last.idx as usize);
        }
        let top = self.items[0];
        let mut i = 0;
        loop {
            let first = 4 * i + 1;
            if first >= n {
                break;
            }
            let mut c = first;
            for k in first + 1..(first + 4).min(n) {
                if self.items[k].before(&self.items[c]) {
                    c = k;
                }
            }
            if !self.items[c].before(&last) {
                break;
            }
            self.items[i] = self.items[c];
            nodes.pos[self.items[i].idx as usize] = i as u32;
            i = c;
        }
        self.items[i] = last;
        nodes.pos[last.idx as usize] = i as u32;
        Some(top.idx as usize)
    }
}

#[inline]
fn coords(i: usize, dims: [usize; 3]) -> [usize; 3] {
    let x = i % dims[0];
    let r = i / dims[0];
    [x, r % dims[1], r / dims[1]]
}

#[inline]
fn index(v: [usize; 3], dims: [usize; 3]) -> usize {
    v[0] + dims[0] * (v[1] + dims[1] * v[2])
}

/// The free voxels of a grid as a graph: 26-connected moves of the Moving
/// AI model, linear indices x fastest. Voxels whose centre lies outside the
/// flight volume count as blocked: `segment_free` refuses points outside it,
/// so a path through them could not be flown.
pub struct Lattice<'g> {
    pub(crate) grid: &'g VoxelGrid,
    pub(crate) dims: [usize; 3],
    /// Per axis, the voxels `lo..hi` have their centre in the volume.
    lo: [usize; 3],
    hi: [usize; 3],
    pub(crate) moves: Vec<Move>,
}

impl<'g> Lattice<'g> {
    pub fn new(grid: &'g VoxelGrid) -> Result<Self, SearchError> {
        let n = grid.dims.iter().product::<usize>();
        if n >= u32::MAX as usize {
            return Err(SearchError::TooLarge(n));
        }
        let (lo, hi) = grid.enterable();
        Ok(Self { grid, dims: grid.dims, lo, hi, moves: moves(grid.dims) })
    }

    pub(crate) fn len(&self) -> usize {
        self.dims.iter().product()
    }

    #[inline]
    pub(crate) fn index(&self, v: [usize; 3]) -> usize {
        index(v, self.dims)
    }

    #[inline]
    pub(crate) fn coords(&self, i: usize) -> [usize; 3] {
        coords(i, self.dims)
    }

    #[inline]
    fn inside(&self, c: [i64; 3]) -> bool {
        (0..3).all(|a| c[a] >= self.lo[a] as i64 && c[a] < self.hi[a] as i64)
    }

    /// Whether voxel `v` is a node of the graph (in the volume and free).
    #[inline]
    pub(crate) fn free(&self, v: [usize; 3]) -> bool {
        self.inside(v.map(|c| c as i64)) && !self.grid.occupied(v)
    }

    /// Linear index of voxel `v`, checked to be a node: the endpoints of a
    /// search, `what` naming which.
    pub(crate) fn check(&self, v: [usize; 3], what: &'static str) -> Result<usize, SearchError> {
        if (0..3).any(|a| v[a] >= self.dims[a]) {
            let voxel = v.map(|c| c as i64);
            return Err(SearchError::OutsideGrid { what, voxel, dims: self.dims });
        }
        if self.grid.occupied(v) {
            return Err(SearchError::Occupied { what, point: self.grid.center(v).to_array(), voxel: v });
        }
        if !self.inside(v.map(|c| c as i64)) {
            return Err(SearchError::CentreOutside { what, voxel: v });
        }
        Ok(self.index(v))
    }

    /// Free voxels among the 26 neighbours of `v` as a mask (bits by `bit`;
    /// `v`'s own bit too). Most voxels' blocks lie inside one brick's x and
    /// y, and are read as three words; the rest voxel by voxel.
    #[inline]
    pub(crate) fn free_neighbours(&self, v: [usize; 3]) -> u32 {
        let interior = (0..3).all(|a| v[a] > self.lo[a] && v[a] + 1 < self.hi[a]);
        match interior.then(|| self.grid.occupied_around(v)).flatten() {
            Some(occupied) => !occupied & ((1 << 27) - 1),
            None => self.free_neighbours_one_by_one(v, interior),
        }
    }

    fn free_neighbours_one_by_one(&self, v: [usize; 3], interior: bool) -> u32 {
        let mut m = 0u32;
        let mut k = 0;
        for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let c = [v[0] as i64 + dx, v[1] as i64 + dy, v[2] as i64 + dz];
                    if (interior || self.inside(c)) && !self.grid.occupied(c.map(|x| x as usize)) {
                        m |= 1 << k;
                    }
                    k += 1;
                }
            }
        }
        m
    }

    /// The moves out of `v` (index `i`): `(target index, cost in voxels)`.
    #[inline]
    pub(crate) fn successors(&self, v: [usize; 3], i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let free = self.free_neighbours(v);
        self.moves
            .iter()
            .filter(move |m| free & m.need == m.need)
            .map(move |m| ((i as i64 + m.offset) as usize, m.cost))
    }
}

/// Per-voxel search state kept from one search to the next: the arrays are
/// sized to the grid once, and a stamp per node tells whether the current
/// search wrote it, so a search costs what it touches rather than a pass
/// over the whole grid (10^6-10^7 voxels) to clear it.
///
/// A node is (cost from the start, parent, stamp of the search that last
/// wrote it). All zeros is a node no search has written (stamps start at
/// 2), so the arrays start as zeros: the allocator hands those out as
/// untouched pages, and a search on a large map holds the pages of the
/// voxels it reaches, not 20 bytes for every voxel (3.2 GB at 1.6e8).
pub struct SearchNodes {
    node: Vec<(f64, u32, u32)>,
    /// Place in the open list of the nodes the current search has seen.
    pos: Vec<u32>,
    /// Nodes stamped `open` belong to the current search; `open + 1` marks
    /// them closed (taken off the open list).
    open: u32,
}

impl Default for SearchNodes {
    fn default() -> Self {
        Self::new()
    }
}

impl SearchNodes {
    pub fn new() -> Self {
        Self { node: Vec::new(), pos: Vec::new(), open: 0 }
    }

    /// Start a search on a lattice of `n` voxels.
    pub(crate) fn begin(&mut self, n: usize) {
        if self.node.len() != n || self.open >= u32::MAX - 2 {
            self.node = vec![(0.0, 0, 0); n];
            self.pos = vec![0; n];
            self.open = 0;
        }
        self.open += 2;
    }

    #[inline]
    pub(crate) fn g(&self, i: usize) -> f64 {
        let (g, _, stamp) = self.node[i];
        if stamp >= self.open { g } else { f64::INFINITY }
    }

    #[inline]
    pub(crate) fn parent(&self, i: usize) -> usize {
        self.node[i].1 as usize
    }

    /// Reached by the current search and not closed: on its open list.
    #[inline]
    fn seen(&self, i: usize) -> bool {
        self.node[i].2 == self.open
    }

    #[inline]
    pub(crate) fn closed(&self, i: usize) -> bool {
        self.node[i].2 == self.open + 1
    }

    #[inline]
    pub(crate) fn set(&mut self, i: usize, g: f64, parent: usize) {
        self.node[i] = (g, parent as u32, self.open);
    }

    #[inline]
    pub(crate) fn close(&mut self, i: usize) {
        self.node[i].2 = self.open + 1;
    }

    /// The voxels from the search's start to `t`, following parents.
    pub(crate) fn trace(&self, lattice: &Lattice, s: usize, t: usize) -> Vec<[usize; 3]> {
        let mut voxels = vec![lattice.coords(t)];
        let mut c = t;
        while c != s {
            c = self.parent(c);
            voxels.push(lattice.coords(c));
        }
        voxels.reverse();
        voxels
    }
}

/// Best-first search from `s` to `t` over the lattice's moves, a move into
/// node `j` costing its length times `weight(j)` (1 for a plain search,
/// infinite where the node may not be entered), ordered by g + `h`: A* with
/// a heuristic consistent for unit weights (it stays so for weights >= 1),
/// Dijkstra with `h = 0`.
pub(crate) fn best_first(
    lattice: &Lattice,
    s: usize,
    t: usize,
    h: impl Fn([usize; 3]) -> f64,
    weight: impl Fn(usize) -> f64,
    nodes: &mut SearchNodes,
) -> Result<GridPath, SearchError> {
    nodes.begin(lattice.len());
    let mut open = OpenList::start(s, h(lattice.coords(s)), nodes);
    let mut expanded = 0usize;
    while let Some(i) = open.pop(nodes) {
        nodes.close(i);
        expanded += 1;
        let gn = nodes.g(i);
        if i == t {
            let voxels = nodes.trace(lattice, s, t);
            return Ok(GridPath { voxels, cost: gn * lattice.grid.resolution, expanded });
        }
        for (j, cost) in lattice.successors(lattice.coords(i), i) {
            let gj = gn + cost * weight(j);
            // Strictly better only: with a consistent heuristic a closed node
            // is never improved, except by rounding (equal-cost paths summed
            // in another order), which reopens it as before the open list
            // held each node once, so the reference paths stay the same.
            if gj < nodes.g(j) {
                open.reach(nodes, j, gj, i, h(lattice.coords(j)));
            }
        }
    }
    Err(SearchError::NoPath)
}

/// Breadth-first search from `from` over the lattice's moves until a node
/// `found` accepts: that node, or `None` when none is reachable, and the
/// nodes taken off the queue. A node's g in `nodes` is its number of moves
/// from `from`, its parent the node it was reached from.
pub(crate) fn breadth_first(
    lattice: &Lattice,
    from: usize,
    found: impl Fn(usize) -> bool,
    nodes: &mut SearchNodes,
) -> (Option<usize>, usize) {
    nodes.begin(lattice.len());
    nodes.set(from, 0.0, from);
    if found(from) {
        return (Some(from), 0);
    }
    let mut queue = std::collections::VecDeque::from([from as u32]);
    let mut expanded = 0usize;
    while let Some(idx) = queue.pop_front() {
        let i = idx as usize;
        expanded += 1;
        let next = nodes.g(i) + 1.0;
        for (j, _) in lattice.successors(lattice.coords(i), i) {
            if nodes.g(j).is_infinite() {
                nodes.set(j, next, i);
                if found(j) {
                    return (Some(j), expanded);
                }
                queue.push_back(j as u32);
            }
        }
    }
    (None, expanded)
}

/// Whether the move `m` from voxel `v` (linear index `i`) stays in the grid
/// and sweeps only free voxels: the plain form of the mask test, kept for
/// the tests' independent oracle.
#[cfg(test)]
fn can_move(cells: &[u8], dims: [usize; 3], v: [usize; 3], i: usize, m: &Move) -> Option<usize> {
    for a in 0..3 {
        let c = v[a] as i64 + m.d[a];
        if c < 0 || c >= dims[a] as i64 {
            return None;
        }
    }
    let t = (i as i64 + m.offset) as usize;
    if cells[t] != 0 {
        return None;
    }
    // The mixed voxels lie in the move's bounding box, hence in the grid.
    if m.mixed.iter().any(|&o| cells[(i as i64 + o) as usize] != 0) {
        return None;
    }
    Some(t)
}

/// Optimal 26-connected path between two free voxels (see the module docs).
pub fn astar(grid: &VoxelGrid, start: [usize; 3], goal: [usize; 3]) -> Result<GridPath, SearchError> {
    astar_weighted(grid, start, goal, |_| 1.0)
}

/// A* where a move into voxel `v` costs its length times `weight(v)`, at
/// least 1 everywhere: the cheapest path by that measure, which detours
/// around the voxels weighed up while the detour costs less than their
/// weight. `cost` is the weighted cost.
pub fn astar_weighted(grid: &VoxelGrid, start: [usize; 3], goal: [usize; 3], weight: impl Fn([usize; 3]) -> f64)
                      -> Result<GridPath, SearchError> {
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(start, "start")?;
    let t = lattice.check(goal, "goal")?;
    let w = |j: usize| weight(lattice.coords(j));
    best_first(&lattice, s, t, |v| octile(v, goal), w, &mut SearchNodes::new())
}

/// Whether `goal` can be reached from `start` by 26-connected moves without
/// corner cutting (the A* model). A flood fill with a bitset of visited
/// voxels and an explicit stack: linear in the free voxels reached.
pub fn connected(grid: &VoxelGrid, start: [usize; 3], goal: [usize; 3]) -> Result<bool, SearchError> {
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(start, "start")?;
    let t = lattice.check(goal, "goal")?;
    Ok(flood(&lattice, s, Some(t)).0)
}

/// Flood fill from `s`; stops early at `target`. Returns (target reached,
/// voxels visited, the visited voxels as a bitset over the linear index).
fn flood(lattice: &Lattice, s: usize, target: Option<usize>) -> (bool, usize, Vec<u64>) {
    let mut seen = vec![0u64; lattice.len().div_ceil(64)];
    let mark = |seen: &mut [u64], i: usize| -> bool {
        let (w, b) = (i >> 6, 1u64 << (i & 63));
        let new = seen[w] & b == 0;
        seen[w] |= b;
        new
    };
    mark(&mut seen, s);
    let mut stack = vec![s as u32];
    let mut visited = 1usize;
    while let Some(idx) = stack.pop() {
        let i = idx as usize;
        if Some(i) == target {
            return (true, visited, seen);
        }
        for (j, _) in lattice.successors(lattice.coords(i), i) {
            if mark(&mut seen, j) {
                if Some(j) == target {
                    return (true, visited + 1, seen);
                }
                visited += 1;
                stack.push(j as u32);
            }
        }
    }
    (false, visited, seen)
}

/// Number of free voxels reachable from `start` (its connected component).
pub fn component_size(grid: &VoxelGrid, start: [usize; 3]) -> Result<usize, SearchError> {
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(start, "start")?;
    Ok(flood(&lattice, s, None).1)
}

/// The free voxels reachable from `start` (its connected component): one
/// flag per voxel, x fastest (the order of `VoxelGrid::occupancy_xyz`), so
/// that many candidate goals are tested against one flood fill.
pub fn component(grid: &VoxelGrid, start: [usize; 3]) -> Result<Vec<bool>, SearchError> {
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(start, "start")?;
    let seen = flood(&lattice, s, None).2;
    let n = grid.dims.iter().product::<usize>();
    Ok((0..n).map(|i| seen[i >> 6] >> (i & 63) & 1 == 1).collect())
}

/// Travel cost from `start` to every free voxel it reaches, in tenths of a
/// voxel (`u32::MAX` where it does not reach): Dijkstra over the lattice's
/// moves with their costs rounded to 10, 14 and 17 (1, sqrt 2, sqrt 3; at
/// most 2 % short), so that a circular queue of 18 buckets (Dial 1969)
/// replaces the heap and the whole component costs about a flood fill.
/// The tests' exhaustive oracle of [`least_score`].
#[cfg(test)]
pub(crate) fn distances(grid: &VoxelGrid, start: [usize; 3]) -> Result<Vec<u32>, SearchError> {
    const BUCKETS: usize = 18;
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(start, "start")?;
    let mut dist = Costs::new(lattice.len());
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); BUCKETS];
    dist.set(s, 0);
    buckets[0].push(s as u32);
    let (mut queued, mut cost) = (1usize, 0u32);
    while queued > 0 {
        let bucket = std::mem::take(&mut buckets[cost as usize % BUCKETS]);
        queued -= bucket.len();
        for &idx in &bucket {
            let i = idx as usize;
            if dist.get(i) != cost {
                continue; // reached more cheaply since it was queued
            }
            for (j, step) in lattice.successors(lattice.coords(i), i) {
                let d = cost + tenths(step);
                if d < dist.get(j) {
                    dist.set(j, d);
                    buckets[d as usize % BUCKETS].push(j as u32);
                    queued += 1;
                }
            }
        }
        cost += 1;
    }
    Ok((0..lattice.len()).map(|i| dist.get(i)).collect())
}

/// A search's least cost so far per voxel (`u32::MAX`: unreached), held
/// as `u32::MAX - cost` so that the array starts as zeros: the allocator
/// hands those out as untouched pages, and a search pays for the pages it
/// reaches, not for writing the whole grid (64 MB at 16 million voxels).
struct Costs(Vec<u32>);

impl Costs {
    fn new(n: usize) -> Self {
        Self(vec![0; n])
    }

    #[inline]
    fn get(&self, i: usize) -> u32 {
        u32::MAX - self.0[i]
    }

    #[inline]
    fn set(&mut self, i: usize, cost: u32) {
        self.0[i] = u32::MAX - cost;
    }
}

/// A move's cost in tenths of a voxel, rounded: 10, 14 or 17. Its squared
/// length is 1, 2 or 3 within rounding, so truncating it plus a half picks
/// the entry rounding would, without a libm call per move.
#[inline]
fn tenths(step: f64) -> u32 {
    [0, 10, 14, 17][(step * step + 0.5) as usize]
}

/// The reached voxel of least score `weight * travel + |centre - target|`
/// among those `accept` takes (of equal scores, the one of least index),
/// `travel` being [`distances`]' cost from `start` in metres: the same
/// voxel as scoring every entry of `distances`, found without reaching the
/// whole component. The search is A* with [`distances`]' integer costs and
/// the integer heuristic `floor(r * |centre - target|)` in tenths of a voxel,
/// `r` the lesser of 0.9 and `1 / weight`. It is consistent (a move's
/// rounded cost is at least 0.9 of its length plus the tenth a floor can
/// lose), so a voxel is taken with its final cost, in order of keys, from
/// a circular queue of buckets as in `distances`; and a key, in metres and
/// times `weight`, never exceeds the voxel's score. Once it exceeds the
/// best score found, nothing left can beat that. `accept` is asked only of
/// a voxel that would be the best so far.
pub fn least_score(
    grid: &VoxelGrid,
    start: [usize; 3],
    target: Vec3,
    weight: f64,
    mut accept: impl FnMut([usize; 3]) -> bool,
) -> Result<Option<[usize; 3]>, SearchError> {
    // A move raises the key by at most 17 plus 0.9 of its 17.3 tenths plus 1.
    const BUCKETS: usize = 64;
    let lattice = Lattice::new(grid)?;
    let s = lattice.check(start, "start")?;
    let tenth = 0.1 * grid.resolution;
    let r = 0.9f64.min(1.0 / weight);
    let heuristic = |v: [usize; 3]| (r * grid.center(v).distance(target) / tenth) as u32;
    let mut dist = Costs::new(lattice.len());
    let mut buckets: Vec<Vec<(u32, u32)>> = vec![Vec::new(); BUCKETS];
    dist.set(s, 0);
    let mut key = heuristic(start);
    buckets[key as usize % BUCKETS].push((s as u32, 0));
    let mut queued = 1usize;
    let mut best: Option<(f64, usize)> = None;
    while queued > 0 && best.is_none_or(|(b, _)| key as f64 * tenth * weight <= b + 1e-9) {
        while let Some((idx, w)) = buckets[key as usize % BUCKETS].pop() {
            queued -= 1;
            let i = idx as usize;
            if dist.get(i) != w {
                continue; // reached more cheaply since it was queued
            }
            let v = lattice.coords(i);
            let score = weight * (w as f64 * 0.1 * grid.resolution) + grid.center(v).distance(target);
            if best.is_none_or(|(b, bi)| score < b || (score == b && i < bi)) && accept(v) {
                best = Some((score, i));
            }
            for (j, step) in lattice.successors(v, i) {
                let d = w + tenths(step);
                if d < dist.get(j) {
                    dist.set(j, d);
                    buckets[(d + heuristic(lattice.coords(j))) as usize % BUCKETS].push((j as u32, d));
                    queued += 1;
                }
            }
        }
        key += 1;
    }
    Ok(best.map(|(_, i)| lattice.coords(i)))
}

pub fn polyline_length(p: &[Vec3]) -> f64 {
    p.windows(2).map(|w| (w[1] - w[0]).length()).sum()
}

/// Any-angle shortening by greedy string pulling: from each kept vertex,
/// jump to the furthest later vertex reachable by a `segment_free` straight
/// line (walking forward until the first blocked one), and repeat over the
/// result until no vertex is removed. Endpoints are kept; every leg of the
/// result is `segment_free` provided every leg of the input is, and by the
/// triangle inequality the result is never longer than the input.
pub fn shorten(world: &dyn CollisionWorld, path: &[Vec3]) -> Vec<Vec3> {
    let mut cur: Vec<Vec3> = path.to_vec();
    loop {
        let n = cur.len();
        if n <= 2 {
            return cur;
        }
        let mut out = vec![cur[0]];
        let mut i = 0;
        while i < n - 1 {
            let mut j = i + 1;
            let mut k = i + 2;
            while k < n && world.segment_free(cur[i], cur[k]) {
                j = k;
                k += 1;
            }
            out.push(cur[j]);
            i = j;
        }
        if out.len() == n {
            return out;
        }
        cur = out;
    }
}

/// Pulls a free polyline taut, in passes of two steps until a pass shortens
/// it by less than `TOLERANCE` m. First the legs are cut into points half a
/// voxel apart and string-pulled again ([`shorten`]): its greedy jumps then
/// start and end anywhere along the old legs, not only at their ends, so a
/// bend that stopped at a voxel centre near a corner moves towards it. Then
/// each interior vertex `b` moves towards the nearest point of the chord
/// between its neighbours `a` and `c`: `|ab| + |bc|` is convex along that
/// move and least on the chord, so any move whose two legs are
/// `segment_free` shortens the path; the move is halved until they are, or
/// given up. Endpoints stay; every leg stays free.
pub fn tighten(world: &dyn CollisionWorld, path: &[Vec3]) -> Vec<Vec3> {
    const PASSES: usize = 20;
    const TOLERANCE: f64 = 1e-3;
    let spacing = 0.5 * world.voxels().resolution;
    let mut cur = shorten(world, path);
    for _ in 0..PASSES {
        let mut next = shorten(world, &densified(&cur, spacing));
        // A point laid on a free leg can fall on the corner the leg grazes,
        // and `shorten` trusts the legs between neighbours.
        if !next.windows(2).all(|w| world.segment_free(w[0], w[1])) {
            next = cur.clone();
        }
        for i in 1..next.len().saturating_sub(1) {
            if let Some(moved) = taut_move(world, next[i - 1], next[i], next[i + 1]) {
                next[i] = moved;
            }
        }
        let gain = polyline_length(&cur) - polyline_length(&next);
        cur = next;
        if gain < TOLERANCE {
            break;
        }
    }
    cur
}

/// Where vertex `b` between `a` and `c` moves to shorten `|ab| + |bc|` with
/// both legs free, if anywhere: towards the chord `ac` (the shortest way,
/// often blocked when a leg grazes a corner), else along one of its own
/// legs (never longer, by the triangle inequality), which slides a bend
/// resting on a corner's line towards the corner; each move halved until
/// free or given up.
fn taut_move(world: &dyn CollisionWorld, a: Vec3, b: Vec3, c: Vec3) -> Option<Vec3> {
    const HALVINGS: usize = 12;
    let chord = c - a;
    let t = if chord.length_squared() > 0.0 { ((b - a).dot(chord) / chord.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    let free = |m: Vec3| world.segment_free(a, m) && world.segment_free(m, c);
    let halved = |step: Vec3| (0..HALVINGS).map(move |k| b + step * 0.5f64.powi(k as i32));
    let length = |m: Vec3| (m - a).length() + (c - m).length();
    if let Some(m) = halved(a + chord * t - b).find(|&m| free(m)) {
        return Some(m);
    }
    // Both legs are checked even here: a point computed on a free leg may
    // round into the corner the leg grazes. Half-way keeps vertices apart.
    let towards_a = halved((a - b) * 0.5).find(|&m| free(m));
    let towards_c = halved((c - b) * 0.5).find(|&m| free(m));
    [towards_a, towards_c]
        .into_iter()
        .flatten()
        .filter(|&m| length(m) < length(b) - 1e-12)
        .min_by(|p, q| length(*p).total_cmp(&length(*q)))
}

/// `path` with points added along each leg, at most `spacing` apart.
fn densified(path: &[Vec3], spacing: f64) -> Vec<Vec3> {
    let mut out = Vec::with_capacity(path.len());
    for w in path.windows(2) {
        let n = ((w[1] - w[0]).length() / spacing).ceil().max(1.0) as usize;
        out.extend((0..n).map(|k| w[0].lerp(w[1], k as f64 / n as f64)));
    }
    out.extend(path.last());
    out
}

#[derive(Clone, Debug)]
pub struct GridPlan {
    /// Shortened path from the start point to the goal point.
    pub path: Vec<Vec3>,
    pub length: f64,
    /// The A* path: start point, the voxel centres, goal point.
    pub astar_path: Vec<Vec3>,
    pub astar_length: f64,
    /// A* cost between the start and goal voxels (metres).
    pub astar_cost: f64,
    pub expanded: usize,
    pub search_s: f64,
    pub shorten_s: f64,
}

/// The voxel holding point `p`, checked to be in the grid.
pub fn voxel_at(grid: &VoxelGrid, p: Vec3, what: &'static str) -> Result<[usize; 3], SearchError> {
    let q = (p - grid.origin) / grid.resolution;
    let v = [q.x.floor() as i64, q.y.floor() as i64, q.z.floor() as i64];
    if (0..3).any(|a| v[a] < 0 || v[a] >= grid.dims[a] as i64) || !grid.bounds.contains(p) {
        return Err(SearchError::OutsideGrid { what, voxel: v, dims: grid.dims });
    }
    let u = [v[0] as usize, v[1] as usize, v[2] as usize];
    if grid.occupied(u) {
        return Err(SearchError::Occupied { what, point: p.to_array(), voxel: u });
    }
    Ok(u)
}

/// Shortest grid path from point `start` to point `goal`, then shortened.
/// The start and goal points are joined to the centres of their voxels
/// (a segment inside one free voxel is free).
pub fn plan(grid: &VoxelGrid, start: Vec3, goal: Vec3) -> Result<GridPlan, SearchError> {
    let t0 = Instant::now();
    let sv = voxel_at(grid, start, "start")?;
    let gv = voxel_at(grid, goal, "goal")?;
    let found = astar(grid, sv, gv)?;
    let search_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mut astar_path = Vec::with_capacity(found.voxels.len() + 2);
    astar_path.push(start);
    astar_path.extend(found.voxels.iter().map(|&v| grid.center(v)));
    astar_path.push(goal);
    astar_path.dedup();
    let path = shorten(grid, &astar_path);
    Ok(GridPlan {
        length: polyline_length(&path),
        astar_length: polyline_length(&astar_path),
        astar_cost: found.cost,
        astar_path,
        path,
        expanded: found.expanded,
        search_s,
        shorten_s: t1.elapsed().as_secs_f64(),
    })
}

/// A grid whose occupied voxels are exactly `occupied` (linear indices are
/// not used so callers need not know the layout), covering
/// `origin + dims * resolution`.
pub fn grid_from_voxels(
    dims: [usize; 3],
    origin: Vec3,
    resolution: f64,
    occupied: &[[usize; 3]],
) -> Result<VoxelGrid, String> {
    let max = origin + Vec3::new(dims[0] as f64, dims[1] as f64, dims[2] as f64) * resolution;
    let mut grid = VoxelGrid::empty(crate::Aabb::new(origin, max), resolution).map_err(|e| e.to_string())?;
    if grid.dims != dims {
        return Err(format!("dims {dims:?} give a grid of {:?} voxels (rounding)", grid.dims));
    }
    for &v in occupied {
        if (0..3).any(|a| v[a] >= dims[a]) {
            return Err(format!("voxel {v:?} is outside the grid of {dims:?} voxels"));
        }
        grid.set_occupied(v, true);
    }
    Ok(grid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::testing::{box_world, boxes};
    use proptest::prelude::*;

    fn grid(dims: [usize; 3], occ: &[[usize; 3]]) -> VoxelGrid {
        grid_from_voxels(dims, Vec3::ZERO, 1.0, occ).unwrap()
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
            let mut g = crate::grid::tests::off_lattice(shift, extent);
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
        ) {
            let g = box_world(&b);
            let s = [s[0], s[1], s[2] % 8];
            prop_assume!(!g.occupied(s));
            let target = Vec3::from_array(target);
            // A scattered set of acceptable voxels, many of them not reached.
            let accept = |v: [usize; 3]| (taken >> ((v[0] * 7 + v[1] * 3 + v[2] * 5) % 64)) & 1 == 1;
            let way = distances(&g, s).unwrap();
            let mut best: Option<(f64, usize)> = None;
            for (i, &w) in way.iter().enumerate().filter(|(_, &w)| w != u32::MAX) {
                let v = coords(i, g.dims);
                let score = weight * (w as f64 * 0.1 * g.resolution) + g.center(v).distance(target);
                if accept(v) && best.is_none_or(|(b, _)| score < b) {
                    best = Some((score, i));
                }
            }
            let mut asked = 0;
            let found = least_score(&g, s, target, weight, |v| { asked += 1; accept(v) }).unwrap();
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
}
