//! 1 000 UAVs in two crossing flows with 100 moving obstacles, through the
//! plugin: most UAVs must manoeuvre, none penetrates any R_p (checked
//! geometrically here, every step, with a spatial hash over all bodies),
//! and every UAV reaches its goal.

use std::collections::HashMap;

use bevy_ecs::prelude::*;
use glam::DVec3;
use pn_avoid::scene::generators::CrossingFlows;
use pn_avoid::sim::*;
use pn_avoid::verify::Verdict;

/// Result of a swarm run.
#[derive(Debug)]
struct Report {
    steps: usize,
    uavs: usize,
    maneuvered: usize,
    arrived: usize,
    /// Smallest surface gap seen between a UAV and any other body, m.
    min_gap: f64,
    /// (step, uav, other, gap) of every penetration.
    penetrations: Vec<(usize, Entity, Entity, f64)>,
    /// The verifier's encounters: (collisions, tangent misses, clear misses).
    verifier: (usize, usize, usize),
}

fn check_gaps(world: &mut World, step: usize, report: &mut Report) {
    // every live body: position, radius, is_uav
    let mut bodies: Vec<(Entity, DVec3, f64, bool)> = Vec::new();
    let mut q = world.query::<(
        Entity,
        &Motion,
        Option<&Uav>,
        Option<&Obstacle>,
        Option<&Guidance>,
    )>();
    for (e, m, u, o, g) in q.iter(world) {
        match (u, o) {
            (Some(u), _) if g.is_some_and(|g| g.mode != Mode::Arrived) => {
                bodies.push((e, m.position, u.radius, true))
            }
            (None, Some(o)) => bodies.push((e, m.position, o.radius, false)),
            _ => {}
        }
    }
    let rmax = bodies.iter().map(|b| b.2).fold(0.0, f64::max);
    let cell = 2.0 * rmax + 1.0;
    let key = |p: DVec3| {
        (
            (p.x / cell).floor() as i64,
            (p.y / cell).floor() as i64,
            (p.z / cell).floor() as i64,
        )
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    for (i, b) in bodies.iter().enumerate() {
        grid.entry(key(b.1)).or_default().push(i);
    }
    for (i, a) in bodies.iter().enumerate() {
        if !a.3 {
            continue;
        }
        let (kx, ky, kz) = key(a.1);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&(kx + dx, ky + dy, kz + dz)) else {
                        continue;
                    };
                    for &j in list {
                        let b = &bodies[j];
                        if j == i || (b.3 && j < i) {
                            continue; // UAV pairs once
                        }
                        let gap = (a.1 - b.1).length() - a.2 - b.2;
                        report.min_gap = report.min_gap.min(gap);
                        if gap < 0.0 {
                            report.penetrations.push((step, a.0, b.0, gap));
                        }
                    }
                }
            }
        }
    }
}

fn run(scene: &CrossingFlows, cfg: SimConfig, max_steps: usize) -> Report {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    install(&mut world, &mut schedule, cfg).unwrap();
    let uavs = scene.spawn(&mut world);
    let mut report = Report {
        steps: 0,
        uavs: uavs.len(),
        maneuvered: 0,
        arrived: 0,
        min_gap: f64::INFINITY,
        penetrations: vec![],
        verifier: (0, 0, 0),
    };
    for step in 0..max_steps {
        schedule.run(&mut world);
        report.steps = step + 1;
        check_gaps(&mut world, step, &mut report);
        let arrived = uavs
            .iter()
            .filter(|&&e| world.get::<Guidance>(e).unwrap().mode == Mode::Arrived)
            .count();
        if arrived == uavs.len() {
            break;
        }
    }
    report.arrived = uavs
        .iter()
        .filter(|&&e| world.get::<Guidance>(e).unwrap().mode == Mode::Arrived)
        .count();
    report.maneuvered = uavs
        .iter()
        .filter(|&&e| world.get::<Guidance>(e).unwrap().maneuvers > 0)
        .count();
    let rejected = world
        .resource::<SimLog>()
        .events
        .iter()
        .filter(|e| matches!(e.kind, SimEventKind::Rejected(_)))
        .count();
    assert_eq!(rejected, 0);
    let v = &world.resource::<Verification>().verifier;
    let recs = v.records();
    let count = |verdict| recs.iter().filter(|r| r.verdict == verdict).count();
    report.verifier = (
        count(Verdict::Collision),
        count(Verdict::TangentMiss),
        count(Verdict::ClearMiss),
    );
    report
}

fn swarm_config() -> SimConfig {
    SimConfig {
        dt: 0.05,
        sensing_range: 600.0,
        horizon: 6.0,
        goal_tolerance: 10.0,
        ..Default::default()
    }
}

#[test]
fn thousand_uavs_cross_with_no_penetration_and_all_arrive() {
    let scene = CrossingFlows::default(); // 1 000 UAVs, 100 obstacles
    let r = run(&scene, swarm_config(), 4_000);
    let fraction = r.maneuvered as f64 / r.uavs as f64;
    println!(
        "{} UAVs, {} steps: {:.1} % manoeuvred, {} arrived, min gap {:.3} m, {} penetrations (first: {:?})",
        r.uavs,
        r.steps,
        100.0 * fraction,
        r.arrived,
        r.min_gap,
        r.penetrations.len(),
        &r.penetrations[..r.penetrations.len().min(12)]
    );
    println!(
        "verifier: {} collisions, {} tangent misses, {} clear misses",
        r.verifier.0, r.verifier.1, r.verifier.2
    );
    assert_eq!(r.uavs, 1000);
    // the README's "0 collisions" on this test, by the independent verifier
    assert_eq!(r.verifier.0, 0, "verifier collisions");
    assert!(
        r.verifier.1 > 0,
        "tangent misses: the pairs did avoid each other"
    );
    assert!(fraction > 0.5, "only {:.1} % manoeuvred", 100.0 * fraction);
    assert!(
        r.penetrations.is_empty(),
        "{} penetrations",
        r.penetrations.len()
    );
    assert_eq!(r.arrived, r.uavs, "not every UAV reached its goal");
}
