//! Alert levels (`alerting` in a scene): on Table 1's encounter the levels
//! and their times are those the straight-line geometry gives, recomputed
//! here from `trajectories.csv` alone and from closed forms; levels are
//! monotone in the thresholds over whole runs; alerting changes nothing
//! the guidance does; bad thresholds get exit 2 naming the field.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::BIN;

fn run(scene: &str, sets: &[&str], out: &Path) -> serde_json::Value {
    common::run_scene(scene, &[], sets, out, &[0])
}

fn tmp(name: &str) -> PathBuf {
    common::tmp("alerting", name)
}

/// Table 1: obstacle centre (−10, 10, 10) km, R_p = 2 km, UAV at 244 m/s.
const OBSTACLE: [f64; 3] = [-10_000.0, 10_000.0, 10_000.0];
const RP: f64 = 2_000.0;

/// The level (0–3) of a UAV at `p` flying `v` against the still Table 1
/// obstacle, for levels (volume scale, alerting time), least severe
/// first — written out from the definition, not with the crate.
fn level(p: [f64; 3], v: [f64; 3], levels: &[(f64, f64); 3]) -> usize {
    let l: Vec<f64> = (0..3).map(|i| OBSTACLE[i] - p[i]).collect();
    let d2: f64 = l.iter().map(|x| x * x).sum();
    let b: f64 = (0..3).map(|i| l[i] * v[i]).sum();
    let v2: f64 = v.iter().map(|x| x * x).sum();
    let holds = |&(scale, t): &(f64, f64)| {
        let r = scale * RP;
        if d2 < r * r {
            return true;
        }
        let disc = b * b - v2 * (d2 - r * r);
        b > 0.0 && disc > 0.0 && (b - disc.sqrt()) / v2 <= t
    };
    levels.iter().take_while(|x| holds(x)).count()
}

/// Each row's time and level, from trajectories.csv's UAV rows.
fn levels_from_rows(out: &Path, levels: &[(f64, f64); 3]) -> Vec<(f64, usize)> {
    let text = std::fs::read_to_string(out.join("trajectories.csv")).unwrap();
    text.lines()
        .skip(1)
        .filter(|l| l.contains(",uav,") && l.ends_with(",uav,0"))
        .map(|l| {
            let f: Vec<f64> = l
                .split(',')
                .take(8)
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect();
            let (s, psi, phi) = (f[5], f[6].to_radians(), f[7].to_radians());
            let v = [
                s * phi.cos() * psi.cos(),
                s * phi.cos() * psi.sin(),
                s * phi.sin(),
            ];
            (f[0], level([f[2], f[3], f[4]], v, levels))
        })
        .collect()
}

/// Asserts the summary's alert record of the Table 1 pair against the
/// levels recomputed from the rows (one row per 0.01 s step).
fn matches_rows(summary: &serde_json::Value, rows: &[(f64, usize)]) {
    let dt = 0.01;
    let a = &summary["alerts"][0];
    assert_eq!(summary["alerts"].as_array().unwrap().len(), 1);
    assert_eq!(
        (a["uav"].as_str(), a["other"].as_str()),
        (Some("uav"), Some("obstacle"))
    );
    let names = ["preventive", "corrective", "warning"];
    for (k, name) in names.iter().enumerate() {
        let steps = rows.iter().filter(|r| r.1 == k + 1).count();
        let t = a["time_s"][name].as_f64().unwrap();
        // a boundary sample may round either way: one step
        assert!(
            (t - steps as f64 * dt).abs() <= 1.0001 * dt,
            "{name}: summary {t} s, rows {} s",
            steps as f64 * dt
        );
        let first = rows.iter().find(|r| r.1 > k).map(|r| r.0);
        match (a["first_s"][name].as_f64(), first) {
            (Some(s), Some(r)) => assert!((s - r).abs() <= 1.0001 * dt, "{name}: {s} vs {r}"),
            (None, None) => {}
            (s, r) => panic!("{name}: first {s:?} in the summary, {r:?} from the rows"),
        }
    }
    let max = rows.iter().map(|r| r.1).max().unwrap();
    assert_eq!(
        a["max_level"],
        ["none", "preventive", "corrective", "warning"][max]
    );
}

