//! Where the time of one fixed step goes: runs a seeded scene on one thread
//! and prints the median time of each system set (Sync, Sense, Guide,
//! Actuate, Step, Writeback, Record) per step and per UAV-step.
//!
//! `cargo run --release --example step_profile -- [crossing|sphere] N [STEPS] [--verify]`

use std::time::Instant;

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::SingleThreadedExecutor;
use pn_avoid::sim::scenarios::{Antipodal, CrossingFlows, Fleet, Layout, ObstacleBox, Occupancy};
use pn_avoid::sim::*;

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
    bevy_tasks::ComputeTaskPool::get_or_init(|| {
        bevy_tasks::TaskPoolBuilder::new().num_threads(1).build()
    });
    let mut world = World::new();
    let mut schedule = Schedule::default();
    schedule.set_executor(SingleThreadedExecutor::new());
    let (cfg, warmup) = scene_config(&kind);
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
    spawn(&kind, n, &mut world);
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
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let t = median(&mut total);
    println!(
        "{kind}, {n} UAVs, verifier {}: median step {:.3} ms = {:.3} µs per UAV-step",
        if verify { "on" } else { "off" },
        t * 1e3,
        t * 1e6 / n as f64
    );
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

/// The benchmark scenes' settings and warm-up (steps until the UAVs meet).
fn scene_config(kind: &str) -> (SimConfig, usize) {
    let cfg = SimConfig {
        dt: 0.05,
        sensing_range: 600.0,
        horizon: 6.0,
        ..Default::default()
    };
    match kind {
        "sphere" => (cfg, 1200),
        _ => (cfg, 300),
    }
}

fn spawn(kind: &str, n: usize, world: &mut World) {
    let scale = (n as f64 / 1000.0).sqrt();
    match kind {
        "sphere" => {
            let radius = 5000.0 * scale;
            let g = Antipodal {
                layout: Layout::Sphere,
                uavs: n,
                radius,
                centre: Default::default(),
                seed: 1,
                jitter: 0.1,
                fleet: Fleet::default(),
            }
            .generate();
            let mut occ = Occupancy::new(200.0);
            for u in &g.uavs {
                occ.insert(u.motion.position, u.uav.radius);
            }
            let h = 0.6 * radius;
            let o = ObstacleBox {
                count: n / 10,
                min: glam::DVec3::splat(-h),
                max: glam::DVec3::splat(h),
                radius: (20.0, 50.0),
                speed: (5.0, 20.0),
                horizontal: false,
                seed: 2,
            }
            .generate(&mut occ);
            g.spawn(world);
            o.spawn(world);
        }
        _ => {
            CrossingFlows {
                uavs: n,
                obstacles: n / 10,
                block: 3000.0 * scale,
                ..Default::default()
            }
            .spawn(world);
        }
    }
}
