//! Scene-loader fuzzing: random mutations of the real scenes in `scenes/`
//! (bytes deleted, inserted, duplicated or flipped; numbers replaced by
//! extremes; brackets piled up) never panic, never hang and stay in bounded
//! memory: every case ends in a scene or a `SceneError`, and the loader's
//! limits (file size, bodies, nesting, steps) hold. The whole path too: a
//! scene that loads (of up to 2 000 bodies) is spawned and stepped, with no
//! panic, no body refused by the plugin (the loader checks all it checks)
//! and finite states. And the CLI's arguments: random command lines end
//! with exit code 0, 1 or 2, never a panic or a hang.
//!
//! 10 000 cases in CI, from a fixed seed so that CI is reproducible; to
//! explore, more cases from other seeds: `PN_AVOID_FUZZ_CASES=100000
//! PN_AVOID_FUZZ_SEED=random cargo test --release --test fuzz_scene_loader`
//! (or a number for `PN_AVOID_FUZZ_SEED`). A failure prints the mutated
//! case, which reproduces it whatever the seed.

use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Insert(usize, Vec<u8>),
    Duplicate(usize, usize),
    Flip(usize, u8),
    Number(usize, &'static str),
    Nest(usize, usize),
}

const EXTREMES: &[&str] = &[
    "0",
    "-0.0",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "NaN",
    "inf",
    "-inf",
    "199999",
    "200001",
    "18446744073709551615",
    "99999999999999999999999",
    "0.0000001",
    "1e15",
    "\"x\"",
    "()",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1..64usize).prop_map(|(p, n)| Mutation::Delete(p, n)),
        (
            any::<usize>(),
            prop::collection::vec(
                prop_oneof![
                    Just(b'('),
                    Just(b')'),
                    Just(b'['),
                    Just(b']'),
                    Just(b','),
                    Just(b':'),
                    Just(b'"'),
                    Just(b'9'),
                    any::<u8>()
                ],
                1..16
            )
        )
            .prop_map(|(p, b)| Mutation::Insert(p, b)),
        (any::<usize>(), 1..256usize).prop_map(|(p, n)| Mutation::Duplicate(p, n)),
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Mutation::Flip(p, b)),
        (any::<usize>(), prop::sample::select(EXTREMES)).prop_map(|(p, s)| Mutation::Number(p, s)),
        (any::<usize>(), 1..2000usize).prop_map(|(p, n)| Mutation::Nest(p, n)),
    ]
}

fn apply(mut b: Vec<u8>, m: &Mutation) -> Vec<u8> {
    let at = |p: usize, len: usize| if len == 0 { 0 } else { p % (len + 1) };
    match m {
        Mutation::Delete(p, n) => {
            let s = at(*p, b.len());
            let e = (s + n).min(b.len());
            b.drain(s..e);
        }
        Mutation::Insert(p, bytes) => {
            let s = at(*p, b.len());
            b.splice(s..s, bytes.iter().copied());
        }
        Mutation::Duplicate(p, n) => {
            let s = at(*p, b.len());
            let e = (s + n).min(b.len());
            let piece = b[s..e].to_vec();
            b.splice(e..e, piece);
        }
        Mutation::Flip(p, x) => {
            if !b.is_empty() {
                let s = p % b.len();
                b[s] ^= x | 1;
            }
        }
        Mutation::Number(p, s) => {
            // replace the number nearest after p
            let start = at(*p, b.len());
            if let Some(i) = (start..b.len()).find(|&i| b[i].is_ascii_digit()) {
                let mut j = i;
                while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.' || b[j] == b'e') {
                    j += 1;
                }
                b.splice(i..j, s.bytes());
            }
        }
        Mutation::Nest(p, n) => {
            let s = at(*p, b.len());
            let open = "(".repeat(*n);
            b.splice(s..s, open.bytes());
        }
    }
    b
}

/// The cases' seed: fixed unless `PN_AVOID_FUZZ_SEED` says otherwise.
fn fuzz_seed() -> RngSeed {
    match std::env::var("PN_AVOID_FUZZ_SEED").as_deref() {
        Ok("random") => RngSeed::Random,
        Ok(n) => RngSeed::Fixed(n.parse().expect("PN_AVOID_FUZZ_SEED: a number or `random`")),
        Err(_) => RngSeed::Fixed(20_261_217),
    }
}

