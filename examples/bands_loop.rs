//! The bands benchmark's call in a plain loop, for `perf record` and for
//! paired before/after timings of whole processes (criterion keeps one
//! build at a time):
//!
//! `cargo run --release --example bands_loop -- [CALLS]` prints the mean
//! time of `pn_avoid::plan::bands` per call on the encounter of
//! `cargo bench --bench step -- guidance_maths/bands`.

#[path = "../benches/common.rs"]
mod common;

fn main() {
    let (own, bodies, cfg) = common::bands_encounter();
    let calls: usize = match std::env::args().nth(1) {
        None => 200_000,
        Some(s) => match s.parse() {
            Ok(n) if n > 0 => n,
            _ => {
                eprintln!("bands_loop: CALLS must be a positive integer, got {s:?}");
                std::process::exit(2);
            }
        },
    };
    let t = std::time::Instant::now();
    let mut intervals = 0usize;
    for _ in 0..calls {
        let b = pn_avoid::plan::bands(
            std::hint::black_box(&own),
            std::hint::black_box(&bodies),
            &cfg,
            10.0,
            100.0,
        );
        intervals += b.heading.len() + b.flight_path.len() + b.speed.len();
    }
    println!(
        "{:.2} µs per call ({} intervals a call)",
        t.elapsed().as_secs_f64() * 1e6 / calls as f64,
        intervals / calls
    );
}
