//! Benchmarks, one group per concern (seeded scenes from `benches/common.rs`,
//! 10 % moving obstacles, dt 0.05 s, sensing 600 m, horizon 6 s):
//!
//! * `guidance_maths`: one collision-cone check, one PN command (pure
//!   maths, Table 1 geometry);
//! * `avoidance`: the avoidance computation alone, given the same neighbour
//!   lists (collected untimed from a warmed-up scene): `guide_one` (cone
//!   checks, threat selection, PN command) against ORCA (dodgy_3d's raw
//!   `Agent::compute_avoiding_velocity`) for every UAV, no ECS;
//! * `avoidance_system`: the same as the systems run in the plugin: the
//!   Guide system (in-place reads, time-to-threat schedule) against the
//!   ORCA system on the same candidates;
//! * `step`: the whole fixed step (sensing, guidance, actuation, rapier
//!   step, writeback, and the verifier when on), crossing flows and a
//!   sphere, 100 to 100 000 UAVs: PN with the verifier off and on, ORCA in
//!   place of PN, and PN with all-pairs sensing in place of the BVH (up to
//!   10 000 UAVs), and from 10 000 UAVs PN with rapier's collision
//!   pipeline only before a due BVH query (`PhysicsStep::WhenSensed`).
//!
//! One thread by default, `PN_AVOID_THREADS=2` for two. `PN_AVOID_SIZES`
//! (comma-separated) picks the sizes. Each scene is warmed up for 100 steps
//! (5 s) before timing; a step is timed as it advances the scene, for at
//! most 200 steps before the scene is rebuilt. Run: `cargo bench --bench
//! step`; the step group reports time per step: divide by the UAV count for
//! the cost per UAV-step (BENCHMARKS.md).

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
use pn_avoid::sim::*;

mod common;
use common::Kind;

const WARMUP: usize = 100;
const BUDGET: usize = 200;

