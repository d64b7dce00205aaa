//! The paper's §3 (Table 1) analysis and simulation, reproduced with the
//! guidance core. Tolerances are stated beside each assertion with their
//! reason; the paper's own figures are compared where the README discusses
//! them ("Reproducing the paper").

use nalgebra::Vector3;
use pn_avoid::guidance::{
    DEFAULT_CONVERGENCE_TOLERANCE, EncounterConfig, EncounterRun, ManeuverConfig, ManeuverStatus,
    ObstacleState, OverloadLimit, Plane, STANDARD_GRAVITY, Side, UavState, avoidance_vector,
    collision_cone_check, completion_time_eq23, completion_time_exact, gain_bounds,
    plane_decomposition, simulate_encounter,
};

const RP: f64 = 2000.0;

fn uav() -> UavState {
    UavState::new(
        Vector3::zeros(),
        244.0,
        137f64.to_radians(),
        35f64.to_radians(),
    )
}

fn obstacle() -> ObstacleState {
    ObstacleState::still(Vector3::new(-10e3, 10e3, 10e3))
}

/// The paper prints angles to two decimals: a correct value is within half a
/// unit of the last digit.
fn assert_printed_deg(value_rad: f64, printed_deg: f64) {
    let d = value_rad.to_degrees();
    assert!(
        (d - printed_deg).abs() <= 0.005,
        "{d:.5} deg does not round to the paper's {printed_deg}"
    );
}

#[test]
fn geometry_check_and_choice_match_table1_analysis() {
    let g = plane_decomposition(&uav(), &obstacle(), RP).unwrap();
    assert_printed_deg(g.sigma1, 135.0);
    assert_printed_deg(g.sigma2, 35.26);
    assert_printed_deg(g.eps1.unwrap(), 8.13);
    assert_printed_deg(g.eps2, 6.63);
    // ρ = 10√3 km, r = 10√2 km (exact up to rounding)
    assert!((g.rho - 1e4 * 3f64.sqrt()).abs() < 1e-9);
    assert!((g.r - 1e4 * 2f64.sqrt()).abs() < 1e-9);

    let c = collision_cone_check(&g, f64::INFINITY).unwrap();
    assert!(c.horizontal_in_cone && c.vertical_in_cone, "eqs (1)-(2)");
    assert!(c.planar_predicts_collision && c.in_cone_3d && c.collision_predicted);

    // the four options (README's "choice" row). The UAV is far outside the
    // footprint (r > R_p), so the vertical ones are the paper's σ2 ± ε2 in
    // rOZ; ψ = 137° is 2° off σ1 = 135°, and there the paper's tangent passes
    // farther out than the exact tangent in the plane of the relative motion
    for (side, change_deg, exact_deg) in [
        (Side::Left, 6.1301, 6.1301),
        (Side::Right, 10.1301, 10.1301),
        (Side::Up, 6.8951, 6.7083),
        (Side::Down, 6.3663, 6.1466),
    ] {
        let o = c.option(side).unwrap();
        assert!(
            (o.change.abs().to_degrees() - change_deg).abs() < 5e-5,
            "{side:?} needs {}°",
            o.change.to_degrees()
        );
        if side.plane() == Plane::Vertical {
            let paper = g.sigma2 + side.sign() * g.eps2;
            assert!((o.target - paper).abs() < 1e-12, "{side:?} is not σ2 ± ε2");
            let exact = pn_avoid::guidance::cone::vertical_tangent_in(&g, g.rel_heading, side)
                .unwrap()
                - g.rel_flight_path;
            assert!((exact.abs().to_degrees() - exact_deg).abs() < 5e-5);
            let miss = |theta: f64| {
                let v =
                    pn_avoid::guidance::geometry::velocity_from_angles(244.0, g.rel_heading, theta);
                g.los.cross(&v).norm() / v.norm()
            };
            assert!((miss(exact + g.rel_flight_path) - RP).abs() < 1e-6);
            assert!(miss(o.target) > RP + 1.0, "{side:?}: {} m", miss(o.target));
        }
    }
    let choice = c.smallest_change().unwrap();
    assert_eq!(choice.side, Side::Left);
    assert_eq!(choice.side.plane(), Plane::Horizontal);
    assert_printed_deg(choice.target, 143.13);
    assert_printed_deg(choice.change, 6.13);

    let av = avoidance_vector(&g, choice.side).unwrap();
    // tangent length √(r² − R_p²) = √(2e8 − 4e6) = 14 000 m exactly
    assert!((av.tangent_length - 14_000.0).abs() < 1e-9);
    // horizontal speed 244 cos 35° (the paper's "200 m/s")
    assert!((av.rel_speed - 244.0 * 35f64.to_radians().cos()).abs() < 1e-12);

    let b = gain_bounds(
        &uav(),
        &g,
        &av,
        &OverloadLimit::new(5.0),
        DEFAULT_CONVERGENCE_TOLERANCE.sin(),
    )
    .unwrap();
    // t_max = 14 000 / 199.87 = 70.04 s: the paper's "≈ 70 s"
    assert!((b.t_max - 70.0).abs() < 0.05, "t_max = {}", b.t_max);
}

