//! The bands against dense sampling, and each shortcut against the
//! bands without it.

use super::*;

use crate::plan::PlainBody;
use std::f64::consts::PI;

const CFG: PlanConfig = PlanConfig {
    margin: 0.0,
    horizon: 60.0,
    convergence_tolerance: 1e-3,
};

fn own(speed: f64, heading: f64, flight_path: f64) -> Own {
    Own::for_test_angles(speed, heading, flight_path)
}

fn body(id: u64, p: [f64; 3], v: [f64; 3], r: f64) -> PlainBody {
    PlainBody {
        id,
        position: Vector3::from(p),
        velocity: Vector3::from(v),
        radius: r,
        is_uav: false,
        intent: None,
    }
}

use crate::plan::body::TestRng as Rng;

fn free_at(bands: &[Band], x: f64) -> Option<bool> {
    bands
        .iter()
        .find(|b| b.lo <= x && x <= b.hi)
        .map(|b| b.free)
}

fn near_edge(bands: &[Band], x: f64, tol: f64) -> bool {
    bands
        .iter()
        .any(|b| (b.lo - x).abs() <= tol || (b.hi - x).abs() <= tol)
}

#[test]
fn a_head_on_obstacle_blocks_a_symmetric_heading_band() {
    let o = own(50.0, 0.0, 0.0);
    let b = [body(1, [1000.0, 0.0, 0.0], [0.0, 0.0, 0.0], 95.0)];
    let h = heading_bands(&o, &b, &CFG);
    // conflict where the heading is within asin(R_p/ρ) of the LOS
    let half = (100.0f64 / 1000.0).asin();
    let blocked: Vec<&Band> = h.iter().filter(|x| !x.free).collect();
    assert_eq!(blocked.len(), 1, "{h:?}");
    assert!(
        (blocked[0].lo + half).abs() < 1e-9 && (blocked[0].hi - half).abs() < 1e-9,
        "{h:?}"
    );
    assert_eq!(h.first().unwrap().lo, -std::f64::consts::PI);
    assert_eq!(h.last().unwrap().hi, std::f64::consts::PI);
}

#[test]
fn every_speed_toward_a_still_obstacle_is_a_conflict() {
    let o = own(50.0, 0.0, 0.0);
    let b = [body(1, [1000.0, 0.0, 0.0], [0.0, 0.0, 0.0], 95.0)];
    let cfg = PlanConfig {
        horizon: 1e9,
        ..CFG
    };
    let s = speed_bands(&o, &b, &cfg, 0.001, f64::INFINITY);
    assert_eq!(
        s,
        vec![Band {
            lo: 0.001,
            hi: f64::INFINITY,
            free: false
        }]
    );
    // within 60 s only speeds that reach R_p in time: ρ − R_p = 900 m
    let s = speed_bands(&o, &b, &CFG, 0.001, 100.0);
    assert_eq!(s.len(), 2, "{s:?}");
    assert!(
        s[0].free && !s[1].free && (s[0].hi - 15.0).abs() < 1e-9,
        "{s:?}"
    );
}

/// No velocity slower than `slowest_conflict_speed` is in conflict,
/// and the bound is attained: 2 000 random bodies (some receding,
/// some closing, horizons 2–60 s), 400 velocities each drawn from the
/// cone's balls and around the body's velocity, and a velocity just
/// inside the minimising ball in conflict at the bound's speed.
#[test]
fn no_velocity_slower_than_the_bound_is_in_conflict() {
    let mut rng = Rng(0x6a09_e667_f3bc_c909);
    let (mut in_conflict, mut attained) = (0, 0);
    for case in 0..2000 {
        let o = own(50.0, 0.0, 0.0);
        let horizon = rng.range(2.0, 60.0);
        let l = rng.unit() * rng.range(30.0, 3000.0);
        let u = rng.unit() * rng.range(0.0, 120.0);
        let b = body(1, l.into(), u.into(), rng.range(5.0, 25.0));
        let r = b.radius + o.radius;
        let c = l.norm_squared() - r * r;
        let slowest = slowest_conflict_speed(&l, &u, c, horizon);
        assert!(
            slowest.is_finite() && slowest >= 0.0,
            "case {case}: {slowest}"
        );
        for i in 0..400 {
            let v = if i % 2 == 0 {
                let k = 1.0 / horizon + rng.range(0.0, 0.5);
                u + l * k + rng.unit() * (r * k * rng.next())
            } else {
                u + rng.unit() * rng.range(0.0, 250.0)
            };
            if conflict_time(&o, &v, &b, 1.0, horizon).is_some() {
                in_conflict += 1;
                assert!(
                    v.norm() >= slowest * (1.0 - 1e-12) - 1e-9,
                    "case {case}: |v| {} below {slowest}",
                    v.norm()
                );
            }
        }
        // the minimising ball's nearest point to the origin, moved a
        // hair toward the ball's centre
        let k = ((r
            * ((l.norm_squared() * u.norm_squared() - u.dot(&l).powi(2)).max(0.0) / c).sqrt()
            - u.dot(&l))
            / l.norm_squared())
        .max(1.0 / horizon);
        let m = u + l * k;
        if m.norm() > r * k {
            let v = m * (1.0 - (r * k * (1.0 - 1e-6)) / m.norm());
            if conflict_time(&o, &v, &b, 1.0, horizon).is_some() {
                attained += 1;
                assert!(
                    (v.norm() - slowest).abs() <= 1e-5 * (1.0 + slowest),
                    "case {case}: {} against {slowest}",
                    v.norm()
                );
            }
        }
    }
    assert!(
        in_conflict > 50_000 && attained > 1_500,
        "{in_conflict} in conflict, {attained} attained"
    );
}

