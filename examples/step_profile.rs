//! Where the time of one fixed step goes: runs a seeded scene on one thread
//! and prints the median time of each system set (Sync, Sense, Guide,
//! Actuate, Step, Writeback, Record) per step and per UAV-step: the median
//! over windows of `sense_every` consecutive steps of each window's mean.
//!
//! `cargo run --release --example step_profile -- [crossing|sphere] N [STEPS] [--verify] [--orca] [--all-pairs] [--no-schedule] [--sense-every K] [--when-sensed] [--warmup K] [--per-step K]`
//!
//! The scenes are the benchmarks' (`benches/common.rs`), warmed up for K
//! steps (default 100). `--per-step K` also prints each set's time in each
//! of the first K measured steps. `--when-sensed`: rapier's collision
//! pipeline only before a due BVH query ([`PhysicsStep::WhenSensed`]; its
//! cost then shows under Sense).

use std::time::Instant;

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::SingleThreadedExecutor;
use pn_avoid::sim::*;

#[path = "../benches/common.rs"]
mod common;

#[derive(Resource, Default)]
struct Marks(Vec<Instant>);

fn mark(mut m: ResMut<Marks>) {
    m.0.push(Instant::now());
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let kind = args.first().map_or("crossing", String::as_str).to_string();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100);
    let verify = args.iter().any(|a| a == "--verify");
    let orca = args.iter().any(|a| a == "--orca");
    let all_pairs = args.iter().any(|a| a == "--all-pairs");
    let warmup: usize = args
        .iter()
        .position(|a| a == "--warmup")
        .and_then(|i| args.get(i + 1)?.parse().ok())
        .unwrap_or(100);
    bevy_tasks::ComputeTaskPool::get_or_init(|| {
        bevy_tasks::TaskPoolBuilder::new().num_threads(1).build()
    });
    let mut world = World::new();
    let mut schedule = Schedule::default();
    schedule.set_executor(SingleThreadedExecutor::new());
    let mut cfg = common::bench_config();
    if all_pairs {
        cfg.sensing = Sensing::AllPairs;
    }
    cfg.schedule_threats = !args.iter().any(|a| a == "--no-schedule");
    if args.iter().any(|a| a == "--when-sensed") {
        cfg.physics_step = PhysicsStep::WhenSensed;
    }
    if let Some(k) = args
        .iter()
        .position(|a| a == "--sense-every")
        .and_then(|i| args.get(i + 1)?.parse().ok())
    {
        cfg.sense_every = k;
    }
    install(&mut world, &mut schedule, cfg).unwrap();
    world.resource_mut::<Verification>().enabled = verify;
    world.init_resource::<Marks>();
    let sets = [
        SimSystems::Sync,
        SimSystems::Sense,
        SimSystems::Guide,
        SimSystems::Actuate,
        SimSystems::Step,
        SimSystems::Writeback,
        SimSystems::Record,
    ];
    // a time mark before the first set and between each two
    schedule.add_systems(mark.before(SimSystems::Sync));
    for (k, s) in sets.iter().enumerate() {
        match sets.get(k + 1) {
            Some(next) => schedule.add_systems(mark.after(*s).before(*next)),
            None => schedule.add_systems(mark.after(*s)),
        };
    }
    let scene = if kind == "sphere" {
        common::Kind::Sphere
    } else {
        common::Kind::Crossing
    };
    common::spawn_scene(scene, n, &mut world);
    if orca {
        common::use_orca(&mut world, &mut schedule);
    }
    for _ in 0..warmup {
        schedule.run(&mut world);
    }
    let mut per_set = vec![Vec::new(); sets.len()];
    let mut total = Vec::new();
    for _ in 0..steps {
        world.resource_mut::<Marks>().0.clear();
        let t = Instant::now();
        schedule.run(&mut world);
        total.push(t.elapsed().as_secs_f64());
        let m = world.resource::<Marks>().0.clone();
        for (k, w) in m.windows(2).enumerate().take(sets.len()) {
            per_set[k].push((w[1] - w[0]).as_secs_f64());
        }
    }
    // the BVH is queried once every `sense_every` steps: the median, over
    // windows of that many consecutive steps, of each window's mean (robust
    // to the shared machine's noise, and it counts the query steps)
    let window = world.resource::<SimConfig>().sense_every.max(1) as usize;
    let median = |v: &mut Vec<f64>| {
        let mut means: Vec<f64> = v
            .chunks_exact(window)
            .map(|c| c.iter().sum::<f64>() / window as f64)
            .collect();
        means.sort_by(f64::total_cmp);
        means[means.len() / 2]
    };
    // each set's time in each of the first K steps (the schedule's bursts)
    if let Some(k) = args
        .iter()
        .position(|a| a == "--per-step")
        .and_then(|i| args.get(i + 1)?.parse::<usize>().ok())
    {
        for (s, v) in sets.iter().zip(&per_set) {
            let ns: Vec<String> = v
                .iter()
                .take(k)
                .map(|x| format!("{:.0}", x * 1e9 / n as f64))
                .collect();
            println!(
                "  {:<10} ns/UAV per step: {}",
                format!("{s:?}"),
                ns.join(" ")
            );
        }
    }
    let t = median(&mut total);
    println!(
        "{kind}, {n} UAVs, {}{}, verifier {}: median step (mean of {window}) {:.3} ms = {:.3} µs per UAV-step",
        if orca { "ORCA" } else { "PN" },
        if all_pairs { ", all-pairs sensing" } else { "" },
        if verify { "on" } else { "off" },
        t * 1e3,
        t * 1e6 / n as f64
    );
    let (mut uavs, mut cands, mut sensed, mut skipped) = (0usize, 0usize, 0usize, 0usize);
    let mut modes = std::collections::BTreeMap::<String, usize>::new();
    for g in world.query::<&Guidance>().iter(&world) {
        *modes.entry(format!("{:?}", g.mode)).or_default() += 1;
    }
    let step = world.resource::<SimClock>().step;
    {
        let cfg = world.resource::<SimConfig>().clone();
        let mut q = world.query::<(Entity, &Motion, &Neighbors)>();
        let physics = world.resource::<Physics>();
        for (me, m, nb) in q.iter(&world) {
            uavs += 1;
            cands += nb.candidates();
            skipped += nb.certified_beyond(step);
            sensed += nb
                .sensed(physics, me, m.position, cfg.sensing_range)
                .count();
        }
    }
    println!(
        "  per UAV at the end: {:.1} candidates ({:.1} certified threat-free for the next step), {:.1} within the sensing range; schedule resets {} in {} steps",
        cands as f64 / uavs.max(1) as f64,
        skipped as f64 / uavs.max(1) as f64,
        sensed as f64 / uavs.max(1) as f64,
        world.resource::<Physics>().schedule_resets(),
        warmup + steps
    );
    println!("  UAV modes at the end: {modes:?}");
    for (s, v) in sets.iter().zip(per_set.iter_mut()) {
        let m = median(v);
        println!(
            "  {:<10} {:>9.3} ms {:>8.3} µs/UAV {:>5.1} %",
            format!("{s:?}"),
            m * 1e3,
            m * 1e6 / n as f64,
            100.0 * m / t
        );
    }
}
