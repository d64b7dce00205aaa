//! pn-avoid as a bevy_app plugin (feature `app`; `cargo run` of an example
//! has it through the crate's dev-dependency on itself): 200 UAVs in two
//! crossing flows, in an `App` with bevy_time and no renderer, and one of
//! the app's own systems in `FixedUpdate` beside the plugin's, printing a
//! status line every 5 s of simulated time. The app's clock is advanced by
//! hand (`TimeUpdateStrategy::ManualDuration`), as a headless server or a
//! test would; with `DefaultPlugins` it is the wall clock.
//!
//! Run: `cargo run --release --example app`

use std::time::Duration;

use bevy_app::{App, FixedUpdate};
use bevy_ecs::prelude::*;
use bevy_time::{TimePlugin, TimeUpdateStrategy};
use pn_avoid::scene::generators::CrossingFlows;
use pn_avoid::sim::*;

/// The app's own system: runs after the plugin has written the new state.
fn status(clock: Res<SimClock>, q: Query<&Guidance>, log: Res<SimLog>) {
    if !clock.step.is_multiple_of(100) {
        return;
    }
    let (mut avoiding, mut arrived) = (0, 0);
    for g in &q {
        avoiding += usize::from(g.mode == Mode::Avoiding);
        arrived += usize::from(g.mode == Mode::Arrived);
    }
    println!(
        "t = {:5.1} s: {avoiding:3} avoiding, {arrived:3} arrived, {} events so far",
        clock.time,
        log.events.len()
    );
}

fn main() {
    let mut app = App::new();
    app.add_plugins(TimePlugin);
    // 60 frames a second of app time
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        1.0 / 60.0,
    )));
    app.add_systems(FixedUpdate, status.after(SimSystems::Record));
    app.add_plugins(PnAvoidPlugin::new(SimConfig {
        dt: 0.05,
        sensing_range: 600.0,
        horizon: 6.0,
        ..Default::default()
    }));
    let uavs = CrossingFlows {
        uavs: 200,
        obstacles: 20,
        block: 1_200.0,
        ..Default::default()
    }
    .spawn(app.world_mut());
    // 60 s of app time
    for _ in 0..3_600 {
        app.update();
    }
    let w = app.world_mut();
    let arrived = uavs
        .iter()
        .filter(|&&e| {
            w.get::<Guidance>(e)
                .is_some_and(|g| g.mode == Mode::Arrived)
        })
        .count();
    let clock = w.resource::<SimClock>();
    let collisions = w.resource::<Verification>().verifier.collisions();
    println!(
        "after 60 s of app time: {} steps, {:.2} s simulated, {arrived} of {} arrived, {collisions} collisions",
        clock.step,
        clock.time,
        uavs.len()
    );
}
