//! A grid coarsened (optimistically: it never closes what the fine grid
//! leaves open) and a grid sealed (unseen slots in seen walls closed up to a
//! width).

use super::grid::{bit, new_stamp, VoxelGrid, BRICK};
use crate::geometry::{Aabb, Vec3};

impl VoxelGrid {

    /// This grid coarsened by `factor` voxels per side, optimistically: a
    /// coarse voxel is blocked only when every enterable voxel of this grid
    /// inside it is. A route on it is a guide that never closes a real
    /// passage; a blocked band as thick as the vehicle (any inflated
    /// obstacle) stays blocked as long as a coarse voxel is at most a
    /// vehicle radius wide. Its volume is grown to the centres of the coarse
    /// voxels that hold an enterable voxel, so that a coarse voxel jutting
    /// out of the flight volume (a thin volume, an edge) can be entered.
    pub fn coarsened(&self, factor: usize) -> VoxelGrid {
        let factor = factor.max(1);
        let res = self.resolution * factor as f64;
        let dims = self.dims.map(|d| d.div_ceil(factor));
        let bricks = dims.map(|d| d.div_ceil(BRICK));
        let (lo, hi) = self.enterable();
        let centre = |c: [usize; 3]| self.origin + (Vec3::new(c[0] as f64, c[1] as f64, c[2] as f64) + 0.5) * res;
        let bounds = if (0..3).all(|a| lo[a] < hi[a]) {
            let first = centre(lo.map(|c| c / factor));
            let last = centre(hi.map(|c| (c - 1) / factor));
            Aabb::new(self.bounds.min.min(first), self.bounds.max.max(last))
        } else {
            self.bounds
        };
        let mut coarse = VoxelGrid {
            origin: self.origin,
            resolution: res,
            dims,
            bounds,
            cells: vec![0; bricks.iter().product::<usize>() * BRICK],
            bricks,
            stamp: new_stamp(),
        };
        // Every coarse voxel starts blocked; each free enterable voxel opens
        // its own. The free bits of a coarse voxel's layers are OR-ed word by
        // word (a word is an 8 x 8 layer of a brick), then read a row of 8
        // voxels (a byte) at a time.
        coarse.fill();
        if (0..3).any(|a| lo[a] >= hi[a]) {
            return coarse;
        }
        let row_mask = |b: usize| -> u64 {
            let (from, to) = (lo[0].max(b * BRICK), hi[0].min((b + 1) * BRICK));
            if from >= to { 0 } else { ((1u64 << (to - from)) - 1) << (from - b * BRICK) }
        };
        let rows = |b: usize| lo[1].max(b * BRICK)..hi[1].min((b + 1) * BRICK);
        for cz in lo[2] / factor..=(hi[2] - 1) / factor {
            let layers = lo[2].max(cz * factor)..hi[2].min((cz + 1) * factor);
            for by in 0..self.bricks[1] {
                let ys = rows(by).fold(0u64, |m, y| m | 0xFF << (BRICK * (y % BRICK)));
                for bx in 0..self.bricks[0] {
                    let enterable = (row_mask(bx) * 0x0101_0101_0101_0101) & ys;
                    let free = layers.clone().fold(0u64, |f, z| f | !self.cells[self.slot([bx * BRICK, by * BRICK, z]).0])
                        & enterable;
                    if free == 0 {
                        continue;
                    }
                    for y in rows(by) {
                        let mut row = (free >> (BRICK * (y % BRICK))) & 0xFF;
                        while row != 0 {
                            let x = bx * BRICK + row.trailing_zeros() as usize;
                            let c = [x / factor, y / factor, cz];
                            coarse.set_occupied(c, false);
                            // The rest of this coarse voxel's share of the row is decided.
                            let next = (c[0] + 1) * factor - bx * BRICK;
                            row = if next >= BRICK { 0 } else { row & !((1u64 << next) - 1) };
                        }
                    }
                }
            }
        }
        coarse
    }

    /// Every voxel of the grid occupied (the bits beyond `dims` in the last
    /// bricks left free, as everywhere).
    fn fill(&mut self) {
        for z in 0..self.dims[2] {
            for by in 0..self.bricks[1] {
                let rows = (self.dims[1] - by * BRICK).min(BRICK);
                for bx in 0..self.bricks[0] {
                    let xs = (1u64 << (self.dims[0] - bx * BRICK).min(BRICK)) - 1;
                    let word = (0..rows).fold(0u64, |w, y| w | xs << (BRICK * y));
                    let w = self.slot([bx * BRICK, by * BRICK, z]).0;
                    self.cells[w] = word;
                }
            }
        }
        self.stamp.1 += 1;
    }