fn peak_rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

#[test]
fn mutated_scenes_never_panic_hang_or_blow_up() {
    let mut originals = vec![];
    for e in std::fs::read_dir("scenes").unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "ron") {
            originals.push((p.display().to_string(), std::fs::read(&p).unwrap()));
        }
    }
    originals.sort();
    let cases: u32 = std::env::var("PN_AVOID_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        rng_seed: fuzz_seed(),
        ..Config::default()
    });
    let n = originals.len();
    let stats = std::cell::RefCell::new((0u64, 0u64, Duration::ZERO, 0u64));
    let kinds = std::cell::RefCell::new(std::collections::BTreeMap::<String, u64>::new());
    let strategy = (0..n, prop::collection::vec(mutation(), 1..4));
    let result = runner.run(&strategy, |(k, muts)| {
        let (name, bytes) = &originals[k];
        let bytes = muts.iter().fold(bytes.clone(), apply);
        let t = Instant::now();
        let r = std::panic::catch_unwind(|| pn_avoid::scene::parse_bytes(name, &bytes));
        let took = t.elapsed();
        {
            let mut st = stats.borrow_mut();
            st.2 = st.2.max(took);
        }
        match r {
            Err(_) => return Err(TestCaseError::fail(format!("panic on {muts:?}"))),
            Ok(Ok(scene)) => {
                stats.borrow_mut().0 += 1;
                // the limits hold for whatever loaded
                let bodies = scene.uavs.len() + scene.obstacles.len();
                prop_assert!(bodies <= pn_avoid::scene::MAX_BODIES);
                prop_assert!(scene.steps <= pn_avoid::scene::MAX_STEPS);
                prop_assert!(scene.config.dt > 0.0 && scene.config.dt.is_finite());
                // the whole path: spawn and a few steps (scenes of up to
                // 2 000 bodies, to keep the test short)
                if bodies <= 2_000 {
                    let mut short = match &scene.sweep {
                        Some(sw) => pn_avoid::sweep::encounter_scene(&scene, sw, 1, 0),
                        None => scene.clone(),
                    };
                    short.steps = short.steps.min(3);
                    let t = Instant::now();
                    let run = std::panic::catch_unwind(|| pn_avoid::run::run(&short, |_, _| {}));
                    let Ok(summary) = run else {
                        return Err(TestCaseError::fail(format!("run panicked on {muts:?}")));
                    };
                    // what the loader accepts, the plugin accepts: no body
                    // is refused at spawn
                    prop_assert!(
                        summary.rejected.is_empty(),
                        "{:?} on {muts:?}",
                        summary.rejected
                    );
                    for u in &summary.uavs {
                        prop_assert!(
                            u.final_position_m.iter().all(|x| x.is_finite())
                                && u.final_speed_mps.is_finite()
                                && u.peak_overload_g.is_finite(),
                            "{} on {muts:?}",
                            u.name
                        );
                    }
                    prop_assert!(t.elapsed() < Duration::from_secs(30), "{:?}", t.elapsed());
                    stats.borrow_mut().3 += 1;
                }
            }
            Ok(Err(e)) => {
                stats.borrow_mut().1 += 1;
                let msg = e.to_string();
                prop_assert!(
                    msg.starts_with(name.as_str()),
                    "message names the file: {msg}"
                );
                let kind = match e {
                    pn_avoid::scene::SceneError::Parse { .. } => "parse (line:column)",
                    pn_avoid::scene::SceneError::Invalid { .. } => "invalid (entity, field)",
                    pn_avoid::scene::SceneError::NotText { .. } => "not text",
                    pn_avoid::scene::SceneError::TooLarge { .. } => "too large",
                    _ => "other",
                };
                *kinds.borrow_mut().entry(kind.to_string()).or_default() += 1;
            }
        }
        // a hang guard, not a speed measurement
        prop_assert!(took < Duration::from_secs(30), "{took:?} on {muts:?}");
        Ok(())
    });
    let rss = peak_rss_kib();
    let (ok, errors, slowest, ran) = *stats.borrow();
    let kinds = kinds.borrow();
    println!(
        "{cases} cases: {ok} loaded ({ran} spawned and stepped), {errors} errors {kinds:?}; slowest {slowest:?}; peak RSS {} MiB",
        rss / 1024
    );
    result.unwrap();
    assert!(
        ran * 10 > u64::from(cases),
        "only {ran} of {cases} ran the whole path"
    );
    // bounded memory: the largest scene a file may ask for, plus the test
    assert!(rss < 2 * 1024 * 1024, "peak RSS {rss} KiB");
}

