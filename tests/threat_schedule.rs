//! The time-to-threat schedule (`SimConfig::schedule_threats`, on by
//! default) skips neighbours certified threat-free for the next steps. It
//! must change nothing but the work done: each scene below gives the same
//! summary — every encounter, clearance, manoeuvre, peak overload and
//! arrival, written as JSON — with the schedule on and off. The scenes
//! cover dense crossing traffic (UAV–UAV and moving obstacles), head-on
//! grids, a ring converging on its centre (collisions included: they must
//! match too), and an obstacle patrolling waypoints (its turns exceed the
//! acceleration bound and void the certificates). With the schedule a
//! UAV's turn back to its goal is checked only against the bodies due
//! that step (`AllSensed::certifies` in `src/sim/guide/decide.rs`); a
//! certified body could differ from the full check only when the turned
//! line would meet its sphere within the first step or graze it by less
//! than a step's acceleration (a_max dt², centimetres), and these scenes
//! show no such case.

use bevy_ecs::prelude::*;
use pn_avoid::run;
use pn_avoid::scene;
use pn_avoid::scene::generators::CrossingFlows;
use pn_avoid::sim::*;

fn summary(path: &str, schedule: bool) -> (String, usize) {
    let mut s = scene::load(std::path::Path::new(path)).unwrap();
    s.config.schedule_threats = schedule;
    let sum = run::run(&s, |_, _| {});
    let maneuvers = sum.uavs.iter().map(|u| u.maneuvers.len()).sum();
    (serde_json::to_string(&sum).unwrap(), maneuvers)
}

fn same_with_and_without(path: &str) {
    let (on, maneuvers) = summary(path, true);
    let (off, _) = summary(path, false);
    assert!(maneuvers > 0, "{path}: the scene must make UAVs avoid");
    assert!(on == off, "{path}: the schedule changed the summary");
    println!("{path}: identical summaries ({maneuvers} manoeuvres)");
}

#[test]
fn crossing_flows_are_unchanged() {
    same_with_and_without("scenes/crossing_flows_1000.ron");
}

#[test]
fn head_on_grids_are_unchanged() {
    same_with_and_without("scenes/grids_head_on.ron");
}

#[test]
fn converging_ring_is_unchanged() {
    same_with_and_without("scenes/ring_64.ron");
}

#[test]
fn waypoint_patrol_is_unchanged() {
    same_with_and_without("scenes/moving_obstacle.ron");
}

/// The final states of 200 crossing UAVs (and 20 obstacles) after 400
/// steps in which `change` is applied to the world every 50 steps (from
/// step 25), with the schedule on or off.
fn states_with_changes(schedule_threats: bool, change: fn(&mut World)) -> String {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    let cfg = SimConfig {
        dt: 0.05,
        sensing_range: 600.0,
        horizon: 6.0,
        schedule_threats,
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
    for step in 0..400 {
        if step % 50 == 25 {
            change(&mut world);
        }
        schedule.run(&mut world);
    }
    let mut q = world.query::<(Entity, &Motion, &Guidance)>();
    let mut rows: Vec<_> = q
        .iter(&world)
        .map(|(e, m, g)| (e.to_bits(), m.position.to_array(), g.maneuvers, g.mode))
        .collect();
    rows.sort_by_key(|r| r.0);
    format!("{rows:?}")
}

/// A flight state changed from outside the plugin (between two steps) is
/// what the guidance and the actuation use at once, schedule on or off:
/// the same states after the change, bit for bit.
#[test]
fn a_flight_state_set_by_the_user_is_seen_at_once() {
    // every UAV turns 20° left and speeds up by 5 %
    let change = |world: &mut World| {
        let mut q = world.query::<&mut Flight>();
        for mut f in q.iter_mut(world) {
            f.heading += 20f64.to_radians();
            f.speed *= 1.05;
        }
    };
    assert!(
        states_with_changes(true, change) == states_with_changes(false, change),
        "the schedule changed the outcome of outside changes"
    );
}

/// While a UAV keeps its velocity its certificates bound only the
/// neighbour's acceleration; the first step it turns must void them (the
/// unit tests of `sim::guide` check that directly). Here every UAV is sent
/// to a new goal 90° to its left every 50 steps, so each starts a turn at
/// its overload limit from straight flight: the same states as without the
/// schedule, bit for bit.
#[test]
fn a_uav_turning_from_straight_flight_ends_as_without_the_schedule() {
    let change = |world: &mut World| {
        let mut q = world.query::<(&mut Uav, &Flight, &Motion)>();
        for (mut u, f, m) in q.iter_mut(world) {
            let left = f.heading + std::f64::consts::FRAC_PI_2;
            u.goal = Some(m.position + 5_000.0 * glam::DVec3::new(left.cos(), left.sin(), 0.0));
        }
    };
    assert!(
        states_with_changes(true, change) == states_with_changes(false, change),
        "the schedule changed the outcome of the UAVs' own turns"
    );
}