    /// Calls `f` with every occupied voxel in the inclusive range `lo..=hi`
    /// (within the grid), a brick layer's word at a time: a 1 m cell of a
    /// 0.05 m map is 8,000 voxels, most of them free.
    fn for_occupied_in(&self, lo: [usize; 3], hi: [usize; 3], mut f: impl FnMut([usize; 3])) {
        // The bits of x0..=x1 in a brick row.
        let row = |x0: usize, x1: usize| ((1u64 << (x1 + 1)) - 1) & !((1u64 << x0) - 1);
        for bz in lo[2] / BRICK..=hi[2] / BRICK {
            for by in lo[1] / BRICK..=hi[1] / BRICK {
                let (y0, y1) = (lo[1].max(by * BRICK) - by * BRICK, hi[1].min(by * BRICK + BRICK - 1) - by * BRICK);
                for bx in lo[0] / BRICK..=hi[0] / BRICK {
                    let xs = row(lo[0].max(bx * BRICK) - bx * BRICK, hi[0].min(bx * BRICK + BRICK - 1) - bx * BRICK);
                    let mask = (y0..=y1).fold(0u64, |m, y| m | xs << (BRICK * y));
                    for z in lo[2].max(bz * BRICK)..=hi[2].min(bz * BRICK + BRICK - 1) {
                        let mut bits = self.cells[self.slot([bx * BRICK, by * BRICK, z]).0] & mask;
                        while bits != 0 {
                            let i = bits.trailing_zeros() as usize;
                            bits &= bits - 1;
                            f([bx * BRICK + i % BRICK, by * BRICK + i / BRICK, z]);
                        }
                    }
                }
            }
        }
    }

    /// This grid with every gap of at most `k` voxels that `unseen` calls
    /// unseen, between two occupied voxels on one of the 13 lattice lines
    /// (axes, face and body diagonals), marked occupied: a seen surface
    /// with unseen stripes (the gaps between a spinning laser's scan
    /// planes) is closed, while an opening wider than `k`, or one a ray
    /// has crossed, stays open. With `regions` (inclusive voxel ranges),
    /// only the gaps that start at an occupied voxel inside one are sealed.
    pub fn sealed(&self, k: usize, regions: Option<&[([usize; 3], [usize; 3])]>,
                  unseen: impl Fn([usize; 3]) -> bool) -> VoxelGrid {
        let mut out = self.clone();
        self.seal_gaps(k, regions, unseen, |_, v| out.set_occupied(v, true));
        out
    }

