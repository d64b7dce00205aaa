//! Imperfect sensing (`sensor` in a scene): a perfect model is the
//! noiseless run byte for byte; noise changes what the guidance does but
//! not the truth the verifier judges, the same whatever the thread count;
//! latency changes nothing against a still obstacle (it is where it was)
//! and does against a moving one, unless dead-reckoned; a UAV that detects nothing never
//! manoeuvres; `batch` reports collision rate and clearance per noise
//! level; bad models exit 2 naming the field.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::BIN;

fn tmp(name: &str) -> PathBuf {
    common::tmp("sensing", name)
}

/// Runs `scene` with the assignments into `out`; the summary.
fn run(scene: &str, sets: &[&str], threads: &str, out: &Path) -> serde_json::Value {
    common::run_scene(scene, &["--threads", threads], sets, out, &[0, 1])
}

/// What a run did: its trajectories and the summary but for provenance.
fn outcome(s: &serde_json::Value, out: &Path) -> (Vec<u8>, serde_json::Value) {
    let mut s = s.clone();
    s["provenance"] = serde_json::Value::Null;
    (std::fs::read(out.join("trajectories.csv")).unwrap(), s)
}

#[test]
fn a_perfect_sensor_is_no_sensor_and_noise_is_seeded() {
    let scene = "scenes/ring_64.ron";
    let dirs: Vec<PathBuf> = (0..6).map(|k| tmp(&format!("ring{k}"))).collect();
    let plain = run(scene, &[], "2", &dirs[0]);
    let plain = outcome(&plain, &dirs[0]);
    for (k, set) in [
        "sensor=()",
        "sensor=(position_sigma_m: 0, velocity_sigma_mps: 0, latency_s: 0, detection_probability: 1, seed: 9)",
    ]
    .iter()
    .enumerate()
    {
        let s = run(scene, &[set], "2", &dirs[k + 1]);
        assert!(s["provenance"]["config"]["sensor"].is_null(), "{set}");
        assert!(outcome(&s, &dirs[k + 1]) == plain, "{set}: not the noiseless run");
    }
    // noise: a different flight, the same whatever the thread count, and
    // judged on the truth (the trajectories are the true states)
    let noisy = "sensor=(position_sigma_m: 10, velocity_sigma_mps: 1, position_bias_m: 3, seed: 4)";
    let a = run(scene, &[noisy], "1", &dirs[3]);
    let b = run(scene, &[noisy], "2", &dirs[4]);
    assert!(
        outcome(&a, &dirs[3]) == outcome(&b, &dirs[4]),
        "thread count changed the run"
    );
    assert!(outcome(&a, &dirs[3]).0 != plain.0, "noise changed nothing");
    assert_eq!(
        a["provenance"]["config"]["sensor"]["position_sigma_m"],
        10.0
    );
    // another seed, another run
    let c = run(
        scene,
        &["sensor=(position_sigma_m: 10, velocity_sigma_mps: 1, position_bias_m: 3, seed: 5)"],
        "2",
        &dirs[5],
    );
    assert!(outcome(&c, &dirs[5]).0 != outcome(&a, &dirs[3]).0);
    // the verifier's clearances are those of the true tracks: every
    // encounter's minimum distance is at least the least centre distance
    // between the two bodies' rows (sampled at the steps), within a metre
    // of motion per step, never the noisy picture's
    let text = std::fs::read_to_string(dirs[3].join("trajectories.csv")).unwrap();
    let mut at: std::collections::HashMap<(String, String), [f64; 3]> = Default::default();
    for l in text.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        let p = [f[2], f[3], f[4]].map(|x| x.parse::<f64>().unwrap());
        at.insert((f[0].to_string(), f[1].to_string()), p);
    }
    let mut checked = 0;
    for e in a["encounters"].as_array().unwrap().iter().take(200) {
        let t = e["time_s"].as_f64().unwrap();
        let step = (t / 0.05 + 1e-9).floor() * 0.05;
        let key = |n: &serde_json::Value| {
            (
                format!("{}", (step * 1e6).round() / 1e6),
                n.as_str().unwrap().to_string(),
            )
        };
        let (Some(p), Some(q)) = (at.get(&key(&e["uav"])), at.get(&key(&e["other"]))) else {
            continue;
        };
        let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
        // the sampled distance bounds the swept minimum from above, less
        // what both move within a step (2 × 50 m/s × 0.05 s)
        assert!(
            e["min_distance_m"].as_f64().unwrap() <= d + 1e-6,
            "{e}: {d}"
        );
        assert!(
            e["min_distance_m"].as_f64().unwrap() >= d - 5.0 - 1e-6,
            "{e}: {d}"
        );
        checked += 1;
    }
    assert!(checked > 50, "{checked}");
    for d in dirs {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn latency_matters_only_for_what_moves_and_the_blind_never_turn() {
    // Table 1's obstacle is still: seen 1 s late it is where it is
    let (o0, o1) = (tmp("p0"), tmp("p1"));
    let a = run("scenes/paper_n165.ron", &[], "1", &o0);
    let b = run(
        "scenes/paper_n165.ron",
        &["sensor=(latency_s: 1.0)"],
        "1",
        &o1,
    );
    assert_eq!(b["provenance"]["config"]["sensor"]["latency_steps"], 100);
    assert!(
        outcome(&a, &o0) == outcome(&b, &o1),
        "latency moved a still obstacle"
    );
    // a moving obstacle seen 2 s late: another flight (the crosser is
    // 120 m farther on than seen)
    let (m0, m1, m2) = (tmp("m0"), tmp("m1"), tmp("m2"));
    let c = run("scenes/moving_obstacle.ron", &[], "1", &m0);
    let d = run(
        "scenes/moving_obstacle.ron",
        &["sensor=(latency_s: 2.0)"],
        "1",
        &m1,
    );
    assert!(outcome(&c, &m0).0 != outcome(&d, &m1).0);
    // dead-reckoned over the latency, a constant-velocity crosser is seen
    // where it is (to rounding): the flight is the no-latency one, within
    // a micrometre at every row
    let e = run(
        "scenes/moving_obstacle.ron",
        &["sensor=(latency_s: 2.0, compensate_latency: true)"],
        "1",
        &m2,
    );
    assert_eq!(
        e["provenance"]["config"]["sensor"]["compensate_latency"],
        true
    );
    let rows = |o: &Path| -> Vec<Vec<String>> {
        std::fs::read_to_string(o.join("trajectories.csv"))
            .unwrap()
            .lines()
            .map(|l| l.split(',').map(String::from).collect())
            .collect()
    };
    let (r0, r2) = (rows(&m0), rows(&m2));
    assert_eq!(r0.len(), r2.len());
    for (x, y) in r0.iter().zip(&r2).skip(1) {
        assert_eq!(x[..2], y[..2]);
        for i in 2..5 {
            let (a, b): (f64, f64) = (x[i].parse().unwrap(), y[i].parse().unwrap());
            assert!((a - b).abs() < 1e-6, "{x:?} vs {y:?}");
        }
    }
    assert_eq!(e["key"]["collisions"], c["key"]["collisions"]);
    // nothing detected (range 1 m, or almost never seen): no manoeuvre
    for (k, set) in [
        "sensor=(range_m: 1)",
        "sensor=(detection_probability: 1e-12)",
    ]
    .iter()
    .enumerate()
    {
        let o = tmp(&format!("blind{k}"));
        let s = run("scenes/paper_n165.ron", &[set], "1", &o);
        assert_eq!(s["key"]["maneuvers"], 0, "{set}");
        assert_eq!(
            s["key"]["collisions"], 1,
            "{set}: the straight line hits (Table 1)"
        );
        let _ = std::fs::remove_dir_all(o);
    }
    for o in [o0, o1, m0, m1, m2] {
        let _ = std::fs::remove_dir_all(o);
    }
}

#[test]
fn batch_reports_collision_rate_and_clearance_per_noise_level() {
    let out = tmp("batch");
    let o = Command::new(BIN)
        .args([
            "batch",
            "scenes/ring_64.ron",
            "--vary",
            "sensor.position_sigma_m=0|20",
            "--set",
            "sensor.seed=1",
            "--threads",
            "2",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let b: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("batch.json")).unwrap()).unwrap();
    let per = b["aggregate"]["per_setting"].as_array().unwrap();
    assert_eq!(per.len(), 2, "{per:?}");
    assert_eq!(per[0]["set"], "sensor.seed=1;sensor.position_sigma_m=0");
    assert_eq!(per[1]["set"], "sensor.seed=1;sensor.position_sigma_m=20");
    // the noiseless level is the noiseless run
    let plain_dir = tmp("batch_plain");
    let plain = run("scenes/ring_64.ron", &[], "2", &plain_dir);
    assert_eq!(per[0]["collisions"], plain["key"]["collisions"]);
    assert_eq!(
        per[0]["closest_clearance_m"],
        plain["key"]["closest"]["min_clearance_m"]
    );
    for p in per {
        assert_eq!(p["runs"], 1);
        let r = p["collision_rate"].as_f64().unwrap();
        let ci = p["collision_rate_95"].as_array().unwrap();
        assert!(ci[0].as_f64().unwrap() <= r && r <= ci[1].as_f64().unwrap());
        assert!(p["median_closest_clearance_m"].is_number());
    }
    let colliding = per.iter().any(|p| p["runs_colliding"] == 1);
    assert_eq!(o.status.code(), Some(if colliding { 1 } else { 0 }));
    let _ = std::fs::remove_dir_all(out);
    let _ = std::fs::remove_dir_all(plain_dir);
}

#[test]
fn bad_sensor_models_exit_2_naming_the_field() {
    for (set, says) in [
        ("sensor=(position_sigma_m: -1)", "field `position_sigma_m`"),
        (
            "sensor=(velocity_bias_mps: 2e6)",
            "field `velocity_bias_mps`",
        ),
        ("sensor=(velocity_bias_mps: inf)", "not a finite number"),
        (
            "sensor=(latency_s: 0.013)",
            "field `latency_s`: must be a whole number of steps",
        ),
        (
            "sensor=(latency_s: 20)",
            "field `latency_s`: at most 1000 steps",
        ),
        (
            "sensor=(detection_probability: 0)",
            "field `detection_probability`",
        ),
        (
            "sensor=(detection_probability: 1.5)",
            "field `detection_probability`",
        ),
        ("sensor=(range_m: -5)", "field `range_m`"),
        ("sensor=(position_sigma_m: NaN)", "not a finite number"),
        ("sensor=(noise: 3)", "unknown field `noise`"),
    ] {
        let out = tmp("bad");
        let o = Command::new(BIN)
            .args([
                "run",
                "scenes/paper_n165.ron",
                "--no-plots",
                "--set",
                set,
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{set}: {err}");
        assert!(err.contains(says), "{set}: {err}");
    }
}

#[test]
fn sweep_reports_each_noise_level_with_the_same_draws() {
    let (out, plain) = (tmp("sweep"), tmp("sweep_plain"));
    let sweep = |extra: &[&str], dir: &Path| {
        Command::new(BIN)
            .args([
                "sweep",
                "scenes/sweep_single.ron",
                "--runs",
                "24",
                "--no-plots",
                "--threads",
                "2",
                "--out",
            ])
            .arg(dir)
            .args(extra)
            .output()
            .unwrap()
    };
    let o = sweep(
        &[
            "--set",
            "sensor=(position_sigma_m: 30, velocity_sigma_mps: 3)",
            "--noise-levels",
            "0,1",
        ],
        &out,
    );
    assert!(o.status.code() == Some(0) || o.status.code() == Some(1));
    let o = sweep(&[], &plain);
    assert!(o.status.code() == Some(0) || o.status.code() == Some(1));
    let n: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("noise.json")).unwrap()).unwrap();
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(plain.join("sweep.json")).unwrap()).unwrap();
    let levels = n["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 2);
    assert_eq!(levels[1]["position_sigma_m"], 30.0);
    // level 0 is the noiseless sweep, run for run
    let a = &p["aggregate"];
    assert_eq!(levels[0]["collisions"], a["all"]["collisions"]);
    assert_eq!(
        levels[0]["min_clearance_fraction"],
        a["min_clearance_fraction"]
    );
    assert_eq!(levels[0]["runs"], 24);
    // level 1 is the scene as written: its sweep.json
    let w: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(
        levels[1]["min_clearance_fraction"],
        w["aggregate"]["min_clearance_fraction"]
    );
    assert_ne!(
        levels[1]["min_clearance_fraction"],
        levels[0]["min_clearance_fraction"]
    );
    for (extra, says) in [
        (vec!["--noise-levels", "0,1"], "no `sensor` section"),
        (
            vec![
                "--set",
                "sensor=(position_sigma_m: 1)",
                "--noise-levels",
                "0,-1",
            ],
            "not a level",
        ),
        (
            vec![
                "--set",
                "sensor=(position_sigma_m: 1)",
                "--noise-levels",
                "1",
                "--shard",
                "0/2",
            ],
            "not with --shard",
        ),
    ] {
        let o = sweep(&extra, &tmp("sweep_bad"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(says), "{extra:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(out);
    let _ = std::fs::remove_dir_all(plain);
}

#[test]
fn a_uav_s_own_sensor_overrides_the_scene_s() {
    let d: Vec<PathBuf> = (0..6).map(|k| tmp(&format!("own{k}"))).collect();
    // the one UAV's own model is the scene-wide one
    let a = run(
        "scenes/moving_obstacle.ron",
        &["sensor=(latency_s: 2.0)"],
        "1",
        &d[0],
    );
    let b = run(
        "scenes/moving_obstacle.ron",
        &["uavs.uav.sensor=(latency_s: 2.0)"],
        "1",
        &d[1],
    );
    assert!(outcome(&a, &d[0]).0 == outcome(&b, &d[1]).0);
    // a perfect own model in a noisy scene senses perfectly
    let plain = run("scenes/moving_obstacle.ron", &[], "1", &d[2]);
    let c = run(
        "scenes/moving_obstacle.ron",
        &[
            "sensor=(position_sigma_m: 50, latency_s: 2.0)",
            "uavs.uav.sensor=()",
        ],
        "1",
        &d[3],
    );
    assert!(outcome(&plain, &d[2]).0 == outcome(&c, &d[3]).0);
    // three UAVs meeting at one point (intruder.ron): "east" blind, the
    // others not — east never manoeuvres, "south" still does
    let e = run("scenes/intruder.ron", &[], "1", &d[4]);
    let f = run(
        "scenes/intruder.ron",
        &["uavs.east.sensor=(range_m: 1)"],
        "1",
        &d[5],
    );
    let maneuvers = |s: &serde_json::Value, name: &str| {
        s["uavs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|u| u["name"] == name)
            .unwrap()["maneuvers"]
            .as_array()
            .unwrap()
            .len()
    };
    assert!(maneuvers(&e, "east") > 0 && maneuvers(&e, "south") > 0);
    assert_eq!(maneuvers(&f, "east"), 0);
    assert!(maneuvers(&f, "south") > 0);
    // a bad own model is refused naming the UAV and the field
    let o = Command::new(BIN)
        .args([
            "run",
            "scenes/intruder.ron",
            "--no-plots",
            "--set",
            "uavs.east.sensor=(detection_probability: 2)",
            "--out",
        ])
        .arg(tmp("own_bad"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("east") && err.contains("detection_probability"),
        "{err}"
    );
    for x in d {
        let _ = std::fs::remove_dir_all(x);
    }
}