#[test]
fn gain_bounds_follow_from_the_formulas() {
    let u = uav();
    let g = plane_decomposition(&u, &obstacle(), RP).unwrap();
    let av = avoidance_vector(&g, Side::Left).unwrap();
    let eps = DEFAULT_CONVERGENCE_TOLERANCE.sin();
    let b = gain_bounds(&u, &g, &av, &OverloadLimit::new(5.0), eps).unwrap();

    // N_max, independently: eq (10) at t = 0 is θ̇0 = v sin η0 / L0 (still
    // obstacle), eq (5) a = N v θ̇0, eq (26) with ψ_rel = ψ_uav: a_uav = a.
    let v = 244.0 * 35f64.to_radians().cos();
    let eta0 = av.eta;
    let n_max = 5.0 * STANDARD_GRAVITY * 14_000.0 / (v * v * eta0.sin());
    let got = b.n_max.unwrap();
    assert!((got - n_max).abs() <= 1e-9 * n_max, "{got} vs {n_max}");
    // The paper's 165 is not reproduced by its stated inputs (README): we
    // get 160.9, 2.5 % lower. Guard the documented figure.
    assert!((got - 160.91).abs() < 0.01, "N_max = {got}");

    // N_min for t_max with ε = sin 0.1°: eq (23) is met by any N above the
    // root, which lies below the law's bound N > 2, so N_min = 2.
    let root = b.n_min.from_time;
    let t = completion_time_eq23(root, eta0, 14_000.0, v, eps).unwrap();
    assert!((t - b.t_max).abs() < 1e-9 * b.t_max);
    assert!((root - 1.6825).abs() < 1e-3, "root {root}");
    assert_eq!(b.n_min.n_min, 2.0);
    assert!(!b.n_min.time_binding);
    assert!(b.feasible());
}

fn run(gain: f64, dt: f64) -> EncounterRun {
    let cfg = EncounterConfig {
        maneuver: ManeuverConfig {
            gain,
            limit: OverloadLimit::new(5.0),
            convergence_tolerance: DEFAULT_CONVERGENCE_TOLERANCE,
        },
        dt,
        duration: 100.0,
        horizon: f64::INFINITY,
    };
    simulate_encounter(uav(), obstacle(), RP, &cfg).unwrap()
}

/// Properties both gains share.
fn common_checks(r: &EncounterRun, dt: f64) {
    let s = &r.summary;
    let m = s.maneuver.expect("a manoeuvre starts at t = 0");
    assert_eq!((m.side, m.start, s.maneuvers), (Side::Left, 0.0, 1));
    let converged = m.converged.expect("converges");
    let end = m.end.expect("passes");
    // heading converges onto the avoidance vector and stays on it until the
    // pass (|ψ − θ| <= 0.1°)
    for smp in r.samples.iter().filter(|x| x.t >= converged && x.t < end) {
        assert_eq!(smp.status, Some(ManeuverStatus::Tracking), "t = {}", smp.t);
        assert!(smp.eta.unwrap().abs() <= DEFAULT_CONVERGENCE_TOLERANCE);
    }
    // speed and flight-path angle are held (still obstacle: a pure turn)
    assert!((s.final_uav.speed - 244.0).abs() < 1e-9);
    assert!((s.final_uav.flight_path - 35f64.to_radians()).abs() < 1e-12);
    // Tangent pass in the horizontal plane: the heading converges onto the
    // tangent from inside, with sin η ∝ L^(N−1), so the track touches the
    // circle r = R_p from outside. The minimum is sampled every v dt (2 m at
    // dt = 0.01 s); the sagitta of a 2 m chord of the 2 km circle is 0.25 mm.
    // PN converges from inside the cone with sin η ∝ L^(N−1), so the
    // continuous pass touches r = R_p exactly; what is left is the
    // integration error, O(dt²) per step, far below a millimetre over 14 km
    // (measured: a few µm). We allow 1 mm either side.
    let (h, _) = s.min_horizontal_distance;
    assert!(h >= RP - 1e-3, "penetrates the horizontal circle: {h}");
    assert!(h <= RP + 1e-3, "not tangent: {h}");
    // 3-D: the UAV passes about 200 m below the centre's altitude, so the
    // 3-D distance is larger than R_p (NOTES.md)
    assert!(s.min_distance.0 > RP + 1.0);
    // end of the manoeuvre at the tangent point: t_max = 70.04 s at most
    assert!(end <= 70.05 + dt, "ended at {end}");
}

