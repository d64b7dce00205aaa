//! Every scene in `scenes/` loads and runs; the CLI's summary of
//! `paper_n165.ron` matches the guidance core's numbers; bad scenes get
//! their message and exit code 2, never a panic or a hang.

use std::path::Path;
use std::process::Command;

use nalgebra::Vector3;
use pn_avoid::guidance::{
    DEFAULT_CONVERGENCE_TOLERANCE, EncounterConfig, ManeuverConfig, ObstacleState, OverloadLimit,
    UavState, simulate_encounter,
};

const BIN: &str = env!("CARGO_BIN_EXE_pn-avoid");

#[test]
fn every_scene_loads_and_runs() {
    let mut n = 0;
    for entry in std::fs::read_dir("scenes").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "ron" && e != "json") {
            continue;
        }
        let mut scene = pn_avoid::scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        n += 1;
        // sweep scenes list no bodies: run a few of their encounters
        if let Some(sweep) = &scene.sweep {
            for i in 0..3 {
                let r = pn_avoid::sweep::run_one(&scene, sweep, 1, i);
                assert!(r.maneuvered, "{}: run {i}", path.display());
            }
            continue;
        }
        // big scenes: a shortened run
        scene.steps = scene.steps.min(200);
        let s = pn_avoid::run::run(&scene, |_, _| {});
        assert!(s.steps > 0 && !s.uavs.is_empty(), "{}", path.display());
    }
    assert!(n >= 6, "only {n} scenes");
}

#[test]
fn generators_make_what_they_say() {
    let text = r#"(name: "g", dt_s: 0.1, duration_s: 1.0, generators: [
        Ring(uavs: 12, radius_m: 1000.0, speed_mps: 20.0, seed: 1, centre_m: (0, 0, 100)),
        Sphere(uavs: 500, radius_m: 2000.0, speed_mps: 30.0, seed: 2, jitter: 0.2),
        Grid(counts: (3, 4, 2), spacing_m: 50.0, centre_m: (5000, 0, 0), heading_deg: 90,
             distance_m: 1000.0, speed_mps: 25.0, seed: 3),
        Obstacles(count: 200, seed: 4, min_m: (-1500, -1500, -1500), max_m: (1500, 1500, 1500),
                  radius_m: (10, 30), speed_mps: (1, 5)),
    ])"#;
    let scene = pn_avoid::scene::parse("g.ron", text).unwrap();
    assert_eq!(scene.uavs.len(), 12 + 500 + 24);
    assert_eq!(scene.obstacles.len(), 200);
    // ring and sphere: on the circle / sphere, flying to the antipode at
    // their speed; grid: along the heading for its distance
    for (name, b) in &scene.uavs {
        let p = b.motion.position;
        let goal = b.uav.goal.unwrap();
        let v = b.flight.velocity();
        let (centre, radius, speed) = if name.starts_with("gen0") {
            (glam::DVec3::new(0.0, 0.0, 100.0), 1000.0, 20.0)
        } else if name.starts_with("gen1") {
            (glam::DVec3::ZERO, 2000.0, 30.0)
        } else {
            assert!((goal - p - glam::DVec3::new(0.0, 1000.0, 0.0)).length() < 1e-9);
            assert!((v.length() - 25.0).abs() < 1e-9);
            continue;
        };
        assert!(((p - centre).length() - radius).abs() < 1e-6, "{name}");
        assert!((goal - (2.0 * centre - p)).length() < 1e-6, "{name}");
        assert!((v.length() - speed).abs() < 1e-9);
        assert!(
            v.normalize().dot((goal - p).normalize()) > 1.0 - 1e-12,
            "{name}"
        );
    }
    // obstacles in their box, moving, clear of every UAV and of each other
    let all: Vec<(glam::DVec3, f64)> = scene
        .obstacles
        .iter()
        .map(|(_, o)| (o.motion.position, o.obstacle.radius))
        .chain(
            scene
                .uavs
                .iter()
                .map(|(_, u)| (u.motion.position, u.uav.radius)),
        )
        .collect();
    for (i, (_, o)) in scene.obstacles.iter().enumerate() {
        let p = o.motion.position;
        assert!(p.abs().max_element() <= 1500.0);
        assert!((10.0..30.0).contains(&o.obstacle.radius));
        for (j, (q, r)) in all.iter().enumerate() {
            if i != j {
                assert!(
                    (p - *q).length() >= o.obstacle.radius + r,
                    "{i} touches {j}"
                );
            }
        }
    }
    // the same seed gives the same scene
    let again = pn_avoid::scene::parse("g.ron", text).unwrap();
    for (a, b) in scene.obstacles.iter().zip(&again.obstacles) {
        assert_eq!(a.1.motion.position, b.1.motion.position);
    }
}

