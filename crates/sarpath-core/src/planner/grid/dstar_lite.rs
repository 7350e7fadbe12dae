//! D* Lite (S. Koenig, M. Likhachev, "D* Lite", AAAI 2002; the optimised
//! version, fig. 4 of the paper) on the 26-connected voxel lattice of the
//! inflated grid, with the Moving AI movement model of `search`.
//!
//! The search runs backwards, from the fixed goal towards the moving start,
//! and is kept from one `plan` to the next: the map built in flight changes
//! a few voxels per scan, and D* Lite repairs only the part of the search
//! those changes reach. Each plan:
//!
//! 1. the start moved: `k_m += h(s_last, s_start)`, `s_last = s_start`,
//!    which keeps the keys already queued lower bounds;
//! 2. the changed voxels are found by comparing the grid's occupancy words
//!    with those seen at the last plan (`VoxelGrid::for_each_change`); a
//!    voxel's occupancy decides every move whose bounding box holds it, so
//!    the vertices within one voxel of it get their `rhs` recomputed from
//!    their successors and `UpdateVertex` (the paper's edge-cost update,
//!    without keeping old edge costs);
//! 3. `ComputeShortestPath` until the start is consistent and no queued key
//!    is below its key;
//! 4. the path follows, from the start, the successor minimising
//!    `c(s, s') + g(s')`.
//!
//! A new goal, or a grid of another shape, starts the search afresh
//! (`Initialize`). The priority queue is a binary heap with lazy deletion:
//! an entry is live while its stamp is the vertex's; dead entries are swept
//! out when they outnumber the live ones, which bounds the heap by the grid.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::time::Instant;

use serde::Serialize;

use crate::planner::grid::gridplan::{endpoints_or_failure, failure, voxel_plan, Shape, VOXEL_PATH_SHORTEN};
use crate::planner::params::flag;
use crate::planner::{reports_last, secs, PlanOutcome, PlanStats, Planner};
use crate::geometry::Vec3;
use crate::world::CollisionWorld;
use crate::search::{octile, Lattice, SearchError};

crate::parameters! {
    pub struct DstarLiteParams {
        shorten: bool = true => flag().about(VOXEL_PATH_SHORTEN),
    }
}

/// What one plan did to the search it kept.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct DstarLiteStats {
    /// The search was started afresh (first plan, new goal, other grid).
    pub initialised: bool,
    /// Voxels whose occupancy changed since the last plan.
    pub changed_voxels: usize,
    /// Vertices whose `rhs` was recomputed because of those changes.
    pub updated_vertices: usize,
    /// Vertices made consistent by `ComputeShortestPath` (also `expanded`).
    pub expanded: usize,
    /// Vertices queued when the plan ended.
    pub queued: usize,
    /// Cost (m) of the path between the voxel centres.
    pub grid_cost_m: Option<f64>,
}

#[derive(Clone, Copy, PartialEq)]
struct Key(f64, f64);

impl Key {
    fn less(self, o: Key) -> bool {
        self.0 < o.0 || (self.0 == o.0 && self.1 < o.1)
    }

    /// Whether the first component exceeds `o`'s by more than rounding.
    fn beyond(self, o: Key) -> bool {
        self.0 > o.0 + 1e-9 * (1.0 + o.0.abs())
    }
}

struct Entry {
    key: Key,
    idx: u32,
    stamp: u32,
}

impl PartialEq for Entry {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    /// Max-heap order: the lexicographically smallest key first.
    fn cmp(&self, o: &Self) -> Ordering {
        o.key.0.total_cmp(&self.key.0).then_with(|| o.key.1.total_cmp(&self.key.1)).then_with(|| o.idx.cmp(&self.idx))
    }
}

/// The search D* Lite keeps between plans.
struct Search {
    shape: Shape,
    /// The grid's occupancy words at the last plan.
    seen: Vec<u64>,
    goal: usize,
    last_start: usize,
    km: f64,
    g: Vec<f64>,
    rhs: Vec<f64>,
    /// Stamp of a vertex's live heap entry; 0 when it is not queued.
    queued: Vec<u32>,
    live: usize,
    next_stamp: u32,
    heap: BinaryHeap<Entry>,
    /// Vertices whose `rhs` was already recomputed for the current changes.
    touched: Vec<u32>,
    round: u32,
}

