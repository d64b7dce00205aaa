//! Helpers shared by the integration tests that run the CLI.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The CLI under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_pn-avoid");

/// A fresh scratch directory for test file `test`'s `name` (one per
/// process, removed first if it exists).
pub fn tmp(test: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pn_avoid_{test}_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `pn-avoid run SCENE --no-plots ARGS… --set SET… --out OUT`, which must
/// exit with one of `codes`; its summary.json.
pub fn run_scene(
    scene: &str,
    args: &[&str],
    sets: &[&str],
    out: &Path,
    codes: &[i32],
) -> serde_json::Value {
    let mut c = Command::new(BIN);
    c.args(["run", scene, "--no-plots"]).args(args);
    for s in sets {
        c.args(["--set", s]);
    }
    let o = c.arg("--out").arg(out).output().unwrap();
    assert!(
        o.status.code().is_some_and(|k| codes.contains(&k)),
        "{scene}: exit {:?}\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// A scene of two UAVs that do not avoid, head-on along x at 100 m/s
/// each from ±`x0` m, `dz` m apart vertically (radius 10 m, dt 0.05 s,
/// `duration` s), with the further top-level `sections` (RON, each ending
/// in a comma).
pub fn head_on_pass(x0: f64, dz: f64, duration: f64, sections: &str) -> String {
    format!(
        r#"(name: "pass", dt_s: 0.05, duration_s: {duration:?}, {sections}
            uavs: [
              (name: "west", position_m: (-{x0:?}, 0, 0), speed_mps: 100, heading_deg: 0,
               flight_path_deg: 0, radius_m: 10, avoids: false),
              (name: "east", position_m: ({x0:?}, 0, {dz:?}), speed_mps: 100, heading_deg: 180,
               flight_path_deg: 0, radius_m: 10, avoids: false),
            ])"#
    )
}

/// A world with the plugin's systems installed under `cfg`, and its
/// schedule.
pub fn world_with(
    cfg: pn_avoid::sim::SimConfig,
) -> (bevy_ecs::world::World, bevy_ecs::schedule::Schedule) {
    let mut world = bevy_ecs::world::World::new();
    let mut schedule = bevy_ecs::schedule::Schedule::default();
    pn_avoid::sim::install(&mut world, &mut schedule, cfg).unwrap();
    (world, schedule)
}
