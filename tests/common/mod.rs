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