impl Search {
    /// `Initialize()`: everything at infinity but `rhs(goal) = 0`, the goal queued.
    fn new(lattice: &Lattice, start: usize, goal: usize) -> Self {
        let n = lattice.len();
        let mut s = Self {
            shape: Shape::of(lattice),
            seen: lattice.grid.occupancy_words().to_vec(),
            goal,
            last_start: start,
            km: 0.0,
            g: vec![f64::INFINITY; n],
            rhs: vec![f64::INFINITY; n],
            queued: vec![0; n],
            live: 0,
            next_stamp: 1,
            heap: BinaryHeap::new(),
            touched: vec![0; n],
            round: 0,
        };
        s.rhs[goal] = 0.0;
        s.update_vertex(lattice, start, goal);
        s
    }

    fn h(lattice: &Lattice, a: usize, b: usize) -> f64 {
        octile(lattice.coords(a), lattice.coords(b))
    }

    /// `CalculateKey(s)`.
    fn key(&self, lattice: &Lattice, start: usize, s: usize) -> Key {
        let m = self.g[s].min(self.rhs[s]);
        Key(m + Self::h(lattice, start, s) + self.km, m)
    }

    /// `UpdateVertex(u)`: queued, with a fresh key, exactly when inconsistent.
    fn update_vertex(&mut self, lattice: &Lattice, start: usize, u: usize) {
        if self.g[u] != self.rhs[u] {
            if self.queued[u] == 0 {
                self.live += 1;
            }
            if self.next_stamp == u32::MAX {
                self.renumber();
            }
            let stamp = self.next_stamp;
            self.next_stamp += 1;
            self.queued[u] = stamp;
            self.heap.push(Entry { key: self.key(lattice, start, u), idx: u as u32, stamp });
        } else if self.queued[u] != 0 {
            self.queued[u] = 0;
            self.live -= 1;
        }
    }

    /// `rhs(u) = min over successors s' of c(u, s') + g(s')`; a blocked
    /// voxel has no moves in or out.
    fn best_rhs(&self, lattice: &Lattice, u: usize) -> f64 {
        if u == self.goal {
            return 0.0;
        }
        let v = lattice.coords(u);
        if !lattice.free(v) {
            return f64::INFINITY;
        }
        lattice.successors(v, u).map(|(j, c)| c + self.g[j]).fold(f64::INFINITY, f64::min)
    }

    /// The live entry of least key, dead ones dropped on the way.
    fn top(&mut self) -> Option<(Key, usize)> {
        while let Some(e) = self.heap.peek() {
            if self.queued[e.idx as usize] == e.stamp {
                return Some((e.key, e.idx as usize));
            }
            self.heap.pop();
        }
        None
    }

    fn remove(&mut self, u: usize) {
        self.queued[u] = 0;
        self.live -= 1;
    }

