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
        let summary = pn_avoid::report::run_with(&s, Some(&mut csv), 1, None, |_, _| {}).unwrap();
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
