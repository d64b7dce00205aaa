//! `SimConfig::physics_step`: with `WhenSensed`, rapier's collision
//! pipeline runs only before a due BVH query instead of after every step.
//! It must change nothing but the work done: each scene below gives the
//! same summary (every encounter, clearance, manoeuvre, arrival, as JSON)
//! both ways — dense crossing traffic (sensing every 15 steps, arrivals
//! removing bodies), a converging ring (its collisions included), timed
//! spawns and removals (a new body forces a query at once). And a user who
//! queries rapier between sensing steps gets, after `Physics::refresh`, a
//! world where every collider is where its body is.

use bevy_ecs::prelude::*;
use pn_avoid::run;
use pn_avoid::scene;
use pn_avoid::scene::generators::CrossingFlows;
use pn_avoid::sim::*;

fn summary(path: &str, when: PhysicsStep) -> (String, usize) {
    let mut s = scene::load(std::path::Path::new(path)).unwrap();
    s.config.physics_step = when;
    let sum = run::run(&s, |_, _| {});
    let maneuvers = sum.uavs.iter().map(|u| u.maneuvers.len()).sum();
    (serde_json::to_string(&sum).unwrap(), maneuvers)
}

fn same_both_ways(path: &str) {
    let (every, maneuvers) = summary(path, PhysicsStep::EveryStep);
    let (lazy, _) = summary(path, PhysicsStep::WhenSensed);
    assert!(maneuvers > 0, "{path}: the scene must make UAVs avoid");
    assert!(every == lazy, "{path}: WhenSensed changed the summary");
}

#[test]
fn crossing_flows_are_unchanged() {
    same_both_ways("scenes/crossing_flows_1000.ron");
}

#[test]
fn converging_ring_is_unchanged() {
    same_both_ways("scenes/ring_64.ron");
}

#[test]
fn timed_spawns_and_removals_are_unchanged() {
    same_both_ways("scenes/timed_events.ron");
}

#[test]
fn a_refreshed_world_has_every_collider_where_its_body_is() {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    let cfg = SimConfig {
        dt: 0.05,
        sensing_range: 600.0,
        horizon: 6.0,
        physics_step: PhysicsStep::WhenSensed,
        ..Default::default()
    };
    let every = cfg.sense_every as usize;
    install(&mut world, &mut schedule, cfg).unwrap();
    CrossingFlows {
        uavs: 100,
        obstacles: 10,
        block: 1_000.0,
        ..Default::default()
    }
    .spawn(&mut world);
    let mut stale_steps = 0;
    for step in 0..(4 * every) {
        if step == 7 {
            // a user despawns an obstacle between two queries
            let mut q = world.query_filtered::<Entity, With<Obstacle>>();
            let e = q.iter(&world).min_by_key(|e| e.to_bits()).unwrap();
            world.despawn(e);
        }
        schedule.run(&mut world);
        if !world.resource::<Physics>().is_current() {
            stale_steps += 1;
        }
        world.resource_mut::<Physics>().refresh();
        assert!(world.resource::<Physics>().is_current());
        let mut q = world.query::<(Entity, &Motion, &PhysicsHandle)>();
        let bodies: Vec<_> = q.iter(&world).map(|(e, m, h)| (e, *m, *h)).collect();
        let physics = world.resource::<Physics>();
        assert_eq!(physics.world.colliders.len(), bodies.len(), "step {step}");
        let queries = physics.world.query_pipeline();
        for (e, m, h) in bodies {
            let c = &physics.world.colliders[h.collider];
            assert_eq!(c.translation(), m.position, "step {step}: {e:?}");
            // rapier's own point query finds it there
            let found = queries
                .intersect_point(m.position)
                .any(|(handle, _)| handle == h.collider);
            assert!(found, "step {step}: {e:?} not found at its position");
        }
    }
    // the pipeline was skipped between queries
    assert!(stale_steps >= 3 * (every - 1), "{stale_steps} stale steps");
}
