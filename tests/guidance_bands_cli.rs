//! `pn-avoid bands`: the guidance bands of a UAV at a time of its scene's
//! run. On Table 1's encounter the UAV starts on a collision course (its
//! heading, flight-path angle and speed each inside a conflict band) and
//! after the manoeuvre flies clear (inside free bands); the bands tile
//! each range in order; bad input gets exit 2 and a message naming it.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_pn-avoid");

fn bands(at: &str) -> serde_json::Value {
    bands_with(at, &[])
}

fn bands_with(at: &str, extra: &[&str]) -> serde_json::Value {
    bands_of("scenes/paper_n165.ron", "uav", at, extra)
}

/// `pn-avoid bands SCENE --uav UAV --at AT --json EXTRA…`, which must
/// succeed; its JSON.
fn bands_of(scene: &str, uav: &str, at: &str, extra: &[&str]) -> serde_json::Value {
    let out = Command::new(BIN)
        .args(["bands", scene, "--uav", uav, "--at", at, "--json"])
        .args(extra)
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

/// The level of the labelled interval holding `x`.
fn level_at(kind: &serde_json::Value, x: f64) -> String {
    let v = kind["bands"].as_array().unwrap();
    for w in v.windows(2) {
        assert_eq!(w[0]["hi"], w[1]["lo"], "{kind}");
        assert_ne!(
            w[0]["level"], w[1]["level"],
            "adjacent equal labels merge: {kind}"
        );
    }
    v.iter()
        .find(|b| b["lo"].as_f64().unwrap() <= x && x <= b["hi"].as_f64().unwrap_or(f64::INFINITY))
        .map(|b| b["level"].as_str().unwrap().to_string())
        .expect("the value lies in a labelled interval")
}

#[test]
fn labels_agree_with_the_run_s_alert_at_the_start() {
    // the default alerter: no alert at the start (tests/alerting.rs), so
    // the current heading, flight-path angle and speed are unlabelled;
    // a faster speed on the same line reaches the corrective level
    // (contact with R_p within 55 s: 17 320 m less the chord, at ≥ 290 m/s)
    let d = bands("0");
    let l = &d["alert_levels"];
    assert_eq!(level_at(&l["heading_deg"], 137.0), "none");
    assert_eq!(level_at(&l["flight_path_deg"], 35.0), "none");
    assert_eq!(level_at(&l["speed_mps"], 244.0), "none");
    assert_eq!(level_at(&l["speed_mps"], 300.0), "corrective");
    assert!(l["heading_deg"]["recovery"].is_null());
    // with the run's longer alerting times the start is corrective
    // (summary first_s.corrective = 0 in tests/alerting.rs), and a
    // heading far from the obstacle is not alerted
    let set = "alerting=(preventive: (alerting_time_s: 70), corrective: (alerting_time_s: 70), warning: (alerting_time_s: 62))";
    let d = bands_with("0", &["--set", set]);
    let l = &d["alert_levels"];
    assert_eq!(d["alerting"]["alerting_time_s"]["warning"], 62.0);
    assert_eq!(level_at(&l["heading_deg"], 137.0), "corrective");
    assert_eq!(level_at(&l["flight_path_deg"], 35.0), "corrective");
    assert_eq!(level_at(&l["heading_deg"], -43.0), "none");
    // the figure
    let png = std::env::temp_dir().join(format!("pn_avoid_bands_{}.png", std::process::id()));
    let out = Command::new(BIN)
        .args([
            "bands",
            "scenes/paper_n165.ron",
            "--uav",
            "uav",
            "--at",
            "0",
            "--set",
            set,
            "--plot",
        ])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let px = &buf[..info.buffer_size()];
    // the corrective colour (240, 120, 0) is drawn
    assert!(
        px.chunks(3).any(|c| c == [240, 120, 0]),
        "no corrective band in the figure"
    );
    let _ = std::fs::remove_file(&png);
}

#[test]
fn bad_requests_exit_2_naming_what_is_wrong() {
    for (args, says) in [
        (vec!["--uav", "nobody", "--at", "0"], "nobody"),
        (vec!["--uav", "uav", "--at", "1e9"], "--at"),
        (vec!["--uav", "uav", "--at", "nan"], "--at"),
        (
            vec![
                "--uav",
                "uav",
                "--at",
                "0",
                "--plot",
                "/nonexistent/dir/b.png",
            ],
            "--plot",
        ),
        (
            vec![
                "--uav",
                "uav",
                "--at",
                "0",
                "--set",
                "alerting=(warning: (volume_scale: 2))",
            ],
            "warning.volume_scale",
        ),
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

#[test]
fn uav_labels_use_the_scene_s_well_clear_volume() {
    // head_on.ron at 0 s: east 6 km ahead, closing at 200 m/s. Under
    // DO-365's well-clear (1 219.2 m wide) the straight-ahead heading
    // enters the cylinder at (6 000 − 1 219.2)/200 = 23.9 s, within the
    // warning's 25 s; the spheres (R_p = 20 m) only at 29.9 s: corrective
    let labels = |extra: &[&str]| bands_of("scenes/head_on.ron", "west", "0", extra);
    let spheres = labels(&[]);
    assert_eq!(
        level_at(&spheres["alert_levels"]["heading_deg"], 0.0),
        "corrective"
    );
    assert!(spheres["alerting"]["well_clear_m"].is_null());
    let daa = labels(&[
        "--set",
        "verify.well_clear=(horizontal_m: 1219.2, vertical_m: 137.16)",
    ]);
    let heading = &daa["alert_levels"]["heading_deg"];
    assert_eq!(level_at(heading, 0.0), "warning");
    assert_eq!(
        daa["alerting"]["well_clear_m"]["warning"]["horizontal_m"].as_f64(),
        Some(1219.2)
    );
    // turned 90°, the relative velocity (100, 100) m/s passes east at
    // 4 243 m: clear of the cylinder, no alert
    assert_eq!(level_at(heading, 90.0), "none");
    // the guidance's own bands stay the spheres'
    assert_eq!(daa["heading_deg_bands"], spheres["heading_deg_bands"]);
}
