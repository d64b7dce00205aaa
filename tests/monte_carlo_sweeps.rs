//! Monte Carlo sweeps through the plugin, certified by the verifier.
//!
//! * Inside the guaranteed envelope (`scenes/sweep_single.ron`: a threat
//!   sensed from the start, N drawn inside [N_min, N_max] of the encounter
//!   when the manoeuvre starts): 1 000 random single encounters, still and
//!   moving obstacles, both planes — zero collisions and zero overload
//!   violations (no step with the command saturated).
//! * The 9 runs of the 100 000-run long sweep that once saturated or never
//!   completed (passes over the centre): clean.
//! * Outside it (`scenes/sweep_outside.ron`: N from below N_min to past
//!   N_max, the threat sensed late): the outcomes are counted and printed,
//!   not asserted away; the counts must add up.
//! * Sharding: shards merged by `pn-avoid merge` give byte for byte the
//!   files one unsharded run writes, and the thread count changes nothing.

use std::path::{Path, PathBuf};
use std::process::Command;

use pn_avoid::sweep::{aggregate, run_many};

const BIN: &str = env!("CARGO_BIN_EXE_pn-avoid");

fn pool() {
    bevy_tasks::ComputeTaskPool::get_or_init(|| {
        bevy_tasks::TaskPoolBuilder::new().num_threads(1).build()
    });
}

/// Runs 0..runs of a scene's sweep (seed 1, two threads): the records and
/// their aggregate.
fn sweep_runs(
    path: &str,
    runs: u64,
) -> (Vec<pn_avoid::sweep::RunRecord>, pn_avoid::sweep::Aggregate) {
    pool();
    let scene = pn_avoid::scene::load(Path::new(path)).unwrap();
    let sweep = scene.sweep.clone().unwrap();
    let indices: Vec<u64> = (0..runs).collect();
    let records = run_many(&scene, &sweep, 1, &indices, 2, |_| {});
    let a = aggregate(&scene.name, 1, &records);
    (records, a)
}

#[test]
fn one_thousand_encounters_inside_the_bounds_never_collide_nor_saturate() {
    let (_, a) = sweep_runs("scenes/sweep_single.ron", 1000);
    println!("{}", serde_json::to_string_pretty(&a).unwrap());
    assert_eq!(a.runs, 1000);
    assert_eq!(
        a.all.no_maneuver, 0,
        "every encounter is on a collision course"
    );
    assert_eq!(a.outside_bounds.runs, 0, "N drawn inside the bounds");
    assert_eq!(a.all.collisions, 0, "verifier found collisions");
    // 0 of 1 000 bounds the rate below 0.38 % at 95 %
    assert_eq!(a.collision_rate_95[0], 0.0);
    assert!(
        (a.collision_rate_95[1] - 0.003_827).abs() < 1e-5,
        "{:?}",
        a.collision_rate_95
    );
    assert_eq!(
        a.clearance_histogram_edges.len(),
        a.clearance_histogram.len()
    );
    assert_eq!(a.clearance_histogram_edges[0], None);
    assert_eq!(a.clearance_histogram_edges[1], Some(0.0));
    assert_eq!(a.all.overload_violations, 0, "saturated commands");
    assert_eq!(a.all.not_converged, 0);
    // coverage: both planes, still and moving obstacles
    assert!(
        a.horizontal >= 200 && a.vertical >= 200,
        "{} / {}",
        a.horizontal,
        a.vertical
    );
    assert!(
        (300..=700).contains(&a.moving_obstacle),
        "{}",
        a.moving_obstacle
    );
    // every pass outside R_p, at least by the margin aimed for (0.5 %) less
    // one step's graze (dt 0.01 s at up to 300 m/s: millimetres, at most
    // 1e-4 R_p here); the README's 0.00500 R_p
    let worst = a.min_clearance_fraction.min.unwrap();
    assert!(worst >= 0.005 - 1e-4, "worst clearance {worst} R_p");
}

/// The 9 runs of the documented long sweep (`--runs 100000 --seed 11`) that
/// saturated (22157 … 91026) or never completed (3227, 48123, 51671) while
/// the vertical tangent was the paper's everywhere: vertical passes under or
/// over the centre, where the plane rOZ swings. Taken in the plane of the
/// relative motion inside the footprint, each is clean.
#[test]
fn the_long_sweeps_passes_over_the_centre_are_clean() {
    pool();
    let scene = pn_avoid::scene::load(Path::new("scenes/sweep_single.ron")).unwrap();
    let sweep = scene.sweep.clone().unwrap();
    let indices = [22157, 27695, 57975, 72346, 82258, 91026, 3227, 48123, 51671];
    let records = run_many(&scene, &sweep, 11, &indices, 2, |_| {});
    let a = aggregate(&scene.name, 11, &records);
    assert_eq!(a.runs, 9);
    assert_eq!(a.vertical, 9, "all vertical manoeuvres");
    assert_eq!(a.outside_bounds.runs, 0, "N drawn inside the bounds");
    assert_eq!(a.all.collisions, 0);
    assert_eq!(a.all.overload_violations, 0, "saturated commands");
    assert_eq!(a.all.not_converged, 0, "manoeuvres that never completed");
    let worst = a.min_clearance_fraction.min.unwrap();
    assert!(worst >= 0.005 - 1e-4, "worst clearance {worst} R_p");
}

