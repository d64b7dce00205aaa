//! The fallback when no tangent is clear: a velocity the UAV can reach
//! within its overload, chosen to put its first conflict as late as
//! possible. Where hundreds of UAVs meet (the sphere's centre, a ring)
//! every tangent of every threat can be blocked by some other body; the
//! tangents are then only a few points of the velocities the UAV could
//! fly, and the latest-conflict tangent can be much worse than a velocity
//! between them, a climb, or holding course.
//!
//! Candidates are the current velocity's direction turned in heading and
//! flight-path angle by up to the angle the UAV can turn before the
//! earliest threat's contact at its maximum normal acceleration
//! (a_max · τ / v), on an even grid, at the current speed. Each is judged
//! as the tangents are ([`super::conflict_time`]: constant-velocity
//! bodies, the summed radii inflated by the margin, within the horizon),
//! so the two rankings compare: the first conflict's time to contact,
//! later is better, none is best; ties go to the smaller turn.
//! (The turn's own path is not judged, as for the tangents.)
//!
//! When no grid candidate is clear, the guidance bands
//! ([`super::heading_bands`], [`super::flight_path_bands`]: the same
//! conflict test, solved exactly) add the points just inside each
//! conflict-free interval within reach, which the grid's steps can miss:
//! one computation for the bands a user reads and the planner's fallback.
//! Only then: on `sphere_1000` they found nothing the grid had not (the
//! run is the same), and computing them for every escape doubled its
//! cost and changed clear grid choices for smaller turns (BENCHMARKS.md).
//!
//! Still nothing clear, and the UAV may change its speed
//! ([`SpeedChange`], [`EscapeGrid::speeds`]): the same grid at slower
//! speeds, evenly down to the lowest it can reach before the contact
//! (`min(v − v_min, v̇_max τ)` below the current speed), each turned by
//! what the time left after slowing allows (a_max (τ − Δv / v̇_max) / v).
//! Where every direction meets someone, arriving later can still pass
//! behind them: time separation, which no turn at constant speed gives
//! UAVs converging on one point. A slower candidate is taken only with a
//! strictly later first conflict than every one at the current speed, so
//! a UAV slows only when turning alone cannot do as well.
//!
//! Work per decision: [`EscapeGrid::candidates`] × the tracked bodies,
//! with the scan of a candidate stopped as soon as it cannot beat the best
//! so far; when nothing on the grid is clear, two band kinds over the
//! tracked bodies (at most four quartics a body each) and at most two
//! candidates per conflict-free interval.

use nalgebra::Vector3;

use super::body::{Body, Own, PlanConfig};
use super::search::conflict_time;
use crate::guidance::geometry::velocity_from_angles;

/// The grid of candidate turns: `headings` steps each way in heading and
/// `climbs` each way in flight-path angle (so (2·headings + 1) ·
/// (2·climbs + 1) candidates, the current direction among them), at the
/// current speed and, for a UAV that may change its speed
/// ([`SpeedChange`]), at `speeds` slower ones too.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct EscapeGrid {
    /// Heading steps each way.
    pub headings: u32,
    /// Flight-path steps each way.
    pub climbs: u32,
    /// Slower speeds, each with the grid of turns still reachable after
    /// slowing to it (0: the current speed only; reported only when set).
    #[serde(skip_serializing_if = "is_zero")]
    pub speeds: u32,
}

fn is_zero(n: &u32) -> bool {
    *n == 0
}

impl Default for EscapeGrid {
    /// 6 heading and 2 flight-path steps each way: 65 candidates, at the
    /// current speed.
    fn default() -> Self {
        Self {
            headings: 6,
            climbs: 2,
            speeds: 0,
        }
    }
}

impl EscapeGrid {
    /// The number of candidates (at most, with speed changes).
    pub fn candidates(&self) -> usize {
        (2 * self.headings as usize + 1)
            * (2 * self.climbs as usize + 1)
            * (1 + self.speeds as usize)
    }
}

/// How a UAV may change its speed on purpose: down to `min_speed` (m/s),
/// at most `max_rate` (m/s²) along its velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedChange {
    /// The lowest speed, m/s.
    pub min_speed: f64,
    /// The largest speed rate, m/s² (> 0).
    pub max_rate: f64,
}

