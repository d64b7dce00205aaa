//! The same scene ends in bit-identical states under a single-threaded
//! executor with a one-thread task pool and under the multi-threaded
//! executor with a four-thread pool.
//!
//! bevy's `ComputeTaskPool` (which `par_iter_mut` uses) is a process-wide
//! singleton fixed at first use, so each configuration runs in its own
//! child process (this same test binary, re-invoked on the ignored
//! `child_run` test with `PN_AVOID_THREADS` set), which prints a hash of
//! every component's bits.

use std::process::Command;

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{MultiThreadedExecutor, SingleThreadedExecutor};
use pn_avoid::scene::generators::CrossingFlows;
use pn_avoid::sim::*;

const VAR: &str = "PN_AVOID_THREADS";

/// FNV-1a over the bits of every UAV's and obstacle's state.
fn state_hash(world: &mut World) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    let mut q = world.query::<(Entity, &Motion, Option<&Flight>, Option<&Guidance>)>();
    let mut rows: Vec<_> = q.iter(world).collect();
    rows.sort_by_key(|r| r.0.to_bits());
    for (e, m, f, g) in rows {
        eat(e.to_bits());
        for v in [m.position, m.velocity] {
            for c in v.to_array() {
                eat(c.to_bits());
            }
        }
        if let Some(f) = f {
            for c in [f.speed, f.heading, f.flight_path] {
                eat(c.to_bits());
            }
        }
        if let Some(g) = g {
            eat(g.maneuvers as u64);
            eat(g.mode as u64);
            eat(g.overload.to_bits());
        }
    }
    let log = world.resource::<SimLog>();
    eat(log.events.len() as u64);
    h
}

/// The scene both tests run: 300 UAVs, 30 obstacles, 600 steps.
fn run_scene(schedule_executor: Option<bool>, sense_every: u32) -> (u64, u32) {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    match schedule_executor {
        Some(true) => {
            schedule.set_executor(MultiThreadedExecutor::new());
        }
        Some(false) => {
            schedule.set_executor(SingleThreadedExecutor::new());
        }
        None => {}
    }
    let cfg = SimConfig {
        dt: 0.05,
        sensing_range: 600.0,
        horizon: 6.0,
        sense_every,
        ..Default::default()
    };
    install(&mut world, &mut schedule, cfg).unwrap();
    CrossingFlows {
        uavs: 300,
        obstacles: 30,
        block: 1_650.0,
        ..Default::default()
    }
    .spawn(&mut world);
    for _ in 0..600 {
        schedule.run(&mut world);
    }
    let maneuvers: u32 = world
        .query::<&Guidance>()
        .iter(&world)
        .map(|g| g.maneuvers)
        .sum();
    (state_hash(&mut world), maneuvers)
}

/// Reusing BVH candidates for several steps (with the documented reach)
/// gives the same states as querying the BVH every step.
#[test]
fn candidate_reuse_does_not_change_the_outcome() {
    let (every_step, m1) = run_scene(None, 1);
    for k in [5, 10, 20] {
        let (every_kth, mk) = run_scene(None, k);
        println!("sense_every 1: {every_step:016x} ({m1}); {k}: {every_kth:016x} ({mk})");
        assert_eq!(every_step, every_kth, "sense_every {k}");
    }
}

#[test]
#[ignore = "run by determinism_across_thread_counts in a child process"]
fn child_run() {
    let Ok(threads) = std::env::var(VAR) else {
        return;
    };
    let threads: usize = threads.parse().unwrap();
    bevy_tasks::ComputeTaskPool::get_or_init(|| {
        bevy_tasks::TaskPoolBuilder::new()
            .num_threads(threads)
            .build()
    });
    let (hash, maneuvers) = run_scene(Some(threads > 1), SimConfig::default().sense_every);
    println!("HASH {hash:016x} MANEUVERS {maneuvers}");
}

fn run_child(threads: usize) -> (String, u32) {
    let exe = std::env::current_exe().unwrap();
    let out = Command::new(exe)
        .args([
            "--exact",
            "child_run",
            "--ignored",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env(VAR, threads.to_string())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "child failed: {text}");
    // the line may start with the harness's "test child_run ... "
    let at = text
        .find("HASH ")
        .unwrap_or_else(|| panic!("no hash in {text}"));
    let parts: Vec<_> = text[at..].split_whitespace().collect();
    (parts[1].to_string(), parts[3].parse().unwrap())
}

#[test]
fn determinism_across_thread_counts() {
    let (one, m1) = run_child(1);
    let (four, m4) = run_child(4);
    println!("1 thread: {one} ({m1} manoeuvres); 4 threads: {four} ({m4} manoeuvres)");
    assert!(
        m1 > 50,
        "the scene must exercise the guidance: {m1} manoeuvres"
    );
    assert_eq!(one, four, "states differ between thread counts");
}
