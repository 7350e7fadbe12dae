//! The motion module against Ruckig's own states and the textbook: the
//! limits hold on every sampled state, a stop move stays on its segment and
//! ends where asked, braking comes to rest, the chords stay within
//! CHORD_ERROR of the curve, and the peaks are the sampled ones' bound.

use std::sync::Arc;

use proptest::prelude::*;
use ruckig::{ControlInterface, InputParameter, Ruckig, Synchronization, Trajectory};

use crate::Vec3;

use super::chords::CHORD_ERROR;
use super::limits::{stopping_distance, stopping_speed, AxisLimits, Limits};
use super::solve::brake_phases;
use super::placed::Samples;
use super::moves::braking_scans;
use super::{toward, Kind, Moving, Timed};

fn fine(duration: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| duration * i as f64 / (n - 1) as f64).collect()
}

fn most(v: &[Vec3]) -> f64 {
    v.iter().map(|x| x.length()).fold(0.0, f64::max)
}

fn within(s: &Samples, lim: &Limits) {
    let rel = 1.0 + 1e-6;
    assert!(most(&s.velocity) <= lim.speed * rel + 1e-12, "speed {} over {}", most(&s.velocity), lim.speed);
    assert!(most(&s.acceleration) <= lim.accel * rel + 1e-12, "accel {} over {}", most(&s.acceleration), lim.accel);
    assert!(most(&s.jerk) <= lim.jerk * rel + 1e-12, "jerk {} over {}", most(&s.jerk), lim.jerk);
}

/// The largest distance from `points` to the polyline `path`.
fn off_path(points: &[Vec3], path: &[Vec3]) -> f64 {
    let gap = |p: Vec3| {
        path.windows(2)
            .map(|w| {
                let ab = w[1] - w[0];
                let u = ((p - w[0]).dot(ab) / ab.dot(ab).max(1e-300)).clamp(0.0, 1.0);
                (p - w[0] - u * ab).length()
            })
            .fold(f64::INFINITY, f64::min)
    };
    points.iter().map(|&p| gap(p)).fold(0.0, f64::max)
}

fn ruckig_rest_to_rest(length: f64, lim: &Limits) -> Trajectory {
    let mut input = InputParameter::new(1);
    input.target_position = vec![length];
    input.max_velocity = vec![lim.speed];
    input.max_acceleration = vec![lim.accel];
    input.max_jerk = vec![lim.jerk];
    let mut traj = Trajectory::new_direct(1);
    Ruckig::new_direct_and_offline(1).calculate(&mut input, &mut traj);
    traj
}

#[test]
fn a_long_move_takes_the_textbook_time_and_brakes_the_textbook_distance() {
    // 20 m at 1 m/s, 3 m/s^2, 4 m/s^3: the acceleration limit is not reached
    let lim = Limits::new(1.0, 3.0, 4.0);
    let m = Arc::new(Timed::stop(Vec3::new(0.0, 0.0, 1.0), Vec3::new(12.0, 16.0, 1.0), lim, 10.0).unwrap());
    assert!((m.duration() - (20.0 + 2.0 * 0.25f64.sqrt())).abs() < 1e-9);
    let fast = Timed::stop(Vec3::ZERO, Vec3::new(100.0, 0.0, 0.0), Limits::new(10.0, 3.0, 4.0), 0.0).unwrap();
    assert!((fast.duration() - (10.0 + 10.0 / 3.0 + 0.75)).abs() < 1e-9);
    let p = m.peaks(f64::INFINITY);
    assert!((p.speed - 1.0).abs() < 1e-12 && (p.jerk - 4.0).abs() < 1e-9 && p.accel <= 3.0);
    // braking at 10 s, in the cruise: 0.5 m in 1 s
    let braked = m.stopped(100).unwrap();
    let scan = m.scans()[99];
    assert!(((braked.end - scan).length() - 0.5).abs() < 1e-9);
    assert!((braked.duration() - 11.0).abs() < 1e-9);
    assert!((stopping_distance(1.0, &lim) - 0.5).abs() < 1e-12);
    assert!((stopping_speed(0.5, &lim) - 1.0).abs() < 1e-12);
}

