//! Reproduces the analysis of the paper's §3 (Table 1) with the guidance
//! core and prints every figure the README's "Reproducing the paper" section
//! quotes.
//!
//! Run: `cargo run --release --example reproduce_paper`

use nalgebra::Vector3;
use pn_avoid::guidance::{
    DEFAULT_CONVERGENCE_TOLERANCE, EncounterConfig, ManeuverConfig, ObstacleState, OverloadLimit,
    Side, UavState, avoidance_vector, collision_cone_check, completion_time_eq23,
    completion_time_exact, gain_bounds, max_gain_for_overload, min_gain_for_time_budget,
    plane_decomposition, simulate_encounter,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let deg = f64::to_degrees;
    let uav = UavState::new(
        Vector3::zeros(),
        244.0,
        137f64.to_radians(),
        35f64.to_radians(),
    );
    let obstacle = ObstacleState::still(Vector3::new(-10e3, 10e3, 10e3));
    let rp = 2000.0;
    let geom = plane_decomposition(&uav, &obstacle, rp)?;
    println!("## Geometry (R_p = {rp} m)");
    println!(
        "rho = {:.1} m, r = {:.1} m, sigma1 = {:.4} deg, sigma2 = {:.4} deg, eps1 = {:.4} deg, eps2 = {:.4} deg",
        geom.rho,
        geom.r,
        deg(geom.sigma1),
        deg(geom.sigma2),
        deg(geom.eps1.unwrap()),
        deg(geom.eps2)
    );
    let check = collision_cone_check(&geom, f64::INFINITY)?;
    println!(
        "eq (1): {}, eq (2): {}, exact 3-D: {} (angle {:.4} deg < eps2), t_ca = {:.2} s, miss = {:.1} m",
        check.horizontal_in_cone,
        check.vertical_in_cone,
        check.in_cone_3d,
        deg(check.los_angle),
        check.time_to_closest_approach.unwrap(),
        check.miss_distance
    );
    for o in check.options.iter().flatten() {
        println!(
            "  option {:>5}: theta = {:8.4} deg, change = {:+.4} deg",
            o.side.name(),
            deg(o.target),
            deg(o.change)
        );
    }
    let choice = check.smallest_change().unwrap();
    let av = avoidance_vector(&geom, choice.side)?;
    println!(
        "chosen: {} {}, theta0 = {:.4} deg, eta0 = {:.4} deg, tangent length = {:.3} m, v_xy = {:.3} m/s, theta_dot0 = {:.6e} rad/s",
        choice.side.plane().name(),
        choice.side.name(),
        deg(av.theta),
        deg(av.eta),
        av.tangent_length,
        av.rel_speed,
        av.theta_dot
    );

    println!("\n## Gains");
    let limit = OverloadLimit::new(5.0);
    let eps = DEFAULT_CONVERGENCE_TOLERANCE.sin();
    let b = gain_bounds(&uav, &geom, &av, &limit, eps)?;
    println!(
        "t_max = R0/v = {:.3} s; N_min (eps = sin 0.1 deg = {eps:.3e}): eq (23) alone gives {:.4}, law bound gives N > {}; N_max (n = 5, g = 9.80665) = {:.3}",
        b.t_max,
        b.n_min.from_time,
        b.n_min.n_min,
        b.n_max.unwrap()
    );
    for g in [9.80665, 9.81, 9.8] {
        let n = max_gain_for_overload(&uav, &geom, &av, &limit.with_gravity(g))?.unwrap();
        println!("  N_max with g = {g}: {n:.3}");
    }
    let paper_v = 200.0; // the paper's rounded horizontal speed
    let paper_thetadot = paper_v * (6.13f64.to_radians()).sin() / 14_000.0;
    println!(
        "  N_max from the paper's rounded inputs (v = 200, eta0 = 6.13 deg, R0 = 14000, g = 9.8): {:.3}",
        5.0 * 9.8 / (paper_v * paper_thetadot)
    );
    println!("  eq (23) completion time and the N_min it gives for t_max, by eps:");
    for eps_deg in [1.0, 0.1, 0.01, 0.001, 1e-4] {
        let e = f64::sin(f64::to_radians(eps_deg));
        let t26 = completion_time_eq23(2.6, b.eta0, b.tangent_length, b.rel_speed, e)?;
        let tx = completion_time_exact(2.6, b.eta0, b.tangent_length, b.rel_speed, rp, e)?;
        let m = min_gain_for_time_budget(b.t_max, b.eta0, b.tangent_length, b.rel_speed, e)?;
        println!(
            "    eps = sin({eps_deg} deg): t_f(N=2.6) eq23 = {t26:.3} s, exact = {:.3} s; N from t_f = t_max: {:.4}",
            tx.time, m.from_time
        );
    }
    // which eps would make eq (23) give exactly N = 2.6 at t_max?
    let (mut lo, mut hi) = (1e-12f64.ln(), (b.eta0.sin() * 0.999).ln());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let t = completion_time_eq23(2.6, b.eta0, b.tangent_length, b.rel_speed, mid.exp())?;
        // t_f grows as eps shrinks: too slow means eps must grow
        if t > b.t_max {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let e = (0.5 * (lo + hi)).exp();
    println!(
        "  eq (23) gives N_min = 2.6 at t_max only for eps = {e:.3e} (eta_f = {:.2e} deg)",
        deg(e.asin())
    );

    println!("\n## Integration (psi driven by the law; speed and phi held by the geometry)");
    for n in [2.6, 165.0, b.n_max.unwrap()] {
        for dt in [0.01, 0.001] {
            let cfg = EncounterConfig {
                maneuver: ManeuverConfig {
                    gain: n,
                    limit,
                    convergence_tolerance: DEFAULT_CONVERGENCE_TOLERANCE,
                },
                dt,
                duration: 100.0,
                horizon: f64::INFINITY,
            };
            let run = simulate_encounter(uav, obstacle, rp, &cfg)?;
            let s = run.summary;
            let m = s.maneuver.unwrap();
            assert_eq!(m.side, Side::Left);
            println!(
                "N = {n:7.3}, dt = {dt}: converged (|psi - theta| < 0.1 deg) at {:.3} s, peak overload {:.4} g at {:.3} s, saturated: {}, min horizontal distance R_p {:+.3e} m at {:.2} s, min 3-D distance {:.3} m at {:.2} s, pass ended {:.2} s, final heading {:.4} deg",
                m.converged.unwrap_or(f64::NAN),
                s.peak_overload.0,
                s.peak_overload.1,
                s.ever_saturated,
                s.min_horizontal_distance.0 - rp,
                s.min_horizontal_distance.1,
                s.min_distance.0,
                s.min_distance.1,
                m.end.unwrap_or(f64::NAN),
                deg(s.final_uav.heading)
            );
        }
    }
    Ok(())
}
