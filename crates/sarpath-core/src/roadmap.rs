//! Roadmaps: nodes joined to their k nearest neighbours within a radius by
//! collision-free edges, and shortest paths over them.

use std::num::NonZero;

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use ordered_float::OrderedFloat;

use crate::geometry::Vec3;
use crate::search::{OpenList, SearchNodes};

type Cost = OrderedFloat<f64>;

#[derive(Clone, Debug, Default)]
pub struct Roadmap {
    pub nodes: Vec<Vec3>,
    /// Undirected adjacency: `(neighbour, edge length)`.
    pub adjacency: Vec<Vec<(u32, f64)>>,
    pub edges_tried: usize,
    pub edges_kept: usize,
}

impl Roadmap {
    /// Join every node to at most `k` nearest other nodes within `radius`
    /// (`f64::INFINITY` for no limit), keeping the edges `edge_free` accepts.
    /// A pair found from both ends is checked once.
    pub fn connect(
        nodes: Vec<Vec3>,
        k: usize,
        radius: f64,
        edge_free: impl Fn(Vec3, Vec3) -> bool,
    ) -> Self {
        let n = nodes.len();
        let mut adjacency = vec![Vec::new(); n];
        if n < 2 || k == 0 {
            return Self { nodes, adjacency, ..Self::default() };
        }
        let points: Vec<[f64; 3]> = nodes.iter().map(|p| p.to_array()).collect();
        let tree: ImmutableKdTree<f64, 3> =
            ImmutableKdTree::new_from_slice(&points).expect("finite node coordinates");
        let max_sq = radius * radius;
        let want = NonZero::new(k + 1).expect("k + 1 > 0");
        let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(n * k);
        for (i, p) in points.iter().enumerate() {
            let found = if radius.is_finite() {
                tree.query(p).nearest_n::<SquaredEuclidean<f64>>(want).within(max_sq).execute()
            } else {
                tree.query(p).nearest_n::<SquaredEuclidean<f64>>(want).execute()
            };
            pairs.extend(
                found
                    .into_iter()
                    .map(|r| r.item as usize)
                    .filter(|&j| j != i)
                    .take(k)
                    .map(|j| (i.min(j) as u32, i.max(j) as u32)),
            );
        }
        pairs.sort_unstable();
        pairs.dedup();
        // Sequential on purpose: one iteration is ~1 ms, below what pays for
        // a thread hand-off; parallelism belongs to runs (many seeds) instead.
        let mut edges_kept = 0;
        for &(i, j) in &pairs {
            if edge_free(nodes[i as usize], nodes[j as usize]) {
                let len = nodes[i as usize].distance(nodes[j as usize]);
                adjacency[i as usize].push((j, len));
                adjacency[j as usize].push((i, len));
                edges_kept += 1;
            }
        }
        Self { nodes, adjacency, edges_tried: pairs.len(), edges_kept }
    }

