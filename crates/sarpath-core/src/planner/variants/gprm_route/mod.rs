//! GPRM along a route: the thesis' GPRM lays its grid of cells around the
//! vehicle only, so where the way to the goal turns away (a maze, a
//! stairwell) its samples lie on the wrong side of the walls. This variant
//! first finds a coarse route to the goal on the current map (A* on the map
//! coarsened optimistically to `coarse` metres, `VoxelGrid::coarsened`:
//! it never closes a passage), then lays GPRM's cells of `cell_size` along
//! the whole route, `corridor` cells to each side of it in 3D, draws
//! `samples_per_cell` valid states in each, and builds the roadmap and
//! Dijkstra as GPRM does, but checks every edge over its whole length (the
//! grid spans start to goal). The route's own cells also give one node each
//! (the free voxel nearest their centre), so a passage narrower than a cell
//! holds a node. When the roadmap has no path the samples per cell double,
//! up to `max_per_cell`; then the coarse map is refined (half the voxel,
//! down to the map's own) and the route found again: a coarse voxel can
//! join two sides of a wall thinner than itself. The path is shortcut on
//! the map. The coarse map is kept until the map changes, and so is the
//! plan: on an unchanged map, from the plan's own `P(2)`, the rest of the
//! last plan is the plan (`reuse`), so a known site is planned once. With
//! `keep`, the rest of the last plan is kept on a changed map too, as long
//! as every leg of it is still free there: a map built in flight changes at
//! every scan, and a plan made anew costs tens of milliseconds on a large
//! one, while checking the old one costs a few segment checks. The plan is
//! made anew when a leg is blocked, the goal moved or the vehicle stopped
//! short of `P(2)`. With `hold`, a plan made anew whose first coarse size
//! fails is not refined while the rest of the last plan is still free
//! (whatever its goal): the vehicle flies on along it, and refinement, which
//! costs several plans' time on a large map, is left to an iteration with
//! nothing to fly.
//!
//! On a map built in flight that takes unknown space as free, a coarse
//! route through space no scan has reached is a gamble: the wall behind it
//! turns the vehicle back. `unseen_cost` > 1 weighs each move into a coarse
//! voxel whose centre is unseen by that factor, so the route keeps to space
//! seen free unless the detour is longer than the gamble (1, the default,
//! routes by length alone).
//!
//! A spinning laser leaves unseen stripes between its scan planes on the
//! surfaces it sees; where the vehicle is small against the map's voxels,
//! inflation no longer closes them, and with unknown space free every
//! stripe is a way through a seen wall that turns the vehicle back when the
//! next scan fills it. `seal` (m) routes on the coarse map, and builds the
//! roadmap on the fine map within its cells, with every unseen opening up
//! to that wide between the obstacles shut (`VoxelGrid::sealed` on the gaps
//! between blocked voxels, less the map's inflation on each side); where
//! that closes every way, the open map is used (0, the default: off).

use std::collections::{BTreeMap, BTreeSet};
use std::time::Instant;

use crate::planner::thesis::prm::connect_and_search;
use crate::planner::params::{above, block, count, flag, real, Shortening, NEIGHBOURS};
use crate::planner::{
    keeps_roadmap, require, secs, shortened, KeptRoadmap, Plan, PlanFailure, PlanOutcome, PlanStats, Planner,
};
use crate::geometry::{Aabb, Vec3};
use crate::world::{CollisionWorld, VoxelGrid};
use crate::search::{astar, astar_weighted, voxel_at};
use crate::path::polyline_length;
use crate::sampling::{free_samples_in, seeded, PlannerRng};