/// `avoids: false`: the intruder of `intruder.ron` flies straight to its
/// goal through the meeting point; the two avoiding UAVs give way to it and
/// to each other.
#[test]
fn a_non_cooperative_intruder_flies_straight_and_is_avoided() {
    let scene = pn_avoid::scene::load(Path::new("scenes/intruder.ron")).unwrap();
    let s = pn_avoid::run::run(&scene, |_, _| {});
    assert_eq!(s.collisions, 0, "{:?}", s.encounters);
    let uav = |n: &str| s.uavs.iter().find(|u| u.name == n).unwrap();
    let intruder = uav("intruder");
    assert!(intruder.maneuvers.is_empty(), "{:?}", intruder.maneuvers);
    assert_eq!(intruder.peak_overload_g, 0.0);
    assert_eq!(intruder.reached_goal, Some(true));
    for n in ["east", "south"] {
        assert!(!uav(n).maneuvers.is_empty(), "{n} never manoeuvred");
        assert_eq!(uav(n).reached_goal, Some(true), "{n}");
    }
    // both avoided the intruder itself (a threat from the start: the
    // three straight lines meet at the origin at 50 s), and passed it
    for n in ["east", "south"] {
        assert!(
            uav(n).maneuvers.iter().any(|m| m.threat == "intruder"),
            "{n}: {:?}",
            uav(n).maneuvers
        );
    }
    let with_intruder: Vec<_> = s
        .encounters
        .iter()
        .filter(|e| e.uav == "intruder" || e.other == "intruder")
        .collect();
    assert_eq!(with_intruder.len(), 2, "{with_intruder:?}");
    assert!(
        with_intruder.iter().all(|e| e.min_clearance_m >= 0.0),
        "{with_intruder:?}"
    );
    // and the field is refused when it is not a bool
    let text = std::fs::read_to_string("scenes/intruder.ron")
        .unwrap()
        .replace("avoids: false", "avoids: 0");
    let e = pn_avoid::scene::parse("bad.ron", &text)
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.ron"), "{e}");
}

