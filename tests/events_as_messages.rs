//! The plugin's events as bevy messages: a `MessageReader<SimEvent>`
//! sees every event of the log exactly once, in the same order, both with
//! `install` (in the same schedule, after `Record`) and with the bevy_app
//! plugin (in `Update`, the app draining them per frame); with
//! `SimLog::keep` false the log stays empty while the messages still come.

use std::time::Duration;

use bevy_app::{App, Update};
use bevy_ecs::prelude::*;
use bevy_time::{TimePlugin, TimeUpdateStrategy};
use glam::DVec3;
use pn_avoid::sim::*;

#[derive(Resource, Default)]
struct Seen(Vec<SimEvent>);

fn read(mut r: MessageReader<SimEvent>, mut seen: ResMut<Seen>) {
    seen.0.extend(r.read().cloned());
}

/// A head-on pair and an obstacle beside their track: manoeuvres, ends,
/// and a rejected body (negative radius) at the first step.
fn spawn(world: &mut World) {
    for (x, heading) in [(-3000.0, 0.0), (3000.0, std::f64::consts::PI)] {
        world.spawn(UavBundle::new(
            Uav::default()
                .with_radius(5.0)
                .with_max_overload(3.0)
                .with_goal(DVec3::new(-x, 0.0, 0.0)),
            DVec3::new(x, 0.0, 0.0),
            Flight {
                speed: 100.0,
                heading,
                flight_path: 0.0,
            },
        ));
    }
    world.spawn(ObstacleBundle::new(
        Obstacle::still(40.0),
        DVec3::new(0.0, 60.0, 0.0),
    ));
    world.spawn(ObstacleBundle::new(
        Obstacle::still(-1.0),
        DVec3::new(0.0, 900.0, 0.0),
    ));
}

fn config() -> SimConfig {
    SimConfig {
        dt: 0.05,
        sensing_range: 5_000.0,
        ..Default::default()
    }
}

#[test]
fn with_install_every_event_is_read_once() {
    for keep in [true, false] {
        let mut world = World::new();
        let mut schedule = Schedule::default();
        install(&mut world, &mut schedule, config()).unwrap();
        world.resource_mut::<SimLog>().keep = keep;
        world.init_resource::<Seen>();
        schedule.add_systems(read.after(SimSystems::Record));
        spawn(&mut world);
        for _ in 0..1200 {
            schedule.run(&mut world);
        }
        let seen = &world.resource::<Seen>().0;
        let kinds = |k: fn(&SimEventKind) -> bool| seen.iter().filter(|e| k(&e.kind)).count();
        assert!(kinds(|k| matches!(k, SimEventKind::ManeuverStarted { .. })) >= 2);
        assert_eq!(kinds(|k| matches!(k, SimEventKind::Rejected(_))), 1);
        assert_eq!(kinds(|k| matches!(k, SimEventKind::GoalReached)), 2);
        let log = &world.resource::<SimLog>().events;
        if keep {
            assert_eq!(log, seen);
        } else {
            assert!(log.is_empty());
        }
    }
}

#[test]
fn with_the_app_plugin_update_reads_every_event_once() {
    let mut app = App::new();
    app.add_plugins(TimePlugin);
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
        20,
    )));
    app.add_plugins(PnAvoidPlugin::new(config()));
    app.init_resource::<Seen>();
    app.add_systems(Update, read);
    spawn(app.world_mut());
    // 60 s of app time: 1 200 steps of 50 ms
    for _ in 0..3_001 {
        app.update();
    }
    let w = app.world();
    let seen = &w.resource::<Seen>().0;
    assert_eq!(&w.resource::<SimLog>().events, seen);
    assert!(seen.len() >= 5, "{}", seen.len());
}