crate::parameters! {
    pub struct GprmRouteParams {
        /// Side of a cell, as GPRM's `sizeG`.
        cell_size: f64 = 1.0 => above(0.0, 100.0).unit("m").about("side of a cell in m (sizeG)"),
        samples_per_cell: usize = 1 => count(1, 100).about("valid samples drawn in each cell"),
        max_per_cell: usize = 8 => count(1, 100).about("samples per cell at most (doubling while no path)"),
        /// Cells on each side of the route.
        corridor: usize = 1 => count(0, 10).about("cells on each side of the route, in 3D"),
        k_neighbours: usize = 15 => NEIGHBOURS,
        /// Side of a voxel of the coarse map the route is found on.
        coarse: f64 = 0.5 => above(0.0, 10.0).unit("m").about(
            "voxel of the coarse map the route is found on (m; at most the vehicle radius keeps every wall closed; \
             refined when the route's roadmap fails)"),
        /// Keep the last plan while the map is unchanged and the vehicle flew
        /// to its `P(2)`.
        reuse: bool = true => flag().about("keep the last plan while the map is unchanged and the vehicle flew to its P(2)"),
        /// Keep the rest of the last plan on a changed map while its legs are
        /// free there.
        keep: bool = false => flag().about(
            "keep the rest of the last plan on a changed map too, while every leg of it is still free there (a plan \
             checked, not made, at most iterations of a flight that maps as it goes)"),
        /// Fly on along the rest of the last plan, while its legs are free,
        /// rather than refine the coarse map.
        hold: bool = false => flag().about(
            "when a plan anew fails at the first coarse size, fly on along the rest of the last plan while its legs \
             are free, whatever its goal, instead of refining the coarse map (refinement only with nothing to fly)"),
        /// Cost factor of a coarse move into space no scan has reached.
        unseen_cost: f64 = 1.0 => real(1.0, 1000.0).about(
            "cost factor of a coarse move into space no scan has reached, on a map built in flight that takes \
             unknown space as free (1: route by length)"),
        /// Unseen openings up to this wide (m, between the obstacles: the gap
        /// between blocked voxels plus the map's inflation on each side) are
        /// planned shut (`VoxelGrid::sealed`), unless that closes every way.
        seal: f64 = 1.5 => real(0.0, 10.0).unit("m").about(
            "unseen openings up to this wide (m, between the obstacles) are planned shut, unless that closes every \
             way; for a vehicle small against the map's voxels flown blind with unknown space free (0: off)"),
        #[serde(flatten)]
        shortening: Shortening = Shortening::default() => block::<Shortening>(),
    }
    joint |p| {
        require(p.max_per_cell >= p.samples_per_cell, "max_per_cell", p.max_per_cell,
                &format!("must be at least samples_per_cell {}", p.samples_per_cell))
    }
}

/// The voxels the gaps that start in each lattice cell seal (`seal`).
type Seals = BTreeMap<[i64; 3], Vec<[usize; 3]>>;

/// The map coarsened by `factor`, as it was at `stamp`, and sealed (`seal`).
struct Coarse {
    stamp: (u64, u64),
    factor: usize,
    open: VoxelGrid,
    sealed: Option<VoxelGrid>,
}

crate::planner! {
    pub struct GprmRoute |seed| {
        params: GprmRouteParams,
        rng: PlannerRng = seeded(seed),
        /// The last coarse map, kept until the map changes.
        coarse: Option<Coarse>,
        /// The last plan's path and the stamp of the map it was made on.
        last: Option<((u64, u64), Vec<Vec3>)>,
        reused: bool,
        /// The last plan anew was found on the map sealed (`seal`).
        sealed: bool,
        /// The last plan was the rest of the one before, flown on for want of
        /// a plan at the first coarse size (`hold`).
        held: bool,
        /// Coarse sizes the last plan anew tried.
        rounds: usize,
        /// Seconds the last plan anew spent sealing the fine map and shortening
        /// its path (the coarse map and its search are `stats.search_s`).
        seal_s: f64,
        shorten_s: f64,
        kept: KeptRoadmap,
    }
    "gprm_route", "GPRM (route)", Variant,
    "GPRM's cells laid along a coarse A* route to the goal on the current map instead of \
     around the vehicle only; edges checked in full, shortcut",
    &[
        ("Cell size (m)", "cell_size"),
        ("Samples per cell", "samples_per_cell"),
        ("Corridor (cells)", "corridor"),
        ("Neighbours", "k_neighbours"),
        ("Coarse map (m)", "coarse"),
    ]
}