    /// Step 2: the changed voxels, `rhs` recomputed around each. Returns
    /// (changed voxels, vertices updated).
    fn apply_changes(&mut self, lattice: &Lattice, start: usize) -> (usize, usize) {
        let mut changed = Vec::new();
        lattice.grid.for_each_change(&self.seen, |v, _| changed.push(v));
        if changed.is_empty() {
            return (0, 0);
        }
        self.seen.copy_from_slice(lattice.grid.occupancy_words());
        if self.round == u32::MAX {
            self.touched.fill(0);
            self.round = 0;
        }
        self.round += 1;
        let dims = lattice.dims;
        let mut updated = 0;
        for w in &changed {
            for dz in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        let c = [w[0] as i64 + dx, w[1] as i64 + dy, w[2] as i64 + dz];
                        if (0..3).any(|a| c[a] < 0 || c[a] >= dims[a] as i64) {
                            continue;
                        }
                        let u = lattice.index(c.map(|x| x as usize));
                        if self.touched[u] == self.round {
                            continue;
                        }
                        self.touched[u] = self.round;
                        self.rhs[u] = self.best_rhs(lattice, u);
                        self.update_vertex(lattice, start, u);
                        updated += 1;
                    }
                }
            }
        }
        (changed.len(), updated)
    }

    /// `ComputeShortestPath()`; returns the vertices made consistent. With
    /// `past_ties`, it goes on through every key whose first component
    /// equals the start's within rounding (see `plan`).
    fn compute_shortest_path(&mut self, lattice: &Lattice, start: usize, past_ties: bool) -> usize {
        let mut expanded = 0;
        while let Some((k_old, u)) = self.top() {
            let k_start = self.key(lattice, start, start);
            let more = if past_ties { !k_old.beyond(k_start) } else { k_old.less(k_start) };
            if !(more || self.rhs[start] > self.g[start]) {
                break;
            }
            if k_old.less(self.key(lattice, start, u)) {
                // U.Update(u, k_new): a fresh entry, the old one dead.
                self.update_vertex(lattice, start, u);
                continue;
            }
            self.heap.pop();
            self.remove(u);
            expanded += 1;
            let v = lattice.coords(u);
            if self.g[u] > self.rhs[u] {
                // Overconsistent: settle u, offer it to its predecessors.
                self.g[u] = self.rhs[u];
                let gu = self.g[u];
                for (s, c) in lattice.successors(v, u) {
                    if s != self.goal && c + gu < self.rhs[s] {
                        self.rhs[s] = c + gu;
                        self.update_vertex(lattice, start, s);
                    }
                }
            } else {
                // Underconsistent: u's old cost is void; so is every rhs built on it.
                let g_old = self.g[u];
                self.g[u] = f64::INFINITY;
                for (s, c) in lattice.successors(v, u).chain([(u, 0.0)]) {
                    if s != self.goal && self.rhs[s] == c + g_old {
                        self.rhs[s] = self.best_rhs(lattice, s);
                    }
                    self.update_vertex(lattice, start, s);
                }
            }
            self.compact();
        }
        expanded
    }

    /// Live entries only, stamped afresh from 1: stamps run out after 2^32
    /// pushes, which a long flight on a large grid can reach.
    fn renumber(&mut self) {
        let mut live: Vec<Entry> = std::mem::take(&mut self.heap)
            .into_vec()
            .into_iter()
            .filter(|e| self.queued[e.idx as usize] == e.stamp)
            .collect();
        for (k, e) in live.iter_mut().enumerate() {
            e.stamp = k as u32 + 1;
            self.queued[e.idx as usize] = e.stamp;
        }
        self.next_stamp = live.len() as u32 + 1;
        self.heap = BinaryHeap::from(live);
    }

    /// Sweeps dead entries out once they outnumber the live ones fourfold.
    fn compact(&mut self) {
        if self.heap.len() > 4 * self.live + 4096 {
            let queued = &self.queued;
            self.heap.retain(|e| queued[e.idx as usize] == e.stamp);
        }
    }

    /// Step 4: from the start, the successor minimising `c + g` each time.
    fn path(&self, lattice: &Lattice, start: usize) -> Result<(Vec<[usize; 3]>, f64), SearchError> {
        // The loop may end with the start overconsistent: rhs, not g, says
        // whether a path is known (the paper's main loop tests rhs too).
        if !self.rhs[start].is_finite() {
            return Err(SearchError::NoPath);
        }
        let mut voxels = vec![lattice.coords(start)];
        let (mut u, mut cost) = (start, 0.0);
        // g falls by at least a move's cost at each step, so the walk ends.
        let mut bound = self.rhs[start];
        while u != self.goal {
            let v = lattice.coords(u);
            let step = lattice.successors(v, u).min_by(|a, b| (a.1 + self.g[a.0]).total_cmp(&(b.1 + self.g[b.0])));
            match step {
                Some((j, c)) if self.g[j] < bound => {
                    cost += c;
                    u = j;
                    bound = self.g[j];
                    voxels.push(lattice.coords(u));
                }
                _ => return Err(SearchError::NoPath),
            }
        }
        Ok((voxels, cost * lattice.grid.resolution))
    }
}

crate::planner! {
    pub struct DstarLite |_seed| {
        pub params: DstarLiteParams,
        search: Option<Search>,
        last: DstarLiteStats,
    }
    "dstar_lite", "D* Lite", Baseline,
    "backward incremental search kept across iterations: only the vertices the map's \
     changes reach are repaired (Koenig & Likhachev 2002)",
    &[("Shorten", "shorten")]
}

impl DstarLite {
    /// The kept search, made afresh when it cannot carry over to this plan.
    fn search_for(&mut self, lattice: &Lattice, start: usize, goal: usize) -> &mut Search {
        let fits = self.search.as_ref().is_some_and(|s| s.goal == goal && s.shape == Shape::of(lattice));
        if !fits {
            self.search = Some(Search::new(lattice, start, goal));
            self.last.initialised = true;
        }
        self.search.as_mut().expect("just made")
    }
}