/// Every sampled velocity's verdict (conflict with some body or not)
/// is its band's, away from the band edges by the sampling step: 300
/// random states against 1–20 moving bodies within 2.5 km, horizon
/// 60 s, heading and flight-path angle at 0.05° steps, speed at
/// 0.01 m/s.
#[test]
fn bands_agree_with_dense_sampling() {
    let (checked, blocked) = check_against_sampling(0x9e37_79b9_7f4a_7c15, 300, 60.0, 2500.0, None);
    // the cases must exercise both verdicts
    assert!(
        checked > 1_000_000 && blocked > 10_000,
        "{checked} checked, {blocked} blocked"
    );
}

/// The same with the shortcuts taken: a 20 s horizon and bodies out
/// to 6 km, where many are beyond reach of any velocity on the circle
/// (no edges computed), and a 600 s horizon, where near bodies cannot
/// be bound by it (no horizon edges computed).
#[test]
fn bands_agree_with_dense_sampling_where_shortcuts_apply() {
    for (seed, horizon) in [
        (0x2545_f491_4f6c_dd1d, 20.0),
        (0x1405_7b7e_f767_814f, 600.0),
    ] {
        let (checked, blocked) = check_against_sampling(seed, 150, horizon, 6000.0, None);
        assert!(
            checked > 500_000 && blocked > 5_000,
            "horizon {horizon}: {checked} checked, {blocked} blocked"
        );
    }
    // where the shortcuts apply, for the bodies drawn as above: out of
    // reach needs ρ − R_p > (|v| + |u|) T at the least, and no
    // horizon bound needs ||v| − |u|| ≥ √c / T
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let (mut far, mut unbound) = (0, 0);
    for _ in 0..1000 {
        let (d, s, u, r) = (
            rng.range(150.0, 6000.0),
            rng.range(20.0, 80.0),
            rng.range(0.0, 60.0),
            rng.range(10.0, 125.0),
        );
        far += usize::from(d - r > (s + u) * 20.0);
        unbound += usize::from((s - u).abs() >= (d * d - r * r).sqrt() / 600.0);
    }
    assert!(far > 100 && unbound > 100, "{far} far, {unbound} unbound");
}

/// The same with every other body a UAV judged by a well-clear
/// cylinder (its own edges, `cylinder_edges`): a wide flat one, some
/// bodies starting inside it, and a tall narrow one, at the 60 s and
/// the 20 s horizons.
#[test]
fn cylinder_bands_agree_with_dense_sampling() {
    for (seed, horizon, h, v) in [
        (0x3c6e_f372_fe94_f82b, 60.0, 600.0, 80.0),
        (0xa54f_f53a_5f1d_36f1, 20.0, 200.0, 400.0),
    ] {
        let cyl = Cylinder {
            horizontal: h,
            vertical: v,
        };
        let (checked, blocked) = check_against_sampling(seed, 150, horizon, 3000.0, Some(cyl));
        assert!(
            checked > 500_000 && blocked > 5_000,
            "{cyl:?}: {checked} checked, {blocked} blocked"
        );
    }
}

/// Clearing bodies by separation (`separate`) changes no band: 400
/// random UAVs in flows (neighbours flying the UAV's velocity or
/// near it, a crossing flow, slow obstacles, within 600 m and a few
/// metres of its altitude, some bodies within a metre of R_p), horizons
/// 6 and 20 s, bands with and without it equal, most with some
/// conflict; and it clears over a third of the heading circles.
#[test]
fn separation_changes_no_band() {
    let mut rng = Rng(0xb7e1_5162_8aed_2a6b);
    let (mut bodies_seen, mut cleared, mut blocked) = (0usize, 0usize, 0usize);
    for case in 0..400 {
        let horizon = if case % 2 == 0 { 6.0 } else { 20.0 };
        let cfg = PlanConfig { horizon, ..CFG };
        let o = own(
            rng.range(60.0, 100.0),
            rng.range(-PI, PI),
            rng.range(-0.05, 0.05),
        );
        let v = o.state.velocity();
        let across = Vector3::new(-v.y, v.x, 0.0);
        let bodies: Vec<PlainBody> = (0..40)
            .map(|i| {
                let d = rng.range(20.0, 600.0);
                let az = rng.range(-PI, PI);
                let p = [d * az.cos(), d * az.sin(), rng.range(-5.0, 5.0)];
                let u = match i % 4 {
                    0 => v,
                    1 => v + Vector3::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), 0.0),
                    2 => across,
                    _ => Vector3::new(rng.range(-20.0, 20.0), rng.range(-20.0, 20.0), 0.0),
                };
                body(i + 1, p, u.into(), rng.range(2.0, 10.0))
            })
            .collect();
        let on = bands(&o, &bodies, &cfg, 20.0, 120.0);
        separate::OFF.set(true);
        let off = bands(&o, &bodies, &cfg, 20.0, 120.0);
        separate::OFF.set(false);
        assert_eq!(on, off, "case {case}");
        blocked += usize::from(on.heading.iter().any(|b| !b.free));
        for b in &bodies {
            let seen = Seen::of(&o, b, &Volumes::spheres(&cfg));
            let a = -seen.u + Vector3::new(0.0, 0.0, v.z);
            let r = v.xy().norm();
            let f = separate::Frame::of(&Vector3::x(), &Vector3::y());
            let f = separate::Frame { radius: r, ..f };
            bodies_seen += 1;
            cleared += usize::from(seen.reach.is_some_and(|x| x.misses_circle(&a, &f)));
        }
    }
    assert!(
        cleared * 3 > bodies_seen && blocked > 200,
        "{cleared} of {bodies_seen} heading circles cleared, {blocked} cases blocked"
    );
}