impl GprmRoute {
    /// The coarse route from `start` to `goal` on the map coarsened by
    /// `factor`, as points (start and goal included), the free fine voxels
    /// nearest the centres of its cells, and the voxels the search expanded;
    /// None without one.
    fn route(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld, factor: usize)
             -> Option<(Vec<Vec3>, Vec<Vec3>, usize)> {
        let fine = world.voxels();
        let key = (fine.stamp(), factor);
        // The fine voxel at the coarse voxel's centre stands for it.
        let centre = |c: [usize; 3]| [0, 1, 2].map(|a| (c[a] * factor + factor / 2).min(fine.dims[a] - 1));
        if self.coarse.as_ref().is_none_or(|c| (c.stamp, c.factor) != key) {
            let open = fine.coarsened(factor);
            let k = self.seal_voxels(world, open.resolution);
            let sealed = (k > 0).then(|| open.sealed(k, None, |c| world.unseen(centre(c))));
            self.coarse = Some(Coarse { stamp: key.0, factor, open, sealed });
        }
        let Coarse { open, sealed, .. } = self.coarse.as_ref().expect("just made");
        let search = |coarse: &VoxelGrid| {
            let s = voxel_at(coarse, start, "start").ok()?;
            let g = voxel_at(coarse, goal, "goal").ok()?;
            if self.params.unseen_cost > 1.0 {
                let cost = self.params.unseen_cost;
                astar_weighted(coarse, s, g, |c| if world.unseen(centre(c)) { cost } else { 1.0 }).ok()
            } else {
                astar(coarse, s, g).ok()
            }
        };
        // Sealed unless that closes every way.
        let (coarse, found) = match sealed.as_ref().and_then(|c| Some((c, search(c)?))) {
            Some(hit) => hit,
            None => (open, search(open)?),
        };
        // Start and goal in one coarse voxel: a route without inner cells.
        let inner = found.voxels.get(1..found.voxels.len().saturating_sub(1)).unwrap_or_default();
        let mut points = vec![start];
        points.extend(inner.iter().map(|&v| coarse.center(v)));
        points.push(goal);
        let half_diagonal = coarse.half_diagonal();
        let anchors = inner.iter().filter_map(|&v| fine.nearest_free(coarse.center(v), half_diagonal)).collect();
        Some((points, anchors, found.expanded))
    }

    /// The lattice cells (of `cell_size`, through the world origin) within
    /// `corridor` cells of the route, sampled every half cell.
    fn cells(&self, route: &[Vec3]) -> BTreeSet<[i64; 3]> {
        let s = self.params.cell_size;
        let c = self.params.corridor as i64;
        let mut cells = BTreeSet::new();
        for w in route.windows(2) {
            let steps = ((w[1] - w[0]).length() / (0.5 * s)).ceil().max(1.0) as usize;
            for k in 0..=steps {
                let q = (w[0] + (w[1] - w[0]) * (k as f64 / steps as f64)) / s;
                let base = [q.x.floor() as i64, q.y.floor() as i64, q.z.floor() as i64];
                for dz in -c..=c {
                    for dy in -c..=c {
                        for dx in -c..=c {
                            cells.insert([base[0] + dx, base[1] + dy, base[2] + dz]);
                        }
                    }
                }
            }
        }
        cells
    }
}

