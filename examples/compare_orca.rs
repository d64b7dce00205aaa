//! Quality beside speed: the benchmark scenes flown to the end by PN and by
//! ORCA (dodgy_3d, the same neighbours, see `benches/common.rs`), each
//! certified by the verifier. Prints, per scene and method: collisions,
//! minimum clearance, mean path-length increase over the straight start–goal
//! line, mean time to goal, UAVs that arrived, and the peak overload PN
//! commanded (ORCA sets velocities directly and has no overload limit; the
//! largest turn rate it asks for is printed as an overload equivalent).
//! A third row flies ORCA with its velocity change per step held to the
//! UAV's maximum overload, the limit PN flies within: whether ORCA's result
//! comes from turning faster than the airframe can.
//!
//! `cargo run --release --example compare_orca -- [N]` (default 1 000 UAVs)

use bevy_ecs::prelude::*;
use pn_avoid::sim::*;

#[path = "../benches/common.rs"]
mod common;

struct Quality {
    collisions: usize,
    min_clearance: f64,
    path_increase: f64,
    time_to_goal: f64,
    arrived: usize,
    peak_g: f64,
    steps: usize,
}

/// The avoidance flown.
#[derive(Clone, Copy, PartialEq)]
enum Method {
    Pn,
    Orca,
    /// ORCA with the velocity change per step held to the UAV's overload.
    OrcaLimited,
}

fn fly(kind: common::Kind, n: usize, method: Method, max_steps: usize) -> Quality {
    let orca = method != Method::Pn;
    let mut world = World::new();
    let mut schedule = Schedule::default();
    let cfg = common::bench_config();
    let dt = cfg.dt;
    install(&mut world, &mut schedule, cfg).unwrap();
    common::spawn_scene(kind, n, &mut world);
    match method {
        Method::Pn => {}
        Method::Orca => common::use_orca(&mut world, &mut schedule),
        Method::OrcaLimited => common::use_orca_limited(&mut world, &mut schedule),
    }
    let mut q = world.query::<(Entity, &Uav, &Motion)>();
    let uavs: Vec<(Entity, f64)> = q
        .iter(&world)
        .map(|(e, u, m)| (e, (u.goal.unwrap() - m.position).length()))
        .collect();
    let mut last: Vec<(glam::DVec3, glam::DVec3)> = uavs
        .iter()
        .map(|(e, _)| {
            let m = world.get::<Motion>(*e).unwrap();
            (m.position, m.velocity)
        })
        .collect();
    let mut length = vec![0.0; uavs.len()];
    let mut arrived_at = vec![None; uavs.len()];
    let mut peak_g = 0.0f64;
    let mut steps = 0;
    while steps < max_steps {
        schedule.run(&mut world);
        steps += 1;
        let mut all = true;
        for (k, (e, _)) in uavs.iter().enumerate() {
            if arrived_at[k].is_some() {
                continue;
            }
            let g = world.get::<Guidance>(*e).unwrap();
            let m = world.get::<Motion>(*e).unwrap();
            length[k] += (m.position - last[k].0).length();
            // the turn the step took, as an overload: |Δv| / dt / g
            let dv = (m.velocity - last[k].1).length() / dt / 9.80665;
            peak_g = peak_g.max(if orca { dv } else { g.overload });
            last[k] = (m.position, m.velocity);
            if g.mode == Mode::Arrived {
                arrived_at[k] = Some(steps as f64 * dt);
            } else {
                all = false;
            }
        }
        if all {
            break;
        }
    }
    let v = &world.resource::<Verification>().verifier;
    let records = v.records();
    let arrived: Vec<usize> = (0..uavs.len())
        .filter(|&k| arrived_at[k].is_some())
        .collect();
    let mean = |f: &dyn Fn(usize) -> f64| {
        arrived.iter().map(|&k| f(k)).sum::<f64>() / arrived.len().max(1) as f64
    };
    Quality {
        collisions: v.collisions(),
        min_clearance: records
            .iter()
            .map(|r| r.min_clearance)
            .fold(f64::INFINITY, f64::min),
        path_increase: mean(&|k| length[k] / uavs[k].1 - 1.0),
        time_to_goal: mean(&|k| arrived_at[k].unwrap()),
        arrived: arrived.len(),
        peak_g,
        steps,
    }
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000);
    println!(
        "| scene | method | collisions | min clearance (m) | mean path increase | mean time to goal (s) | arrived | peak overload (g) | steps |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for kind in [common::Kind::Crossing, common::Kind::Sphere] {
        for method in [Method::Pn, Method::Orca, Method::OrcaLimited] {
            let q = fly(kind, n, method, 8_000);
            println!(
                "| {} {n} | {} | {} | {:.3} | {:.2} % | {:.1} | {} / {n} | {:.2} | {} |",
                kind.name(),
                match method {
                    Method::Pn => "PN (pn-avoid)",
                    Method::Orca => "ORCA (dodgy_3d)",
                    Method::OrcaLimited => "ORCA, overload-limited",
                },
                q.collisions,
                q.min_clearance,
                100.0 * q.path_increase,
                q.time_to_goal,
                q.arrived,
                q.peak_g,
                q.steps
            );
        }
    }
}
