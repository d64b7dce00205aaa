//! The independent verifier on plugin runs: Table 1 with the law is a
//! tangent miss, without it a collision; and a scene where the guidance
//! believes its manoeuvre converged but the pass still penetrates is
//! reported as the collision it is.

use bevy_ecs::prelude::*;
use glam::DVec3;
use pn_avoid::sim::*;
use pn_avoid::verify::{Verdict, VerifyConfig};

fn table1(avoid: bool) -> (World, Entity, Entity) {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    let cfg = SimConfig {
        dt: 0.01,
        sensing_range: 50_000.0,
        horizon: f64::INFINITY,
        margin: 0.0,
        ..Default::default()
    };
    install(&mut world, &mut schedule, cfg).unwrap();
    // see the pair from the start, so the counterfactual starts there too
    world.resource_mut::<Verification>().verifier.config = VerifyConfig {
        radius: 30_000.0,
        ..Default::default()
    };
    let uav = Uav::default()
        .with_radius(0.0)
        .with_max_overload(5.0)
        .with_gain(GainPolicy::Fixed(2.6));
    let uav = if avoid { uav } else { uav.without_avoidance() };
    let u = world
        .spawn(UavBundle::new(
            uav,
            DVec3::ZERO,
            Flight {
                speed: 244.0,
                heading: 137f64.to_radians(),
                flight_path: 35f64.to_radians(),
            },
        ))
        .id();
    let o = world
        .spawn(ObstacleBundle::new(
            Obstacle::still(2000.0),
            DVec3::new(-10e3, 10e3, 10e3),
        ))
        .id();
    for _ in 0..10_000 {
        schedule.run(&mut world);
    }
    (world, u, o)
}

#[test]
fn table1_with_the_law_is_a_tangent_miss_and_without_it_a_collision() {
    for avoid in [true, false] {
        let (world, u, o) = table1(avoid);
        let v = &world.resource::<Verification>().verifier;
        let recs = v.records();
        assert_eq!(recs.len(), 1, "{recs:?}");
        let r = recs[0];
        assert_eq!((r.uav, r.other), (u.to_bits(), o.to_bits()));
        println!(
            "avoid {avoid}: {:?}, min distance {:.3} m, clearance {:.4} m at {:.2} s, would have collided {:?}",
            r.verdict, r.min_distance, r.min_clearance, r.time, r.would_have_collided
        );
        // without avoidance the straight line misses the centre by 500.8 m
        // (the guidance core's figure), well inside R_p = 2 km
        assert_eq!(r.would_have_collided, Some(true));
        if avoid {
            assert_eq!(r.verdict, Verdict::TangentMiss);
            assert!(r.min_clearance >= 0.0);
        } else {
            assert_eq!(r.verdict, Verdict::Collision);
            assert!((r.min_distance - 500.8).abs() < 0.1, "{}", r.min_distance);
        }
    }
}

#[test]
fn a_pass_the_guidance_thinks_converged_is_still_judged_by_geometry() {
    // The obstacle flies straight across the UAV's path, so the UAV
    // manoeuvres and converges on its tangent; then, 1.5 s before the pass,
    // it swerves onto the UAV (a waypoint path: the law assumes constant
    // velocity). The UAV, limited to 0.3 g, cannot react in time.
    let mut world = World::new();
    let mut schedule = Schedule::default();
    let cfg = SimConfig {
        dt: 0.02,
        sensing_range: 20_000.0,
        horizon: 120.0,
        ..Default::default()
    };
    install(&mut world, &mut schedule, cfg).unwrap();
    let u = world
        .spawn(UavBundle::new(
            Uav::default()
                .with_radius(5.0)
                .with_max_overload(0.3)
                .with_gain(GainPolicy::Fixed(10.0)),
            DVec3::ZERO,
            Flight {
                speed: 100.0,
                heading: 0.0,
                flight_path: 0.0,
            },
        ))
        .id();
    // crosses (2000, 0, 0) at t = 20 s on its straight leg; at t = 18.5 s
    // (waypoint at y = −75) it turns to where the UAV will be 1.5 s later
    let o = world
        .spawn(ObstacleBundle::new(
            Obstacle::route(
                60.0,
                vec![
                    DVec3::new(2_000.0, -75.0, 0.0),
                    DVec3::new(2_300.0, 0.0, 0.0),
                ],
                50.0,
            ),
            DVec3::new(2_000.0, -1_000.0, 0.0),
        ))
        .id();
    for _ in 0..2_000 {
        schedule.run(&mut world);
    }
    let log = world.resource::<SimLog>();
    let converged = log.events.iter().any(|e| {
        e.entity == u && matches!(e.kind, SimEventKind::Converged { threat } if threat == o)
    });
    let r = world.resource::<Verification>().verifier.records();
    let r = r
        .iter()
        .find(|r| r.other == o.to_bits())
        .expect("an encounter");
    println!(
        "guidance converged: {converged}; verifier: {:?}, clearance {:.2} m at {:.2} s",
        r.verdict, r.min_clearance, r.time
    );
    assert!(
        converged,
        "the guidance believed its manoeuvre converged: {:?}",
        log.events
    );
    assert_eq!(r.verdict, Verdict::Collision);
}
