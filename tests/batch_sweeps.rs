//! `pn-avoid batch`: a sweep over whole scenes. Each run's record is the
//! key figures `run` gives for the same scene and overrides; shards merge
//! into the unsharded result byte for byte, whatever the thread count;
//! bad batches get exit 2 and a message naming what is wrong.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_pn-avoid");

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pn_avoid_batch_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn pn(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A small generated scene: 8 UAVs on a ring and 3 obstacles.
fn ring(d: &Path) -> PathBuf {
    let f = d.join("ring.ron");
    std::fs::write(
        &f,
        r#"(name: "ring", dt_s: 0.05, duration_s: 60.0, until_goals: true,
            generators: [Ring(uavs: 8, radius_m: 1500.0, speed_mps: 60.0, seed: 1, jitter: 0.1),
                         Obstacles(count: 3, seed: 2, min_m: (-600, -600, -50), max_m: (600, 600, 50),
                                   radius_m: (20, 40), speed_mps: (1, 5), horizontal: true)])"#,
    )
    .unwrap();
    f
}

/// A second one: 12 UAVs on a sphere.
fn sphere(d: &Path) -> PathBuf {
    let f = d.join("sphere.ron");
    std::fs::write(
        &f,
        r#"(name: "sphere", dt_s: 0.05, duration_s: 60.0, until_goals: true,
            generators: [Sphere(uavs: 12, radius_m: 1500.0, speed_mps: 60.0, seed: 1, jitter: 0.1)])"#,
    )
    .unwrap();
    f
}

/// A batch's exit code says whether a run collided: 1 when one did.
fn check_exit(o: &Output, out: &Path) {
    let err = String::from_utf8_lossy(&o.stderr);
    let collided = rows(out).iter().any(|r| r[4].parse::<u64>().unwrap() > 0);
    assert_eq!(o.status.code(), Some(i32::from(collided)), "{err}");
}

fn rows(out: &Path) -> Vec<csv::StringRecord> {
    csv::Reader::from_path(out.join("runs.csv"))
        .unwrap()
        .records()
        .map(Result::unwrap)
        .collect()
}

#[test]
fn each_record_is_the_run_of_its_scene_and_overrides() {
    let d = dir("records");
    let (ring, sphere) = (ring(&d), sphere(&d));
    let out = d.join("b");
    let o = pn(&[
        "batch",
        s(&ring),
        s(&sphere),
        "--seeds",
        "4..6",
        "--vary",
        "guidance.max_overload_g=2|4",
        "--out",
        s(&out),
    ]);
    check_exit(&o, &out);
    let r = rows(&out);
    assert_eq!(r.len(), 2 * 3 * 2);
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("batch.json")).unwrap()).unwrap();
    assert_eq!(meta["runs_requested"], 12);
    assert_eq!(meta["aggregate"]["runs"], 12);
    // every run against `run` with the same overrides
    for row in &r {
        let scene = &row[1];
        let (seed, set) = (&row[2], &row[3]);
        let one = d.join(format!("one_{}", &row[0]));
        let o = pn(&[
            "run",
            scene,
            "--no-plots",
            "--out",
            s(&one),
            "--seed",
            seed,
            "--set",
            set,
        ]);
        assert_ne!(
            o.status.code(),
            Some(2),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(one.join("summary.json")).unwrap())
                .unwrap();
        let k = &v["key"];
        assert_eq!(
            row[4].parse::<u64>().unwrap(),
            k["collisions"].as_u64().unwrap()
        );
        assert_eq!(
            row[6].parse::<u64>().unwrap(),
            k["encounters"].as_u64().unwrap()
        );
        // (within an ulp or two: serde_json's default float parsing is
        // not correctly rounded; the CSV's is)
        let (a, b) = (
            row[7].parse::<f64>().unwrap(),
            k["closest"]["min_clearance_m"].as_f64().unwrap(),
        );
        assert!((a - b).abs() <= 4.0 * f64::EPSILON * a.abs(), "{a} {b}");
        assert_eq!(
            row[13].parse::<u64>().unwrap(),
            v["steps"].as_u64().unwrap()
        );
    }
    // the seeds change the generated scenes
    let ring_rows: Vec<_> = r.iter().filter(|row| &row[1] == s(&ring)).collect();
    assert_eq!(ring_rows.len(), 6);
    assert!(ring_rows.windows(2).any(|w| w[0][7] != w[1][7]));
}

#[test]
fn shards_merge_into_the_whole_whatever_the_threads() {
    let d = dir("shards");
    let ring = ring(&d);
    let base = [
        "batch",
        s(&ring),
        "--seeds",
        "1..4",
        "--vary",
        "guidance.gain=Fixed(3)|FromBounds(0.5)",
    ];
    let with = |extra: &[&str], out: &Path| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(extra);
        a.extend(["--out", s(out)]);
        check_exit(&pn(&a), out);
    };
    let (whole, s0, s1, merged, one) = (
        d.join("whole"),
        d.join("s0"),
        d.join("s1"),
        d.join("merged"),
        d.join("one"),
    );
    with(&[], &whole);
    with(&["--threads", "1"], &one);
    with(&["--shard", "0/2"], &s0);
    with(&["--shard", "1/2"], &s1);
    let read = |p: &Path| std::fs::read_to_string(p.join("runs.csv")).unwrap();
    assert_eq!(read(&whole), read(&one));
    assert_eq!(rows(&s0).len() + rows(&s1).len(), 8);
    // a shard alone is not the whole batch
    let o = pn(&["merge", s(&s0), "--out", s(&merged)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("4 missing"));
    let o = pn(&["merge", s(&s0), s(&s1), "--out", s(&merged)]);
    check_exit(&o, &merged);
    assert_eq!(read(&merged), read(&whole));
    // shards of another batch do not merge
    let other = d.join("other");
    let o = pn(&[
        "batch",
        s(&ring),
        "--seeds",
        "1..4",
        "--shard",
        "1/2",
        "--out",
        s(&other),
    ]);
    check_exit(&o, &other);
    let o = pn(&["merge", s(&s0), s(&other), "--out", s(&d.join("m2"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different batches"));
}

#[test]
fn bad_batches_get_exit_2_and_say_why() {
    let d = dir("bad");
    let out = d.join("o");
    for (args, says) in [
        (
            vec!["scenes/head_on.ron", "--seeds", "5..3"],
            "above the last",
        ),
        (vec!["scenes/head_on.ron", "--seeds", "1-3"], "FIRST..LAST"),
        (vec!["scenes/head_on.ron", "--vary", "dt_s"], "PATH=V1|V2"),
        (
            vec!["scenes/head_on.ron", "--vary", "guidance.gian=1|2"],
            "unknown field `gian`",
        ),
        (
            vec!["scenes/head_on.ron", "--seeds", "1..2"],
            "no generators",
        ),
        (vec!["scenes/nowhere.ron"], "nowhere.ron"),
        (vec!["scenes/head_on.ron", "--shard", "2/2"], "--shard"),
        (
            vec!["scenes/head_on.ron", "--seeds", "0..18446744073709551615"],
            "runs",
        ),
    ] {
        let mut a = vec!["batch"];
        a.extend(args.iter().copied());
        a.extend(["--out", s(&out)]);
        let o = pn(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