impl Planner for DstarLite {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let started = Instant::now();
        self.last = DstarLiteStats::default();
        let mut stats = PlanStats::default();
        let (lattice, s, t) = endpoints_or_failure(world, start, goal, started)?;
        let search = self.search_for(&lattice, s, t);
        // Step 1.
        if s != search.last_start {
            search.km += Search::h(&lattice, search.last_start, s);
            search.last_start = s;
        }
        let (changed, updated) = search.apply_changes(&lattice, s);
        let mut expanded = search.compute_shortest_path(&lattice, s, false);
        // Keys are float sums: a vertex of the start's shortest path has
        // g + h equal to the start's key in exact arithmetic, and when the
        // sum lands an ulp above it the search can stop with that vertex
        // stale. The path then is not the one rhs(start) promises (or there
        // is none); the search goes on through the tied keys and tries again.
        let promised = search.rhs[s] * lattice.grid.resolution;
        let mut found = search.path(&lattice, s);
        if !matches!(&found, Ok((_, c)) if (c - promised).abs() <= 1e-9 * (1.0 + promised)) {
            expanded += search.compute_shortest_path(&lattice, s, true);
            found = search.path(&lattice, s);
        }
        let queued = search.live;
        stats.expanded = expanded;
        stats.search_s = secs(started);
        self.last.changed_voxels = changed;
        self.last.updated_vertices = updated;
        self.last.expanded = expanded;
        self.last.queued = queued;
        match found {
            Ok((voxels, cost)) => {
                self.last.grid_cost_m = Some(cost);
                voxel_plan(world, start, goal, &voxels, self.params.shorten, stats, started)
            }
            Err(e) => Err(failure(e, stats, started)),
        }
    }

    reports_last!();
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::planner::FromParams;
    use crate::search::astar;
    use crate::planner::testing::{box_world, boxes, check_outcome};

    fn cost(p: &DstarLite) -> Option<f64> {
        p.last.grid_cost_m
    }

    #[test]
    fn a_new_wall_is_repaired_not_searched_again() {
        let mut world = box_world(&[]);
        let (s, g) = (Vec3::new(1.5, 8.5, 3.5), Vec3::new(14.5, 8.5, 3.5));
        let mut p = DstarLite::new(DstarLiteParams::default(), 0).unwrap();
        p.plan(s, g, &world).unwrap();
        assert!(p.last.initialised);
        let first = p.last.expanded;
        for y in 4..12 {
            for z in 0..8 {
                world.set_occupied([8, y, z], true);
            }
        }
        let plan = p.plan(s, g, &world).unwrap();
        assert!(!p.last.initialised);
        assert_eq!(p.last.changed_voxels, 64);
        assert!(plan.path.iter().all(|q| world.point_free(*q)));
        let fresh = astar(&world, [1, 8, 3], [14, 8, 3]).unwrap();
        assert!((cost(&p).unwrap() - fresh.cost).abs() < 1e-9);
        // Nothing changed: no vertex needs work.
        p.plan(s, g, &world).unwrap();
        assert_eq!((p.last.changed_voxels, p.last.expanded), (0, 0));
        assert!(first > 0);
    }

    /// Voxels toggled between plans: `(corner, size, occupied)`.
    fn changes() -> impl Strategy<Value = Vec<([usize; 3], [usize; 3], bool)>> {
        prop::collection::vec((prop::array::uniform3(0usize..16), prop::array::uniform3(1usize..4), any::<bool>()), 1..4)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn equals_a_fresh_astar_after_every_change(
            initial in boxes(),
            rounds in prop::collection::vec((changes(), 0usize..4), 1..8),
            s in prop::array::uniform3(0usize..16),
            t in prop::array::uniform3(0usize..16),
        ) {
            let mut world = box_world(&initial);
            let (mut s, t) = ([s[0], s[1], s[2] % 8], [t[0], t[1], t[2] % 8]);
            let centre = |v: [usize; 3]| world.center(v);
            let goal = centre(t);
            let mut p = DstarLite::new(DstarLiteParams { shorten: false }, 0).unwrap();
            for (round, (toggles, advance)) in rounds.iter().enumerate() {
                if round > 0 {
                    for &(lo, size, occupied) in toggles {
                        for z in lo[2]..(lo[2] + size[2]).min(8) {
                            for y in lo[1]..(lo[1] + size[1]).min(16) {
                                for x in lo[0]..(lo[0] + size[0]).min(16) {
                                    world.set_occupied([x, y, z], occupied);
                                }
                            }
                        }
                    }
                }
                let start = world.center(s);
                let out = p.plan(start, goal, &world);
                check_outcome(&out, &world, start, goal)?;
                let fresh = astar(&world, s, t);
                match (&out, &fresh) {
                    (Ok(_), Ok(f)) => prop_assert!((cost(&p).unwrap() - f.cost).abs() < 1e-9, "{:?} vs {}", cost(&p), f.cost),
                    (Err(_), Err(_)) => {}
                    _ => prop_assert!(false, "D* Lite {:?} but A* {:?}", out.as_ref().err().map(|f| &f.reason), fresh.err()),
                }
                // The vehicle moves a few voxels along the path it was given.
                if let Ok(plan) = &out {
                    let k = (*advance).min(plan.path.len() - 1);
                    s = world.voxel_of(plan.path[k]).map(|c| c as usize);
                }
            }
        }
    }
}