#[test]
fn paper_n165_summary_matches_the_guidance_core() {
    let out = std::env::temp_dir().join(format!("pn-avoid-test-{}", std::process::id()));
    let st = Command::new(BIN)
        .args(["run", "scenes/paper_n165.ron", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        st.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let core = simulate_encounter(
        UavState::new(
            Vector3::zeros(),
            244.0,
            137f64.to_radians(),
            35f64.to_radians(),
        ),
        ObstacleState::still(Vector3::new(-10e3, 10e3, 10e3)),
        2000.0,
        &EncounterConfig {
            maneuver: ManeuverConfig {
                gain: 165.0,
                limit: OverloadLimit::new(5.0),
                convergence_tolerance: DEFAULT_CONVERGENCE_TOLERANCE,
            },
            dt: 0.01,
            duration: 100.0,
            horizon: f64::INFINITY,
        },
    )
    .unwrap()
    .summary;
    let u = &v["uavs"][0];
    let m = &u["maneuvers"][0];
    let close = |a: f64, b: f64, tol: f64, what: &str| {
        assert!((a - b).abs() <= tol, "{what}: summary {a} vs core {b}");
    };
    assert_eq!(v["collisions"], 0);
    // the key figures at the top, and where the run came from
    assert_eq!(v["schema_version"], pn_avoid::run::SUMMARY_SCHEMA_VERSION);
    let key = &v["key"];
    assert_eq!(
        (
            &key["collisions"],
            &key["encounters"],
            &key["maneuvers"],
            &key["uavs"]
        ),
        (&0.into(), &1.into(), &1.into(), &1.into())
    );
    assert_eq!(key["closest"]["other"], "obstacle");
    assert_eq!(
        key["closest"]["min_clearance_m"],
        v["encounters"][0]["min_clearance_m"]
    );
    let p = &v["provenance"];
    assert_eq!(p["pn_avoid_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(p["scene_file"], "scenes/paper_n165.ron");
    let sha = {
        use sha2::Digest;
        let d = sha2::Sha256::digest(std::fs::read("scenes/paper_n165.ron").unwrap());
        d.iter().map(|b| format!("{b:02x}")).collect::<String>()
    };
    assert_eq!(p["scene_sha256"], sha.as_str());
    let commit = &p["git_commit"];
    assert!(
        commit.is_null() || commit.as_str().is_some_and(|c| c.len() == 40),
        "{commit}"
    );
    assert!(p["wall_time_s"].as_f64().unwrap() > 0.0);
    // times on the step grid: 100 s is 100, not 100.00000000000001
    assert_eq!(v["t_end_s"], 100.0);
    for t in [
        &m["start_s"],
        &m["converged_s"],
        &m["end_s"],
        &u["peak_overload_time_s"],
    ] {
        let t = t.as_f64().unwrap();
        assert_eq!(pn_avoid::run::tidy_time(t), t);
        let steps = t / 0.01;
        assert!((steps - steps.round()).abs() < 1e-9, "{t} is off the grid");
    }
    assert_eq!(m["plane"], "horizontal");
    assert_eq!(m["side"], "left");
    close(m["gain_n"].as_f64().unwrap(), 165.0, 0.0, "gain");
    // the plugin reproduces the core bit for bit; the summary prints them
    close(
        u["peak_overload_g"].as_f64().unwrap(),
        core.peak_overload.0,
        1e-12,
        "peak overload",
    );
    close(
        u["peak_overload_time_s"].as_f64().unwrap(),
        core.peak_overload.1,
        1e-12,
        "its time",
    );
    let mc = core.maneuver.unwrap();
    close(
        m["converged_s"].as_f64().unwrap(),
        mc.converged.unwrap(),
        1e-9,
        "converged",
    );
    close(m["end_s"].as_f64().unwrap(), mc.end.unwrap(), 1e-9, "end");
    close(
        u["final_heading_deg"].as_f64().unwrap(),
        core.final_uav.heading.to_degrees(),
        1e-9,
        "final heading",
    );
    // the verifier's 3-D minimum against the core's (refined within the
    // step by both; independent computations)
    let e = &v["encounters"][0];
    close(
        e["min_distance_m"].as_f64().unwrap(),
        core.min_distance.0,
        1e-6,
        "min distance",
    );
    assert_eq!(e["verdict"], "tangent_miss");
    // trajectories.csv: header and one row per step for the UAV and for
    // the obstacle (10 000 steps each)
    let traj = std::fs::read_to_string(out.join("trajectories.csv")).unwrap();
    let mut lines = traj.lines();
    assert_eq!(
        lines.next(),
        Some(pn_avoid::run::TRAJECTORY_HEADER.trim_end())
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 20_000);
    assert!(
        rows[0].starts_with("0,uav,0,0,0,244,137,35,143.13") && rows[0].ends_with(",uav,0"),
        "{}",
        rows[0]
    );
    assert_eq!(
        rows[1], "0,obstacle,-10000,10000,10000,0,0,0,,,,Obstacle,obstacle,2000",
        "the still obstacle, with its radius"
    );
    assert!(
        rows[19_999].starts_with("99.99,obstacle,-10000,"),
        "{}",
        rows[19_999]
    );
    // the plots: PNG files
    for f in [
        "uav_heading.png",
        "uav_overload.png",
        "uav_track.png",
        "uav_3d.png",
        "overview.png",
    ] {
        let bytes = std::fs::read(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{f} is not a PNG");
    }
    let _ = std::fs::remove_dir_all(out);
}

fn run_bad(name: &str, bytes: &[u8]) -> (Option<i32>, String) {
    let dir = std::env::temp_dir().join(format!("pn-avoid-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.ron"));
    std::fs::write(&path, bytes).unwrap();
    let out = Command::new(BIN)
        .args(["run"])
        .arg(&path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_scenes_get_a_message_and_exit_code_2() {
    let good = std::fs::read_to_string("scenes/paper_n2_6.ron").unwrap();
    let deep = format!("{}{}", "(".repeat(10_000), ")".repeat(10_000));
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("syntax", good.replace("dt_s: 0.01,", "dt_s: 0.01 0.02,").into_bytes(), ":"),
        ("truncated", good.as_bytes()[..good.len() / 2].to_vec(), ":"),
        ("unknown_field", good.replace("dt_s:", "dt_seconds:").into_bytes(), "dt_seconds"),
        ("wrong_type", good.replace("speed_mps: 244.0", "speed_mps: \"fast\"").into_bytes(), ":"),
        ("nan", good.replace("speed_mps: 244.0", "speed_mps: NaN").into_bytes(), "speed_mps"),
        ("negative_radius", good.replace("radius_m: 2000.0", "radius_m: -2000.0").into_bytes(), "radius_m"),
        (
            "duplicate_name",
            good.replace("(name: \"obstacle\"", "(name: \"uav\"").into_bytes(),
            "duplicate",
        ),
        (
            "uav_inside_obstacle",
            good.replace("(-10000.0, 10000.0, 10000.0)", "(100.0, 0.0, 0.0)").into_bytes(),
            "inside",
        ),
        ("zero_speed", good.replace("speed_mps: 244.0", "speed_mps: 0.0").into_bytes(), "speed_mps"),
        ("zero_dt", good.replace("dt_s: 0.01", "dt_s: 0.0").into_bytes(), "dt_s"),
        ("negative_dt", good.replace("dt_s: 0.01", "dt_s: -1.0").into_bytes(), "dt_s"),
        (
            "absurd_count",
            b"(name: \"x\", dt_s: 0.1, duration_s: 1.0, generators: [CrossingFlows(uavs: 999999999999, obstacles: 1, seed: 1, block_m: 10.0, speed_mps: 1.0)])".to_vec(),
            "limit",
        ),
        ("absurd_duration", good.replace("duration_s: 100.0", "duration_s: 1e15").into_bytes(), "limit"),
        ("bad_gain", good.replace("Fixed(2.6)", "Fixed(1.5)").into_bytes(), "gain"),
        ("empty", Vec::new(), ":"),
        ("binary", vec![0xff, 0xfe, 0x00, 0x13, 0x80, 0x81], "not a text file"),
        ("deep_nesting", deep.into_bytes(), ":"),
        (
            "waypoints_without_speed",
            good.replace("radius_m: 2000.0", "radius_m: 2000.0, waypoints_m: [(0, 0, 0)]").into_bytes(),
            "waypoint_speed_mps",
        ),
        (
            "sphere_too_dense",
            b"(name: \"x\", dt_s: 0.1, duration_s: 1.0, generators: [Sphere(uavs: 100000, radius_m: 100.0, speed_mps: 10.0, seed: 1)])".to_vec(),
            "do not fit",
        ),
        (
            "generator_unknown_field",
            b"(name: \"x\", dt_s: 0.1, duration_s: 1.0, generators: [Ring(uavs: 10, radius_m: 1000.0, speed_mps: 10.0, seed: 1, colour: 3)])".to_vec(),
            "colour",
        ),
        (
            "reversed_range",
            b"(name: \"x\", dt_s: 0.1, duration_s: 1.0, generators: [Obstacles(count: 3, seed: 1, min_m: (0, 0, 0), max_m: (10, 10, 10), radius_m: (5, 1), speed_mps: (0, 1))])".to_vec(),
            "reversed",
        ),
        (
            "escape_grid_too_fine",
            b"(name: \"x\", dt_s: 0.1, duration_s: 1.0, guidance: (escape: Grid(headings: 65, climbs: 2)), generators: [Ring(uavs: 10, radius_m: 1000.0, speed_mps: 10.0, seed: 1)])".to_vec(),
            "field `escape`: headings must be at most 64",
        ),
        (
            "escape_grid_empty",
            b"(name: \"x\", dt_s: 0.1, duration_s: 1.0, guidance: (escape: Grid(headings: 0, climbs: 0)), generators: [Ring(uavs: 10, radius_m: 1000.0, speed_mps: 10.0, seed: 1)])".to_vec(),
            "not both 0",
        ),
        (
            "escape_unknown_kind",
            b"(name: \"x\", dt_s: 0.1, duration_s: 1.0, guidance: (escape: Sometimes), generators: [Ring(uavs: 10, radius_m: 1000.0, speed_mps: 10.0, seed: 1)])".to_vec(),
            "Sometimes",
        ),
        (
            "generated_uav_inside_obstacle",
            b"(name: \"x\", dt_s: 0.1, duration_s: 1.0, obstacles: [(name: \"rock\", position_m: (1000, 0, 0), radius_m: 50)], generators: [Ring(uavs: 10, radius_m: 1000.0, speed_mps: 10.0, seed: 1)])".to_vec(),
            "gen0-uav0: field `position_m`: starts inside obstacle `rock`",
        ),
    ];
    for (name, bytes, needle) in cases {
        let (code, err) = run_bad(name, &bytes);
        assert_eq!(code, Some(2), "{name}: exit {code:?}, stderr {err}");
        assert!(
            err.contains(needle),
            "{name}: message `{err}` lacks `{needle}`"
        );
        assert!(!err.contains("panicked"), "{name}: {err}");
        println!("{name:>20}: {}", err.trim());
    }
    // a missing file
    let out = Command::new(BIN)
        .args(["run", "no/such/scene.ron"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    // usage errors
    let out = Command::new(BIN).args(["fly"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(Path::new("scenes").is_dir());
}

#[test]
fn check_and_gains_print_the_paper_analysis() {
    let out = Command::new(BIN)
        .args(["check", "scenes/paper_n165.ron", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let r = &v["uavs"][0];
    assert_eq!(r["threat"], "obstacle");
    assert_eq!(r["plane"], "horizontal");
    assert_eq!(r["side"], "left");
    assert!((r["eps1_deg"].as_f64().unwrap() - 8.1301).abs() < 1e-4);
    assert!((r["n_max"].as_f64().unwrap() - 160.914).abs() < 1e-3);
    assert_eq!(r["n_min"].as_f64().unwrap(), 2.0);
    let out = Command::new(BIN)
        .args([
            "gains",
            "--speed-mps",
            "244",
            "--heading-deg",
            "137",
            "--flight-path-deg",
            "35",
            "--obstacle-m=-10000,10000,10000",
            "--radius-m",
            "2000",
            "--json",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let g: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(g["uavs"][0]["n_max"], r["n_max"]);
    assert!((g["uavs"][0]["t_max_s"].as_f64().unwrap() - 70.044).abs() < 1e-3);
    // bad input: a zero radius, a short vector
    for args in [
        &[
            "gains",
            "--speed-mps",
            "244",
            "--heading-deg",
            "0",
            "--obstacle-m=100,0,0",
            "--radius-m",
            "0",
        ][..],
        &[
            "gains",
            "--speed-mps",
            "244",
            "--heading-deg",
            "0",
            "--obstacle-m=100,0",
            "--radius-m",
            "5",
        ][..],
    ] {
        let out = Command::new(BIN).args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn summary_is_byte_identical_across_thread_counts() {
    let base = std::env::temp_dir().join(format!("pn-avoid-threads-{}", std::process::id()));
    let mut outputs = vec![];
    for t in ["1", "2"] {
        let dir = base.join(t);
        let st = Command::new(BIN)
            .args([
                "run",
                "scenes/crossing_flows_1000.ron",
                "--threads",
                t,
                "--out",
            ])
            .arg(&dir)
            .output()
            .unwrap();
        assert_eq!(
            st.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        // the provenance's wall time and thread count are the run's, not
        // the scene's: everything else must be the same
        let p = v["provenance"].as_object_mut().unwrap();
        assert_eq!(p.remove("threads").unwrap(), t.parse::<u64>().unwrap());
        assert!(p.remove("wall_time_s").unwrap().as_f64().unwrap() > 0.0);
        outputs.push(serde_json::to_string(&v).unwrap());
    }
    assert!(
        outputs[0] == outputs[1],
        "summary.json differs between 1 and 2 threads"
    );
    let _ = std::fs::remove_dir_all(base);
}

/// `pn-avoid compare`: a run against itself is "no change" (exit 0); the
/// paper's N = 165 against N = 2.6 differs in its closest clearance and
/// in the UAV's peak overload (exit 1); a missing or foreign file exits 2.
#[test]
fn compare_shows_what_changed_between_two_runs() {
    let base = std::env::temp_dir().join(format!("pn-avoid-compare-{}", std::process::id()));
    let run = |scene: &str, dir: &Path| {
        let st = Command::new(BIN)
            .args([
                "run",
                scene,
                "--no-plots",
                "--trajectory-every",
                "0",
                "--out",
            ])
            .arg(dir)
            .output()
            .unwrap();
        assert_eq!(
            st.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
    };
    let (a, b) = (base.join("n165"), base.join("n2_6"));
    run("scenes/paper_n165.ron", &a);
    run("scenes/paper_n2_6.ron", &b);
    let compare = |x: &Path, y: &Path, json: bool| {
        let mut c = Command::new(BIN);
        c.arg("compare").arg(x).arg(y);
        if json {
            c.arg("--json");
        }
        let o = c.output().unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stdout).to_string(),
            String::from_utf8_lossy(&o.stderr).to_string(),
        )
    };
    let (code, out, _) = compare(&a, &a.join("summary.json"), false);
    assert_eq!(code, Some(0), "{out}");
    assert!(
        out.contains("no change") && out.contains("UAVs whose outcome changed: 0"),
        "{out}"
    );

    let (code, out, _) = compare(&a, &b, false);
    assert_eq!(code, Some(1), "{out}");
    assert!(out.contains("(different scene files)"), "{out}");
    let (code, out, _) = compare(&a, &b, true);
    assert_eq!(code, Some(1));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["same"], false);
    let fig = |name: &str| {
        v["figures"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["figure"] == name)
            .unwrap()
            .clone()
    };
    assert_eq!(fig("collisions")["change"], "");
    assert_ne!(fig("closest clearance, m")["change"], "");
    let changed = v["uavs_changed"].as_array().unwrap();
    assert_eq!(changed.len(), 1);
    assert_eq!(changed[0]["uav"], "uav");
    assert_ne!(
        changed[0]["a"]["peak_overload_g"],
        changed[0]["b"]["peak_overload_g"]
    );

    let (code, _, err) = compare(&a, &base.join("missing"), false);
    assert_eq!(code, Some(2));
    assert!(err.contains("missing"), "{err}");
    let (code, _, err) = compare(&a, Path::new("scenes/paper_n165.ron"), false);
    assert_eq!(code, Some(2));
    assert!(err.contains("not JSON"), "{err}");
    let _ = std::fs::remove_dir_all(base);
}