#[test]
fn a_zero_move_is_at_rest_and_a_smooth_move_without_a_corner_ends_at_rest() {
    let here = Vec3::new(1.0, 2.0, 3.0);
    let m = Timed::stop(here, here, Limits::new(1.0, 3.0, 4.0), 10.0).unwrap();
    assert_eq!(m.duration(), 0.0);
    assert_eq!(m.at(&[0.0, 1.0]).position, vec![here, here]);
    let lim = Limits::new(2.0, 3.0, 4.0);
    let s = toward(Moving::at_rest(Vec3::ZERO), Vec3::new(3.0, 0.0, 0.0), None, None, lim, 10.0).unwrap();
    assert_eq!(s.end_velocity, Vec3::ZERO);
    // from rest to rest: the stop move, under the whole limits along the chord
    let stop = Timed::stop(Vec3::ZERO, Vec3::new(3.0, 0.0, 0.0), lim, 10.0).unwrap();
    assert_eq!((s.kind, s.duration()), (Kind::Stop, stop.duration()));
    let no_room = toward(Moving::at_rest(Vec3::ZERO), Vec3::new(3.0, 0.0, 0.0), Some(Vec3::new(3.0, 3.0, 0.0)),
                         Some(&mut |_, _| 0.0), lim, 10.0).unwrap();
    assert_eq!((no_room.kind, no_room.duration()), (Kind::Stop, stop.duration()));
    // moving, it curves to rest
    let moving = Moving::new(Vec3::ZERO, Vec3::new(0.0, 1.0, 0.0), Vec3::ZERO);
    assert_eq!(toward(moving, Vec3::new(3.0, 0.0, 0.0), None, None, lim, 10.0).unwrap().kind, Kind::Smooth);
}

#[test]
fn a_short_move_from_rest_gains_its_arrival_speed_without_backing_up() {
    // 3 m/s, 1 m/s^2, 4 m/s^3: from rest, 1 to 4 m cannot gain all of the speed
    let lim = Limits::new(3.0, 1.0, 4.0);
    for length in [0.5, 1.0, 2.0, 4.0] {
        let end = Vec3::new(length, 0.0, 0.0);
        let m = toward(Moving::at_rest(Vec3::ZERO), end, Some(2.0 * end), None, lim, 10.0).unwrap();
        assert!(m.end_velocity.x > 0.0);
        let behind = m.at(&fine(m.duration(), 2001)).position.iter().map(|p| p.x).fold(0.0, f64::min);
        assert!(behind >= -1e-9, "a move of {length} m backs up {behind} m");
    }
}

#[test]
fn a_move_from_rest_synchronised_to_a_long_turn_arrives_slower_rather_than_back_up() {
    // proptest's case: at the corner's speed, the chord's axis waits for the
    // turn across it by first backing up 3.5 cm
    let a = Vec3::new(11.319177815995067, 19.345007990715352, 0.0);
    let b = Vec3::new(5.476811291312285, 7.822827470835283, 0.0);
    let c = Vec3::new(-18.95799205384881, 0.0, 0.0);
    let lim = Limits::new(9.613227905276602, 4.827251031091032, 3.9428988025409053);
    let m = toward(Moving::at_rest(a), b, Some(c), None, lim, 10.0).unwrap();
    assert!(m.end_velocity.length() > 0.0);
    let u = (b - a) / (b - a).length();
    let behind = m.at(&fine(m.duration(), 4001)).position.iter().map(|p| (*p - a).dot(u)).fold(0.0, f64::min);
    assert!(behind >= -1e-9 * (b - a).length(), "backs up {behind} m");
    assert!(m.placed.phases.lowest(0) <= behind + 1e-12);
}

fn limits() -> impl Strategy<Value = Limits> {
    (0.2..10.0f64, 0.5..10.0f64, 0.5..50.0f64).prop_map(|(v, a, j)| Limits::new(v, a, j))
}

