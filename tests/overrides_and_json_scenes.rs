//! `run --set` and `--seed` give the summary of the same edit made in the
//! file; a JSON scene gives its RON twin's summary; the provenance block
//! records what was run, and the scene it holds runs again to the same
//! summary; bad overrides get exit 2 and a message naming the field.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_pn-avoid");

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pn_avoid_overrides_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(scene: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(BIN)
        .arg("run")
        .arg(scene)
        .args(["--no-plots", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

/// The summary of a successful run, without the provenance (which names
/// the file and the wall time).
fn summary(scene: &Path, out: &Path, extra: &[&str]) -> (Value, Value) {
    let o = run(scene, out, extra);
    assert!(
        o.status.success(),
        "{}: {}",
        scene.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    let mut v: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let p = v["provenance"].take();
    (v, p)
}

#[test]
fn set_gives_the_summary_of_the_edited_file() {
    let d = dir("set");
    let original = std::fs::read_to_string("scenes/head_on.ron").unwrap();
    let edited = original
        .replace(
            "guidance: (max_overload_g: 3.0,",
            "guidance: (gain: Fixed(3), max_overload_g: 3.0,",
        )
        .replace(
            "(name: \"east\", position_m: (3000.0, 0.0, 0.0), speed_mps: 100.0",
            "(name: \"east\", position_m: (3000.0, 0.0, 0.0), speed_mps: 90.0",
        );
    assert_ne!(edited, original);
    let file = d.join("edited.ron");
    std::fs::write(&file, &edited).unwrap();
    let (by_file, _) = summary(&file, &d.join("a"), &[]);
    let (by_set, prov) = summary(
        Path::new("scenes/head_on.ron"),
        &d.join("b"),
        &[
            "--set",
            "guidance.gain=Fixed(3)",
            "--set",
            "uavs.east.speed_mps=90",
        ],
    );
    assert_eq!(by_file, by_set);
    let (plain, _) = summary(Path::new("scenes/head_on.ron"), &d.join("c"), &[]);
    assert_ne!(plain, by_set, "the overrides changed nothing");
    assert_eq!(
        prov["overrides"],
        serde_json::json!(["guidance.gain=Fixed(3)", "uavs.east.speed_mps=90"])
    );
    assert_eq!(
        prov["scene"]["guidance"]["gain"],
        serde_json::json!({"Fixed": 3.0})
    );
    assert_eq!(prov["scene"]["uavs"][1]["speed_mps"], 90.0);
    assert_eq!(prov["config"]["dt_s"], 0.02);
    assert_eq!(prov["config"]["horizon_s"], 60.0, "the default filled in");
}

#[test]
fn a_json_scene_runs_as_its_ron_twin() {
    let d = dir("json");
    let (ron, _) = summary(Path::new("scenes/head_on.ron"), &d.join("a"), &[]);
    let (json, prov) = summary(Path::new("scenes/head_on.json"), &d.join("b"), &[]);
    assert_eq!(ron, json);
    assert_eq!(prov["scene_file"], "scenes/head_on.json");
}

#[test]
fn the_provenance_scene_runs_again_to_the_same_summary() {
    let d = dir("again");
    let scene = d.join("ring.ron");
    std::fs::write(
        &scene,
        r#"(name: "ring", dt_s: 0.05, duration_s: 60.0, until_goals: true,
            generators: [Ring(uavs: 6, radius_m: 1500.0, speed_mps: 60.0, seed: 1, jitter: 0.1),
                         Obstacles(count: 3, seed: 2, min_m: (-600, -600, -50), max_m: (600, 600, 50),
                                   radius_m: (20, 40), speed_mps: (1, 5), horizontal: true)])"#,
    )
    .unwrap();
    let (first, prov) = summary(&scene, &d.join("a"), &["--seed", "7", "--set", "dt_s=0.04"]);
    assert_eq!(prov["seed_override"], 7);
    assert_eq!(prov["seeds"], serde_json::json!([7, 8]));
    assert_eq!(prov["config"]["dt_s"], 0.04);
    assert_eq!(prov["scene_sha256"].as_str().unwrap().len(), 64);
    let resolved = d.join("resolved.json");
    std::fs::write(
        &resolved,
        serde_json::to_string_pretty(&prov["scene"]).unwrap(),
    )
    .unwrap();
    let (again, prov2) = summary(&resolved, &d.join("b"), &[]);
    assert_eq!(first, again);
    assert_eq!(prov2["seeds"], serde_json::json!([7, 8]));
    // and --seed is the edit of each generator's seed in the file
    let text = std::fs::read_to_string(&scene)
        .unwrap()
        .replace("seed: 1,", "seed: 7,")
        .replace("seed: 2,", "seed: 8,")
        .replace("dt_s: 0.05", "dt_s: 0.04");
    let edited = d.join("edited.ron");
    std::fs::write(&edited, text).unwrap();
    let (by_file, _) = summary(&edited, &d.join("c"), &[]);
    assert_eq!(first, by_file);
    let (other_seed, _) = summary(&scene, &d.join("d"), &["--seed", "8", "--set", "dt_s=0.04"]);
    assert_ne!(first, other_seed, "the seed changed nothing");
}

#[test]
fn bad_overrides_get_exit_2_and_name_the_field() {
    let d = dir("bad");
    let head_on = Path::new("scenes/head_on.ron");
    for (args, says) in [
        (
            vec!["--set", "guidance.max_overload_g=-1"],
            "max_overload_g",
        ),
        (
            vec!["--set", "guidance.gian=Fixed(3)"],
            "unknown field `gian`",
        ),
        (
            vec!["--set", "uavs.north.speed_mps=1"],
            "no item named `north`",
        ),
        (vec!["--set", "dt_s"], "PATH=VALUE"),
        (vec!["--set", "dt_s=fast"], "dt_s=fast"),
        (vec!["--set", "uavs.0.speed_mps=inf"], "not a finite number"),
        (vec!["--seed", "3"], "no generators"),
        (vec!["--seed", "x"], "--seed"),
    ] {
        let o = run(head_on, &d.join("o"), &args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    // a JSON scene's errors name the line and the column
    let bad = d.join("bad.json");
    std::fs::write(&bad, "{\n  \"name\": \"x\",\n  \"dt_s\": \"fast\"\n}").unwrap();
    let o = run(&bad, &d.join("o"), &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("bad.json:3:"), "{err}");
    // check takes the same overrides
    let o = Command::new(BIN)
        .args(["check", "scenes/head_on.ron", "--set", "uavs.0.radius_m=-5"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("radius_m"), "{err}");
}
