//! Embedding pn-avoid in your own bevy_ecs world: install the plugin, spawn
//! UAVs and obstacles with its components, and run one of your own systems
//! beside it — here a "traffic monitor" that tracks the closest approach
//! between any UAV and anything else and prints a status line every 10 s of
//! simulated time.
//!
//! Run: `cargo run --release --example embed`

use bevy_ecs::prelude::*;
use glam::DVec3;
use pn_avoid::scene::generators::CrossingFlows;
use pn_avoid::sim::*;

/// The user's own resource: the smallest surface gap seen so far.
#[derive(Resource, Default)]
struct Monitor {
    min_gap: f64,
    min_gap_at: f64,
}

/// The user's own system, run after the plugin has written the new state
/// back. It reads the plugin's components and resources.
fn monitor(
    clock: Res<SimClock>,
    mut mon: ResMut<Monitor>,
    physics: Res<Physics>,
    cfg: Res<SimConfig>,
    uavs: Query<(Entity, &Motion, &Uav, &Guidance, &Neighbors)>,
) {
    for (me, m, u, g, neighbors) in &uavs {
        if g.mode == Mode::Arrived {
            continue;
        }
        // after `Writeback`, the sensing table holds the new state
        for n in neighbors.sensed(&physics, me, m.position, cfg.sensing_range) {
            let gap = (n.position - m.position).length() - n.radius - u.radius;
            if gap < mon.min_gap {
                mon.min_gap = gap;
                mon.min_gap_at = clock.time;
            }
        }
    }
    let steps_per_report = (10.0 / 0.05) as u64;
    if clock.step.is_multiple_of(steps_per_report) {
        let (mut avoiding, mut arrived, mut saturated) = (0, 0, 0);
        for (_, _, _, g, _) in &uavs {
            avoiding += usize::from(g.mode == Mode::Avoiding);
            arrived += usize::from(g.mode == Mode::Arrived);
            saturated += usize::from(g.saturated);
        }
        println!(
            "t = {:6.1} s: {avoiding:4} avoiding, {saturated:3} at their overload limit, {arrived:4} arrived; closest approach so far {:.2} m (t = {:.1} s)",
            clock.time, mon.min_gap, mon.min_gap_at
        );
    }
}

fn main() {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    install(
        &mut world,
        &mut schedule,
        SimConfig {
            dt: 0.05,
            sensing_range: 600.0,
            horizon: 6.0,
            ..Default::default()
        },
    )
    .expect("valid configuration");
    schedule.add_systems(monitor.after(SimSystems::Writeback));
    world.insert_resource(Monitor {
        min_gap: f64::INFINITY,
        min_gap_at: 0.0,
    });

    // 400 UAVs in two crossing flows and 40 moving obstacles...
    let uavs = CrossingFlows {
        uavs: 400,
        obstacles: 40,
        block: 1_900.0,
        ..Default::default()
    }
    .spawn(&mut world);
    // ...plus one of our own: a slow, big balloon drifting across.
    world.spawn(ObstacleBundle::new(
        Obstacle::patrol(
            150.0,
            vec![
                DVec3::new(-1_000.0, 1_000.0, 0.0),
                DVec3::new(1_000.0, -1_000.0, 0.0),
            ],
            8.0,
        ),
        DVec3::new(-1_000.0, 1_000.0, 0.0),
    ));

    let mut steps = 0;
    while steps < 4_000
        && uavs
            .iter()
            .any(|&e| world.get::<Guidance>(e).unwrap().mode != Mode::Arrived)
    {
        schedule.run(&mut world);
        steps += 1;
    }
    let log = world.resource::<SimLog>();
    let maneuvers = log
        .events
        .iter()
        .filter(|e| matches!(e.kind, SimEventKind::ManeuverStarted { .. }))
        .count();
    let inside = log
        .events
        .iter()
        .filter(|e| matches!(e.kind, SimEventKind::InsideExpandedRadius { .. }))
        .count();
    let mon = world.resource::<Monitor>();
    println!(
        "done after {steps} steps ({:.1} s): {maneuvers} manoeuvres, {inside} steps inside an expanded radius, closest approach {:.2} m",
        steps as f64 * 0.05,
        mon.min_gap
    );
}