fn point() -> impl Strategy<Value = Vec3> {
    (-20.0..20.0f64, -20.0..20.0f64, -20.0..20.0f64).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn a_stop_move_keeps_the_limits_and_its_segment_and_its_states_are_ruckigs(
        a in point(), b in point(), lim in limits(), frac in prop::collection::vec(0.0..1.0f64, 1..10)) {
        let m = Timed::stop(a, b, lim, 10.0).unwrap();
        let s = m.at(&fine(m.duration(), 2001));
        within(&s, &lim);
        let length = (b - a).length();
        prop_assume!(length > 1e-6);
        let d = (b - a) / length;
        let mut last = -1e-9;
        for p in &s.position {
            let along = (*p - a).dot(d);
            prop_assert!((*p - a - along * d).length() <= 1e-9);
            prop_assert!(along >= last - 1e-9 && along <= length + 1e-9);
            last = along;
        }
        prop_assert!((s.position[0] - a).length() <= 1e-12);
        prop_assert!((s.position[s.position.len() - 1] - b).length() <= 1e-9 * length.max(1.0));
        // the recovered stretches give Ruckig's own states
        let traj = ruckig_rest_to_rest(length, &lim);
        for f in frac {
            let t = f * m.duration();
            let (p, v, acc) = traj.at_time(t);
            let mine = m.placed.phases.at(t);
            prop_assert!((mine.p.x - p[0]).abs() <= 1e-9 * length.max(1.0));
            prop_assert!((mine.v.x - v[0]).abs() <= 1e-9 * length.max(1.0));
            prop_assert!((mine.a.x - acc[0]).abs() <= 1e-9 * length.max(1.0));
        }
    }

    #[test]
    fn smooth_moves_keep_the_limits_brake_to_rest_and_their_chords_hold_the_curve(
        a in point(), b in point(), c in point(), d in point(), lim in limits(), where_ in 0.0..1.0f64) {
        prop_assume!((b - a).length() > 1e-3 && (c - b).length() > 1e-3);
        let first = toward(Moving::at_rest(a), b, Some(c), None, lim, 10.0).unwrap();
        let m = Arc::new(toward(Moving::new(b, first.end_velocity, Vec3::ZERO), c, Some(d), None, lim, 10.0).unwrap());
        // from rest, the curve never backs up behind its start to gain its arrival speed
        let u = (b - a) / (b - a).length();
        let behind = first.at(&fine(first.duration(), 2001)).position.iter().map(|p| (*p - a).dot(u)).fold(0.0, f64::min);
        prop_assert!(behind >= -1e-9 * (b - a).length().max(1.0), "backs up {behind} m");
        let n = 4001;
        let s = m.at(&fine(m.duration(), n));
        within(&s, &lim);
        let scale = (c - b).length().max(1.0);
        prop_assert!((s.position[0] - b).length() <= 1e-9);
        prop_assert!((s.velocity[0] - first.end_velocity).length() <= 1e-9);
        prop_assert!((s.position[n - 1] - c).length() <= 1e-8 * scale);
        prop_assert!((s.velocity[n - 1] - m.end_velocity).length() <= 1e-8 * scale);
        // the peaks bound the samples, by at most a step of their slope
        let p = m.peaks(f64::INFINITY);
        let dt = m.duration() / (n - 1) as f64;
        prop_assert!(p.speed - most(&s.velocity) >= -1e-9 && p.speed - most(&s.velocity) <= lim.accel * dt + 1e-9);
        prop_assert!(p.accel - most(&s.acceleration) >= -1e-9);
        prop_assert!(p.accel - most(&s.acceleration) <= lim.jerk * dt + 1e-9);
        let (path, chord) = m.path(0.0);
        prop_assert!(chord == CHORD_ERROR);
        prop_assert!(off_path(&s.position[..], &path) <= CHORD_ERROR);
        // braking from any scan keeps the limits and comes to rest
        let k = (where_ * m.scans().len() as f64) as usize;
        let braked = m.stopped(k).unwrap();
        let bs = braked.at(&fine(braked.duration(), 2001));
        within(&bs, &lim);
        prop_assert!(bs.velocity[2000].length() <= 1e-8 * lim.speed.max(1.0));
        prop_assert!((bs.position[2000] - braked.end).length() <= 1e-9 * scale);
        let (bpath, _) = braked.path(0.0);
        prop_assert!(off_path(&bs.position[..], &bpath) <= CHORD_ERROR);
    }

    #[test]
    fn the_ways_to_rest_hold_every_scans_braking(a in point(), b in point(), c in point(), lim in limits()) {
        prop_assume!((b - a).length() > 1e-3 && (c - b).length() > 1e-3);
        let first = toward(Moving::at_rest(a), b, Some(c), None, lim, 10.0).unwrap();
        let m = Arc::new(toward(Moving::new(b, first.end_velocity, Vec3::ZERO), c, None, None, lim, 10.0).unwrap());
        let (starts, ends) = m.brakes(1).unwrap();
        prop_assert_eq!(starts.len(), ends.len());
        let scans = m.scans();
        // every scan's braking, sampled finely, lies on the chords given, from the scan to rest
        let mut chords = 0;
        for (k, at) in scans.iter().enumerate() {
            let braked = m.stopped(k + 1).unwrap();
            let (path, _) = braked.path(braked.t);
            let n = path.len() - 1;
            prop_assert!((starts[chords] - *at).length() <= 1e-9 * (c - b).length().max(1.0));
            prop_assert!((ends[chords + n - 1] - braked.end).length() <= 1e-12);
            let fine_t: Vec<f64> = fine(braked.duration() - braked.t, 401).iter().map(|x| x + braked.t).collect();
            let mut own: Vec<Vec3> = starts[chords..chords + n].to_vec();
            own.push(ends[chords + n - 1]);
            prop_assert!(off_path(&braked.at(&fine_t).position, &own) <= CHORD_ERROR);
            chords += n;
        }
        prop_assert_eq!(chords, starts.len());
    }

    #[test]
    fn a_sparser_set_of_ways_to_rest_is_the_first_every_nth_and_last_scans_braking(
        a in point(), b in point(), c in point(), lim in limits(), every in 2..12usize) {
        prop_assume!((b - a).length() > 1e-3 && (c - b).length() > 1e-3);
        let m = Arc::new(toward(Moving::at_rest(a), b, Some(c), None, lim, 10.0).unwrap());
        let n = m.scans().len();
        let kept: Vec<usize> = braking_scans(n, every).collect();
        // the first and the last scan, `every` apart in between, the last gap no longer
        prop_assert!(n == 0 || (kept[0] == 1 && *kept.last().unwrap() == n));
        let gaps: Vec<usize> = kept.windows(2).map(|w| w[1] - w[0]).collect();
        if let Some((last, between)) = gaps.split_last() {
            prop_assert!(between.iter().all(|&g| g == every) && (1..=every).contains(last));
        }
        prop_assert_eq!(braking_scans(n, 1).count(), n);
        // the chords are those of the kept scans' brakes, in order (to rounding: the batch
        // shares one Ruckig, which can differ from a fresh one in the last digits)
        let (starts, ends) = m.brakes(every).unwrap();
        let (mut want_starts, mut want_ends) = (Vec::new(), Vec::new());
        for k in kept {
            let braked = m.stopped(k).unwrap();
            let (path, _) = braked.path(braked.t);
            want_starts.extend_from_slice(&path[..path.len() - 1]);
            want_ends.extend_from_slice(&path[1..]);
        }
        prop_assert_eq!(starts.len(), want_starts.len());
        let tol = 1e-9 * (c - a).length().max(1.0);
        for (got, want) in starts.iter().zip(&want_starts).chain(ends.iter().zip(&want_ends)) {
            prop_assert!((*got - *want).length() <= tol);
        }
    }

    #[test]
    fn a_brakes_stretches_found_from_its_coarse_grid_give_ruckigs_own_states(
        v in point(), acc in point(), lim in limits(), frac in prop::collection::vec(0.0..1.0f64, 1..20)) {
        // in phase (acceleration along the velocity) and not (across it: Ruckig synchronises in time)
        let v = v * (0.9 * lim.speed / v.length().max(1e-9)).min(1.0);
        let across = acc * (0.5 * lim.accel / acc.length().max(1e-9)).min(1.0);
        let along = v * (0.5 * lim.accel / v.length().max(1e-9));
        let axis = AxisLimits::of(Vec3::splat(lim.speed), Vec3::splat(lim.accel), Vec3::splat(lim.jerk));
        for a in [along, across] {
            let phases = brake_phases(v, a, 3, &axis).unwrap();
            let mut input = InputParameter::new(3);
            input.control_interface = ControlInterface::Velocity;
            input.synchronization = Synchronization::Phase;
            input.current_velocity = v.to_array().to_vec();
            input.current_acceleration = a.to_array().to_vec();
            input.max_velocity.clone_from(&axis.speed);
            input.max_acceleration.clone_from(&axis.accel);
            input.max_jerk.clone_from(&axis.jerk);
            let mut traj = Trajectory::new_direct(3);
            Ruckig::new_direct_and_offline(3).calculate(&mut input, &mut traj);
            prop_assert!((phases.duration() - traj.get_duration()).abs() <= 1e-12 * traj.get_duration().max(1.0));
            let scale = lim.speed.max(lim.accel).max(1.0) * traj.get_duration().max(1.0);
            for &f in frac.iter().chain(&[0.0, 1.0]) {
                let t = f * traj.get_duration();
                let (p, vel, ac) = traj.at_time(t);
                let mine = phases.at(t);
                for i in 0..3 {
                    prop_assert!((mine.p[i] - p[i]).abs() <= 1e-9 * scale);
                    prop_assert!((mine.v[i] - vel[i]).abs() <= 1e-9 * scale);
                    prop_assert!((mine.a[i] - ac[i]).abs() <= 1e-9 * scale);
                }
            }
        }
    }

    #[test]
    fn braking_from_any_state_comes_to_rest_within_the_limits(
        v in point(), acc in point(), lim in limits()) {
        // a state within the limits: the velocity and acceleration scaled into them
        let v = v * (0.9 * lim.speed / v.length().max(1e-9)).min(1.0);
        let acc = acc * (0.5 * lim.accel / acc.length().max(1e-9)).min(1.0);
        let brake = Timed::brake(Moving::new(Vec3::ZERO, v, acc), lim, 0.0).unwrap();
        let s = brake.at(&fine(brake.duration(), 2001));
        // speeding up before it can slow down, it may pass the speed limit: not the others
        within(&s, &Limits::new(f64::INFINITY, lim.accel, lim.jerk));
        let calm = Timed::brake(Moving::new(Vec3::ZERO, v, Vec3::ZERO), lim, 0.0).unwrap();
        within(&calm.at(&fine(calm.duration(), 2001)), &lim);
        prop_assert!(s.velocity[2000].length() <= 1e-8 * lim.speed.max(1.0));
        prop_assert!(s.acceleration[2000].length() <= 1e-8 * lim.accel.max(1.0));
        prop_assert!((s.position[2000] - brake.end).length() <= 1e-12);
    }

    #[test]
    fn the_stopping_distance_is_ruckigs(speed in 0.01..20.0f64, lim in limits()) {
        let brake = Timed::brake(Moving::new(Vec3::ZERO, Vec3::new(speed, 0.0, 0.0), Vec3::ZERO),
                                 Limits::new(2.0 * speed, lim.accel / 0.98f64.sqrt(),
                                             lim.jerk / 0.98f64.sqrt()), 0.0).unwrap();
        let want = stopping_distance(speed, &lim);
        prop_assert!((brake.end.x - want).abs() <= 1e-9 * want.max(1.0));
    }
}


