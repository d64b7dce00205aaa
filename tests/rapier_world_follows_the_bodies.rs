//! The rapier world of `Physics` is what users' scene queries run on (ray
//! casts, intersection tests): after every step each body's collider must be
//! exactly where its `Motion` says, with its radius and its entity, and
//! found there by rapier's own query pipeline; a UAV that reached its goal
//! (or a despawned body) must be gone from it.

use bevy_ecs::prelude::*;
use pn_avoid::scene::generators::CrossingFlows;
use pn_avoid::sim::*;

#[test]
fn every_collider_is_where_its_body_is_after_every_step() {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    let cfg = SimConfig {
        dt: 0.05,
        sensing_range: 600.0,
        horizon: 6.0,
        ..Default::default()
    };
    install(&mut world, &mut schedule, cfg).unwrap();
    CrossingFlows {
        uavs: 200,
        obstacles: 20,
        block: 1_350.0,
        ..Default::default()
    }
    .spawn(&mut world);
    let mut arrived_seen = 0;
    let mut despawned = None;
    for step in 0..1500 {
        if step == 100 {
            // a user despawns an obstacle
            let mut q = world.query_filtered::<Entity, With<Obstacle>>();
            let e = q.iter(&world).min_by_key(|e| e.to_bits()).unwrap();
            world.despawn(e);
            despawned = Some(e);
        }
        schedule.run(&mut world);
        let mut q = world.query::<(
            Entity,
            &Motion,
            Option<&Uav>,
            Option<&Obstacle>,
            &PhysicsHandle,
        )>();
        let bodies: Vec<_> = q
            .iter(&world)
            .map(|(e, m, u, o, h)| {
                let radius = u.map(|u| u.radius).or(o.map(|o| o.radius)).unwrap();
                (e, *m, u.is_some(), radius, *h)
            })
            .collect();
        let physics = world.resource::<Physics>();
        assert_eq!(
            physics.world.colliders.len(),
            bodies.len(),
            "step {step}: one collider per body, no more"
        );
        let queries = physics.world.query_pipeline();
        for (e, m, is_uav, radius, h) in &bodies {
            let c = &physics.world.colliders[h.collider];
            assert_eq!(c.translation(), m.position, "step {step}: {e:?} moved");
            assert_eq!(Physics::entity_of(c), (*e, *is_uav));
            let ball = c.shape().as_ball().unwrap();
            assert_eq!(ball.radius, radius.max(1e-6));
            assert!(
                queries
                    .intersect_point(m.position)
                    .any(|(found, _)| found == h.collider),
                "step {step}: rapier's query pipeline does not find {e:?} at its centre"
            );
        }
        let mut arrived = world.query::<(&Guidance, Has<PhysicsHandle>)>();
        for (g, has) in arrived.iter(&world) {
            if g.mode == Mode::Arrived {
                assert!(!has, "step {step}: an arrived UAV keeps its collider");
            }
        }
        arrived_seen = arrived
            .iter(&world)
            .filter(|(g, _)| g.mode == Mode::Arrived)
            .count();
    }
    assert!(despawned.is_some());
    assert!(
        arrived_seen > 0,
        "the test must see UAVs arrive (and leave the rapier world)"
    );
    println!("{arrived_seen} UAVs arrived and left the rapier world");
}