/// A velocity chosen by [`escape`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Escape {
    /// The velocity to turn to, m/s.
    pub velocity: Vector3<f64>,
    /// Its speed, m/s: the current speed exactly, or a slower one
    /// ([`EscapeGrid::speeds`]).
    pub speed: f64,
    /// Its first conflict's time to contact ([`conflict_time`]), s;
    /// infinite when it is clear of every body.
    pub first_conflict: f64,
    /// The angle it turns the current velocity by, rad.
    pub turn: f64,
}

/// Whether the escape is due when the best tangent's first conflict comes
/// after `first_conflict` seconds: only when that is no later than `own`
/// takes to turn a full circle at its maximum normal acceleration,
/// 2π v / a_max. A later conflict leaves the tangent plan a whole turn's
/// time to be replanned before it, and the escape's grid, spread over the
/// turn reachable before contact (up to π), would be a re-route, not an
/// avoidance: three UAVs meeting at one point 50 s ahead
/// (`scenes/intruder.ron`) each find every tangent blocked by the third,
/// and fly a 3 g turn with the escape, against the paper's 1.45 g
/// manoeuvre with the tangent. A quarter turn instead of a full one was
/// tried: 9 collisions over `sphere_1000`'s seed pairs (1, 2) to
/// (11, 12), against 0 (BENCHMARKS.md).
pub fn escape_is_due(own: &Own, first_conflict: f64) -> bool {
    first_conflict <= std::f64::consts::TAU * own.state.speed / own.limit.max_normal_accel()
}

/// The reachable velocity whose first conflict with `all` comes latest
/// (see the module documentation); `within` (s) is the time the turn may
/// take, at most π of heading and π/2 of flight-path angle. With `slow`
/// and [`EscapeGrid::speeds`], when nothing at the current speed is
/// clear, slower speeds too (evenly down to the lowest reachable within
/// `within`, each with the turns left in the time after slowing), chosen
/// only for a strictly later first conflict than every candidate at the
/// current speed. `None` only when the UAV's state gives no direction
/// (zero speed).
pub fn escape<B: Body>(
    own: &Own,
    all: &[B],
    cfg: &PlanConfig,
    grid: EscapeGrid,
    within: f64,
    slow: Option<SpeedChange>,
) -> Option<Escape> {
    let s = own.state.speed;
    if !(s > 0.0 && s.is_finite()) {
        return None;
    }
    let within = within.max(0.0);
    let reach_in = |t: f64| (own.limit.max_normal_accel() * t / s).min(std::f64::consts::PI);
    let reach = reach_in(within);
    let inflate = cfg.inflate();
    let mut best: Option<Escape> = None;
    let (mut cands, (step_h, step_c)) = grid_candidates(own, grid, s, reach);
    // the candidates in order of growing turn; a later one replaces the
    // best only with a later first conflict (a tie keeps the smaller turn)
    let judge = |cands: &[Candidate], speed: f64, best: &mut Option<Escape>| {
        for &(v, turn) in cands {
            let beaten = best.map_or(f64::NEG_INFINITY, |b| b.first_conflict);
            let mut first = f64::INFINITY;
            for n in all {
                if let Some(t) = conflict_time(own, &v, n, inflate, cfg.horizon) {
                    first = first.min(t);
                    if first <= beaten {
                        break;
                    }
                }
            }
            if best.is_none_or(|b| first > b.first_conflict) {
                *best = Some(Escape {
                    velocity: v,
                    speed,
                    first_conflict: first,
                    turn,
                });
                if first == f64::INFINITY {
                    break;
                }
            }
        }
    };
    let blocked = |best: &Option<Escape>| best.is_none_or(|b| b.first_conflict.is_finite());
    judge(&cands, s, &mut best);
    // nothing on the grid is clear: the free intervals of the bands, which
    // the grid's steps may have stepped over
    if blocked(&best) {
        cands.clear();
        band_candidates(own, all, cfg, reach, (step_h, step_c), &mut cands);
        cands.sort_by(|a, b| a.1.total_cmp(&b.1));
        judge(&cands, s, &mut best);
    }
    // still nothing clear: slower speeds, the largest first (slowing by
    // Δv at the largest rate takes Δv / rate of the time; the turn's
    // reach is judged at the current speed, which turns slowest)
    if let Some(sc) = slow.filter(|sc| grid.speeds > 0 && sc.max_rate > 0.0) {
        let drop = (s - sc.min_speed).min(sc.max_rate * within).max(0.0);
        for k in 1..=grid.speeds {
            if !blocked(&best) || drop <= 0.0 {
                break;
            }
            let dv = drop * f64::from(k) / f64::from(grid.speeds);
            let speed = s - dv;
            let reach = reach_in((within - dv / sc.max_rate).max(0.0));
            (cands, _) = grid_candidates(own, grid, speed, reach);
            judge(&cands, speed, &mut best);
        }
    }
    best
}