#[test]
fn braking_where_ruckigs_phase_synchronisation_fails_still_comes_to_rest() {
    // a scan's state in proptest's case: the second axis barely moving, not accelerating
    let v = Vec3::new(3.05265995437689, 0.005595826604441578, 1.689844531074099);
    let a = Vec3::new(-0.5380139791807438, 0.0, 0.31362950006205814);
    let axis = AxisLimits::of(Vec3::new(7.7793395689598395, 0.777933956895984, 2.8294230533021953),
                              Vec3::splat(1.7591687275416206), Vec3::splat(0.8047404298929088));
    let braking = brake_phases(v, a, 3, &axis).unwrap();
    let end = braking.at(braking.duration());
    assert!(end.v.length() <= 1e-9 && end.a.length() <= 1e-9, "ends at {:?}, {:?}", end.v, end.a);
    let first = braking.at(0.0);
    assert!((first.v - v).length() <= 1e-12 && (first.a - a).length() <= 1e-12);
}

#[test]
fn a_brake_keeps_the_jerk_limit_in_its_stretches_of_a_few_microseconds() {
    // proptest's case: braking begins and ends with stretches of microseconds
    // where the jerk found from Ruckig's states was 8e-6 over the axis' limit
    let a = Vec3::new(-12.292323064119039, 3.872789115825784, 4.280503752004793);
    let b = Vec3::new(-19.430763939267745, 8.169221585799407, 10.870988331759305);
    let c = Vec3::new(-0.34243968260314445, -1.484656988214213, -5.523197644598846);
    let d = Vec3::new(8.429310104805113, 12.753502805526537, 18.656576697324567);
    let lim = Limits::new(8.69201783295134, 0.8163217582219477, 35.077392112154804);
    let first = toward(Moving::at_rest(a), b, Some(c), None, lim, 10.0).unwrap();
    let m = Arc::new(toward(Moving::new(b, first.end_velocity, Vec3::ZERO), c, Some(d), None, lim, 10.0).unwrap());
    let braked = m.stopped((0.7751501272061947 * m.scans().len() as f64) as usize).unwrap();
    let short = braked.braking.phases.phases.iter().filter(|p| p.end - p.start < 1e-5).count();
    assert!(short > 0, "the case no longer has stretches of microseconds");
    for p in &braked.braking.phases.phases {
        for (j, most) in p.jerk.to_array().iter().zip(&m.axis_limits.jerk) {
            assert!(j.abs() <= *most, "jerk {j} over the axis' {most}");
        }
    }
    let jerk = most(&braked.at(&fine(braked.duration(), 2001)).jerk);
    assert!(jerk <= lim.jerk * (1.0 + 1e-12), "jerk {jerk} over {}", lim.jerk);
}

