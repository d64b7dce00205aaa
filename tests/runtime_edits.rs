//! Edits of a running scene (`sim` module `edits`): a changed radius
//! reaches the collider and the sensing, so guidance and verifier judge
//! the same sphere; an edit that fails the spawn checks removes the body
//! with an event; removing `Uav` without despawning removes the body; a
//! changed `dt` or an invalid configuration is undone with an event, a
//! valid change is kept.

mod common;

use bevy_ecs::prelude::*;
use glam::DVec3;
use pn_avoid::sim::*;

fn world() -> (World, Schedule) {
    common::world_with(SimConfig {
        dt: 0.05,
        sensing_range: 5_000.0,
        ..Default::default()
    })
}

fn uav(world: &mut World) -> Entity {
    world
        .spawn(UavBundle::new(
            Uav::default().with_radius(5.0).with_max_overload(3.0),
            DVec3::ZERO,
            Flight {
                speed: 100.0,
                heading: 0.0,
                flight_path: 0.0,
            },
        ))
        .id()
}

fn collider_radius(world: &World, e: Entity) -> f64 {
    let physics = world.resource::<Physics>();
    let h = world.get::<PhysicsHandle>(e).unwrap();
    physics.world.colliders[h.collider]
        .shape()
        .as_ball()
        .unwrap()
        .radius
}

fn started(world: &World, u: Entity) -> usize {
    world
        .resource::<SimLog>()
        .events
        .iter()
        .filter(|e| e.entity == u && matches!(e.kind, SimEventKind::ManeuverStarted { .. }))
        .count()
}

/// The UAV flies at an obstacle 150 m off its track, grown from 50 m to
/// `grown` m after 1 s; manoeuvres started, collisions.
fn fly_past(grown: f64) -> (usize, usize) {
    let (mut world, mut schedule) = world();
    let u = uav(&mut world);
    // clear at 50 m (R_p 55 m), a threat at 300 m
    let o = world
        .spawn(ObstacleBundle::new(
            Obstacle::still(50.0),
            DVec3::new(3_000.0, 150.0, 0.0),
        ))
        .id();
    for _ in 0..20 {
        schedule.run(&mut world);
    }
    world.get_mut::<Obstacle>(o).unwrap().radius = grown;
    schedule.run(&mut world);
    assert_eq!(collider_radius(&world, o), grown);
    for _ in 0..800 {
        schedule.run(&mut world);
    }
    let collisions = world.resource::<Verification>().verifier.collisions();
    (started(&world, u), collisions)
}

#[test]
fn a_grown_obstacle_is_avoided_and_collided_at_its_new_radius() {
    assert_eq!(fly_past(50.0), (0, 0));
    let (maneuvers, collisions) = fly_past(300.0);
    assert!(maneuvers >= 1, "the sensing kept the old radius");
    assert_eq!(collisions, 0);
}

#[test]
fn an_invalid_edit_removes_the_body_with_an_event() {
    let (mut world, mut schedule) = world();
    let u = uav(&mut world);
    let o = world
        .spawn(ObstacleBundle::new(
            Obstacle::still(50.0),
            DVec3::new(3_000.0, 0.0, 0.0),
        ))
        .id();
    schedule.run(&mut world);
    assert_eq!(world.resource::<Physics>().len(), 2);
    world.get_mut::<Obstacle>(o).unwrap().radius = f64::NAN;
    world.get_mut::<Uav>(u).unwrap().max_overload = -1.0;
    schedule.run(&mut world);
    assert_eq!(world.resource::<Physics>().len(), 0);
    let rejected: Vec<Entity> = world
        .resource::<SimLog>()
        .events
        .iter()
        .filter(|e| matches!(e.kind, SimEventKind::Rejected(_)))
        .map(|e| e.entity)
        .collect();
    assert!(
        rejected.contains(&u) && rejected.contains(&o),
        "{rejected:?}"
    );
    for _ in 0..5 {
        schedule.run(&mut world);
    }
    assert!(world.get::<PhysicsHandle>(u).is_none());
    // marked, so a user's query can leave it out
    let mut live = world.query_filtered::<Entity, (With<Uav>, Without<Rejected>)>();
    assert_eq!(live.iter(&world).count(), 0);
    assert!(world.get::<Rejected>(o).is_some());
}

#[test]
fn removing_uav_without_despawning_removes_the_body() {
    let (mut world, mut schedule) = world();
    let u = uav(&mut world);
    schedule.run(&mut world);
    assert_eq!(world.resource::<Physics>().len(), 1);
    world.entity_mut(u).remove::<Uav>();
    schedule.run(&mut world);
    assert_eq!(world.resource::<Physics>().len(), 0);
    assert!(world.get::<PhysicsHandle>(u).is_none());
}