impl Planner for GprmRoute {
    fn plan(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld) -> PlanOutcome {
        let stamp = world.voxels().stamp();
        let GprmRouteParams { reuse, keep, hold, .. } = self.params;
        // The rest of the last plan, where the vehicle flew to its P(2) and
        // the plan is still free: on the map it was made on, or its legs
        // checked where an option would use it.
        let rest = self.last.take().filter(|(_, path)| path.len() > 2 && path[1] == start).and_then(|(s, path)| {
            let unchanged = s == stamp;
            let rest = path[1..].to_vec();
            let free = unchanged || ((keep || hold) && rest.windows(2).all(|w| world.segment_free(w[0], w[1])));
            free.then_some((unchanged, rest))
        });
        let same_goal = rest.as_ref().is_some_and(|(_, path)| path.last() == Some(&goal));
        let (kept, fallback) = match rest {
            Some((unchanged, path)) if same_goal && ((reuse && unchanged) || keep) => (Some(path), None),
            Some((_, path)) => (None, hold.then_some(path)),
            None => (None, None),
        };
        self.reused = kept.is_some();
        self.held = false;
        self.kept.clear();
        (self.rounds, self.seal_s, self.shorten_s) = (0, 0.0, 0.0);
        let outcome = match kept {
            Some(path) => Ok(Plan { length: polyline_length(&path), path, stats: PlanStats::default() }),
            None => self.plan_anew(start, goal, world, fallback),
        };
        if let Ok(plan) = &outcome {
            self.last = Some((stamp, plan.path.clone()));
        }
        outcome
    }

    fn details(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!({ "reused": self.reused, "sealed": self.sealed, "held": self.held,
                                 "rounds": self.rounds, "seal_s": self.seal_s, "shorten_s": self.shorten_s }))
    }

    keeps_roadmap!();
}

impl GprmRoute {
    /// A plan made anew; `fallback`, where given, is flown instead of
    /// refining the coarse map (`hold`).
    fn plan_anew(&mut self, start: Vec3, goal: Vec3, world: &dyn CollisionWorld, mut fallback: Option<Vec<Vec3>>)
                 -> PlanOutcome {
        let started = Instant::now();
        let p = self.params.clone();
        let mut stats = PlanStats::default();
        self.sealed = false;
        let mut factor = (p.coarse / world.voxels().resolution).floor().max(1.0) as usize;
        let mut seals = Seals::new();
        loop {
            self.rounds += 1;
            let t = Instant::now();
            let Some((route, anchors, expanded)) = self.route(start, goal, world, factor) else {
                stats.total_s = secs(started);
                return Err(PlanFailure { reason: "no route to the goal on the coarse map".into(), stats });
            };
            stats.expanded += expanded;
            stats.search_s += secs(t);
            let cells = self.cells(&route);
            let areas = self.areas(&cells, world.bounds());
            // The roadmap on the map sealed within its cells, unless that closes every way.
            let t = Instant::now();
            let sealed = self.sealed_within(&cells, world, &mut seals);
            self.seal_s += secs(t);
            if let Some(sealed) = sealed {
                match self.along(&areas, anchors.clone(), start, goal, &sealed, &mut stats, started) {
                    Ok(plan) => {
                        self.sealed = true;
                        return self.shorten(plan, &sealed);
                    }
                    Err(f) => stats = f.stats,
                }
            }
            match self.along(&areas, anchors, start, goal, world, &mut stats, started) {
                Ok(plan) => return self.shorten(plan, world),
                Err(f) if factor == 1 => {
                    return Err(PlanFailure { reason: format!("{} along the route", f.reason), stats: f.stats })
                }
                Err(f) => stats = f.stats,
            }
            if let Some(path) = fallback.take() {
                self.held = true;
                stats.total_s = secs(started);
                return Ok(Plan { length: polyline_length(&path), path, stats });
            }
            factor /= 2;
        }
    }

    /// `plan` shortcut and tightened on `world` (`shortcut`, `tighten`).
    fn shorten(&mut self, plan: Plan, world: &dyn CollisionWorld) -> PlanOutcome {
        let t = Instant::now();
        let out = shortened(Ok(plan), world, &self.params.shortening);
        self.shorten_s = secs(t);
        out
    }

