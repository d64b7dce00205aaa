//! Monte Carlo sweeps through the plugin, certified by the verifier.
//!
//! * Inside the guaranteed envelope (`scenes/sweep_single.ron`: a threat
//!   sensed from the start, N drawn inside [N_min, N_max] of the encounter
//!   when the manoeuvre starts): 1 000 random single encounters, still and
//!   moving obstacles, both planes — zero collisions and zero overload
//!   violations (no step with the command saturated).
//! * Outside it (`scenes/sweep_outside.ron`: N from below N_min to past
//!   N_max, the threat sensed late): the outcomes are counted and printed,
//!   not asserted away; the counts must add up.
//! * Sharding: shards merged by `pn-avoid merge` give byte for byte the
//!   files one unsharded run writes, and the thread count changes nothing.

use std::path::Path;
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