#[test]
fn a_changed_dt_is_undone_a_valid_change_is_kept() {
    let (mut world, mut schedule) = world();
    uav(&mut world);
    for _ in 0..14 {
        schedule.run(&mut world);
    }
    world.resource_mut::<SimConfig>().dt = 0.5;
    schedule.run(&mut world);
    let clock = *world.resource::<SimClock>();
    assert_eq!(clock.step, 15);
    assert!((clock.time - 0.75).abs() < 1e-12, "{}", clock.time);
    assert_eq!(world.resource::<SimConfig>().dt, 0.05);
    world.resource_mut::<SimConfig>().horizon = f64::NAN;
    schedule.run(&mut world);
    assert_eq!(
        world.resource::<SimConfig>().horizon,
        SimConfig::default().horizon
    );
    let refused = world
        .resource::<SimLog>()
        .events
        .iter()
        .filter(|e| matches!(e.kind, SimEventKind::ConfigEditRefused(_)))
        .count();
    assert_eq!(refused, 2);
    world.resource_mut::<SimConfig>().sensing_range = 800.0;
    schedule.run(&mut world);
    assert_eq!(world.resource::<SimConfig>().sensing_range, 800.0);
}

/// A UAV rejected by an edit while avoiding is no longer guided: its
/// guidance state is frozen and it issues no events (before, the guidance
/// went on commanding it from the candidates it last had).
#[test]
fn a_uav_rejected_while_avoiding_is_not_guided() {
    let (mut world, mut schedule) = world();
    let u = uav(&mut world);
    // a crosser, so that the geometry (and any command) changes every step
    world.spawn(ObstacleBundle::new(
        Obstacle::moving(100.0, DVec3::new(0.0, 40.0, 0.0)),
        DVec3::new(2_500.0, -1_000.0, 0.0),
    ));
    let mut steps = 0;
    while world.get::<Guidance>(u).unwrap().mode != Mode::Avoiding {
        schedule.run(&mut world);
        steps += 1;
        assert!(steps < 400, "never started avoiding");
    }
    world.get_mut::<Uav>(u).unwrap().radius = -1.0;
    schedule.run(&mut world);
    assert!(world.get::<Rejected>(u).is_some());
    let frozen = world.get::<Guidance>(u).unwrap().clone();
    let changed = world
        .entity(u)
        .get_ref::<Guidance>()
        .unwrap()
        .last_changed();
    let events = world.resource::<SimLog>().events.len();
    for _ in 0..40 {
        schedule.run(&mut world);
    }
    let now = world.entity(u).get_ref::<Guidance>().unwrap();
    assert_eq!(now.last_changed(), changed, "the guidance wrote it");
    assert_eq!(*now, frozen);
    let later: Vec<_> = world.resource::<SimLog>().events[events..]
        .iter()
        .filter(|e| e.entity == u)
        .collect();
    assert!(later.is_empty(), "{later:?}");
}

/// A UAV spawned without `Flight` takes its flight state from its
/// `Motion` velocity and flies; without a velocity either it is refused
/// with `MissingFlight`.
#[test]
fn a_uav_without_flight_flies_on_its_velocity() {
    let (mut world, mut schedule) = world();
    let v = DVec3::new(30.0, 40.0, 0.0);
    let u = world
        .spawn((
            Uav::default().with_radius(5.0),
            Motion {
                position: DVec3::ZERO,
                velocity: v,
            },
        ))
        .id();
    let still = world.spawn((Uav::default(), Motion::default())).id();
    for _ in 0..20 {
        schedule.run(&mut world);
    }
    let f = *world.get::<Flight>(u).expect("derived at spawn");
    assert!((f.speed - 50.0).abs() < 1e-12, "{f:?}");
    assert!((f.heading - 0.8f64.atan2(0.6)).abs() < 1e-12, "{f:?}");
    assert_eq!(f.flight_path, 0.0);
    let p = world.get::<Motion>(u).unwrap().position;
    assert!((p - v * 20.0 * 0.05).length() < 1e-9, "{p}");
    assert!(world.get::<Rejected>(still).is_some());
    assert!(world.resource::<SimLog>().events.iter().any(|e| e.entity == still
        && e.kind == SimEventKind::Rejected(SimError::MissingFlight)));
    assert!(world.get::<Rejected>(u).is_none());
}

/// Removing a flying UAV's `Flight` gives it the flight state of its
/// velocity again: it keeps flying as it was.
#[test]
fn removing_flight_keeps_the_uav_flying_as_it_was() {
    let (mut world, mut schedule) = world();
    let u = uav(&mut world);
    for _ in 0..5 {
        schedule.run(&mut world);
    }
    let before = *world.get::<Flight>(u).unwrap();
    world.entity_mut(u).remove::<Flight>();
    schedule.run(&mut world);
    let after = *world.get::<Flight>(u).expect("re-derived");
    assert!((after.speed - before.speed).abs() < 1e-9);
    assert!((after.heading - before.heading).abs() < 1e-9);
    assert!(world.get::<PhysicsHandle>(u).is_some());
    assert!(world.get::<Rejected>(u).is_none());
}