#[test]
fn n_2_6_converges_in_the_time_the_completion_formulas_give() {
    for dt in [0.01, 0.001] {
        let r = run(2.6, dt);
        common_checks(&r, dt);
        let s = &r.summary;
        let m = s.maneuver.unwrap();
        let eta0 = m.eta0;
        let v = 244.0 * 35f64.to_radians().cos();
        let eps = DEFAULT_CONVERGENCE_TOLERANCE.sin();
        let exact = completion_time_exact(2.6, eta0, 14_000.0, v, RP, eps).unwrap();
        let eq23 = completion_time_eq23(2.6, eta0, 14_000.0, v, eps).unwrap();
        let t = m.converged.unwrap();
        // The planar exact-geometry ODE is the horizontal projection of this
        // run; they differ by the zero-order hold, O(dt) in time, a few dt.
        assert!(
            (t - exact.time).abs() <= 5.0 * dt + 1e-3,
            "{t} vs exact {}",
            exact.time
        );
        // eq (23)'s fixed-aim model ignores the tangent point's motion
        // (L̇ = −v(cos η + sin η tan γ) vs −v cos η), which shortens the
        // real manoeuvre; here by 0.9 %. Allow 2 %.
        assert!((t - eq23).abs() <= 0.02 * eq23, "{t} vs eq23 {eq23}");
        // overload well inside the limit, largest at t = 0, never increasing
        assert_eq!(s.peak_overload.1, 0.0);
        assert!(s.peak_overload.0 < 5.0 && !s.ever_saturated);
        assert_overload_non_increasing(&r);
        // the avoidance vector rotates during the turn: the final heading is
        // not σ1 + ε1 (NOTES.md) but the tangent of the R_p circle where the
        // pass is closest (the heading held after the pass)
        let fh = s.final_uav.heading.to_degrees();
        assert!(fh > 143.13 + 1.0, "final heading {fh}");
        assert_final_heading_is_the_tangent_at_the_pass(&r);
    }
}

/// The heading held after the pass is the tangent of the horizontal R_p
/// circle at the closest horizontal point (perpendicular to the radius
/// there), to the convergence tolerance plus one step's turn: derived from
/// the trajectory alone, independently of the law's own angles.
fn assert_final_heading_is_the_tangent_at_the_pass(r: &EncounterRun) {
    let c = obstacle().position;
    let closest = r
        .samples
        .iter()
        .min_by(|a, b| {
            let h =
                |s: &pn_avoid::guidance::integrate::Sample| (s.uav.position.xy() - c.xy()).norm();
            h(a).total_cmp(&h(b))
        })
        .unwrap();
    let radial = closest.uav.position.xy() - c.xy();
    let alpha = radial.y.atan2(radial.x);
    let fh = r.summary.final_uav.heading;
    let wrap = |a: f64| {
        (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    let off = [
        alpha + std::f64::consts::FRAC_PI_2,
        alpha - std::f64::consts::FRAC_PI_2,
    ]
    .iter()
    .map(|t| wrap(fh - t).abs())
    .fold(f64::INFINITY, f64::min);
    assert!(
        off.to_degrees() <= 0.2,
        "final heading {:.3}° is {:.3}° off the tangent at the pass",
        fh.to_degrees(),
        off.to_degrees()
    );
}

fn assert_overload_non_increasing(r: &EncounterRun) {
    let end = r.summary.maneuver.unwrap().end.unwrap();
    // Once converged, η is rounding noise: 1e-15 rad far from the obstacle,
    // growing to ~1e-12 rad in the last metres before the tangent point
    // (θ̇ ∝ 1/L there). The command it produces, N v² η / (L g), stays below
    // 1e-6 g (1e-5 m/s²), which is what we allow a step to rise by: far
    // below any physical overload, far above that noise.
    const NOISE_G: f64 = 1e-6;
    let during: Vec<f64> = r
        .samples
        .iter()
        .filter(|s| s.t < end)
        .map(|s| s.overload)
        .collect();
    for w in during.windows(2) {
        assert!(
            w[1] <= w[0] + NOISE_G,
            "overload rises: {} -> {}",
            w[0],
            w[1]
        );
    }
}

#[test]
fn n_165_starts_at_the_overload_limit_and_converges_in_seconds() {
    for dt in [0.01, 0.001] {
        let r = run(165.0, dt);
        common_checks(&r, dt);
        let s = &r.summary;
        // 165 is above our N_max = 160.9, so the first command is saturated
        // at exactly the limit, then decays monotonically
        assert!((s.peak_overload.0 - 5.0).abs() < 1e-12);
        assert_eq!(s.peak_overload.1, 0.0);
        assert!(r.samples[0].saturated);
        assert_overload_non_increasing(&r);
        let t = s.maneuver.unwrap().converged.unwrap();
        // paper: "converges when t = 2.3 s"; we find 1.7 s (README). The
        // exact-geometry completion time of the unsaturated law is a lower
        // bound (saturation only slows the turn), and the saturated phase
        // is short: within 10 % of it, and the two step sizes agree to a
        // few steps (zero-order hold, O(dt)).
        let m = s.maneuver.unwrap();
        let v = 244.0 * 35f64.to_radians().cos();
        let eps = DEFAULT_CONVERGENCE_TOLERANCE.sin();
        let exact = completion_time_exact(165.0, m.eta0, 14_000.0, v, RP, eps).unwrap();
        assert!(
            t >= exact.time - 5.0 * dt && t <= 1.1 * exact.time + 5.0 * dt,
            "converged at {t}, unsaturated exact {}",
            exact.time
        );
        assert!((t - 1.72).abs() <= 0.02, "the README's 1.72 s: {t}");
        assert_final_heading_is_the_tangent_at_the_pass(&r);
    }
}
