//! What the planners' tests share: the Moving AI 3D benchmark read in place
//! (Brewer & Sturtevant, "Benchmarks for pathfinding in 3D voxel space",
//! SoCS 2018; `$SARPATH_DATA/movingai-3d`, by default `../shared/data`
//! beside the repository), random box worlds, and the checks every returned
//! path must pass.

use std::path::PathBuf;
use std::sync::OnceLock;

use proptest::prelude::*;

use super::{PlanOutcome, Planner};
use crate::geometry::Vec3;
use crate::geometry::Aabb;
use crate::world::obstacles::ObstacleSet;
use crate::world::{CollisionWorld, VoxelGrid};

/// The grid (0.1 m voxels, a vehicle of `radius`) of axis-aligned boxes,
/// each (centre, half extents), in the volume from the origin to `max`.
pub(crate) fn obstacle_world(boxes: &[(Vec3, Vec3)], max: Vec3, radius: f64) -> VoxelGrid {
    const I: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut set = ObstacleSet::new();
    for &(c, h) in boxes {
        set.add_box(c, h, I).unwrap();
    }
    VoxelGrid::from_obstacles(&set, Aabb::new(Vec3::ZERO, max), 0.1, radius).unwrap()
}

fn data_root() -> PathBuf {
    match std::env::var_os("SARPATH_DATA") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data")),
    }
}

/// One `.3dscen` line: start voxel, goal voxel, optimal cost.
pub(crate) type Query = ([usize; 3], [usize; 3], f64);

pub(crate) struct Benchmark {
    pub(crate) grid: VoxelGrid,
    pub(crate) queries: Vec<Query>,
}

fn read(map: &str) -> Option<Benchmark> {
    let dir = data_root().join("movingai-3d");
    let text = std::fs::read_to_string(dir.join(map)).ok()?;
    let mut lines = text.lines();
    let head: Vec<usize> = lines.next()?.split_whitespace().skip(1).map(|v| v.parse().unwrap()).collect();
    let blocked: Vec<[usize; 3]> = lines
        .map(|l| {
            let v: Vec<usize> = l.split_whitespace().map(|c| c.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    let grid = VoxelGrid::from_voxels([head[0], head[1], head[2]], Vec3::ZERO, 1.0, &blocked).unwrap();
    let scen = std::fs::read_to_string(dir.join(format!("{map}.3dscen"))).ok()?;
    let queries = scen
        .lines()
        .skip(2)
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|c| c.parse().unwrap()).collect();
            let at = |k: usize| [v[k] as usize, v[k + 1] as usize, v[k + 2] as usize];
            (at(0), at(3), v[6])
        })
        .collect();
    Some(Benchmark { grid, queries })
}