/// `cases` random states against 1–20 moving bodies within
/// `max_distance` of the UAV (every other one a UAV judged by
/// `well_clear`, when set): every sampled verdict away from the band
/// edges is its band's; returns the samples checked and blocked.
fn check_against_sampling(
    seed: u64,
    cases: usize,
    horizon: f64,
    max_distance: f64,
    well_clear: Option<Cylinder>,
) -> (usize, usize) {
    let cfg = PlanConfig { horizon, ..CFG };
    let vol = Volumes {
        well_clear,
        ..Volumes::spheres(&cfg)
    };
    let mut rng = Rng(seed);
    let mut checked = 0usize;
    let mut blocked = 0usize;
    for case in 0..cases {
        let o = own(
            rng.range(20.0, 80.0),
            rng.range(-3.1, 3.1),
            rng.range(-0.5, 0.5),
        );
        let n = 1 + (rng.next() * 20.0) as usize;
        let bodies: Vec<PlainBody> = (0..n)
            .map(|i| {
                let d = rng.range(150.0, max_distance);
                let (az, el) = (rng.range(-PI, PI), rng.range(-0.6, 0.6));
                let p = [
                    d * el.cos() * az.cos(),
                    d * el.cos() * az.sin(),
                    d * el.sin(),
                ];
                let s = rng.range(0.0, 60.0);
                let (vaz, vel) = (rng.range(-PI, PI), rng.range(-0.4, 0.4));
                let v = [
                    s * vel.cos() * vaz.cos(),
                    s * vel.cos() * vaz.sin(),
                    s * vel.sin(),
                ];
                PlainBody {
                    is_uav: well_clear.is_some() && i % 2 == 0,
                    ..body(i as u64 + 1, p, v, rng.range(5.0, 120.0))
                }
            })
            .collect();
        let (smin, smax) = (10.0, 100.0);
        let all = Bands {
            heading: heading_bands_in(&o, &bodies, &vol),
            flight_path: flight_path_bands_in(&o, &bodies, &vol),
            speed: speed_bands_in(&o, &bodies, &vol, smin, smax),
        };
        if well_clear.is_none() {
            assert_eq!(all, bands(&o, &bodies, &cfg, smin, smax));
        }
        let conflict = |v: Vector3<f64>| {
            bodies.iter().any(|b| {
                if vol.cylinder_for(b).is_some() {
                    vol.conflict(&o, &v, b)
                } else {
                    conflict_time(&o, &v, b, cfg.inflate(), cfg.horizon).is_some()
                }
            })
        };
        let (s, psi, phi) = (o.state.speed, o.state.heading, o.state.flight_path);
        let step = 0.05f64.to_radians();
        let mut a = -std::f64::consts::PI;
        while a < std::f64::consts::PI {
            let v = crate::guidance::geometry::velocity_from_angles(s, a, phi);
            let c = conflict(v);
            if !near_edge(&all.heading, a, step) {
                assert_eq!(
                    free_at(&all.heading, a),
                    Some(!c),
                    "case {case}: heading {a}"
                );
                checked += 1;
                blocked += usize::from(c);
            }
            a += step;
        }
        let mut a = -std::f64::consts::FRAC_PI_2;
        while a <= std::f64::consts::FRAC_PI_2 {
            let v = crate::guidance::geometry::velocity_from_angles(s, psi, a);
            if !near_edge(&all.flight_path, a, step) {
                assert_eq!(
                    free_at(&all.flight_path, a),
                    Some(!conflict(v)),
                    "case {case}: φ {a}"
                );
                checked += 1;
            }
            a += step;
        }
        let d = o.state.velocity().normalize();
        let mut sp = smin;
        while sp <= smax {
            if !near_edge(&all.speed, sp, 0.01) {
                assert_eq!(
                    free_at(&all.speed, sp),
                    Some(!conflict(d * sp)),
                    "case {case}: speed {sp}"
                );
                checked += 1;
            }
            sp += 0.01;
        }
    }
    (checked, blocked)
}
