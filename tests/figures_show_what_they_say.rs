//! The figures of `run --svg`, read back from their SVG text: PNG and SVG
//! both written; the track of `moving_obstacle.ron` shows the moving
//! obstacles' paths and circles; the overview shows the obstacles and a
//! legend for every marker; the angle figure draws θ of a vertical
//! manoeuvre beside the flight-path angle; the overload figure shows the
//! limit; no tick label carries a spurious `.0`.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_pn-avoid");

/// The text elements of an SVG file.
fn texts(file: &Path) -> Vec<String> {
    let svg = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    assert!(svg.starts_with("<svg"), "{}", file.display());
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..t.find("</text>")?];
            // XML's five entities
            Some(
                body.trim()
                    .replace("&apos;", "'")
                    .replace("&quot;", "\"")
                    .replace("&lt;", "<")
                    .replace("&gt;", ">")
                    .replace("&amp;", "&"),
            )
        })
        .collect()
}

fn run(scene: &str, out: &Path, extra: &[&str]) {
    let o = Command::new(BIN)
        .args(["run", scene, "--svg", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn no_spurious_decimals(labels: &[String], file: &str) {
    for l in labels {
        let numeric = !l.is_empty() && l.parse::<f64>().is_ok();
        assert!(
            !(numeric && l.contains('.') && l.ends_with('0')),
            "{file}: tick label {l:?}"
        );
    }
}

#[test]
fn moving_obstacles_and_markers_are_drawn_and_named() {
    let out = std::env::temp_dir().join(format!("pn_avoid_figures_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    run("scenes/moving_obstacle.ron", &out, &[]);
    for f in [
        "uav_heading",
        "uav_overload",
        "uav_track",
        "uav_3d",
        "overview",
    ] {
        assert!(out.join(format!("{f}.png")).is_file(), "{f}.png");
        assert!(out.join(format!("{f}.svg")).is_file(), "{f}.svg");
    }
    let track = texts(&out.join("uav_track.svg"));
    for want in [
        "R_p of a body met, at the closest approach",
        "its path",
        "uav",
    ] {
        assert!(
            track.iter().any(|t| t == want),
            "track: no {want:?} in {track:?}"
        );
    }
    no_spurious_decimals(&track, "uav_track.svg");
    let overview = texts(&out.join("overview.svg"));
    for want in [
        "UAV tracks",
        "obstacles, where they started (radius) and their paths",
        "the 2 closest encounters (the UAV's place)",
    ] {
        assert!(overview.iter().any(|t| t == want), "overview: no {want:?}");
    }
    assert!(
        overview.iter().any(|t| t.contains("2 obstacles")),
        "{overview:?}"
    );
    no_spurious_decimals(&overview, "overview.svg");
    let overload = texts(&out.join("uav_overload.svg"));
    // moving_obstacle.ron sets max_overload_g: 4.0
    assert!(overload.iter().any(|t| t == "limit, 4 g"), "{overload:?}");
    no_spurious_decimals(&overload, "uav_overload.svg");
}

#[test]
fn a_vertical_manoeuvre_is_drawn_against_the_flight_path_angle() {
    let out = std::env::temp_dir().join(format!("pn_avoid_figures_v_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    // an obstacle just above the UAV's level: it dives under it
    let scene = out.join("vertical.ron");
    std::fs::write(
        &scene,
        r#"(name: "vertical", dt_s: 0.02, duration_s: 80, until_goals: true,
            uavs: [(name: "u", position_m: (0, 0, 0), speed_mps: 100, heading_deg: 0,
                    flight_path_deg: 0, radius_m: 5, goal_m: (6000, 0, 0))],
            obstacles: [(name: "o", position_m: (3000, 0, 100), radius_m: 200)])"#,
    )
    .unwrap();
    run(scene.to_str().unwrap(), &out.join("o"), &[]);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("o/summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["uavs"][0]["maneuvers"][0]["plane"], "vertical");
    let angles = texts(&out.join("o/u_heading.svg"));
    assert!(
        angles.iter().any(|t| t == "θ of a vertical manoeuvre"),
        "{angles:?}"
    );
    assert!(
        !angles.iter().any(|t| t == "θ of a horizontal manoeuvre"),
        "a vertical manoeuvre's θ drawn on the heading axis: {angles:?}"
    );
    assert!(angles.iter().any(|t| t == "flight-path angle (deg)"));
    no_spurious_decimals(&angles, "u_heading.svg");
}
