//! Every class of bad input the trust issue found, through the CLI as a
//! user meets it: exit code 2, a message naming the file and field (or the
//! option), no panic, in bounded time; and the outputs: names that are
//! paths or carry CSV syntax stay inside `--out` and in their field, an
//! input is never overwritten, an unwritable output is found before the
//! run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_pn-avoid");

/// A fresh directory of this test's own under the target directory.
fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_bad_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the CLI; asserts it ends within `limit` and did not panic.
fn pn(args: &[&str], limit: Duration) -> Output {
    let t = Instant::now();
    let out = Command::new(BIN).args(args).output().unwrap();
    assert!(t.elapsed() < limit, "{args:?} took {:?}", t.elapsed());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    out
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn expect_refused(args: &[&str], needles: &[&str]) {
    let o = pn(args, Duration::from_secs(20));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: `{n}` not in: {e}");
    }
}

const UAV: &str = "(name: \"u\", position_m: (0, 0, 0), speed_mps: 50, heading_deg: 0,
                    flight_path_deg: 0, radius_m: 1, goal_m: (1000, 0, 0))";

fn write_scene(dir: &Path, file: &str, head: &str, uavs: &str, tail: &str) -> PathBuf {
    let p = dir.join(file);
    std::fs::write(
        &p,
        format!(
            "(name: \"t\", dt_s: 0.1, duration_s: 5, {head} uavs: [{uavs}], obstacles: [] {tail})"
        ),
    )
    .unwrap();
    p
}

#[test]
fn streams_and_devices_are_read_only_up_to_the_limit() {
    let out = scratch("dev");
    let o = out.join("o");
    expect_refused(
        &["run", "/dev/zero", "--out", o.to_str().unwrap()],
        &["/dev/zero", "larger than the limit"],
    );
    // a pipe on standard input, larger than the limit: refused, bounded
    let mut child = Command::new(BIN)
        .args(["check", "/dev/stdin"])
        .stdin(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let feeder = std::thread::spawn(move || {
        use std::io::Write;
        let block = vec![b' '; 1 << 20];
        // (the reader stops at the limit: the write then fails)
        for _ in 0..64 {
            if stdin.write_all(&block).is_err() {
                break;
            }
        }
    });
    let o = child.wait_with_output().unwrap();
    feeder.join().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("larger than the limit"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_generator_that_cannot_place_its_bodies_fails_fast_by_name() {
    let d = scratch("gen");
    let p = write_scene(
        &d,
        "g.ron",
        "",
        UAV,
        ", generators: [Obstacles(count: 5000, seed: 1, min_m: (2e4, 0, 0), max_m: (2.01e4, 100, 100),
                                  radius_m: (5000, 9000), speed_mps: (0, 1))]",
    );
    let o = pn(&["check", p.to_str().unwrap()], Duration::from_secs(10));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("g.ron") && e.contains("generators[0]") && e.contains("count"),
        "{e}"
    );
}

#[test]
fn thread_counts_are_capped() {
    for n in ["0", "100000", "1000000000"] {
        expect_refused(
            &[
                "run",
                "scenes/head_on.ron",
                "--threads",
                n,
                "--out",
                "/nonexistent/x",
            ],
            &["--threads"],
        );
        expect_refused(
            &[
                "sweep",
                "scenes/sweep_single.ron",
                "--runs",
                "2",
                "--threads",
                n,
            ],
            &["--threads"],
        );
    }
}

