//! The largest scene a file may ask for stays within a bounded memory: a
//! `Sphere` of `MAX_BODIES` UAVs, all within each other's sensing range
//! (so every UAV's track list is full, `MAX_TRACKED`), loaded, spawned and
//! stepped. Before the track cap this scene took more than 10 GB; one body
//! more is refused by the loader before anything is allocated. The only
//! test in its file: the process's peak resident memory (VmHWM) is the
//! scene's.

use pn_avoid::scene::{self, MAX_BODIES};

fn sphere(uavs: usize) -> String {
    format!(
        "(name: \"worst\", dt_s: 0.05, duration_s: 0.1,
          guidance: (max_overload_g: 3.0, horizon_s: 10.0, sensing_range_m: 5000.0),
          generators: [Sphere(uavs: {uavs}, radius_m: 20000.0, speed_mps: 50.0, seed: 1,
                              jitter: 0.1)])"
    )
}

/// Peak resident memory of this process, bytes (Linux).
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

#[test]
fn the_largest_scene_runs_in_bounded_memory_and_one_more_body_is_refused() {
    let err = scene::parse("worst.ron", &sphere(MAX_BODIES + 1)).unwrap_err();
    assert!(
        err.to_string().contains("exceeds the limit of 200000"),
        "{err}"
    );
    let before = peak_rss().expect("VmHWM in /proc/self/status");
    assert!(before < 1 << 30, "the refusal itself allocated {before} B");

    let sc = scene::parse("worst.ron", &sphere(MAX_BODIES)).unwrap();
    let summary = pn_avoid::run::run_with(&sc, None, 1, None, |_, _| {}).unwrap();
    assert_eq!(summary.uavs.len(), MAX_BODIES);
    let peak = peak_rss().unwrap();
    // measured 3.2 GB (BENCHMARKS.md); 4 GiB is the documented bound
    assert!(
        peak < 4 << 30,
        "peak resident memory {:.2} GiB",
        peak as f64 / f64::from(1u32 << 30)
    );
}