#[test]
fn limits_have_clear_errors() {
    let big = vec![b' '; (pn_avoid::scene::MAX_FILE_BYTES + 1) as usize];
    let e = pn_avoid::scene::parse_bytes("big.ron", &big).unwrap_err();
    assert!(e.to_string().contains("larger than the limit"), "{e}");
    let deep = format!("{}{}", "(".repeat(100_000), ")".repeat(100_000));
    let e = pn_avoid::scene::parse_bytes("deep.ron", deep.as_bytes()).unwrap_err();
    assert!(e.to_string().starts_with("deep.ron:1:"), "{e}");
    let many = r#"(name: "x", dt_s: 0.1, duration_s: 1.0, generators: [Grid(counts: (1000, 1000, 1000), spacing_m: 100, centre_m: (0, 0, 0), heading_deg: 0, distance_m: 10, speed_mps: 1, seed: 1)])"#;
    let e = pn_avoid::scene::parse_bytes("many.ron", many.as_bytes()).unwrap_err();
    assert!(e.to_string().contains("exceeds the limit of 200000"), "{e}");
    let long = r#"(name: "x", dt_s: 1e-9, duration_s: 1e9)"#;
    let e = pn_avoid::scene::parse_bytes("long.ron", long.as_bytes()).unwrap_err();
    assert!(e.to_string().contains("exceeds the limit"), "{e}");
}

/// Random command lines from the CLI's own vocabulary (subcommands, flags,
/// good and bad values): exit code 0, 1 or 2, no panic, bounded time.
#[test]
fn random_command_lines_never_panic() {
    const BIN: &str = env!("CARGO_BIN_EXE_pn-avoid");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz_cli");
    let out_s = out.to_str().unwrap().to_string();
    let words: Vec<String> = [
        "run",
        "check",
        "sweep",
        "merge",
        "gains",
        "--out",
        "--summary",
        "-",
        "--no-plots",
        "--threads",
        "--trajectory-every",
        "--runs",
        "--seed",
        "--shard",
        "--json",
        "--speed-mps",
        "--heading-deg",
        "--flight-path-deg",
        "--obstacle-m",
        "--radius-m",
        "--max-overload-g",
        "--gravity-mps2",
        "--tolerance-deg",
        "--allow-partial",
        "scenes/head_on.ron",
        "scenes/moving_obstacle.ron",
        "scenes/sweep_single.ron",
        "/dev/null",
        "/nonexistent",
        "0",
        "1",
        "2",
        "-1",
        "3/4",
        "4/3",
        "x",
        "1e308",
        "NaN",
        "99999999999",
        "1000,0,0",
        "1,2",
        "",
        "\u{0}",
        "--",
        "--help",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out_s])
    .collect();
    let mut runner = TestRunner::new(Config {
        cases: 150,
        failure_persistence: None,
        rng_seed: fuzz_seed(),
        ..Config::default()
    });
    let n = words.len();
    runner
        .run(&prop::collection::vec(0..n, 0..7), |picks| {
            let args: Vec<&str> = picks
                .iter()
                .map(|&i| words[i].as_str())
                .filter(|w| !w.contains('\0'))
                .collect();
            let t = Instant::now();
            let o = std::process::Command::new(BIN)
                .args(&args)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            prop_assert!(!err.contains("panicked"), "{args:?}: {err}");
            prop_assert!(
                matches!(o.status.code(), Some(0..=2)),
                "{args:?}: {:?} {err}",
                o.status
            );
            prop_assert!(
                t.elapsed() < Duration::from_secs(60),
                "{args:?}: {:?}",
                t.elapsed()
            );
            Ok(())
        })
        .unwrap();
}