#[test]
fn a_move_left_on_the_way_ends_in_its_state_there_and_a_brake_from_a_curve_sheds_its_turn() {
    let lim = Limits::new(1.0, 3.0, 4.0);
    let first = toward(Moving::at_rest(Vec3::ZERO), Vec3::new(3.0, 0.0, 0.0), Some(Vec3::new(3.0, 3.0, 0.0)), None,
                       lim, 40.0).unwrap();
    let m = Arc::new(toward(Moving::new(first.end, first.end_velocity, Vec3::ZERO), Vec3::new(3.0, 3.0, 0.0), None,
                            None, lim, 40.0).unwrap());
    // the scan where it turns hardest: its acceleration most across its velocity
    let across = |k: usize| {
        let s = m.placed.state(k as f64 / 40.0);
        s.a.cross(s.v).length()
    };
    let k = (1..m.scans().len()).max_by(|&i, &j| across(i).total_cmp(&across(j))).unwrap();
    let left = m.until(k);
    let t = k as f64 / 40.0;
    let (here, there) = (m.at(&[t]), left.at(&[left.duration()]));
    assert_eq!(left.duration(), t);
    assert!((here.position[0] - left.end).length() <= 1e-12 && (here.velocity[0] - there.velocity[0]).length() <= 1e-12);
    assert!(there.velocity[0].length() > 0.1 && there.acceleration[0].length() > 0.1, "left while turning");
    let (path, _) = left.path(0.0);
    assert!(off_path(&left.at(&fine(t, 801)).position, &path) <= CHORD_ERROR);
    // braking from that state, accelerating across its velocity: within the
    // limits, to rest in about the time the speed alone takes (a floor's share
    // of the jerk across would drift on for seconds)
    let s = m.placed.state(t);
    let brake = Timed::brake(Moving::new(s.p, s.v, s.a), lim, 40.0).unwrap();
    within(&brake.at(&fine(brake.duration(), 2001)), &lim);
    assert!(brake.at(&[brake.duration()]).velocity[0].length() <= 1e-9);
    assert!(brake.duration() <= 2.0, "brakes for {} s", brake.duration());
}
