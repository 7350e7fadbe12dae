//! The free voxels of a grid as a graph, the 26 moves of the Moving AI
//! model, and the per-voxel state a search keeps between plans.

use super::open::OpenList;
use super::{GridPath, SearchError, SQRT2, SQRT3};
use crate::world::{bit, VoxelGrid};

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

pub(super) fn moves(dims: [usize; 3]) -> Vec<Move> {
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
#[inline]
pub(super) fn coords(i: usize, dims: [usize; 3]) -> [usize; 3] {
    let x = i % dims[0];
    let r = i / dims[0];
    [x, r % dims[1], r / dims[1]]
}

#[inline]
pub(super) fn index(v: [usize; 3], dims: [usize; 3]) -> usize {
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
    pub(super) lo: [usize; 3],
    pub(super) hi: [usize; 3],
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

    pub(super) fn free_neighbours_one_by_one(&self, v: [usize; 3], interior: bool) -> u32 {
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
    pub(super) pos: Vec<u32>,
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
    pub(super) fn seen(&self, i: usize) -> bool {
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
pub(super) fn can_move(cells: &[u8], dims: [usize; 3], v: [usize; 3], i: usize, m: &Move) -> Option<usize> {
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
