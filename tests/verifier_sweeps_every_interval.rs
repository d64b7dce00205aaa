//! The verifier cannot be blinded: the interval from the initial state to
//! the first sample is swept like every other (a pass within the first
//! step is a collision, not a clear miss), bodies spawned mid-run have
//! their first interval swept too, and no setting turns an overlap into a
//! miss (out-of-range thresholds are refused by name; in code, where a
//! user can set anything, the verdict caps them).

use bevy_ecs::prelude::*;
use glam::DVec3;
use pn_avoid::scene;
use pn_avoid::sim::*;
use pn_avoid::verify::{Verdict, VerifyConfig};

fn scene_text(verify: &str, uavs: &str, obstacles: &str) -> String {
    format!(
        "(name: \"t\", dt_s: 0.1, duration_s: 0.3, {verify}
          uavs: [{uavs}], obstacles: [{obstacles}])"
    )
}

/// A UAV at 100 m/s, dt 0.1 s, a 1 m obstacle 5 m ahead (surface gap
/// 3.5 m with the UAV's 0.5 m): after one step the UAV is 5 m past it.
/// The sampled gaps are 3.5 m and 3.5 m; the sweep finds the overlap.
#[test]
fn a_pass_through_within_the_first_step_is_a_collision() {
    let text = scene_text(
        "",
        "(name: \"u\", position_m: (0, 0, 0), speed_mps: 100, heading_deg: 0,
          flight_path_deg: 0, radius_m: 0.5)",
        "(name: \"o\", position_m: (5, 0, 0), radius_m: 1)",
    );
    let mut s = scene::parse("t.ron", &text).unwrap();
    s.steps = 1;
    // the guidance sees it (inside the expanded radius at once is not
    // avoidable in a step): what matters is the verdict
    let sum = pn_avoid::run::run(&s, |_, _| {});
    assert_eq!(sum.collisions, 1, "{:?}", sum.encounters);
    let e = &sum.encounters[0];
    assert_eq!(e.verdict, "collision");
    // the centres pass through each other: minimum distance 0 (to rounding)
    assert!(e.min_distance_m < 1e-9, "{}", e.min_distance_m);
    assert!((e.time_s - 0.05).abs() < 1e-9, "{}", e.time_s);
}

/// A head-on pair of UAVs 6 m apart closing at 2 × 60 m/s swaps places
/// within the first step (dt 0.1 s): a collision.
#[test]
fn a_head_on_pair_swapping_places_in_step_one_is_a_collision() {
    let text = scene_text(
        "",
        "(name: \"a\", position_m: (0, 0, 0), speed_mps: 60, heading_deg: 0,
          flight_path_deg: 0, radius_m: 1),
         (name: \"b\", position_m: (6, 0, 0), speed_mps: 60, heading_deg: 180,
          flight_path_deg: 0, radius_m: 1)",
        "",
    );
    let mut s = scene::parse("t.ron", &text).unwrap();
    s.steps = 1;
    let sum = pn_avoid::run::run(&s, |_, _| {});
    assert_eq!(sum.collisions, 1, "{:?}", sum.encounters);
    assert!(sum.encounters[0].min_distance_m < 1e-6);
}

/// A body spawned in the middle of a run: its first step is swept too.
#[test]
fn a_body_spawned_mid_run_has_its_first_interval_swept() {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    install(
        &mut world,
        &mut schedule,
        SimConfig {
            dt: 0.1,
            ..Default::default()
        },
    )
    .unwrap();
    // something already flying, far away
    world.spawn(UavBundle::new(
        Uav::default()
            .with_radius(1.0)
            .with_max_overload(5.0)
            .without_avoidance(),
        DVec3::new(0.0, 50_000.0, 0.0),
        Flight {
            speed: 50.0,
            heading: 0.0,
            flight_path: 0.0,
        },
    ));
    for _ in 0..5 {
        schedule.run(&mut world);
    }
    let o = world
        .spawn(ObstacleBundle::new(
            Obstacle::still(1.0),
            DVec3::new(5.0, 0.0, 0.0),
        ))
        .id();
    let u = world
        .spawn(UavBundle::new(
            Uav::default()
                .with_radius(0.5)
                .with_max_overload(5.0)
                .without_avoidance(),
            DVec3::ZERO,
            Flight {
                speed: 100.0,
                heading: 0.0,
                flight_path: 0.0,
            },
        ))
        .id();
    schedule.run(&mut world);
    let recs = world.resource::<Verification>().verifier.records();
    let r = recs
        .iter()
        .find(|r| r.uav == u.to_bits() && r.other == o.to_bits())
        .expect("the pair is an encounter");
    assert_eq!(r.verdict, Verdict::Collision, "{r:?}");
    assert!((r.time - 0.55).abs() < 1e-9, "{}", r.time);
}