    fn successors(&self, i: u32) -> impl Iterator<Item = (u32, Cost)> + '_ {
        self.adjacency[i as usize]
            .iter()
            .map(|&(j, w)| (j, OrderedFloat(w)))
    }

    /// Dijkstra from `start` to `goal`: the node indices and the length.
    pub fn shortest_path(&self, start: u32, goal: u32) -> Option<(Vec<u32>, f64)> {
        pathfinding::directed::dijkstra::dijkstra(
            &start,
            |&i| self.successors(i),
            |&i| i == goal,
        )
        .map(|(p, c)| (p, c.0))
    }

    /// The shortest path, by A* with the straight line to the goal as
    /// heuristic (consistent: an edge costs its straight-line length), on
    /// the lattice searches' open list and search state (`nodes`, kept by
    /// the caller from one search to the next): the path `shortest_path`
    /// finds wherever the shortest is unique, for a search repeated hundreds
    /// of times on one roadmap (lazy PRM*), where Dijkstra's hashed search
    /// state cost more than the search.
    pub(crate) fn shortest_path_in(&self, start: u32, goal: u32, nodes: &mut SearchNodes) -> Option<(Vec<u32>, f64)> {
        let (s, t) = (start as usize, goal as usize);
        let target = self.nodes[t];
        let h = |i: usize| self.nodes[i].distance(target);
        nodes.begin(self.nodes.len());
        let mut open = OpenList::start(s, h(s), nodes);
        while let Some(i) = open.pop(nodes) {
            nodes.close(i);
            let gi = nodes.g(i);
            if i == t {
                let mut path = vec![goal];
                let mut c = t;
                while c != s {
                    c = nodes.parent(c);
                    path.push(c as u32);
                }
                path.reverse();
                return Some((path, gi));
            }
            for &(j, w) in &self.adjacency[i] {
                let (j, gj) = (j as usize, gi + w);
                if gj < nodes.g(j) {
                    open.reach(nodes, j, gj, i, h(j));
                }
            }
        }
        None
    }

    /// The `k` shortest loopless paths (Yen), in non-decreasing length.
    pub fn k_shortest_paths(&self, start: u32, goal: u32, k: usize) -> Vec<(Vec<u32>, f64)> {
        pathfinding::directed::yen::yen(&start, |&i| self.successors(i), |&i| i == goal, k)
            .into_iter()
            .map(|(p, c)| (p, c.0))
            .collect()
    }

    /// Drop the edge between `i` and `j` (both directions), if there is one.
    pub fn remove_edge(&mut self, i: u32, j: u32) {
        self.adjacency[i as usize].retain(|&(k, _)| k != j);
        self.adjacency[j as usize].retain(|&(k, _)| k != i);
    }

    pub fn points(&self, path: &[u32]) -> Vec<Vec3> {
        path.iter().map(|&i| self.nodes[i as usize]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn line(n: usize) -> Vec<Vec3> {
        (0..n).map(|i| Vec3::new(i as f64, 0.0, 0.0)).collect()
    }

    #[test]
    fn k_nearest_within_radius() {
        let r = Roadmap::connect(line(5), 2, 1.5, |_, _| true);
        // Each node reaches only its direct neighbours within 1.5 m.
        assert_eq!(r.edges_tried, 4);
        assert_eq!(r.adjacency[2].len(), 2);
        let r = Roadmap::connect(line(5), 2, f64::INFINITY, |_, _| true);
        // Without a radius, the two nearest: (0,1),(0,2),(1,2),(2,3),(2,4),(3,4)
        assert_eq!(r.edges_tried, 6);
    }

    #[test]
    fn blocked_edges_are_dropped_and_dijkstra_goes_around() {
        let nodes = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ];
        let r = Roadmap::connect(nodes, 2, f64::INFINITY, |a, b| (a.y + b.y) > 0.0);
        assert_eq!((r.edges_tried, r.edges_kept), (3, 2));
        let (p, len) = r.shortest_path(0, 1).unwrap();
        assert_eq!(p, vec![0, 2, 1]);
        assert!((len - 2.0 * 2f64.sqrt()).abs() < 1e-12);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// On random roadmaps with edges blocked at random, and again after
        /// edges of the path are removed (as lazy PRM* does, on the same
        /// search state), A* finds the path Dijkstra finds, to the last bit
        /// of its length.
        #[test]
        fn the_search_on_kept_state_finds_dijkstra_s_path(
            points in prop::collection::vec((0.0..20.0f64, 0.0..20.0f64, 0.0..4.0f64), 2..300),
            k in 1usize..20,
            blocked in 0u64..4,
        ) {
            let nodes: Vec<Vec3> = points.iter().map(|&(x, y, z)| Vec3::new(x, y, z)).collect();
            // A wall-like rule: some edges crossing x = 10 are blocked.
            let free = |a: Vec3, b: Vec3| (a.x - 10.0) * (b.x - 10.0) > 0.0 || ((a.y + b.y) as u64) % 4 >= blocked;
            let mut r = Roadmap::connect(nodes, k, f64::INFINITY, free);
            let goal = r.nodes.len() as u32 - 1;
            let mut state = SearchNodes::new();
            for _ in 0..3 {
                let found = r.shortest_path_in(0, goal, &mut state);
                prop_assert_eq!(&found, &r.shortest_path(0, goal));
                let Some((path, _)) = found else { break };
                if path.len() < 2 {
                    break;
                }
                r.remove_edge(path[0], path[1]);
            }
        }
    }

    #[test]
    fn yen_paths_are_loopless_and_sorted() {
        let nodes: Vec<Vec3> = (0..30)
            .map(|i| Vec3::new((i % 6) as f64, (i / 6) as f64, 0.0))
            .collect();
        let r = Roadmap::connect(nodes, 4, 1.5, |_, _| true);
        let paths = r.k_shortest_paths(0, 29, 5);
        assert_eq!(paths.len(), 5);
        for w in paths.windows(2) {
            assert!(w[0].1 <= w[1].1);
        }
        for (p, _) in &paths {
            let mut s = p.clone();
            s.sort();
            s.dedup();
            assert_eq!(s.len(), p.len());
        }
    }
}