#[test]
fn table_1_levels_and_times() {
    // the default alerter (DO-365's times): at the start the UAV would
    // enter R_p after 63.02 s and 1.5 R_p after 58.8 s — beyond 55 s, no
    // alert. It turns onto R_p's tangent within about 2 s and holds it: on
    // that line it is inside 1.5 R_p for ±√(1.5² − 1) R_p / V = ±9.16 s
    // about the tangent point (70.5 s), so it is preventive from
    // 70.5 − 9.16 − 55 = 6.3 s to 70.5 + 9.16 = 79.7 s, and never
    // corrective (its velocity is outside R_p's cone from then on).
    let out = tmp("t1");
    let s = run("scenes/paper_n165.ron", &["alerting=()"], &out);
    let levels = [(1.5, 55.0), (1.0, 55.0), (1.0, 25.0)];
    let rows = levels_from_rows(&out, &levels);
    assert_eq!(rows.len(), 10_000);
    assert_eq!(rows[0].1, 0, "no alert at the start");
    matches_rows(&s, &rows);
    let a = &s["alerts"][0];
    assert_eq!(a["max_level"], "preventive");
    let tca = s["encounters"][0]["time_s"].as_f64().unwrap();
    let half = (1.5f64 * 1.5 - 1.0).sqrt() * RP / 244.0;
    let first = a["first_s"]["preventive"].as_f64().unwrap();
    assert!((first - (tca - half - 55.0)).abs() < 0.15, "{first}");
    let time = a["time_s"]["preventive"].as_f64().unwrap();
    assert!((time - (2.0 * half + 55.0)).abs() < 0.15, "{time}");
    assert_eq!(s["key"]["alert_pairs"]["preventive"], 1);
    assert_eq!(s["key"]["alert_pairs"]["corrective"], 0);
    // encounters.csv carries the same
    let csv = std::fs::read_to_string(out.join("encounters.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let col = |n: &str| row[head.iter().position(|h| *h == n).unwrap()];
    assert_eq!(col("max_alert"), "preventive");
    assert_eq!(col("preventive_s").parse::<f64>().unwrap(), time);
    assert_eq!(col("corrective_s"), "0");

    // longer alerting times: corrective from the first step (63.02 s ≤
    // 70 s; warning's 62 s is just short), until the turn takes the
    // velocity out of R_p's cone
    let out2 = tmp("t1b");
    let s2 = run(
        "scenes/paper_n165.ron",
        &[
            "alerting=(preventive: (alerting_time_s: 70), corrective: (alerting_time_s: 70), warning: (alerting_time_s: 62))",
        ],
        &out2,
    );
    let levels2 = [(1.5, 70.0), (1.0, 70.0), (1.0, 62.0)];
    let rows2 = levels_from_rows(&out2, &levels2);
    assert_eq!(rows2[0].1, 2);
    matches_rows(&s2, &rows2);
    let a2 = &s2["alerts"][0];
    assert_eq!(a2["first_s"]["corrective"].as_f64(), Some(0.0));
    // the contact time at the start, in closed form
    let (l, v) = (
        [-10_000.0f64, 10_000.0, 10_000.0],
        [
            244.0 * 35f64.to_radians().cos() * 137f64.to_radians().cos(),
            244.0 * 35f64.to_radians().cos() * 137f64.to_radians().sin(),
            244.0 * 35f64.to_radians().sin(),
        ],
    );
    let b: f64 = (0..3).map(|i| l[i] * v[i]).sum();
    let d2: f64 = l.iter().map(|x| x * x).sum();
    let t0 = (b - (b * b - 244.0f64.powi(2) * (d2 - RP * RP)).sqrt()) / 244.0f64.powi(2);
    assert!(t0 > 62.0 && t0 < 70.0, "{t0}");
    // the corrective alert ends after the manoeuvre converged (|η| within
    // 0.1° of the tangent, still inside the cone) and before it ended
    let m = &s2["uavs"][0]["maneuvers"][0];
    let corr = a2["time_s"]["corrective"].as_f64().unwrap();
    assert!(corr >= m["converged_s"].as_f64().unwrap(), "{corr}");
    assert!(corr < m["end_s"].as_f64().unwrap());
    // the same flight, whatever the alerter
    assert_eq!(
        std::fs::read(out.join("trajectories.csv")).unwrap(),
        std::fs::read(out2.join("trajectories.csv")).unwrap()
    );
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&out2);
}

#[test]
fn levels_grow_with_the_thresholds_and_change_no_flight() {
    // a 64-UAV ring: the default alerter, then every threshold larger
    let (o0, o1, o2) = (tmp("r0"), tmp("r1"), tmp("r2"));
    let off = run("scenes/ring_64.ron", &[], &o0);
    let base = run("scenes/ring_64.ron", &["alerting=()"], &o1);
    let big = run(
        "scenes/ring_64.ron",
        &[
            "alerting=(preventive: (volume_scale: 3, alerting_time_s: 80), corrective: (volume_scale: 1.5, alerting_time_s: 70), warning: (volume_scale: 1.2, alerting_time_s: 40))",
        ],
        &o2,
    );
    // alerting off: no record at all
    assert!(off["key"]["alert_pairs"].is_null());
    assert!(off["alerts"].as_array().unwrap().is_empty());
    assert!(off["encounters"][0]["max_alert"].is_null());
    // identical flights
    for o in [&o1, &o2] {
        assert_eq!(
            std::fs::read(o0.join("trajectories.csv")).unwrap(),
            std::fs::read(o.join("trajectories.csv")).unwrap()
        );
    }
    assert_eq!(off["key"]["collisions"], base["key"]["collisions"]);
    // per pair and level: time at or above the level never shrinks, and
    // it is reached no later
    let names = ["preventive", "corrective", "warning"];
    let at_or_above = |a: &serde_json::Value, k: usize| -> f64 {
        names[k..]
            .iter()
            .map(|n| a["time_s"][n].as_f64().unwrap())
            .sum()
    };
    let find = |s: &serde_json::Value, u: &serde_json::Value, o: &serde_json::Value| {
        s["alerts"]
            .as_array()
            .unwrap()
            .iter()
            .find(|a| &a["uav"] == u && &a["other"] == o)
            .cloned()
    };
    let mut compared = 0;
    for a in base["alerts"].as_array().unwrap() {
        let b = find(&big, &a["uav"], &a["other"])
            .expect("a pair alerted with the smaller thresholds is with the larger");
        for (k, n) in names.iter().enumerate() {
            assert!(at_or_above(&b, k) >= at_or_above(a, k) - 1e-9, "{a} vs {b}");
            if let Some(t) = a["first_s"][n].as_f64() {
                assert!(b["first_s"][n].as_f64().unwrap() <= t, "{a} vs {b}");
            }
        }
        compared += 1;
    }
    assert!(compared >= 64, "{compared} pairs");
    for k in names {
        let (x, y) = (
            base["key"]["alert_pairs"][k].as_u64().unwrap(),
            big["key"]["alert_pairs"][k].as_u64().unwrap(),
        );
        assert!(y >= x, "{k}: {y} < {x}");
    }
    // the larger alerter is not idle: something reached the warning level
    assert!(big["key"]["alert_pairs"]["warning"].as_u64().unwrap() > 0);
    for o in [o0, o1, o2] {
        let _ = std::fs::remove_dir_all(o);
    }
}

#[test]
fn bad_thresholds_exit_2_naming_the_field() {
    for (set, field) in [
        (
            "alerting=(warning: (alerting_time_s: -1))",
            "field `warning.alerting_time_s`",
        ),
        (
            "alerting=(warning: (alerting_time_s: 60))",
            "field `warning.alerting_time_s`: 60 exceeds corrective.alerting_time_s",
        ),
        (
            "alerting=(corrective: (volume_scale: 2))",
            "field `corrective.volume_scale`: 2 exceeds preventive.volume_scale",
        ),
        (
            "alerting=(preventive: (volume_scale: 0))",
            "field `preventive.volume_scale`",
        ),
        (
            "alerting=(corrective: (alerting_time_s: inf))",
            "alerting_time_s",
        ),
        (
            "alerting=(corrective: (volume_scale: NaN))",
            "not a finite number",
        ),
        (
            "alerting=(warning: (alerting_time: 5))",
            "unknown field `alerting_time`",
        ),
        (
            "alerting=(well_clear: true)",
            "field `preventive.well_clear`: needed: no verify.well_clear",
        ),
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
        assert!(err.contains(field), "{set}: {err}");
        assert!(!out.join("summary.json").exists());
    }
}

/// Two UAVs that do not avoid, head-on along x at 100 m/s each from
/// ±6 km, `dz` m apart vertically, under DO-365's well-clear volume
/// (4 000 ft by 450 ft) and the alerting section `alerting` (RON).
fn daa_pass(dz: f64, alerting: &str) -> serde_json::Value {
    let text = common::head_on_pass(
        6_000.0,
        dz,
        80.0,
        &format!(
            "guidance: (sensing_range_m: 20000),
             verify: (radius_m: 500.0, well_clear: (horizontal_m: 1219.2, vertical_m: 137.16)),
             alerting: {alerting},"
        ),
    );
    let scene = pn_avoid::scene::parse("pass.ron", &text).unwrap_or_else(|e| panic!("{e}"));
    let mut s = serde_json::to_value(pn_avoid::run::run(&scene, |_, _| {})).unwrap();
    // the alerter as applied, as the CLI's provenance reports it
    s["applied"] = serde_json::to_value(
        scene
            .config
            .alerting
            .as_ref()
            .map(pn_avoid::run::AlerterSettings::of),
    )
    .unwrap();
    s
}

/// West's alert record against east.
fn west_alerts(s: &serde_json::Value) -> Option<serde_json::Value> {
    s["alerts"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["uav"] == "west")
        .cloned()
}

#[test]
fn uav_pairs_are_alerted_by_the_well_clear_cylinders() {
    // closing at 200 m/s from 12 km: the cylinders (1 219.2 m wide) are
    // entered at (12 000 − 1 219.2)/200 = 53.904 s and left at
    // (12 000 + 1 219.2)/200 = 66.096 s. 100 m apart vertically (inside
    // every level's cylinder): corrective from the start (53.9 s ≤ 55 s),
    // warning from 53.904 − 25 = 28.904 s until the exit
    let dt = 0.05;
    let near = |x: Option<f64>, want: f64| {
        let x = x.unwrap();
        assert!((x - want).abs() <= 1.0001 * dt, "{x} vs {want}");
    };
    let s = daa_pass(100.0, "()");
    let a = west_alerts(&s).expect("west is alerted");
    assert_eq!(a["other"], "east");
    assert_eq!(a["max_level"], "warning");
    near(a["first_s"]["corrective"].as_f64(), 0.0);
    near(a["first_s"]["warning"].as_f64(), 28.904);
    near(a["time_s"]["corrective"].as_f64(), 28.904);
    near(a["time_s"]["warning"].as_f64(), 66.096 - 28.904);
    assert_eq!(a["time_s"]["preventive"].as_f64(), Some(0.0));
    // the alerter as applied: DO-365's shape from verify.well_clear
    let wc = &s["applied"]["well_clear_m"];
    assert_eq!(wc["corrective"]["horizontal_m"].as_f64(), Some(1219.2));
    assert_eq!(wc["warning"]["vertical_m"].as_f64(), Some(137.16));
    let tall = wc["preventive"]["vertical_m"].as_f64().unwrap();
    assert!((tall - 137.16 * 700.0 / 450.0).abs() < 1e-9, "{tall}");
    // 180 m apart: inside the preventive cylinder (213.36 m) only
    let a = west_alerts(&daa_pass(180.0, "()")).expect("west is alerted");
    assert_eq!(a["max_level"], "preventive");
    near(a["time_s"]["preventive"].as_f64(), 66.096);
    assert_eq!(a["first_s"]["corrective"], serde_json::Value::Null);
    // 250 m apart: no alert
    assert_eq!(west_alerts(&daa_pass(250.0, "()")), None);
    // the spheres instead (R_p = 20 m, never entered 100 m apart): none
    let spheres = daa_pass(100.0, "(well_clear: false)");
    assert_eq!(west_alerts(&spheres), None);
    assert!(spheres["applied"]["well_clear_m"].is_null());
    // a level's own cylinder: a narrower warning volume is entered later
    let narrow = daa_pass(
        100.0,
        "(warning: (well_clear: (horizontal_m: 600, vertical_m: 137.16)))",
    );
    let a = west_alerts(&narrow).unwrap();
    near(
        a["first_s"]["warning"].as_f64(),
        (12_000.0 - 600.0) / 200.0 - 25.0,
    );
}

#[test]
fn bad_well_clear_alerting_is_refused_naming_the_field() {
    let parse = |verify: &str, alerting: &str| {
        let text = format!(
            r#"(name: "x", dt_s: 0.1, duration_s: 1.0, verify: ({verify}), alerting: {alerting},
                uavs: [(name: "a", position_m: (0, 0, 0), speed_mps: 50, heading_deg: 0,
                        flight_path_deg: 0, radius_m: 10)])"#
        );
        pn_avoid::scene::parse("x.ron", &text)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let daa = "well_clear: (horizontal_m: 1219.2, vertical_m: 137.16)";
    let one = "(horizontal_m: 100, vertical_m: 10)";
    for (verify, alerting, want) in [
        ("", "(well_clear: true)", "`preventive.well_clear`: needed"),
        (
            "",
            &format!("(preventive: (well_clear: {one}))"),
            "`corrective.well_clear`: needed",
        ),
        (
            daa,
            &format!("(well_clear: false, warning: (well_clear: {one}))"),
            "`warning.well_clear`: set while alerting.well_clear is false",
        ),
        (
            daa,
            "(warning: (well_clear: (horizontal_m: 5000, vertical_m: 10)))",
            "`warning.well_clear.horizontal_m`: 5000 exceeds corrective.well_clear.horizontal_m",
        ),
        (
            daa,
            "(corrective: (well_clear: (horizontal_m: 1000, vertical_m: 500)))",
            "`corrective.well_clear.vertical_m`: 500 exceeds preventive.well_clear.vertical_m",
        ),
        (
            daa,
            "(preventive: (well_clear: (horizontal_m: -1, vertical_m: 500)))",
            "`preventive.well_clear.horizontal_m`: must be in (0, 1e5] m",
        ),
        (
            daa,
            "(warning: (well_clear: (horizontal_m: 100)))",
            "missing field named `vertical_m`",
        ),
    ] {
        let err = parse(verify, alerting);
        assert!(err.contains(want), "{alerting}: {err}");
    }
}
