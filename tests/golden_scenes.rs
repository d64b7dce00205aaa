//! Golden regression, as DAIDALUS keeps golden outputs: for every committed
//! scene, its key figures — steps, collisions, the closest encounter, and
//! per UAV the peak overload, saturated steps, manoeuvres, goal and final
//! state, rounded — are compared with `tests/golden/<scene>.txt`. Every
//! change of behaviour then shows in the diff of those files and is made
//! deliberately: rerun with `PN_AVOID_BLESS=1` to write them anew.
//!
//! Sweep scenes list no bodies: their first 20 encounters' figures are
//! kept instead.
//!
//! Rounding: clearances and distances to the millimetre, times to the
//! millisecond, overloads to 10⁻⁴ g, angles to 10⁻³ degrees, positions to
//! the centimetre. The figures are deterministic (`determinism_threads.rs`),
//! so a difference is a change, not noise.

use std::fmt::Write;
use std::path::Path;

fn figures(scene_file: &str) -> String {
    let path = Path::new("scenes").join(scene_file);
    let scene = pn_avoid::scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut out = String::new();
    if let Some(sweep) = &scene.sweep {
        writeln!(out, "sweep {} (first 20 runs, seed 1)", scene.name).unwrap();
        for i in 0..20 {
            let r = pn_avoid::sweep::run_one(&scene, sweep, 1, i);
            writeln!(
                out,
                "run {i} {} {} {} N {:.4} in_bounds {} {} clearance {:.3} peak {:.4} sat {} completion {:.3}",
                r.maneuvered,
                r.plane,
                r.side,
                r.gain_n,
                r.inside_bounds,
                r.verdict,
                r.min_clearance_m,
                r.peak_overload_g,
                r.saturated_steps,
                r.completion_s
            )
            .unwrap();
        }
        return out;
    }
    let s = pn_avoid::run::run(&scene, |_, _| {});
    writeln!(
        out,
        "scene {} steps {} t_end {:.3} collisions {} encounters {} rejected {}",
        s.scene,
        s.steps,
        s.t_end_s,
        s.collisions,
        s.encounters.len(),
        s.rejected.len()
    )
    .unwrap();
    if let Some(w) = s
        .encounters
        .iter()
        .min_by(|a, b| a.min_clearance_m.total_cmp(&b.min_clearance_m))
    {
        writeln!(
            out,
            "closest {} {} clearance {:.3} at {:.3} {}",
            w.uav, w.other, w.min_clearance_m, w.time_s, w.verdict
        )
        .unwrap();
    }
    for e in s.encounters.iter().filter(|e| e.verdict == "collision") {
        writeln!(
            out,
            "collision {} {} clearance {:.3} at {:.3}",
            e.uav, e.other, e.min_clearance_m, e.time_s
        )
        .unwrap();
    }
    for u in &s.uavs {
        let p = u.final_position_m;
        writeln!(
            out,
            "uav {} peak {:.4} sat {} manoeuvres {} goal {:?} final ({:.2}, {:.2}, {:.2}) psi {:.3} phi {:.3} v {:.3}",
            u.name,
            u.peak_overload_g,
            u.saturated_steps,
            u.maneuvers.len(),
            u.reached_goal,
            p[0],
            p[1],
            p[2],
            u.final_heading_deg,
            u.final_flight_path_deg,
            u.final_speed_mps
        )
        .unwrap();
    }
    out
}

fn check(scene_file: &str) {
    let got = figures(scene_file);
    // a JSON scene shares its RON twin's golden file: the same figures
    let golden =
        Path::new("tests/golden").join(scene_file.replace(".ron", ".txt").replace(".json", ".txt"));
    if std::env::var_os("PN_AVOID_BLESS").is_some() {
        std::fs::create_dir_all("tests/golden").unwrap();
        std::fs::write(&golden, &got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&golden).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (write it with PN_AVOID_BLESS=1 cargo test --release --test golden_scenes)",
            golden.display()
        )
    });
    if got != want {
        let diffs: Vec<String> = want
            .lines()
            .zip(got.lines())
            .filter(|(a, b)| a != b)
            .take(10)
            .map(|(a, b)| format!("  golden: {a}\n  now:    {b}"))
            .collect();
        panic!(
            "{scene_file}: the key figures changed ({} lines golden, {} now); first differences:\n{}\n\
             if the change is deliberate, rerun with PN_AVOID_BLESS=1 and commit the diff",
            want.lines().count(),
            got.lines().count(),
            diffs.join("\n")
        );
    }
}

/// Every committed scene has its golden test here.
#[test]
fn every_committed_scene_has_a_golden_file() {
    let mut scenes: Vec<String> = std::fs::read_dir("scenes")
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".ron") || n.ends_with(".json"))
        .collect();
    scenes.sort();
    let source = std::fs::read_to_string(file!()).unwrap();
    for s in scenes {
        assert!(
            source.contains(&format!("check(\"{s}\")")),
            "scenes/{s} has no golden test"
        );
    }
}

#[test]
fn paper_n2_6() {
    check("paper_n2_6.ron");
}

#[test]
fn paper_n165() {
    check("paper_n165.ron");
}

#[test]
fn moving_obstacle() {
    check("moving_obstacle.ron");
}

#[test]
fn head_on() {
    check("head_on.ron");
}

#[test]
fn ring_64() {
    check("ring_64.ron");
}

#[test]
fn grids_head_on() {
    check("grids_head_on.ron");
}

#[test]
fn crossing_flows_1000() {
    check("crossing_flows_1000.ron");
}

#[test]
fn crossing_flows_10000() {
    check("crossing_flows_10000.ron");
}

#[test]
fn sphere_1000() {
    check("sphere_1000.ron");
}

#[test]
fn sweep_single() {
    check("sweep_single.ron");
}

#[test]
fn sweep_outside() {
    check("sweep_outside.ron");
}

#[test]
fn intruder() {
    check("intruder.ron");
}

#[test]
fn head_on_json() {
    check("head_on.json");
}

#[test]
fn timed_events() {
    check("timed_events.ron");
}
