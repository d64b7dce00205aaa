//! The time-to-threat schedule (`SimConfig::schedule_threats`, on by
//! default) skips neighbours certified threat-free for the next steps. It
//! must change nothing but the work done: each scene below gives the same
//! summary — every encounter, clearance, manoeuvre, peak overload and
//! arrival, written as JSON — with the schedule on and off. The scenes
//! cover dense crossing traffic (UAV–UAV and moving obstacles), head-on
//! grids, a ring converging on its centre (collisions included: they must
//! match too), and an obstacle patrolling waypoints (its turns exceed the
//! acceleration bound and void the certificates).

use pn_avoid::report;
use pn_avoid::scene;

fn summary(path: &str, schedule: bool) -> (String, usize) {
    let mut s = scene::load(std::path::Path::new(path)).unwrap();
    s.config.schedule_threats = schedule;
    let sum = report::run(&s, |_, _| {});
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