/// A candidate velocity (m/s) and the angle it turns the current one by
/// (rad).
type Candidate = (Vector3<f64>, f64);

/// The grid's candidates at `speed`, turned by up to `reach` (rad), in
/// order of growing turn, and the grid's heading and flight-path steps.
fn grid_candidates(
    own: &Own,
    grid: EscapeGrid,
    speed: f64,
    reach: f64,
) -> (Vec<Candidate>, (f64, f64)) {
    let (psi0, phi0) = (own.state.heading, own.state.flight_path);
    let half_pi = std::f64::consts::FRAC_PI_2;
    let (h, c) = (i64::from(grid.headings), i64::from(grid.climbs));
    let step_h = if h > 0 { reach / h as f64 } else { 0.0 };
    let step_c = if c > 0 {
        reach.min(half_pi) / c as f64
    } else {
        0.0
    };
    let v0 = own.state.velocity();
    let mut cands = Vec::with_capacity(((2 * h + 1) * (2 * c + 1)) as usize);
    for i in -h..=h {
        for j in -c..=c {
            let v = velocity_from_angles(
                speed,
                psi0 + i as f64 * step_h,
                (phi0 + j as f64 * step_c).clamp(-half_pi, half_pi),
            );
            cands.push((v, v0.angle(&v)));
        }
    }
    cands.sort_by(|a, b| a.1.total_cmp(&b.1));
    (cands, (step_h, step_c))
}