#[test]
fn outside_the_envelope_outcomes_are_counted() {
    let (records, a) = sweep_runs("scenes/sweep_outside.ron", 300);
    for (what, c) in [("inside", &a.inside_bounds), ("outside", &a.outside_bounds)] {
        println!(
            "{what:>8}: {} runs, {} collisions, {} overload violations, {} not converged, {} without manoeuvre",
            c.runs, c.collisions, c.overload_violations, c.not_converged, c.no_maneuver
        );
    }
    assert_eq!(a.inside_bounds.runs + a.outside_bounds.runs, 300);
    assert_eq!(
        a.all.collisions,
        records.iter().filter(|r| r.verdict == "collision").count() as u64
    );
    assert_eq!(a.clearance_histogram.iter().sum::<u64>(), 300);
    // a collision is exactly a negative clearance
    for r in &records {
        assert_eq!(
            r.verdict == "collision",
            r.min_clearance_m < 0.0,
            "run {}",
            r.index
        );
    }
}

fn sweep_cli(args: &[&str], out: &Path) {
    let o = Command::new(BIN)
        .args(["sweep", "scenes/sweep_single.ron", "--no-plots", "--out"])
        .arg(out)
        .args(args)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn shards_merge_into_the_one_machine_result() {
    let dir = std::env::temp_dir().join(format!("pn_avoid_shards_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let whole = dir.join("whole");
    sweep_cli(&["--runs", "30", "--seed", "5", "--threads", "2"], &whole);
    let one_thread = dir.join("one_thread");
    sweep_cli(
        &["--runs", "30", "--seed", "5", "--threads", "1"],
        &one_thread,
    );
    let mut shards = vec![];
    for i in 0..3 {
        let d = dir.join(format!("shard{i}"));
        sweep_cli(
            &["--runs", "30", "--seed", "5", "--shard", &format!("{i}/3")],
            &d,
        );
        shards.push(d);
    }
    // a Slurm array task (the array need not start at 0) is its shard
    let slurm = dir.join("slurm");
    let o = Command::new(BIN)
        .args(["sweep", "scenes/sweep_single.ron", "--no-plots", "--out"])
        .arg(&slurm)
        .args(["--runs", "30", "--seed", "5", "--shard", "slurm"])
        .env("SLURM_ARRAY_TASK_ID", "5")
        .env("SLURM_ARRAY_TASK_MIN", "4")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .env("SLURM_ARRAY_TASK_STEP", "1")
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for f in ["sweep.json", "runs.csv"] {
        assert_eq!(
            std::fs::read(slurm.join(f)).unwrap(),
            std::fs::read(shards[1].join(f)).unwrap(),
            "{f}: the Slurm task differs from shard 1/3"
        );
    }
    for (id, step, says) in [
        (None, None, "SLURM_ARRAY_TASK_ID is not set"),
        (Some("7"), None, "outside the array"),
        (Some("5"), Some("2"), "contiguous array"),
    ] {
        let mut c = Command::new(BIN);
        c.args(["sweep", "scenes/sweep_single.ron", "--no-plots", "--out"])
            .arg(dir.join("slurm_bad"))
            .args(["--runs", "30", "--shard", "slurm"])
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env("SLURM_ARRAY_TASK_MIN", "4")
            .env("SLURM_ARRAY_TASK_COUNT", "3");
        if let Some(id) = id {
            c.env("SLURM_ARRAY_TASK_ID", id);
        }
        if let Some(step) = step {
            c.env("SLURM_ARRAY_TASK_STEP", step);
        }
        let o = c.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(says), "{err}");
    }
    let merged = dir.join("merged");
    let o = Command::new(BIN)
        .arg("merge")
        .args(&shards)
        .args(["--no-plots", "--out"])
        .arg(&merged)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for f in ["sweep.json", "runs.csv"] {
        let a = std::fs::read(whole.join(f)).unwrap();
        assert_eq!(
            a,
            std::fs::read(merged.join(f)).unwrap(),
            "{f}: merged differs"
        );
        assert_eq!(
            a,
            std::fs::read(one_thread.join(f)).unwrap(),
            "{f}: threads differ"
        );
    }
    // shards of different sweeps do not merge
    let other = dir.join("other");
    sweep_cli(&["--runs", "30", "--seed", "6", "--shard", "0/3"], &other);
    let o = Command::new(BIN)
        .arg("merge")
        .args([&shards[1], &other])
        .args(["--no-plots", "--out"])
        .arg(dir.join("bad"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different sweeps"));
    merge_refuses_what_it_cannot_trust(&dir, &shards);
    // bad usage
    for args in [
        vec!["--runs", "0"],
        vec!["--runs", "10", "--shard", "3/3"],
        vec!["--runs", "10", "--shard", "x"],
    ] {
        let o = Command::new(BIN)
            .args(["sweep", "scenes/sweep_single.ron", "--out"])
            .arg(dir.join("bad"))
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
    let o = Command::new(BIN)
        .args(["sweep", "scenes/head_on.ron", "--runs", "3", "--out"])
        .arg(dir.join("bad"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no `sweep` section"));
    let _ = std::fs::remove_dir_all(&dir);
}

fn merge_cli(shards: &[&Path], out: &Path, extra: &[&str]) -> (Option<i32>, String) {
    let o = Command::new(BIN)
        .arg("merge")
        .args(shards)
        .args(["--no-plots", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Rows that this program cannot have written, a scene of the same name
/// but other content, a missing shard, `--out` on a shard: refused (or,
/// for the missing shard with `--allow-partial`, marked).
fn merge_refuses_what_it_cannot_trust(dir: &Path, shards: &[PathBuf]) {
    let bad = dir.join("bad_merge");
    // a forged row in a copy of shard 1
    let forge = |name: &str, edit: &dyn Fn(&str) -> String| {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::copy(shards[1].join("sweep.json"), d.join("sweep.json")).unwrap();
        let csv = std::fs::read_to_string(shards[1].join("runs.csv")).unwrap();
        std::fs::write(d.join("runs.csv"), edit(&csv)).unwrap();
        d
    };
    let second_row = |csv: &str, f: &dyn Fn(Vec<String>) -> Vec<String>| {
        let mut lines: Vec<String> = csv.lines().map(String::from).collect();
        let fields: Vec<String> = lines[1].split(',').map(String::from).collect();
        lines[1] = f(fields).join(",");
        lines.join("\n") + "\n"
    };
    type Edit = Box<dyn Fn(Vec<String>) -> Vec<String>>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "verdict",
            Box::new(|mut f| {
                f[15] = "fine".into();
                f
            }),
            "unknown verdict",
        ),
        (
            "contradiction",
            Box::new(|mut f| {
                f[15] = "clear_miss".into();
                f[16] = "-500".into();
                f
            }),
            "contradicts",
        ),
        (
            "nan",
            Box::new(|mut f| {
                f[1] = "NaN".into();
                f
            }),
            "finite",
        ),
        (
            "beyond",
            Box::new(|mut f| {
                f[0] = "999".into();
                f
            }),
            "beyond",
        ),
    ];
    for (name, edit, needle) in &cases {
        let d = forge(name, &|csv: &str| second_row(csv, edit));
        let (code, err) = merge_cli(&[&shards[0], &d, &shards[2]], &bad, &[]);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(err.contains(needle), "{name}: {err}");
    }
    // same name and seed, other content: the fingerprint differs
    let d = dir.join("other_scene");
    std::fs::create_dir_all(&d).unwrap();
    let json = std::fs::read_to_string(shards[1].join("sweep.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let print = v["scene_fingerprint"].as_str().unwrap().to_string();
    assert_eq!(print.len(), 16, "{print}");
    std::fs::write(
        d.join("sweep.json"),
        json.replace(&print, "0123456789abcdef"),
    )
    .unwrap();
    std::fs::copy(shards[1].join("runs.csv"), d.join("runs.csv")).unwrap();
    let (code, err) = merge_cli(&[&shards[0], &d, &shards[2]], &bad, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("different sweeps"), "{err}");
    // a missing shard: refused, or marked partial
    let (code, err) = merge_cli(&[&shards[0], &shards[2]], &bad, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("missing"), "{err}");
    let (code, err) = merge_cli(&[&shards[0], &shards[2]], &bad, &["--allow-partial"]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(bad.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(v["runs_missing"], 10);
    // --out on a shard's own folder
    let before = std::fs::read(shards[0].join("runs.csv")).unwrap();
    let (code, err) = merge_cli(&[&shards[0], &shards[1], &shards[2]], &shards[0], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("refusing to overwrite"), "{err}");
    assert_eq!(std::fs::read(shards[0].join("runs.csv")).unwrap(), before);
}