/// The blinding scene: two coincident UAVs with a collision
/// tolerance of 10⁶ m. The scene is refused, naming the field.
#[test]
fn a_scene_cannot_widen_the_thresholds() {
    let uavs = "(name: \"a\", position_m: (0, 0, 0), speed_mps: 10, heading_deg: 0,
          flight_path_deg: 0, radius_m: 5),
         (name: \"b\", position_m: (0, 0, 0), speed_mps: 10, heading_deg: 0,
          flight_path_deg: 0, radius_m: 5)";
    for (verify, field) in [
        (
            "verify: (collision_tolerance_m: 1e6),",
            "collision_tolerance_m",
        ),
        (
            "verify: (collision_tolerance_m: 1.01),",
            "collision_tolerance_m",
        ),
        (
            "verify: (collision_tolerance_m: -0.1),",
            "collision_tolerance_m",
        ),
        ("verify: (tangent_band: 0.06),", "tangent_band"),
        ("verify: (tangent_band: inf),", "tangent_band"),
        ("verify: (radius_m: 1e9),", "radius_m"),
        ("verify: (radius_m: 0),", "radius_m"),
    ] {
        let text = scene_text(verify, uavs, "");
        let e = scene::parse("t.ron", &text).unwrap_err().to_string();
        assert!(e.contains(field) && e.contains("verify"), "{verify}: {e}");
    }
}

/// In code a user can set any tolerance; the verdict caps it at 1 % of the
/// summed radii, so coincident UAVs (−10 m) stay a collision, and the
/// summary states the thresholds it applied.
#[test]
fn a_huge_tolerance_set_in_code_cannot_hide_an_overlap() {
    let cfg = VerifyConfig {
        collision_tolerance: 1e6,
        tangent_band: 1e6,
        ..Default::default()
    };
    assert!(cfg.validate().is_err());
    assert_eq!(cfg.collision_tolerance_for(10.0), 0.1);
    assert_eq!(
        pn_avoid::verify::verdict(-10.0, 10.0, &cfg),
        Verdict::Collision
    );
    assert_eq!(
        pn_avoid::verify::verdict(-0.11, 10.0, &cfg),
        Verdict::Collision
    );
    assert_eq!(
        pn_avoid::verify::verdict(0.6, 10.0, &cfg),
        Verdict::ClearMiss
    );
    assert_eq!(
        pn_avoid::verify::verdict(f64::NAN, 10.0, &cfg),
        Verdict::Collision
    );

    let uavs = "(name: \"a\", position_m: (0, 0, 0), speed_mps: 10, heading_deg: 0,
          flight_path_deg: 0, radius_m: 5),
         (name: \"b\", position_m: (0, 0, 0), speed_mps: 10, heading_deg: 90,
          flight_path_deg: 0, radius_m: 5)";
    let mut s = scene::parse("t.ron", &scene_text("", uavs, "")).unwrap();
    s.verify = cfg;
    let sum = pn_avoid::run::run(&s, |_, _| {});
    assert_eq!(sum.collisions, 1, "{:?}", sum.encounters);
    assert!((sum.encounters[0].min_clearance_m + 10.0).abs() < 1e-9);
    assert_eq!(sum.verifier.collision_tolerance_max_fraction, 0.01);
    assert_eq!(sum.verifier.tangent_band, 0.05);
}

/// A UAV that reached its goal leaves the scene for good: no collider and
/// no sample for the verifier after its arrival, even when an obstacle
/// later flies through the place it left. (Its collider used to be
/// re-created in the step after it was removed, and removed again, every
/// step: the arrived UAV flickered back into the sensing table and, with
/// the verifier's spawn-time samples, was "hit" at its goal by a passing
/// obstacle — the 1 000-UAV sphere's eighth collision.)
#[test]
fn an_arrived_uav_leaves_the_scene_for_good() {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    install(
        &mut world,
        &mut schedule,
        SimConfig {
            dt: 0.1,
            ..Default::default()
        },
    )
    .unwrap();
    let u = world
        .spawn(UavBundle::new(
            Uav::default()
                .with_radius(1.0)
                .with_max_overload(5.0)
                .with_goal(DVec3::new(200.0, 0.0, 0.0)),
            DVec3::ZERO,
            Flight {
                speed: 50.0,
                heading: 0.0,
                flight_path: 0.0,
            },
        ))
        .id();
    let mut steps = 0;
    while world.get::<Guidance>(u).unwrap().mode != Mode::Arrived {
        schedule.run(&mut world);
        steps += 1;
        assert!(steps < 100, "never arrived");
    }
    let arrival = world.resource::<SimClock>().time;
    let left_at = world.get::<Motion>(u).unwrap().position;
    // an obstacle through the very place the UAV left, 10 s later
    world.spawn(ObstacleBundle::new(
        Obstacle::moving(5.0, DVec3::new(0.0, 10.0, 0.0)),
        left_at - DVec3::new(0.0, 100.0, 0.0),
    ));
    for k in 0..200 {
        schedule.run(&mut world);
        assert!(world.get::<PhysicsHandle>(u).is_none(), "step {k}");
        assert_eq!(world.resource::<Physics>().len(), 1, "step {k}");
    }
    let recs = world.resource::<Verification>().verifier.records();
    assert!(
        recs.iter().all(|r| r.last_seen <= arrival + 1e-9),
        "sampled after its arrival at {arrival} s: {recs:?}"
    );
}
