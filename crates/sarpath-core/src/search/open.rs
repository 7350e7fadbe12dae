//! The searches' open list.

use super::lattice::SearchNodes;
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
            self.put(i, self.items[p], nodes);
            i = p;
        }
        self.put(i, e, nodes);
    }

    /// `e` at slot `i`, where its node finds it.
    #[inline]
    fn put(&mut self, i: usize, e: Open, nodes: &mut SearchNodes) {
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
            self.put(i, self.items[c], nodes);
            i = c;
        }
        self.put(i, last, nodes);
        Some(top.idx as usize)
    }
}