/// The guidance bands' candidates ([`super::heading_bands`] at the
/// current flight-path angle, [`super::flight_path_bands`] at the current
/// heading, both at the current speed): in each conflict-free interval,
/// the points next to its two edges, half a grid step (or half the
/// interval) inside, where they turn the velocity by at most `reach`; a
/// kind only where the grid turns that way (a step of 0: the grid has no
/// such turns). The grid may step over a narrow free interval; these
/// cannot, and they are judged with the grid's candidates by the same
/// test.
fn band_candidates<B: Body>(
    own: &Own,
    all: &[B],
    cfg: &PlanConfig,
    reach: f64,
    (step_h, step_c): (f64, f64),
    out: &mut Vec<Candidate>,
) {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (s, psi0, phi0) = (own.state.speed, own.state.heading, own.state.flight_path);
    let v0 = own.state.velocity();
    // heading, then flight-path angle: each kind's grid step and the end
    // of its range (±π is the heading circle's seam, ±π/2 the flight-path
    // range's end: neither is an edge)
    for (k, (step, end)) in [(step_h, PI), (step_c, FRAC_PI_2)].into_iter().enumerate() {
        if step <= 0.0 {
            continue;
        }
        let (bands, velocity): (_, &dyn Fn(f64) -> Vector3<f64>) = if k == 0 {
            (super::heading_bands(own, all, cfg), &|a| {
                velocity_from_angles(s, a, phi0)
            })
        } else {
            (super::flight_path_bands(own, all, cfg), &|a| {
                velocity_from_angles(s, psi0, a)
            })
        };
        for b in bands.iter().filter(|b| b.free) {
            let d = (0.5 * (b.hi - b.lo)).min(0.5 * step);
            for (edge, inside) in [(b.lo, b.lo + d), (b.hi, b.hi - d)] {
                if edge.abs() < end {
                    let v = velocity(inside);
                    let turn = v0.angle(&v);
                    if turn <= reach {
                        out.push((v, turn));
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::PlainBody;

    const CFG: PlanConfig = PlanConfig {
        margin: 0.0,
        horizon: 60.0,
        convergence_tolerance: 0.001,
    };

    fn body(id: u64, p: Vector3<f64>, v: Vector3<f64>) -> PlainBody {
        PlainBody {
            id,
            position: p,
            velocity: v,
            radius: 50.0,
            is_uav: false,
            intent: None,
        }
    }

    fn me() -> Own {
        Own::for_test(1, Vector3::zeros(), Vector3::new(100.0, 0.0, 0.0))
    }

    /// Nothing ahead: hold course (the smallest turn, none).
    #[test]
    fn with_nothing_in_the_way_the_course_holds() {
        let far = [body(2, Vector3::new(0.0, 5000.0, 0.0), Vector3::zeros())];
        let e = escape(&me(), &far, &CFG, EscapeGrid::default(), 5.0, None).unwrap();
        assert_eq!(e.first_conflict, f64::INFINITY);
        assert_eq!(e.turn, 0.0);
        assert!((e.velocity - Vector3::new(100.0, 0.0, 0.0)).norm() < 1e-9);
    }

    /// A wall of bodies ahead with one gap: the escape flies through the
    /// gap, clear, and every candidate of the grid that turns less
    /// conflicts.
    #[test]
    fn the_escape_finds_the_clear_direction_and_is_the_smallest_turn() {
        // still bodies across the way at 2 km, every 100 m (touching at
        // R_p = 55 m), but none at y = 500, 600, 700 m
        let wall: Vec<PlainBody> = (-20i32..=20)
            .filter(|k| !(5..=7).contains(k))
            .map(|k| {
                body(
                    (100 + k) as u64,
                    Vector3::new(2000.0, 100.0 * f64::from(k), 0.0),
                    Vector3::zeros(),
                )
            })
            .collect();
        let grid = EscapeGrid {
            headings: 20,
            climbs: 0,
            speeds: 0,
        };
        let blocked = |v: &Vector3<f64>| {
            wall.iter()
                .any(|n| conflict_time(&me(), v, n, 1.0, CFG.horizon).is_some())
        };
        assert!(blocked(&me().state.velocity()));
        let e = escape(&me(), &wall, &CFG, grid, 6.0, None).unwrap();
        assert_eq!(e.first_conflict, f64::INFINITY, "{e:?}");
        assert!(!blocked(&e.velocity));
        // through the gap (seen between 455 and 745 m at 2 km)
        let heading = e.velocity.y.atan2(e.velocity.x);
        assert!((0.2275..0.3567).contains(&heading), "{heading}");
        let reach = me().limit.max_normal_accel() * 6.0 / 100.0;
        for k in -20..=20 {
            let v = velocity_from_angles(100.0, f64::from(k) * reach / 20.0, 0.0);
            if v.angle(&me().state.velocity()) < e.turn - 1e-12 {
                assert!(blocked(&v), "{k}: clear with a smaller turn");
            }
        }
    }

    /// A gap narrower than the grid's step, between two of its headings:
    /// every grid candidate conflicts, and the bands' candidate flies
    /// through the gap, clear.
    #[test]
    fn the_bands_find_a_gap_the_grid_steps_over() {
        // still bodies 2 km away every 0.04 rad of bearing (R_p = 50 m:
        // each blocks ±0.025 rad), none at 0.24 and 0.28 rad: free between
        // 0.225 and 0.295 rad
        let wall: Vec<PlainBody> = (-30i32..=30)
            .filter(|k| !(6..=7).contains(k))
            .map(|k| {
                let a = 0.04 * f64::from(k);
                body(
                    (100 + k) as u64,
                    Vector3::new(a.cos(), a.sin(), 0.0) * 2000.0,
                    Vector3::zeros(),
                )
            })
            .collect();
        // reach 0.6 rad, grid steps of 0.1 rad in heading, no climbs
        let within = 0.6 * 100.0 / me().limit.max_normal_accel();
        let grid = EscapeGrid {
            headings: 6,
            climbs: 0,
            speeds: 0,
        };
        let blocked = |v: &Vector3<f64>| {
            wall.iter()
                .any(|n| conflict_time(&me(), v, n, 1.0, CFG.horizon).is_some())
        };
        for i in -6..=6 {
            let v = velocity_from_angles(100.0, 0.1 * f64::from(i), 0.0);
            assert!(blocked(&v), "grid heading {i}: clear");
        }
        let e = escape(&me(), &wall, &CFG, grid, within, None).unwrap();
        assert_eq!(e.first_conflict, f64::INFINITY, "{e:?}");
        assert!(!blocked(&e.velocity));
        let heading = e.velocity.y.atan2(e.velocity.x);
        assert!((0.225..0.295).contains(&heading), "{heading}");
    }

    /// Every direction blocked: the first conflict comes latest, and no
    /// candidate of the grid does better (checked by brute force).
    #[test]
    fn with_everything_blocked_the_first_conflict_is_the_latest() {
        // a ring of still bodies around the UAV, nearer ahead
        // (2° apart: the gaps, even 2 km away behind, are narrower than
        // the summed radii)
        let ring: Vec<PlainBody> = (0..180)
            .map(|k| {
                let a = f64::from(k) * 2f64.to_radians();
                let d = 800.0 + 600.0 * (1.0 - a.cos());
                body(
                    100 + k as u64,
                    Vector3::new(a.cos(), a.sin(), 0.0) * d,
                    Vector3::zeros(),
                )
            })
            .collect();
        let grid = EscapeGrid {
            headings: 8,
            climbs: 0,
            speeds: 0,
        };
        let e = escape(&me(), &ring, &CFG, grid, 10.0, None).unwrap();
        assert!(e.first_conflict.is_finite());
        let reach = me().limit.max_normal_accel() * 10.0 / 100.0;
        for i in -8..=8 {
            let v = velocity_from_angles(100.0, f64::from(i) * reach / 8.0, 0.0);
            let first = ring
                .iter()
                .filter_map(|n| conflict_time(&me(), &v, n, 1.0, 60.0))
                .fold(f64::INFINITY, f64::min);
            assert!(first <= e.first_conflict + 1e-12, "{i}: {first} > {e:?}");
        }
        // the current course meets the nearest body: the escape turns
        assert!(e.turn > 0.0);
    }

    /// The turn is bounded by the overload over the time given.
    #[test]
    fn candidates_stay_within_the_reachable_turn() {
        let ahead = [body(2, Vector3::new(1000.0, 0.0, 0.0), Vector3::zeros())];
        for within in [0.5, 2.0, 8.0] {
            let e = escape(&me(), &ahead, &CFG, EscapeGrid::default(), within, None).unwrap();
            let reach = (me().limit.max_normal_accel() * within / 100.0).min(std::f64::consts::PI);
            assert!(
                e.turn <= reach * std::f64::consts::SQRT_2 + 1e-9,
                "{within}: {e:?}"
            );
        }
        let none = escape(&me(), &ahead, &CFG, EscapeGrid::default(), 0.0, None).unwrap();
        assert_eq!(none.turn, 0.0);
        assert!(none.first_conflict.is_finite());
    }

    /// A train of bodies crossing ahead, blocking every turn within reach
    /// at the current speed: slowing lets it pass first. The slower speed
    /// is chosen only then, and is reachable in the time given.
    #[test]
    fn slowing_down_lets_a_crossing_train_pass() {
        // still-radius 50 m bodies every 50 m on x = 500, y from −700 to
        // −200, all at 100 m/s along +y: they cover y = 0 from 1.5 to 7.5 s
        let train: Vec<PlainBody> = (0..=10)
            .map(|k| {
                body(
                    200 + k,
                    Vector3::new(500.0, -200.0 - 50.0 * k as f64, 0.0),
                    Vector3::new(0.0, 100.0, 0.0),
                )
            })
            .collect();
        let grid = EscapeGrid {
            headings: 6,
            climbs: 0,
            speeds: 2,
        };
        let slow = SpeedChange {
            min_speed: 10.0,
            max_rate: 60.0,
        };
        let within = 1.0;
        let clear = |v: &Vector3<f64>| {
            train
                .iter()
                .all(|n| conflict_time(&me(), v, n, 1.0, CFG.horizon).is_none())
        };
        // at 100 m/s nothing on the grid (or between its steps) is clear
        let fixed = escape(&me(), &train, &CFG, grid, within, None).unwrap();
        assert!(fixed.first_conflict.is_finite(), "{fixed:?}");
        assert_eq!(fixed.speed, 100.0);
        // slowing by 30 m/s still meets the train (at x = 500 by 7.1 s),
        // by 60 m/s it passes behind it (at 12.5 s)
        let e = escape(&me(), &train, &CFG, grid, within, Some(slow)).unwrap();
        assert_eq!(e.first_conflict, f64::INFINITY, "{e:?}");
        assert!(clear(&e.velocity));
        assert!((e.speed - 40.0).abs() < 1e-9, "{e:?}");
        assert!((e.velocity.norm() - e.speed).abs() < 1e-9);
        assert!(100.0 - e.speed <= slow.max_rate * within + 1e-9);
        // no time to slow: no slower candidate
        let none = escape(&me(), &train, &CFG, grid, 0.0, Some(slow)).unwrap();
        assert_eq!(none.speed, 100.0);
        // with a clear course, the speed holds exactly
        let far = [body(2, Vector3::new(0.0, 5000.0, 0.0), Vector3::zeros())];
        let held = escape(&me(), &far, &CFG, grid, within, Some(slow)).unwrap();
        assert_eq!((held.speed, held.turn), (100.0, 0.0));
    }
}
