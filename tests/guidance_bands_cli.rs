//! `pn-avoid bands`: the guidance bands of a UAV at a time of its scene's
//! run. On Table 1's encounter the UAV starts on a collision course (its
//! heading, flight-path angle and speed each inside a conflict band) and
//! after the manoeuvre flies clear (inside free bands); the bands tile
//! each range in order; bad input gets exit 2 and a message naming it.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_pn-avoid");

fn bands(at: &str) -> serde_json::Value {
    let out = Command::new(BIN)
        .args([
            "bands",
            "scenes/paper_n165.ron",
            "--uav",
            "uav",
            "--at",
            at,
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn verdict_at(bands: &serde_json::Value, x: f64) -> bool {
    let v = bands.as_array().unwrap();
    // contiguous, in order
    for w in v.windows(2) {
        assert_eq!(w[0]["hi"], w[1]["lo"], "{bands}");
    }
    v.iter()
        // (an unbounded speed range ends in null: JSON has no infinity)
        .find(|b| b["lo"].as_f64().unwrap() <= x && x <= b["hi"].as_f64().unwrap_or(f64::INFINITY))
        .map(|b| b["free"].as_bool().unwrap())
        .expect("the value lies in a band")
}

#[test]
fn on_course_at_the_start_and_clear_after_the_manoeuvre() {
    let start = bands("0");
    assert_eq!(start["bodies_sensed"], 1);
    let h = &start["heading_deg_bands"];
    assert_eq!(h[0]["lo"].as_f64(), Some(-180.0));
    assert_eq!(
        h.as_array().unwrap().last().unwrap()["hi"].as_f64(),
        Some(180.0)
    );
    assert!(
        !verdict_at(h, 137.0),
        "heading 137° heads into the obstacle: {h}"
    );
    assert!(!verdict_at(&start["flight_path_deg_bands"], 35.0));
    assert!(!verdict_at(&start["speed_mps_bands"], 244.0));
    // Table 1's horizontal manoeuvre turns to 143.13°: at the start's
    // flight-path angle that heading is free (the cone's edge lies just
    // inside it), as is turning far away
    assert!(verdict_at(h, 150.0) && verdict_at(h, 0.0), "{h}");
    let later = bands("90");
    let psi = later["heading_deg"].as_f64().unwrap();
    assert!(verdict_at(&later["heading_deg_bands"], psi), "{later}");
    assert!(verdict_at(
        &later["speed_mps_bands"],
        later["speed_mps"].as_f64().unwrap()
    ));
}

#[test]
fn bad_requests_exit_2_naming_what_is_wrong() {
    for (args, says) in [
        (vec!["--uav", "nobody", "--at", "0"], "nobody"),
        (vec!["--uav", "uav", "--at", "1e9"], "--at"),
        (vec!["--uav", "uav", "--at", "nan"], "--at"),
    ] {
        let out = Command::new(BIN)
            .args(["bands", "scenes/paper_n165.ron"])
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