/// The benchmark map `map` ("Simple.3dmap", "Complex.3dmap"), read once;
/// `None` (the test then says it skipped) when the data is not there, a
/// panic when `SARPATH_REQUIRE_DATA` says it must be (CI sets it).
pub(crate) fn movingai(map: &'static str) -> Option<&'static Benchmark> {
    static SIMPLE: OnceLock<Option<Benchmark>> = OnceLock::new();
    static COMPLEX: OnceLock<Option<Benchmark>> = OnceLock::new();
    let cell = match map {
        "Simple.3dmap" => &SIMPLE,
        "Complex.3dmap" => &COMPLEX,
        _ => panic!("no such benchmark map in the tests: {map}"),
    };
    let found = cell.get_or_init(|| read(map)).as_ref();
    if found.is_none() {
        let required = std::env::var_os("SARPATH_REQUIRE_DATA").is_some_and(|v| !v.is_empty());
        assert!(!required, "Moving AI map {map} not found under {}, and SARPATH_REQUIRE_DATA says it must be there",
                data_root().display());
        eprintln!("skipped: Moving AI map {map} not found under {}", data_root().display());
    }
    found
}

impl Benchmark {
    /// `n` queries spread evenly over the file (deterministic).
    pub(crate) fn spread(&self, n: usize) -> Vec<Query> {
        let last = self.queries.len() - 1;
        (0..n).map(|k| self.queries[(k * last) / (n - 1).max(1)]).collect()
    }
}

/// A 16 x 16 x 8 grid of 1 m voxels with the given boxes (corner, size)
/// occupied.
pub(crate) fn box_world(boxes: &[([usize; 3], [usize; 3])]) -> VoxelGrid {
    let dims = [16, 16, 8];
    let mut occ = Vec::new();
    for &(lo, sz) in boxes {
        for z in lo[2]..(lo[2] + sz[2]).min(dims[2]) {
            for y in lo[1]..(lo[1] + sz[1]).min(dims[1]) {
                for x in lo[0]..(lo[0] + sz[0]).min(dims[0]) {
                    occ.push([x, y, z]);
                }
            }
        }
    }
    VoxelGrid::from_voxels(dims, Vec3::ZERO, 1.0, &occ).unwrap()
}

/// `box_world` cut at x = 8 by a wall with a gap at y > 12, and a start
/// and a goal on either side of it: the sampling planners' detour.
pub(crate) fn gap_wall() -> (VoxelGrid, Vec3, Vec3) {
    (box_world(&[([8, 0, 0], [1, 12, 8])]), Vec3::new(2.5, 2.5, 3.5), Vec3::new(13.5, 2.5, 3.5))
}

/// Random boxes for `box_world`.
pub(crate) fn boxes() -> impl Strategy<Value = Vec<([usize; 3], [usize; 3])>> {
    prop::collection::vec((prop::array::uniform3(0usize..16), prop::array::uniform3(1usize..6)), 0..14)
}

/// A point anywhere in the 16 x 16 x 8 m volume.
pub(crate) fn point() -> impl Strategy<Value = Vec3> {
    (0.01f64..15.99, 0.01f64..15.99, 0.01f64..7.99).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// What every outcome must be: a path from `start` to `goal` whose legs are
/// all free on `world`, or a failure with a reason.
pub(crate) fn check_outcome(outcome: &PlanOutcome, world: &dyn CollisionWorld, start: Vec3, goal: Vec3) -> Result<(), TestCaseError> {
    match outcome {
        Ok(plan) => {
            prop_assert!(plan.path.len() >= 2);
            prop_assert_eq!(plan.path[0], start);
            prop_assert_eq!(*plan.path.last().unwrap(), goal);
            for w in plan.path.windows(2) {
                prop_assert!(world.segment_free(w[0], w[1]), "blocked leg {:?} -> {:?}", w[0], w[1]);
            }
        }
        Err(f) => prop_assert!(!f.reason.is_empty()),
    }
    Ok(())
}

/// Plans with `planner` on random worlds: every path checked, no panic on
/// blocked or unreachable endpoints, and a path whenever the flood fill
/// says the goal is reachable (`complete`).
pub(crate) fn random_worlds(make: impl Fn() -> Box<dyn Planner>, complete: bool, cases: u32) {
    let config = ProptestConfig { cases, ..ProptestConfig::default() };
    proptest!(config, |(b in boxes(), s in point(), g in point())| {
        let world = box_world(&b);
        let mut planner = make();
        let out = planner.plan(s, g, &world);
        check_outcome(&out, &world, s, g)?;
        if complete && world.point_free(s) && world.point_free(g) {
            let grid = world.voxels();
            let reach = crate::search::connected(grid, grid.voxel_of(s).map(|c| c as usize), grid.voxel_of(g).map(|c| c as usize)).unwrap();
            prop_assert_eq!(out.is_ok(), reach, "{:?}", out.err().map(|f| f.reason));
        }
    });
}

/// Each of `n` queries spread over `map`, planned with a fresh planner from
/// `make` between the voxel centres: (the benchmark's optimal cost, the
/// planner's `grid_cost_m`). Empty when the data is not there.
pub(crate) fn movingai_costs(make: impl Fn() -> Box<dyn Planner>, map: &'static str, n: usize) -> Vec<(f64, f64)> {
    let Some(b) = movingai(map) else { return Vec::new() };
    let centre = |v: [usize; 3]| Vec3::new(v[0] as f64 + 0.5, v[1] as f64 + 0.5, v[2] as f64 + 0.5);
    b.spread(n)
        .into_iter()
        .map(|(s, t, best)| {
            let mut planner = make();
            let plan = planner.plan(centre(s), centre(t), &b.grid);
            let plan = plan.unwrap_or_else(|f| panic!("{map} {s:?} -> {t:?}: {}", f.reason));
            assert!(plan.path.windows(2).all(|w| b.grid.segment_free(w[0], w[1])));
            let cost = planner.details().and_then(|d| d["grid_cost_m"].as_f64()).expect("grid_cost_m in the details");
            (best, cost)
        })
        .collect()
}

/// The planner named `name` in the registry with its defaults.
pub(crate) fn named(name: &str) -> impl Fn() -> Box<dyn Planner> + '_ {
    move || super::build(name, "{}", 0).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The searches that find the 26-connected optimum.
    const OPTIMAL: [&str; 3] = ["dijkstra", "astar", "dstar_lite"];
    /// Any-angle searches: never longer than the optimum on the lattice.
    const ANY_ANGLE: [&str; 2] = ["theta_star", "lazy_theta_star"];

    fn on_movingai(queries: usize) {
        for map in ["Simple.3dmap", "Complex.3dmap"] {
            for name in OPTIMAL {
                for (best, cost) in movingai_costs(named(name), map, queries) {
                    assert!((cost - best).abs() < 1e-6, "{name} {map}: {cost} vs {best}");
                }
            }
            for name in ANY_ANGLE {
                let costs = movingai_costs(named(name), map, queries);
                for &(best, cost) in &costs {
                    assert!(cost <= best + 1e-6, "{name} {map}: {cost} vs {best}");
                }
                assert!(costs.is_empty() || costs.iter().any(|&(b, c)| c < b - 1e-3), "{name} {map}: never shorter");
            }
            // Fewest moves, so never below the least cost.
            for (best, cost) in movingai_costs(named("wavefront"), map, queries) {
                assert!(cost >= best - 1e-6, "wavefront {map}: {cost} vs {best}");
            }
        }
    }

    #[test]
    fn grid_searches_on_the_movingai_benchmark() {
        on_movingai(5);
    }

    #[test]
    #[ignore = "minutes: 200 queries per map"]
    fn grid_searches_on_many_movingai_queries() {
        on_movingai(200);
    }

    /// Every native baseline on random worlds: checked paths or failures
    /// with a reason; the complete ones find a path exactly when the flood
    /// fill joins start and goal.
    #[test]
    fn every_baseline_on_random_worlds() {
        let complete = ["dijkstra", "astar", "theta_star", "lazy_theta_star", "dstar_lite", "wavefront"];
        let others = ["potential_field", "voronoi", "trapezoidal", "rrt", "rrt_star"];
        for name in complete {
            random_worlds(named(name), true, 128);
        }
        for name in others {
            random_worlds(named(name), false, 64);
        }
    }
}
