//! What is done to a path found on a planner's map before it is flown:
//! its length, shortening by string pulling ([`shorten`]) and pulling it
//! taut round the corners it turns ([`tighten`]).

use crate::geometry::Vec3;
use crate::world::CollisionWorld;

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
