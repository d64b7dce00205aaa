//! `maneuvers[].converged_s` is the first time |η| reached the tolerance,
//! and nothing else: the law's stop on a straight relative line already
//! clear of R_p (|η| still above the tolerance there) is `cleared_s`, and
//! each manoeuvre's end carries its reason. Checked against the
//! trajectories (η at each step) of random single encounters.

use pn_avoid::scene;

#[test]
fn converged_means_eta_within_the_tolerance_and_cleared_is_apart() {
    let sc = scene::load(std::path::Path::new("scenes/sweep_single.ron")).unwrap();
    let sweep = sc.sweep.clone().unwrap();
    let tol_deg = sc.config.convergence_tolerance.to_degrees();
    let (mut converged, mut cleared_first, mut ended) = (0, 0, 0);
    for i in 0..60 {
        let s = pn_avoid::sweep::encounter_scene(&sc, &sweep, 3, i);
        let mut csv = Vec::new();
        let summary = pn_avoid::run::run_with(&s, Some(&mut csv), 1, None, |_, _| {}).unwrap();
        // |η| of every trajectory row, by time
        let mut rdr = csv::Reader::from_reader(&csv[..]);
        let eta: Vec<(f64, Option<f64>)> = rdr
            .records()
            .map(|r| {
                let r = r.unwrap();
                (r[0].parse().unwrap(), r[9].parse::<f64>().ok())
            })
            .collect();
        let eta_at = |t: f64| {
            eta.iter()
                .find(|(tr, _)| (tr - t).abs() < 1e-9)
                .unwrap_or_else(|| panic!("run {i}: no row at {t}"))
                .1
        };
        for m in &summary.uavs[0].maneuvers {
            if let Some(t) = m.converged_s {
                converged += 1;
                let e = eta_at(t).expect("η while converging");
                assert!(
                    e.abs() <= tol_deg * (1.0 + 1e-9),
                    "run {i}: |η| {e}° at converged_s"
                );
            }
            if let Some(c) = m.cleared_s
                && m.converged_s.is_none_or(|t| c < t)
                && eta_at(c).is_some_and(|e| e.abs() > tol_deg)
            {
                cleared_first += 1;
            }
            if let Some(end) = m.end_s {
                ended += 1;
                assert!(end >= m.start_s);
                assert!(
                    ["passed", "lost", "replaced", "goal_reached"]
                        .contains(&m.end_reason.expect("an end has a reason")),
                    "{:?}",
                    m.end_reason
                );
            } else {
                assert!(m.end_reason.is_none());
            }
        }
    }
    // not vacuous: both kinds occur among these draws
    assert!(converged >= 30, "{converged}");
    assert!(cleared_first >= 1, "no manoeuvre cleared before converging");
    assert!(ended >= 30, "{ended}");
}

/// An obstacle on a collision course turns away one second into the
/// manoeuvre (a slow one: N = 2.2): the straight relative line then misses
/// R_p on the other side of the cone while |η| is still large, so the
/// manoeuvre clears without converging, holds course until the pass and
/// says so (`cleared_s` set, `converged_s` null, ended `passed`). Before the
/// horizontal hold applied on either side against obstacles, the UAV went on
/// turning after the obstacle for the whole 30 s (final heading −61°).
#[test]
fn an_obstacle_turning_away_clears_the_manoeuvre_before_it_converges() {
    let text = r#"(
        name: "turns_away",
        dt_s: 0.01,
        duration_s: 30.0,
        guidance: (max_overload_g: 5.0, sensing_range_m: 10000.0, gain: Fixed(2.2)),
        uavs: [(name: "uav", position_m: (0.0, 0.0, 0.0), speed_mps: 100.0,
                heading_deg: 0.0, flight_path_deg: 0.0, radius_m: 0.0)],
        obstacles: [(name: "turner", position_m: (4000.0, -2000.0, 0.0),
                     radius_m: 300.0,
                     waypoints_m: [(4000.0, -1950.0, 0.0), (4000.0, -9000.0, 0.0)],
                     waypoint_speed_mps: 50.0)],
    )"#;
    let sc = scene::parse("turns_away.ron", text).unwrap();
    let mut csv = Vec::new();
    let summary = pn_avoid::run::run_with(&sc, Some(&mut csv), 1, None, |_, _| {}).unwrap();
    let u = &summary.uavs[0];
    let m = &u.maneuvers;
    assert_eq!(m.len(), 1, "{m:?}");
    let cleared = m[0].cleared_s.expect("the manoeuvre cleared");
    assert!(m[0].converged_s.is_none(), "{:?}", m[0]);
    assert!((1.0..1.5).contains(&cleared), "cleared at {cleared} s");
    assert_eq!(m[0].end_reason, Some("passed"), "{:?}", m[0]);
    // it held course from there: the heading stayed within a degree of the
    // initial one
    assert!(
        u.final_heading_deg.abs() < 1.0,
        "final heading {}°",
        u.final_heading_deg
    );
    // |η| at that time is far above the tolerance
    let mut rdr = csv::Reader::from_reader(&csv[..]);
    let eta = rdr
        .records()
        .map(|r| r.unwrap())
        .find(|r| (r[0].parse::<f64>().unwrap() - cleared).abs() < 1e-9)
        .and_then(|r| r[9].parse::<f64>().ok())
        .expect("η at cleared_s");
    let tol_deg = sc.config.convergence_tolerance.to_degrees();
    assert!(eta.abs() > 10.0 * tol_deg, "|η| {eta}° at cleared_s");
}
