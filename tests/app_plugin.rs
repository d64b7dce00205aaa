//! The bevy_app plugin (feature `app`, on for the tests through the
//! crate's dev-dependency on itself) in a real `App` with bevy_time and no
//! renderer: the app's own `FixedUpdate` systems still run beside it, one
//! simulated step per fixed tick with simulated time equal to fixed time,
//! edits made by the app's systems are honoured, another schedule can be
//! chosen, and a bad configuration is reported, not a panic.

use std::time::Duration;

use bevy_app::{App, FixedUpdate};
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;
use bevy_time::{Fixed, Time, TimePlugin, TimeUpdateStrategy};
use glam::DVec3;
use pn_avoid::sim::*;

#[derive(Resource, Default)]
struct Ticks(u64);

fn count(mut t: ResMut<Ticks>) {
    t.0 += 1;
}

fn uav(heading: f64) -> UavBundle {
    UavBundle::new(
        Uav::default().with_radius(5.0).with_max_overload(3.0),
        DVec3::ZERO,
        Flight {
            speed: 50.0,
            heading,
            flight_path: 0.0,
        },
    )
}

/// The plugin with a 50 ms step.
fn plugin() -> PnAvoidPlugin {
    PnAvoidPlugin::new(SimConfig {
        dt: 0.05,
        ..Default::default()
    })
}

/// An app whose clock advances by `frame` per update.
fn app(frame: Duration) -> App {
    let mut app = App::new();
    app.add_plugins(TimePlugin);
    app.insert_resource(TimeUpdateStrategy::ManualDuration(frame));
    app
}

#[test]
fn the_apps_fixed_systems_run_and_each_tick_is_one_step() {
    let mut app = app(Duration::from_millis(20));
    // added before the plugin: the plugin used to replace FixedUpdate,
    // and this system never ran
    app.init_resource::<Ticks>();
    app.add_systems(FixedUpdate, count);
    app.add_plugins(plugin());
    let u = app.world_mut().spawn(uav(0.0)).id();
    // 10 s of app time in 20 ms frames: 200 fixed ticks of 50 ms
    for _ in 0..501 {
        app.update();
    }
    let w = app.world();
    assert_eq!(
        w.resource::<Time<Fixed>>().timestep(),
        Duration::from_millis(50)
    );
    let ticks = w.resource::<Ticks>().0;
    let clock = w.resource::<SimClock>();
    assert!((199..=201).contains(&ticks), "{ticks}");
    assert_eq!(clock.step, ticks);
    let fixed = w.resource::<Time<Fixed>>().elapsed_secs_f64();
    assert!((clock.time - fixed).abs() < 1e-9, "{} {fixed}", clock.time);
    // and the UAV flew that time, no more
    let x = w.get::<Motion>(u).unwrap().position.x;
    assert!((x - 50.0 * clock.time).abs() < 1e-6, "{x}");
    assert!(w.get_resource::<PnAvoidError>().is_none());
}

#[test]
fn edits_by_the_apps_systems_are_honoured() {
    // a user's system before the plugin's: turns the UAV north at 2 s
    fn turn(clock: Res<SimClock>, mut q: Query<&mut Flight>) {
        if clock.step == 40 {
            for mut f in &mut q {
                f.heading = std::f64::consts::FRAC_PI_2;
            }
        }
    }
    let mut app = app(Duration::from_millis(50));
    app.add_systems(FixedUpdate, turn.before(SimSystems::Sync));
    app.add_plugins(plugin());
    let u = app.world_mut().spawn(uav(0.0)).id();
    for _ in 0..81 {
        app.update();
    }
    let w = app.world();
    assert_eq!(w.resource::<SimClock>().step, 80);
    let p = w.get::<Motion>(u).unwrap().position;
    // 2 s east, then 2 s north, at 50 m/s
    assert!(
        (p.x - 100.0).abs() < 1e-6 && (p.y - 100.0).abs() < 1e-6,
        "{p}"
    );
}

#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
struct MySteps;

#[test]
fn another_schedule_steps_once_per_run() {
    let mut app = App::new();
    app.add_plugins(PnAvoidPlugin::new(SimConfig::default()).in_schedule(MySteps));
    app.world_mut().spawn(uav(0.0));
    for _ in 0..7 {
        app.world_mut().run_schedule(MySteps);
    }
    // updates of the app do not step it
    app.update();
    assert_eq!(app.world().resource::<SimClock>().step, 7);
}

#[test]
fn a_bad_configuration_is_reported_not_a_panic() {
    let mut app = app(Duration::from_millis(50));
    app.add_plugins(PnAvoidPlugin::new(SimConfig {
        dt: -1.0,
        ..Default::default()
    }));
    app.world_mut().spawn(uav(0.0));
    for _ in 0..5 {
        app.update();
    }
    let err = app.world().get_resource::<PnAvoidError>();
    assert!(
        matches!(err, Some(PnAvoidError(SimError::Invalid { .. }))),
        "{err:?}"
    );
    assert!(app.world().get_resource::<SimClock>().is_none());
}