    /// The voxels [`Self::sealed`] marks, each passed to `mark` with the
    /// index of the region its gap starts in (0 without regions), once per
    /// gap that holds it: a caller can keep each region's seals apart.
    pub fn seal_gaps(&self, k: usize, regions: Option<&[([usize; 3], [usize; 3])]>,
                     unseen: impl Fn([usize; 3]) -> bool, mut mark: impl FnMut(usize, [usize; 3])) {
        const LINES: [[i64; 3]; 13] = [
            [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, -1, 0], [1, 0, 1], [1, 0, -1], [0, 1, 1], [0, 1, -1],
            [1, 1, 1], [1, 1, -1], [1, -1, 1], [1, -1, -1],
        ];
        if k == 0 {
            return;
        }
        // Free voxels are asked about by up to 26 occupied neighbours: ask
        // `unseen` once each (bit sets: asked, and the answer).
        let n = self.dims.iter().product::<usize>();
        let (mut asked, mut answer) = (vec![0u64; n.div_ceil(64)], vec![0u64; n.div_ceil(64)]);
        let mut is_unseen = |v: [usize; 3]| {
            let i = v[0] + self.dims[0] * (v[1] + self.dims[1] * v[2]);
            let (w, bit) = (i / 64, 1u64 << (i % 64));
            if asked[w] & bit == 0 {
                asked[w] |= bit;
                if unseen(v) {
                    answer[w] |= bit;
                }
            }
            answer[w] & bit != 0
        };
        let mut gap = Vec::with_capacity(k);
        let mut seal_from = |v: [usize; 3], region: usize| {
            // A line whose first voxel is occupied holds no gap: inside an
            // inflated obstacle, that is every line (one read of the block).
            let around = self.occupied_around(v);
            let v = v.map(|c| c as i64);
            for d in LINES {
                if around.is_some_and(|m| m & bit(d) != 0) {
                    continue;
                }
                gap.clear();
                for s in 1..=k as i64 + 1 {
                    let n = [v[0] + s * d[0], v[1] + s * d[1], v[2] + s * d[2]];
                    if !self.in_grid(n) {
                        break;
                    }
                    let n = n.map(|c| c as usize);
                    if self.occupied(n) {
                        for &g in &gap {
                            mark(region, g);
                        }
                        break;
                    }
                    if s as usize > k || !is_unseen(n) {
                        break;
                    }
                    gap.push(n);
                }
            }
        };
        match regions {
            Some(regions) => {
                for (i, &(lo, hi)) in regions.iter().enumerate() {
                    self.for_occupied_in(lo, hi, |v| seal_from(v, i));
                }
            }
            None => {
                // Word by word: most of a grid is free.
                for (w, &word) in self.cells.iter().enumerate() {
                    let (brick, z) = (w / BRICK, w % BRICK);
                    let b = [brick % self.bricks[0], (brick / self.bricks[0]) % self.bricks[1],
                             brick / (self.bricks[0] * self.bricks[1])];
                    let mut bits = word;
                    while bits != 0 {
                        let i = bits.trailing_zeros() as usize;
                        bits &= bits - 1;
                        seal_from([b[0] * BRICK + i % BRICK, b[1] * BRICK + i / BRICK, b[2] * BRICK + z], 0);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::grid::tests::{bounds, off_lattice, I};
    use crate::world::obstacles::ObstacleSet;
    use crate::world::{Clearance, CollisionWorld};
    use proptest::prelude::*;

    #[test]
    fn coarsened_keeps_passages_and_walls() {
        let mut set = ObstacleSet::new();
        // A wall with a 1.4 m gap: 0.4 m free for a 0.5 m vehicle centre.
        set.add_box(Vec3::new(5.0, 2.5, 2.0), Vec3::new(0.1, 2.5, 2.0), I).unwrap();
        set.add_box(Vec3::new(5.0, 8.2, 2.0), Vec3::new(0.1, 1.8, 2.0), I).unwrap();
        let g = VoxelGrid::from_obstacles(&set, bounds(), 0.1, 0.5).unwrap();
        let c = g.coarsened(5);
        assert_eq!(c.dims, [20, 20, 8]);
        // The wall stays closed (no coarse voxel of its 1 m band is free) ...
        assert!(!c.point_free(Vec3::new(5.0, 2.0, 2.0)));
        // ... the gap stays open.
        let gap = (0..20).filter(|&y| c.point_free(Vec3::new(5.05, y as f64 * 0.5 + 0.25, 2.0))).count();
        assert!(gap >= 1, "{gap}");
        assert!(crate::search::connected(&c, [2, 2, 4], [18, 2, 4]).unwrap());
    }

    #[test]
    fn a_coarse_voxel_jutting_out_of_a_thin_volume_can_be_entered() {
        // 1.6 m high at 0.05 m: the top coarse layer of 0.5 m (1.5-2.0 m) has its centre
        // above the volume, yet holds the top 0.1 m of free voxels.
        let b = Aabb::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(4.0, 2.0, 1.6));
        let mut g = VoxelGrid::from_obstacles(&ObstacleSet::new(), b, 0.05, 0.0).unwrap();
        // A slab below the top 0.1 m: the way from one end to the other is over it.
        for x in 30..50 {
            for y in 0..g.dims[1] {
                for z in 0..30 {
                    g.set_occupied([x, y, z], true);
                }
            }
        }
        let (s, t) = ([5, 20, 31], [75, 20, 31]);
        assert!(crate::search::connected(&g, s, t).unwrap());
        let c = g.coarsened(10);
        let (cs, ct) = (s.map(|v| v / 10), t.map(|v| v / 10));
        assert_eq!((cs[2], c.dims[2]), (3, 4));
        assert!(crate::search::voxel_at(&c, g.center(s), "start").is_ok());
        assert!(crate::search::connected(&c, cs, ct).unwrap());
    }

    /// A 4 m cube at 0.25 m with a wall of voxels at x = 8 holding a slot
    /// of `width` voxels (y = 6..6 + width), and the slot's voxels.
    fn slotted_wall(width: usize) -> (VoxelGrid, Vec<[usize; 3]>) {
        let mut g = VoxelGrid::empty(Aabb::new(Vec3::ZERO, Vec3::splat(4.0)), 0.25).unwrap();
        let mut slot = vec![];
        for z in 0..16 {
            for y in 0..16 {
                if (6..6 + width).contains(&y) {
                    slot.push([8, y, z]);
                } else {
                    g.set_occupied([8, y, z], true);
                }
            }
        }
        (g, slot)
    }

    #[test]
    fn an_unseen_slot_in_a_seen_wall_is_sealed_up_to_its_width() {
        // Unseen: the slab x = 6..11 around the wall (the laser saw the wall's face only).
        let unseen = |v: [usize; 3]| (6..11).contains(&v[0]);
        let (g, slot) = slotted_wall(2);
        assert!(slot.iter().all(|&v| g.sealed(2, None, unseen).occupied(v)));
        // One voxel of seal leaves a slot of two open, and so does a slot a ray crossed.
        assert!(slot.iter().all(|&v| !g.sealed(1, None, unseen).occupied(v)));
        assert!(slot.iter().all(|&v| !g.sealed(2, None, |v| unseen(v) && v[0] != 8).occupied(v)));
        // A slot wider than the seal stays open, and free space off the wall is left alone.
        let (g, slot) = slotted_wall(4);
        let s = g.sealed(3, None, unseen);
        assert!(slot.iter().all(|&v| !s.occupied(v)));
        assert_eq!(s.occupied_count(), g.occupied_count());
        assert_eq!(g.sealed(0, None, unseen).occupied_count(), g.occupied_count());
    }

    /// [`VoxelGrid::coarsened`] by its definition, voxel by voxel.
    fn coarsened_by_definition(g: &VoxelGrid, factor: usize) -> Vec<bool> {
        let (lo, hi) = g.enterable();
        let dims = g.dims.map(|d| d.div_ceil(factor));
        let mut out = vec![];
        for cz in 0..dims[2] {
            for cy in 0..dims[1] {
                for cx in 0..dims[0] {
                    let c = [cx, cy, cz];
                    let from = [0, 1, 2].map(|a| (c[a] * factor).max(lo[a]));
                    let to = [0, 1, 2].map(|a| ((c[a] + 1) * factor).min(hi[a]));
                    out.push(!(from[2]..to[2]).any(|z| {
                        (from[1]..to[1]).any(|y| (from[0]..to[0]).any(|x| !g.occupied([x, y, z])))
                    }));
                }
            }
        }
        out
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(60))]
        #[test]
        fn the_coarse_map_never_closes_what_the_fine_map_leaves_open(
            boxes in prop::collection::vec((prop::array::uniform3(0.0f64..3.0), prop::array::uniform3(0.05f64..1.2)), 1..10),
            radius in 0.05f64..0.4,
            exact in any::<bool>(),
            factor in 2usize..6,
        ) {
            // Every fine voxel the flood fill reaches from a free one lies in
            // a coarse voxel the coarse flood fill reaches from its coarse voxel.
            let mut set = ObstacleSet::new();
            for (c, h) in &boxes {
                let c = Vec3::from_array(*c);
                set.add_aabb(c, c + Vec3::from_array(*h)).unwrap();
            }
            let clearance = if exact { Clearance::Exact } else { Clearance::Centre };
            let g = VoxelGrid::from_obstacles_with(&set, Aabb::new(Vec3::ZERO, Vec3::new(3.0, 3.0, 1.5)), 0.1, radius, clearance).unwrap();
            let c = g.coarsened(factor);
            let [nx, ny, nz] = g.dims;
            let index = |v: [usize; 3], d: [usize; 3]| v[0] + d[0] * (v[1] + d[1] * v[2]);
            let Some(s) = (0..nx * ny * nz).map(|i| [i % nx, (i / nx) % ny, i / (nx * ny)]).find(|&v| !g.occupied(v)) else {
                return Ok(());
            };
            let fine = crate::search::component(&g, s).unwrap();
            let coarse_of = |v: [usize; 3]| c.voxel_of(g.center(v)).map(|a| a as usize);
            let coarse = crate::search::component(&c, coarse_of(s)).unwrap();
            for z in 0..nz {
                for y in 0..ny {
                    for x in 0..nx {
                        if fine[index([x, y, z], g.dims)] {
                            prop_assert!(coarse[index(coarse_of([x, y, z]), c.dims)], "voxel {:?}", [x, y, z]);
                        }
                    }
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn coarsening_word_by_word_is_coarsening_by_definition(
            extent in prop::array::uniform3(0.15f64..2.7),
            shift in prop::array::uniform3(-0.09f64..0.09),
            factor in 1usize..12,
            blocks in prop::collection::vec((prop::array::uniform3(0usize..27), prop::array::uniform3(1usize..14)), 0..6),
            free in prop::collection::vec(prop::array::uniform3(0usize..27), 0..40),
        ) {
            // Mostly blocked by boxes of voxels with single free voxels in them, or mostly free.
            let mut g = off_lattice(shift, extent);
            for (at, size) in &blocks {
                for z in at[2]..(at[2] + size[2]).min(g.dims[2]) {
                    for y in at[1]..(at[1] + size[1]).min(g.dims[1]) {
                        for x in at[0]..(at[0] + size[0]).min(g.dims[0]) {
                            g.set_occupied([x, y, z], true);
                        }
                    }
                }
            }
            let dims = g.dims;
            for v in free.iter().filter(|v| (0..3).all(|a| v[a] < dims[a])) {
                g.set_occupied(*v, false);
            }
            let c = g.coarsened(factor);
            let want = coarsened_by_definition(&g, factor);
            let mut got = vec![];
            for z in 0..c.dims[2] {
                for y in 0..c.dims[1] {
                    for x in 0..c.dims[0] {
                        got.push(c.occupied([x, y, z]));
                    }
                }
            }
            // No bit beyond the grid's voxels is set.
            prop_assert_eq!(c.occupied_count(), want.iter().filter(|&&b| b).count());
            prop_assert_eq!(got, want);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(100))]
        #[test]
        fn sealing_adds_only_unseen_voxels_and_grows_with_its_width(
            occupied in prop::collection::vec(prop::array::uniform3(0usize..12), 0..120),
            unseen_below in 0usize..12,
            k in 0usize..4,
        ) {
            let mut g = VoxelGrid::empty(Aabb::new(Vec3::ZERO, Vec3::splat(1.2)), 0.1).unwrap();
            for v in &occupied {
                g.set_occupied(*v, true);
            }
            let unseen = |v: [usize; 3]| v[2] < unseen_below;
            let (a, b) = (g.sealed(k, None, unseen), g.sealed(k + 1, None, unseen));
            for z in 0..12 {
                for y in 0..12 {
                    for x in 0..12 {
                        let v = [x, y, z];
                        prop_assert!(!g.occupied(v) || a.occupied(v));
                        prop_assert!(!a.occupied(v) || b.occupied(v));
                        prop_assert!(g.occupied(v) || !b.occupied(v) || unseen(v));
                    }
                }
            }
        }
    }

    /// [`VoxelGrid::sealed`] by its definition: from every occupied voxel,
    /// along each of the 13 lattice lines, a run of at most `k` unseen free
    /// voxels that ends at an occupied one is marked.
    fn sealed_by_definition(g: &VoxelGrid, k: usize, unseen: impl Fn([usize; 3]) -> bool) -> Vec<bool> {
        let mut out = g.occupancy_xyz().iter().map(|&b| b != 0).collect::<Vec<_>>();
        let [nx, ny, nz] = g.dims;
        let lines = (0..27).map(|i| [i % 3 - 1, (i / 3) % 3 - 1, i / 9 - 1]).filter(|d: &[i64; 3]| {
            *d > [0, 0, 0] || (d[0] == 0 && (d[1] > 0 || (d[1] == 0 && d[2] > 0)))
        });
        let lines: Vec<[i64; 3]> = lines.collect();
        assert_eq!(lines.len(), 13);
        for z in 0..nz {
            for y in 0..ny {
                for x in (0..nx).filter(|&x| g.occupied([x, y, z])) {
                    for d in &lines {
                        let mut gap = Vec::new();
                        for s in 1..=k as i64 + 1 {
                            let n = [x as i64 + s * d[0], y as i64 + s * d[1], z as i64 + s * d[2]];
                            if !g.in_grid(n) {
                                break;
                            }
                            let n = n.map(|c| c as usize);
                            if g.occupied(n) {
                                gap.iter().for_each(|v: &[usize; 3]| out[v[0] + nx * (v[1] + ny * v[2])] = true);
                                break;
                            }
                            if gap.len() == k || !unseen(n) {
                                break;
                            }
                            gap.push(n);
                        }
                    }
                }
            }
        }
        out
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn occupied_in_a_range_word_by_word_is_by_definition(
            extent in prop::array::uniform3(0.1f64..3.0),
            occupied in prop::collection::vec(prop::array::uniform3(0usize..30), 0..400),
            a in prop::array::uniform3(0usize..30),
            b in prop::array::uniform3(0usize..30),
        ) {
            let mut g = VoxelGrid::empty(Aabb::new(Vec3::ZERO, Vec3::from(extent)), 0.1).unwrap();
            let dims = g.dims;
            for v in occupied.iter().filter(|v| (0..3).all(|i| v[i] < dims[i])) {
                g.set_occupied(*v, true);
            }
            let lo: [usize; 3] = std::array::from_fn(|i| a[i].min(b[i]).min(dims[i] - 1));
            let hi: [usize; 3] = std::array::from_fn(|i| a[i].max(b[i]).min(dims[i] - 1));
            let mut got = vec![];
            g.for_occupied_in(lo, hi, |v| got.push(v));
            got.sort();
            let mut want = vec![];
            for x in lo[0]..=hi[0] {
                for y in lo[1]..=hi[1] {
                    for z in lo[2]..=hi[2] {
                        if g.occupied([x, y, z]) {
                            want.push([x, y, z]);
                        }
                    }
                }
            }
            prop_assert_eq!(got, want);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(100))]
        #[test]
        fn sealing_is_sealing_by_definition(
            blocks in prop::collection::vec((prop::array::uniform3(0usize..20), prop::array::uniform3(1usize..8)), 0..8),
            holes in prop::collection::vec(prop::array::uniform3(0usize..20), 0..80),
            unseen_below in 0usize..20,
            k in 1usize..5,
            how in 0u8..3,
            split in 0usize..20,
        ) {
            // Blocks with holes: interiors, surfaces and gaps of every width.
            let mut g = VoxelGrid::empty(Aabb::new(Vec3::ZERO, Vec3::new(2.0, 1.9, 1.3)), 0.1).unwrap();
            let dims = g.dims;
            for (at, size) in &blocks {
                for z in at[2]..(at[2] + size[2]).min(dims[2]) {
                    for y in at[1]..(at[1] + size[1]).min(dims[1]) {
                        for x in at[0]..(at[0] + size[0]).min(dims[0]) {
                            g.set_occupied([x, y, z], true);
                        }
                    }
                }
            }
            for v in holes.iter().filter(|v| (0..3).all(|a| v[a] < dims[a])) {
                g.set_occupied(*v, false);
            }
            let unseen = |v: [usize; 3]| v[0] < unseen_below;
            let all = [([0, 0, 0], [dims[0] - 1, dims[1] - 1, dims[2] - 1])];
            let got = match how {
                0 => g.sealed(k, None, unseen),
                1 => g.sealed(k, Some(&all[..]), unseen),
                // Seal by seal in two regions that meet at x = split, each
                // region's seals kept apart: the first region's alone are
                // that region sealed, and both are the whole grid sealed.
                _ => {
                    let (s, top) = (split.min(dims[0] - 1), [dims[0] - 1, dims[1] - 1, dims[2] - 1]);
                    let regions = [([0, 0, 0], [s, top[1], top[2]]), ([s, 0, 0], top)];
                    let mut each = [vec![], vec![]];
                    g.seal_gaps(k, Some(&regions), unseen, |i, v| each[i].push(v));
                    let mut out = g.clone();
                    each[0].iter().for_each(|&v| out.set_occupied(v, true));
                    prop_assert_eq!(out.occupancy_xyz(), g.sealed(k, Some(&regions[..1]), unseen).occupancy_xyz());
                    each[1].iter().for_each(|&v| out.set_occupied(v, true));
                    out
                }
            };
            let got: Vec<bool> = got.occupancy_xyz().iter().map(|&b| b != 0).collect();
            prop_assert_eq!(got, sealed_by_definition(&g, k, unseen));
        }
    }
}
