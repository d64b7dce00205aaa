//! Benchmarks, one group per concern:
//!
//! * `guidance_maths`: one collision-cone check, one PN command (pure
//!   maths, Table 1 geometry);
//! * `step`: the plugin's whole fixed step (sensing, guidance, actuation,
//!   rapier step, writeback) on seeded crossing-flow scenes with 10 %
//!   moving obstacles, at 1 000 and 10 000 UAVs, with the verifier off and
//!   on (default settings, radius 100 m).
//!
//! One thread by default (`PN_AVOID_THREADS=2` for two). Run:
//! `cargo bench --bench step`. The step group reports the time per step;
//! divide by the UAV count for the cost per UAV-step.

use std::hint::black_box;
use std::time::{Duration, Instant};

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{MultiThreadedExecutor, SingleThreadedExecutor};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use pn_avoid::guidance::{
    ObstacleState, OverloadLimit, Side, UavState, avoidance_vector, collision_cone_check,
    plane_decomposition, pn_command,
};
use pn_avoid::sim::scenarios::CrossingFlows;
use pn_avoid::sim::*;

fn threads() -> usize {
    std::env::var("PN_AVOID_THREADS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}

fn guidance_maths(c: &mut Criterion) {
    let mut g = c.benchmark_group("guidance_maths");
    let uav = UavState::new(
        Vector3::zeros(),
        244.0,
        137f64.to_radians(),
        35f64.to_radians(),
    );
    let obs = ObstacleState::still(Vector3::new(-10e3, 10e3, 10e3));
    g.bench_function("cone_check", |b| {
        b.iter(|| {
            let geom = plane_decomposition(black_box(&uav), black_box(&obs), 2000.0).unwrap();
            collision_cone_check(&geom, f64::INFINITY)
                .unwrap()
                .collision_predicted
        })
    });
    let geom = plane_decomposition(&uav, &obs, 2000.0).unwrap();
    let limit = OverloadLimit::new(5.0);
    g.bench_function("pn_command", |b| {
        b.iter(|| {
            let av = avoidance_vector(black_box(&geom), Side::Left).unwrap();
            pn_command(&uav, &geom, &av, 2.6, &limit, 0.01)
                .unwrap()
                .rates
        })
    });
    g.finish();
}

/// A crossing-flow scene of `n` UAVs and n/10 obstacles at the density of
/// the 1 000-UAV test (the square grows with √n), advanced `warmup` steps
/// so that the flows have met.
fn scene(n: usize, warmup: usize, verify: bool) -> (World, Schedule) {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    if threads() == 1 {
        schedule.set_executor(SingleThreadedExecutor::new());
    } else {
        schedule.set_executor(MultiThreadedExecutor::new());
    }
    let cfg = SimConfig {
        dt: 0.05,
        sensing_range: 600.0,
        horizon: 6.0,
        ..Default::default()
    };
    install(&mut world, &mut schedule, cfg).unwrap();
    world.resource_mut::<Verification>().enabled = verify;
    CrossingFlows {
        uavs: n,
        obstacles: n / 10,
        block: 3000.0 * (n as f64 / 1000.0).sqrt(),
        ..Default::default()
    }
    .spawn(&mut world);
    for _ in 0..warmup {
        schedule.run(&mut world);
    }
    (world, schedule)
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    g.sample_size(20);
    g.measurement_time(Duration::from_secs(20));
    for verify in [false, true] {
        for n in [1_000usize, 10_000] {
            // the flows meet after ~15 s (300 steps) and are through by ~75 s
            let (warmup, budget) = (300, 600);
            let (mut world, mut schedule) = scene(n, warmup, verify);
            let mut done = 0;
            g.throughput(Throughput::Elements(n as u64));
            let name = if verify {
                "verifier_on"
            } else {
                "verifier_off"
            };
            g.bench_with_input(BenchmarkId::new(name, n), &n, |b, &n| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        if done >= budget {
                            (world, schedule) = scene(n, warmup, verify);
                            done = 0;
                        }
                        let t = Instant::now();
                        schedule.run(&mut world);
                        total += t.elapsed();
                        done += 1;
                    }
                    total
                })
            });
        }
    }
    g.finish();
}

fn init_pool() {
    let n = threads();
    bevy_tasks::ComputeTaskPool::get_or_init(|| {
        bevy_tasks::TaskPoolBuilder::new().num_threads(n).build()
    });
}

fn benches(c: &mut Criterion) {
    init_pool();
    guidance_maths(c);
    step(c);
}

criterion_group!(all, benches);
criterion_main!(all);
