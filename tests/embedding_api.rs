//! What an embedder reads back: the verifier's encounters with their
//! bodies as entities and the scene's names on them, and (feature
//! `transform`) each body's `Transform` following its `Motion` in bevy's
//! Y-up frame.

use bevy_ecs::prelude::*;
use bevy_transform::components::Transform;
use pn_avoid::prelude::*;
use pn_avoid::sim::to_y_up;

#[test]
fn encounters_name_their_bodies_as_entities() {
    let scene = pn_avoid::scene::load(std::path::Path::new("scenes/head_on.ron")).unwrap();
    let mut world = World::new();
    let mut schedule = Schedule::default();
    install(&mut world, &mut schedule, scene.config.clone()).unwrap();
    let (uavs, _) = scene.spawn(&mut world);
    for _ in 0..scene.steps {
        schedule.run(&mut world);
    }
    let encounters = world.resource::<Verification>().encounters();
    assert_eq!(encounters.len(), 1, "{encounters:?}");
    let e = encounters[0];
    let ids: Vec<Entity> = uavs.iter().map(|(_, e)| *e).collect();
    assert!(ids.contains(&e.uav) && ids.contains(&e.other) && e.uav != e.other);
    assert_eq!(e.record.uav, e.uav.to_bits());
    assert_ne!(e.record.verdict, Verdict::Collision);
    let mut names: Vec<&str> = [e.uav, e.other]
        .iter()
        .map(|&x| world.get::<Name>(x).unwrap().as_str())
        .collect();
    names.sort();
    assert_eq!(names, ["east", "west"]);
}

#[test]
fn transforms_follow_motion_in_y_up() {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    install(
        &mut world,
        &mut schedule,
        SimConfig {
            dt: 0.05,
            ..Default::default()
        },
    )
    .unwrap();
    // north-east and climbing
    let flight = Flight {
        speed: 60.0,
        heading: std::f64::consts::FRAC_PI_4,
        flight_path: 0.2,
    };
    let u = world
        .spawn((
            UavBundle::new(Uav::default(), DVec3::new(100.0, 200.0, 300.0), flight),
            Transform::default(),
        ))
        .id();
    let scale = glam::Vec3::splat(3.0);
    let rock = world
        .spawn((
            ObstacleBundle::new(
                Obstacle::moving(10.0, DVec3::new(0.0, -5.0, 0.0)),
                DVec3::new(-5_000.0, 0.0, 0.0),
            ),
            Transform::from_scale(scale),
        ))
        .id();
    // without a Transform nothing is added
    let bare = world
        .spawn(ObstacleBundle::new(Obstacle::still(1.0), DVec3::ZERO))
        .id();
    for _ in 0..10 {
        schedule.run(&mut world);
    }
    let m = *world.get::<Motion>(u).unwrap();
    let t = *world.get::<Transform>(u).unwrap();
    assert_eq!(t.translation, to_y_up(m.position));
    assert!(t.translation.y > 300.0, "scene up is bevy's +Y: {t:?}");
    let along = t.forward().dot(to_y_up(m.velocity).normalize());
    assert!(
        (along - 1.0).abs() < 1e-5,
        "forward along the velocity: {along}"
    );
    // wings level: the right vector is horizontal
    assert!(t.right().y.abs() < 1e-5, "{:?}", t.right());

    let o = world.get::<Transform>(rock).unwrap();
    let p = world.get::<Motion>(rock).unwrap().position;
    assert_eq!(o.translation, to_y_up(p));
    assert!(
        o.translation.z > 0.0,
        "moving south (−y) is bevy's +Z: {o:?}"
    );
    assert_eq!(o.scale, scale);
    assert_eq!(o.rotation, glam::Quat::IDENTITY);
    assert!(world.get::<Transform>(bare).is_none());
}