#[test]
fn values_that_overflow_in_flight_are_refused_by_field() {
    let d = scratch("ranges");
    let cases = [
        (
            "",
            UAV.replace("speed_mps: 50", "speed_mps: 1e308"),
            "speed_mps",
        ),
        (
            "",
            UAV.replace("speed_mps: 50", "speed_mps: 20000"),
            "speed_mps",
        ),
        // positive but tiny: the turn rates (acceleration over speed)
        // overflowed, a NaN position after one step (found by the fuzzer)
        (
            "",
            UAV.replace("speed_mps: 50", "speed_mps: 1e-320"),
            "speed_mps",
        ),
        (
            "",
            UAV.replace("speed_mps: 50", "speed_mps: 0.0009"),
            "speed_mps",
        ),
        ("gravity_mps2: 1e308,", UAV.to_string(), "gravity_mps2"),
        ("gravity_mps2: 0,", UAV.to_string(), "gravity_mps2"),
        (
            "guidance: (max_overload_g: 1e308),",
            UAV.to_string(),
            "max_overload_g",
        ),
        (
            "",
            UAV.replace("radius_m: 1", "radius_m: 1, max_overload_g: 1e308"),
            "max_overload_g",
        ),
        ("", UAV.replace("(0, 0, 0)", "(1e300, 0, 0)"), "position_m"),
        ("", UAV.replace("(1000, 0, 0)", "(0, 0, 1e300)"), "goal_m"),
        (
            "",
            UAV.replace("radius_m: 1", "radius_m: 1e300"),
            "radius_m",
        ),
    ];
    for (k, (head, uav, field)) in cases.iter().enumerate() {
        let p = write_scene(&d, &format!("s{k}.ron"), head, uav, "");
        let o = d.join(format!("o{k}"));
        expect_refused(
            &["run", p.to_str().unwrap(), "--out", o.to_str().unwrap()],
            &[&format!("s{k}.ron"), field],
        );
    }
    // a step so long that one step overflows (found by the fuzz test)
    let p = write_scene(&d, "dt.ron", "", UAV, "");
    let text = std::fs::read_to_string(&p)
        .unwrap()
        .replace("dt_s: 0.1", "dt_s: 1e308");
    std::fs::write(&p, text).unwrap();
    expect_refused(&["check", p.to_str().unwrap()], &["dt.ron", "dt_s"]);
    // an obstacle faster than any body may be
    let p = d.join("obs.ron");
    std::fs::write(
        &p,
        format!(
            "(name: \"t\", dt_s: 0.1, duration_s: 5, uavs: [{UAV}],
              obstacles: [(name: \"o\", position_m: (500, 50, 0), radius_m: 5,
                           velocity_mps: (1e300, 0, 0))])"
        ),
    )
    .unwrap();
    expect_refused(
        &["check", p.to_str().unwrap()],
        &["obs.ron", "velocity_mps"],
    );
}

#[test]
fn gains_validates_as_run_does() {
    let base = [
        "gains",
        "--speed-mps",
        "100",
        "--heading-deg",
        "0",
        "--obstacle-m=2000,50,0",
        "--radius-m",
        "100",
    ];
    for (extra, flag) in [
        ("--max-overload-g=-1", "--max-overload-g"),
        ("--max-overload-g=0", "--max-overload-g"),
        ("--max-overload-g=1e308", "--max-overload-g"),
        ("--gravity-mps2=0", "--gravity-mps2"),
        ("--gravity-mps2=-9.8", "--gravity-mps2"),
        ("--tolerance-deg=0", "--tolerance-deg"),
        ("--tolerance-deg=45", "--tolerance-deg"),
        ("--flight-path-deg=91", "--flight-path-deg"),
        ("--radius-m=0", "--radius-m"),
    ] {
        let mut args: Vec<&str> = base.to_vec();
        args.push(extra);
        let o = pn(&args, Duration::from_secs(10));
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{extra}: {e}");
        assert!(e.contains(flag), "{extra}: {e}");
        assert!(!String::from_utf8_lossy(&o.stdout).contains("null"));
    }
    // the valid command still prints its finite numbers
    let o = pn(&[&base[..], &["--json"]].concat(), Duration::from_secs(10));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (n_min, n_max) = (
        v["uavs"][0]["n_min"].as_f64().unwrap(),
        v["uavs"][0]["n_max"].as_f64().unwrap(),
    );
    assert!(n_min >= 2.0 && n_max > n_min, "{n_min} {n_max}");
}

