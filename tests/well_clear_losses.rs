//! Losses of separation against a well-clear volume: two straight-flying
//! intruders passing head-on give one loss, entered and left exactly when
//! the horizontal distance crosses the threshold, and none when their
//! vertical offset is above the vertical threshold; the volume changes no
//! encounter; bad thresholds are refused naming the field.

use pn_avoid::run::{Summary, run};

mod common;

/// Two UAVs that do not avoid, head-on along x at 100 m/s each, `dz` m
/// apart vertically, with the volume `well_clear` (RON) if any.
fn pass(dz: f64, well_clear: &str) -> Summary {
    let text = common::head_on_pass(
        3_000.0,
        dz,
        60.0,
        &format!("verify: (radius_m: 500.0{well_clear}),"),
    );
    let scene = pn_avoid::scene::parse("pass.ron", &text).unwrap_or_else(|e| panic!("{e}"));
    run(&scene, |_, _| {})
}

const DAA: &str = ", well_clear: (horizontal_m: 1219.2, vertical_m: 137.16)";

#[test]
fn a_head_on_pass_loses_separation_exactly_while_inside_the_volume() {
    let s = pass(100.0, DAA);
    assert_eq!(s.key.losses_of_separation, Some(1));
    let [l] = s.loss_of_separation.as_slice() else {
        panic!("{:?}", s.loss_of_separation)
    };
    // closing at 200 m/s from 6 000 m: inside while |Δx| < 1 219.2 m
    let (t_in, t_out) = ((6000.0 - 1219.2) / 200.0, (6000.0 + 1219.2) / 200.0);
    assert!((l.start_s - t_in).abs() < 1e-6, "start {}", l.start_s);
    assert!((l.end_s - t_out).abs() < 1e-6, "end {}", l.end_s);
    assert!(l.min_horizontal_m.abs() < 1e-6, "{}", l.min_horizontal_m);
    assert!((l.min_vertical_m - 100.0).abs() < 1e-9);
    let names = [l.uav.as_str(), l.other.as_str()];
    assert!(names.contains(&"west") && names.contains(&"east"));
    // and 100 m apart vertically, 20 m of radii: no collision
    assert_eq!(s.collisions, 0);
    let w = s.verifier.well_clear.unwrap();
    assert_eq!((w.horizontal_m, w.vertical_m), (1219.2, 137.16));
}

#[test]
fn above_the_vertical_threshold_separation_is_kept() {
    let s = pass(150.0, DAA);
    assert_eq!(s.key.losses_of_separation, Some(0));
    assert!(s.loss_of_separation.is_empty());
    // a taller volume sees it, a narrower one sees it for less time
    let tall = pass(
        150.0,
        ", well_clear: (horizontal_m: 1219.2, vertical_m: 200)",
    );
    let narrow = pass(150.0, ", well_clear: (horizontal_m: 600, vertical_m: 200)");
    let (t, n) = (&tall.loss_of_separation[0], &narrow.loss_of_separation[0]);
    assert!(n.start_s > t.start_s && n.end_s < t.end_s);
    assert!((n.start_s - (6000.0 - 600.0) / 200.0).abs() < 1e-6);
}

#[test]
fn the_volume_changes_no_encounter() {
    let (with, without) = (pass(100.0, DAA), pass(100.0, ""));
    assert_eq!(without.key.losses_of_separation, None);
    assert!(without.verifier.well_clear.is_none());
    assert_eq!(with.encounters, without.encounters);
    assert_eq!(with.uavs, without.uavs);
}

#[test]
fn bad_thresholds_are_refused_naming_the_field() {
    for (bad, field) in [
        (
            "(horizontal_m: -1, vertical_m: 100)",
            "well_clear.horizontal_m",
        ),
        (
            "(horizontal_m: 1000, vertical_m: 0)",
            "well_clear.vertical_m",
        ),
        (
            "(horizontal_m: 1000, vertical_m: 1e9)",
            "well_clear.vertical_m",
        ),
        (
            "(horizontal_m: NaN, vertical_m: 100)",
            "well_clear.horizontal_m",
        ),
    ] {
        let text = format!(
            r#"(name: "x", dt_s: 0.1, duration_s: 1.0, verify: (well_clear: {bad}),
                uavs: [(name: "a", position_m: (0, 0, 0), speed_mps: 50, heading_deg: 0,
                        flight_path_deg: 0, radius_m: 1)])"#
        );
        let e = pn_avoid::scene::parse("x.ron", &text)
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{bad}: {e}");
    }
    let text = r#"(name: "x", dt_s: 0.1, duration_s: 1.0, verify: (well_clear: (horizontal_m: 1)),
        uavs: [])"#;
    let e = pn_avoid::scene::parse("x.ron", text)
        .unwrap_err()
        .to_string();
    assert!(e.contains("vertical_m"), "{e}");
}