    /// The lattice `cells` as boxes within `bounds`.
    fn areas<'a>(&self, cells: impl IntoIterator<Item = &'a [i64; 3]>, bounds: Aabb) -> Vec<Aabb> {
        let size = self.params.cell_size;
        cells
            .into_iter()
            .map(|c| {
                let lo = Vec3::new(c[0] as f64, c[1] as f64, c[2] as f64) * size;
                Aabb::new(lo, lo + Vec3::splat(size)).intersection(&bounds)
            })
            .filter(|a| !a.is_empty())
            .collect()
    }

    /// The widest gap between blocked voxels that `seal` shuts, in voxels
    /// of `resolution`; 0 where nothing is unseen.
    fn seal_voxels(&self, world: &dyn CollisionWorld, resolution: f64) -> usize {
        if !world.has_unseen() {
            return 0;
        }
        ((self.params.seal - 2.0 * world.inflation()).max(0.0) / resolution + 1e-9).floor() as usize
    }

    /// The fine map sealed (`seal`) within `cells`; None where it shuts
    /// nothing. `seals` holds the voxels each cell's gaps seal, found once
    /// per plan: a refined route runs through most of the cells before it.
    fn sealed_within(&self, cells: &BTreeSet<[i64; 3]>, world: &dyn CollisionWorld, seals: &mut Seals)
                     -> Option<VoxelGrid> {
        let fine = world.voxels();
        let k = self.seal_voxels(world, fine.resolution);
        if k == 0 {
            return None;
        }
        let new: Vec<_> = cells.iter().filter(|c| !seals.contains_key(*c)).collect();
        let mut regions = Vec::with_capacity(new.len());
        let mut owners = Vec::with_capacity(new.len());
        for &c in &new {
            seals.insert(*c, Vec::new());
            if let Some(r) = self.areas([c], world.bounds()).first().and_then(|a| fine.voxel_range(a)) {
                regions.push(r);
                owners.push(*c);
            }
        }
        let mut found = vec![Vec::new(); regions.len()];
        fine.seal_gaps(k, Some(&regions), |v| world.unseen(v), |i, v| found[i].push(v));
        seals.extend(owners.into_iter().zip(found));
        let mut out = fine.clone();
        for v in cells.iter().flat_map(|c| &seals[c]) {
            out.set_occupied(*v, true);
        }
        Some(out)
    }

    /// GPRM's roadmap over the cells `areas` along the route (and its
    /// `anchors`), samples per cell doubling until a path is found or
    /// `max_per_cell`.
    #[allow(clippy::too_many_arguments)]
    fn along(&mut self, areas: &[Aabb], anchors: Vec<Vec3>, start: Vec3, goal: Vec3, world: &dyn CollisionWorld,
             stats: &mut PlanStats, started: Instant) -> PlanOutcome {
        let p = self.params.clone();
        let mut nodes = vec![start, goal];
        nodes.extend(anchors);
        let mut per_cell = p.samples_per_cell;
        let mut added = 0;
        loop {
            let t = Instant::now();
            for a in areas {
                let (batch, drawn) = free_samples_in(&mut self.rng, a, per_cell - added, 4 * (per_cell - added),
                                                     |q| world.point_free(q));
                stats.samples_drawn += drawn;
                nodes.extend(batch);
            }
            stats.samples_kept = nodes.len() - 2;
            stats.sampling_s += secs(t);
            let (roadmap, outcome) = connect_and_search(nodes.clone(), p.k_neighbours, f64::INFINITY,
                                                        |a, b| world.segment_free(a, b), stats.clone(), started);
            self.kept.keep(roadmap);
            match outcome {
                Ok(plan) => return Ok(plan),
                Err(f) if per_cell >= p.max_per_cell => return Err(f),
                Err(f) => *stats = f.stats,
            }
            added = per_cell;
            per_cell = (per_cell * 2).min(p.max_per_cell);
        }
    }
}

#[cfg(test)]
mod tests;