/// Names that are paths, or carry CSV syntax: every file stays inside
/// `--out`, the CSV reads back with the names intact.
#[test]
fn names_never_escape_the_output_directory_or_their_csv_field() {
    let d = scratch("names");
    let tricky = [
        "../../escaped",
        "/tmp/absolute_escape",
        "a,b\"c",
        "with space",
    ];
    let uavs: Vec<String> = tricky
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let y = 300.0 * i as f64;
            format!(
                "(name: {n:?}, position_m: (0, {y}, 0), speed_mps: 50, heading_deg: 0,
                  flight_path_deg: 0, radius_m: 1, goal_m: (1500, {y}, 0))"
            )
        })
        .collect();
    let obstacles: Vec<String> = (0..tricky.len())
        .map(|i| {
            format!(
                "(name: \"rock{i}\", position_m: (700, {}, 0), radius_m: 30)",
                300.0 * i as f64 + 5.0
            )
        })
        .collect();
    let scene = d.join("names.ron");
    std::fs::write(
        &scene,
        format!(
            "(name: \"names\", dt_s: 0.05, duration_s: 60, until_goals: true,
              uavs: [{}], obstacles: [{}])",
            uavs.join(","),
            obstacles.join(",")
        ),
    )
    .unwrap();
    let out = d.join("deep/out");
    let before: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    let o = pn(
        &[
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        Duration::from_secs(60),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // nothing new beside the scene but `deep`, nothing in /tmp by that name
    let after: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(after.len(), before.len() + 1, "{after:?}");
    assert!(!d.join("escaped_heading.png").exists());
    assert!(!Path::new("/tmp/absolute_escape_heading.png").exists());
    assert_eq!(
        std::fs::read_dir(d.join("deep")).unwrap().count(),
        1,
        "only out/ in deep/"
    );
    // every UAV manoeuvred: its figures are in out/, named safely
    let files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    for n in tricky {
        let stem = pn_avoid::report::plots::file_stem(n);
        assert!(!stem.contains('/') && !stem.contains(".."), "{stem}");
        assert!(
            files.contains(&format!("{stem}_heading.png")),
            "{n}: {files:?}"
        );
    }
    // the CSVs read back with the names whole
    let mut names = std::collections::BTreeSet::new();
    let mut r = csv::Reader::from_path(out.join("trajectories.csv")).unwrap();
    for row in r.records() {
        let row = row.unwrap();
        assert_eq!(row.len(), 14, "{row:?}");
        if &row[12] == "uav" {
            names.insert(row[1].to_string());
        } else {
            assert_eq!(
                (&row[11], &row[12], &row[13]),
                ("Obstacle", "obstacle", "30")
            );
            assert!(row[1].starts_with("rock"), "{row:?}");
        }
    }
    let want: std::collections::BTreeSet<_> = tricky.iter().map(|s| s.to_string()).collect();
    assert_eq!(names, want);
    let mut r = csv::Reader::from_path(out.join("encounters.csv")).unwrap();
    for row in r.records() {
        let row = row.unwrap();
        assert_eq!(row.len(), 11, "{row:?}");
        assert!(want.contains(&row[0]), "{row:?}");
    }
    // control characters and over-long names are refused by field
    for bad in ["line\nbreak", &"x".repeat(65), ""] {
        let p = write_scene(
            &d,
            "bad_name.ron",
            "",
            &UAV.replace("name: \"u\"", &format!("name: {bad:?}")),
            "",
        );
        expect_refused(&["check", p.to_str().unwrap()], &["bad_name.ron", "name"]);
    }
}

#[test]
fn an_input_is_never_overwritten_and_outputs_are_checked_before_the_run() {
    let d = scratch("overwrite");
    let scene = d.join("s.ron");
    std::fs::copy("scenes/head_on.ron", &scene).unwrap();
    let original = std::fs::read(&scene).unwrap();
    let out = d.join("out");
    let (s, o) = (scene.to_str().unwrap(), out.to_str().unwrap());
    let via_dots = format!("{o}/../s.ron");
    for summary in [s, via_dots.as_str()] {
        expect_refused(
            &["run", s, "--out", o, "--summary", summary],
            &["refusing to overwrite"],
        );
        assert_eq!(std::fs::read(&scene).unwrap(), original);
    }
    // the scene inside --out, under an output's name (a JSON scene, as
    // its name says)
    let inside = out.join("summary.json");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::copy("scenes/head_on.json", &inside).unwrap();
    expect_refused(
        &["run", inside.to_str().unwrap(), "--out", o],
        &["refusing to overwrite"],
    );
    assert_eq!(
        std::fs::read(&inside).unwrap(),
        std::fs::read("scenes/head_on.json").unwrap()
    );
    // an output that cannot be written: found before the run (the scene
    // would take many seconds; the refusal comes at once)
    let blocker = d.join("file");
    std::fs::write(&blocker, "").unwrap();
    let t = Instant::now();
    expect_refused(
        &[
            "run",
            "scenes/crossing_flows_1000.ron",
            "--out",
            blocker.join("sub").to_str().unwrap(),
        ],
        &["cannot"],
    );
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
    let summary_dir = d.join("summary_is_a_dir");
    std::fs::create_dir_all(&summary_dir).unwrap();
    let t = Instant::now();
    expect_refused(
        &[
            "run",
            "scenes/crossing_flows_1000.ron",
            "--out",
            o,
            "--summary",
            summary_dir.to_str().unwrap(),
        ],
        &["cannot write"],
    );
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
}