fn threads() -> usize {
    std::env::var("PN_AVOID_THREADS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}

fn sizes() -> Vec<usize> {
    std::env::var("PN_AVOID_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![100, 1_000, 10_000, 100_000])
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
    // guidance bands (heading, flight-path angle, speed) against 20 moving
    // bodies around the UAV, within 2 km (fixed positions and velocities)
    let (own, bodies, cfg) = common::bands_encounter();
    g.bench_function("bands_20_bodies", |b| {
        b.iter(|| pn_avoid::plan::bands(black_box(&own), black_box(&bodies), &cfg, 10.0, 100.0))
    });
    // the same, labelled with the default alerter's three levels (three
    // band computations and the merge; recovery only when nothing is
    // below corrective)
    let alerter = pn_avoid::plan::Alerter::default();
    g.bench_function("alert_bands_20_bodies", |b| {
        b.iter(|| {
            pn_avoid::plan::alert_bands(
                black_box(&own),
                black_box(&bodies),
                &cfg,
                &alerter,
                10.0,
                100.0,
            )
        })
    });
    // the same with well-clear cylinders against the ten UAVs among the
    // bodies (their own band polynomials): DO-365's 1 219.2 × 137.16 m,
    // which six of them are inside (so every value is at the warning
    // level and the recovery bands' bisection runs for all three kinds),
    // and a 250 × 30 m one that none is inside
    for (name, horizontal, vertical) in [
        ("alert_bands_20_bodies_well_clear", 1219.2, 137.16),
        ("alert_bands_20_bodies_small_cylinder", 250.0, 30.0),
    ] {
        let daa = alerter.with_well_clear(pn_avoid::plan::Cylinder {
            horizontal,
            vertical,
        });
        g.bench_function(name, |b| {
            b.iter(|| {
                pn_avoid::plan::alert_bands(
                    black_box(&own),
                    black_box(&bodies),
                    &cfg,
                    &daa,
                    10.0,
                    100.0,
                )
            })
        });
    }
    // the alert levels alone (what the alert stage does per UAV-step)
    let mut out = Vec::new();
    g.bench_function("alerts_20_bodies", |b| {
        b.iter(|| alerter.alerts(black_box(&own), black_box(&bodies), &cfg, &mut out))
    });
    g.finish();
}

/// A variant of the whole step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Variant {
    Pn,
    PnVerified,
    Orca,
    AllPairs,
    /// PN, verifier off, rapier's collision pipeline only before a due
    /// BVH query (`PhysicsStep::WhenSensed`, as scene runs use it).
    PnWhenSensed,
}

impl Variant {
    fn name(self) -> &'static str {
        match self {
            Variant::Pn => "pn_verifier_off",
            Variant::PnVerified => "pn_verifier_on",
            Variant::Orca => "orca_verifier_off",
            Variant::AllPairs => "pn_all_pairs",
            Variant::PnWhenSensed => "pn_when_sensed",
        }
    }
}

/// A scene of `n` UAVs advanced `warmup` steps.
fn scene(kind: Kind, n: usize, variant: Variant, warmup: usize) -> (World, Schedule) {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    if threads() == 1 {
        schedule.set_executor(SingleThreadedExecutor::new());
    } else {
        schedule.set_executor(MultiThreadedExecutor::new());
    }
    let mut cfg = common::bench_config();
    if variant == Variant::AllPairs {
        cfg.sensing = Sensing::AllPairs;
    }
    if variant == Variant::PnWhenSensed {
        cfg.physics_step = PhysicsStep::WhenSensed;
    }
    install(&mut world, &mut schedule, cfg).unwrap();
    world.resource_mut::<Verification>().enabled = variant == Variant::PnVerified;
    common::spawn_scene(kind, n, &mut world);
    if variant == Variant::Orca {
        common::use_orca(&mut world, &mut schedule);
    }
    for _ in 0..warmup {
        schedule.run(&mut world);
    }
    (world, schedule)
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group(format!("step_{}t", threads()));
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(500));
    for kind in [Kind::Crossing, Kind::Sphere] {
        for n in sizes() {
            for variant in [
                Variant::Pn,
                Variant::PnVerified,
                Variant::Orca,
                Variant::AllPairs,
                Variant::PnWhenSensed,
            ] {
                if variant == Variant::AllPairs && n > 10_000 {
                    continue; // quadratic: 100 000² pairs a step is not bearable
                }
                if variant == Variant::PnWhenSensed && n < 10_000 {
                    continue; // rapier's share is small below 10 000 UAVs
                }
                g.measurement_time(Duration::from_secs(if n >= 100_000 { 20 } else { 5 }));
                let (mut world, mut schedule) = scene(kind, n, variant, WARMUP);
                let mut done = 0;
                g.throughput(Throughput::Elements(n as u64));
                let id = BenchmarkId::new(format!("{}/{}", kind.name(), variant.name()), n);
                g.bench_with_input(id, &n, |b, &n| {
                    b.iter_custom(|iters| {
                        let mut total = Duration::ZERO;
                        for _ in 0..iters {
                            if done >= BUDGET {
                                (world, schedule) = scene(kind, n, variant, WARMUP);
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
    }
    g.finish();
}

/// The avoidance computation alone, given the same neighbours: every UAV's
/// sensed bodies are collected from a warmed-up scene first (untimed); then
/// `pn` runs `guide_one` (cone filter, exact check, threat selection, PN or
/// resume command) on each UAV's list from the same starting guidance
/// state, and `orca` runs dodgy_3d's `compute_avoiding_velocity` on the
/// same lists. No ECS, no sensing, one thread.
fn avoidance(c: &mut Criterion) {
    let mut g = c.benchmark_group("avoidance");
    g.sample_size(20);
    g.measurement_time(Duration::from_secs(5));
    for kind in [Kind::Crossing, Kind::Sphere] {
        for n in [1_000usize, 10_000] {
            g.throughput(Throughput::Elements(n as u64));
            let (mut world, _) = scene(kind, n, Variant::Pn, WARMUP);
            let cfg = world.resource::<SimConfig>().clone();
            let agents = common::sensed_lists(&mut world);
            let id = BenchmarkId::new(format!("{}/pn", kind.name()), n);
            g.bench_with_input(id, &n, |b, _| {
                b.iter(|| {
                    for a in &agents {
                        let mut gd = a.guidance.clone();
                        pn_avoid::sim::guide::guide_one(
                            a.entity, &a.uav, &a.flight, &a.motion, &a.sensed, &mut gd, &cfg,
                        );
                        black_box(&gd);
                    }
                })
            });
            let id = BenchmarkId::new(format!("{}/orca", kind.name()), n);
            let mut scratch = Vec::new();
            g.bench_with_input(id, &n, |b, _| {
                b.iter(|| {
                    for a in &agents {
                        black_box(common::orca_velocity(
                            &a.uav,
                            &a.flight,
                            &a.motion,
                            &a.sensed,
                            &cfg,
                            &mut scratch,
                        ));
                    }
                })
            });
        }
    }
    g.finish();
}

/// The same as systems, as they run in the plugin: the Guide system with
/// its in-place reads and the time-to-threat schedule (the clock advanced
/// one step per run on the frozen scene, so certificates expire at their
/// own pace), against the ORCA system reading the same candidates.
fn avoidance_system(c: &mut Criterion) {
    let mut g = c.benchmark_group(format!("avoidance_system_{}t", threads()));
    g.sample_size(20);
    g.measurement_time(Duration::from_secs(5));
    for kind in [Kind::Crossing, Kind::Sphere] {
        for n in [1_000usize, 10_000] {
            g.throughput(Throughput::Elements(n as u64));
            let (mut pn_world, _) = scene(kind, n, Variant::Pn, WARMUP);
            let mut pn = Schedule::default();
            pn.set_executor(SingleThreadedExecutor::new());
            pn.add_systems(pn_avoid::sim::guide::guide_uavs);
            let id = BenchmarkId::new(format!("{}/pn_guide_scheduled", kind.name()), n);
            g.bench_with_input(id, &n, |b, _| {
                b.iter(|| {
                    pn.run(&mut pn_world);
                    pn_world.resource_mut::<SimClock>().step += 1;
                })
            });
            let (mut orca_world, _) = scene(kind, n, Variant::Pn, WARMUP);
            let mut orca = Schedule::default();
            orca.set_executor(SingleThreadedExecutor::new());
            orca.add_systems(common::orca_uavs);
            let id = BenchmarkId::new(format!("{}/orca", kind.name()), n);
            g.bench_with_input(id, &n, |b, _| b.iter(|| orca.run(&mut orca_world)));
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
    avoidance(c);
    avoidance_system(c);
    step(c);
}

criterion_group!(all, benches);
criterion_main!(all);
