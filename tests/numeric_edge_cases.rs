//! Numeric edge cases through the plugin, each with a defined outcome and
//! no NaN anywhere in the state: a UAV exactly on the line of sight, zero
//! relative velocity (an obstacle, and another UAV, matching the UAV's
//! velocity), two coincident UAVs, flight-path angles of ±90°, an
//! obstacle spawned inside R_p, and the slowest UAV the plugin accepts.

use bevy_ecs::prelude::*;
use glam::DVec3;
use pn_avoid::guidance::Side;
use pn_avoid::sim::*;

struct Outcome {
    min_distance: f64,
    sides: Vec<Side>,
    inside_events: usize,
    collisions: usize,
    errors: usize,
}

fn flight(speed: f64, heading_deg: f64, flight_path_deg: f64) -> Flight {
    Flight {
        speed,
        heading: heading_deg.to_radians(),
        flight_path: flight_path_deg.to_radians(),
    }
}

/// Runs `steps` steps; checks every UAV's state is finite after each; the
/// minimum centre distance between the first UAV and `other`.
fn run(
    uavs: Vec<(DVec3, Flight, f64)>,
    obstacles: Vec<(DVec3, DVec3, f64)>,
    steps: usize,
) -> Outcome {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    install(
        &mut world,
        &mut schedule,
        SimConfig {
            dt: 0.02,
            sensing_range: 20_000.0,
            horizon: 120.0,
            ..Default::default()
        },
    )
    .unwrap();
    let us: Vec<Entity> = uavs
        .into_iter()
        .map(|(p, f, r)| {
            world
                .spawn(UavBundle::new(
                    Uav::default().with_radius(r).with_max_overload(5.0),
                    p,
                    f,
                ))
                .id()
        })
        .collect();
    let os: Vec<Entity> = obstacles
        .into_iter()
        .map(|(p, v, r)| {
            world
                .spawn(ObstacleBundle::new(Obstacle::moving(r, v), p))
                .id()
        })
        .collect();
    let other = os.first().or(us.get(1)).copied().unwrap();
    let mut min_distance = f64::INFINITY;
    let mut errors = 0;
    for _ in 0..steps {
        schedule.run(&mut world);
        for &u in &us {
            let m = world.get::<Motion>(u).unwrap();
            let f = world.get::<Flight>(u).unwrap();
            let g = world.get::<Guidance>(u).unwrap();
            assert!(m.position.is_finite() && m.velocity.is_finite(), "{m:?}");
            assert!(f.speed.is_finite() && f.heading.is_finite() && f.flight_path.is_finite());
            assert!(g.overload.is_finite(), "{g:?}");
            assert!(g.theta.is_none_or(f64::is_finite) && g.eta.is_none_or(f64::is_finite));
            errors += usize::from(g.error.is_some());
        }
        let a = world.get::<Motion>(us[0]).unwrap().position;
        let b = world.get::<Motion>(other).unwrap().position;
        min_distance = min_distance.min((a - b).length());
    }
    let log = world.resource::<SimLog>();
    let sides = log
        .events
        .iter()
        .filter(|e| e.entity == us[0])
        .filter_map(|e| match e.kind {
            SimEventKind::ManeuverStarted { side, .. } => Some(side),
            _ => None,
        })
        .collect();
    let inside_events = log
        .events
        .iter()
        .filter(|e| matches!(e.kind, SimEventKind::InsideExpandedRadius { .. }))
        .count();
    let collisions = world.resource::<Verification>().verifier.collisions();
    Outcome {
        min_distance,
        sides,
        inside_events,
        collisions,
        errors,
    }
}

#[test]
fn uav_exactly_on_the_line_of_sight_turns_right_by_the_tie_rule() {
    // dead centre: every tangent needs the same change, Right wins
    let o = run(
        vec![(DVec3::ZERO, flight(100.0, 0.0, 0.0), 0.0)],
        vec![(DVec3::new(5_000.0, 0.0, 0.0), DVec3::ZERO, 500.0)],
        4_000,
    );
    assert_eq!(o.sides.first(), Some(&Side::Right), "{:?}", o.sides);
    assert!(o.min_distance >= 500.0, "{}", o.min_distance);
    assert_eq!(o.collisions, 0);
}

#[test]
fn zero_relative_velocity_is_not_a_threat() {
    // an obstacle flying with the UAV, 1 km ahead: never closer, never avoided
    let f = flight(100.0, 30.0, 10.0);
    let o = run(
        vec![(DVec3::ZERO, f, 5.0)],
        vec![(f.velocity().normalize() * 1_000.0, f.velocity(), 100.0)],
        2_000,
    );
    assert!(o.sides.is_empty(), "{:?}", o.sides);
    assert!(
        (o.min_distance - 1_000.0).abs() < 1e-6,
        "{}",
        o.min_distance
    );
    assert_eq!((o.collisions, o.errors), (0, 0));
    // two UAVs in formation: the same
    let o = run(
        vec![(DVec3::ZERO, f, 5.0), (DVec3::new(0.0, 0.0, 100.0), f, 5.0)],
        vec![],
        2_000,
    );
    assert!(o.sides.is_empty());
    assert!((o.min_distance - 100.0).abs() < 1e-6, "{}", o.min_distance);
    assert_eq!((o.collisions, o.errors), (0, 0));
}

#[test]
fn coincident_uavs_are_reported_not_steered() {
    // two UAVs spawned at the same point: inside each other's R_p from the
    // first step. Defined outcome: an InsideExpandedRadius event per UAV
    // per step inside, no command from that pair (no direction to turn
    // from), the verifier's collision; afterwards they separate as they fly.
    let o = run(
        vec![
            (DVec3::ZERO, flight(50.0, 0.0, 0.0), 5.0),
            (DVec3::ZERO, flight(50.0, 90.0, 0.0), 5.0),
        ],
        vec![],
        200,
    );
    assert!(o.inside_events >= 2, "{}", o.inside_events);
    // after the first step they are one step's flight apart
    assert!(o.min_distance < 2.0, "{}", o.min_distance);
    assert_eq!(o.collisions, 1);
}

#[test]
fn vertical_flight_paths_are_handled() {
    // φ = +90° toward an obstacle straight above, and φ = −90° toward one
    // straight below: the heading is undefined, the vertical plane is not;
    // the UAV avoids it without NaN.
    for (fp, z) in [(90.0, 5_000.0), (-90.0, -5_000.0)] {
        let o = run(
            vec![(DVec3::ZERO, flight(100.0, 0.0, fp), 0.0)],
            vec![(DVec3::new(0.0, 0.0, z), DVec3::ZERO, 500.0)],
            4_000,
        );
        assert!(!o.sides.is_empty(), "φ = {fp}: no manoeuvre");
        assert!(o.min_distance >= 500.0, "φ = {fp}: {}", o.min_distance);
        assert_eq!(o.collisions, 0, "φ = {fp}");
    }
}

#[test]
fn obstacle_spawned_inside_rp_is_reported() {
    // the UAV starts 50 m from the centre of a 100 m obstacle. Defined
    // outcome: InsideExpandedRadius events while inside, no command against
    // it (the cone does not exist inside R_p), the verifier's collision; no
    // NaN; it flies out on its course.
    let o = run(
        vec![(DVec3::ZERO, flight(100.0, 0.0, 0.0), 0.0)],
        vec![(DVec3::new(50.0, 0.0, 0.0), DVec3::ZERO, 100.0)],
        300,
    );
    assert!(o.inside_events > 0);
    assert!(o.sides.is_empty(), "{:?}", o.sides);
    assert_eq!(o.collisions, 1);
}

#[test]
fn the_slowest_uav_flies_and_a_slower_one_is_refused() {
    // a speed that is positive but tiny overflowed the turn rates
    // (acceleration over speed): `1e-320 m/s` gave a NaN position in the
    // first step (found by the scene fuzzer). The floor is
    // `limits::MIN_UAV_SPEED`; at it a UAV met head-on is steered with
    // finite states (`run` asserts them every step), below it is refused.
    let floor = pn_avoid::sim::limits::MIN_UAV_SPEED;
    let o = run(
        vec![
            (DVec3::ZERO, flight(floor, 0.0, 0.0), 5.0),
            (DVec3::new(2000.0, 0.0, 0.0), flight(100.0, 180.0, 0.0), 5.0),
        ],
        vec![],
        1500,
    );
    // it was steered (turn rates of 10⁴ rad/s and more) past the pass
    assert!(!o.sides.is_empty() && o.min_distance < 2000.0);
    assert_eq!(o.errors, 0);
    for speed in [1e-320, 0.999 * floor] {
        let mut world = World::new();
        let mut schedule = Schedule::default();
        install(&mut world, &mut schedule, SimConfig::default()).unwrap();
        let u = world
            .spawn(UavBundle::new(
                Uav::default().with_radius(5.0).with_max_overload(5.0),
                DVec3::ZERO,
                flight(speed, 0.0, 0.0),
            ))
            .id();
        schedule.run(&mut world);
        let log = world.resource::<SimLog>();
        assert!(
            log.events.iter().any(|e| e.entity == u
                && matches!(
                    e.kind,
                    SimEventKind::Rejected(SimError::Invalid {
                        what: "UAV speed",
                        ..
                    })
                )),
            "{speed} m/s: {:?}",
            log.events
        );
    }
    // a speed limit below the floor is refused too: the actuation clamps
    // the speed to it
    let mut world = World::new();
    let mut schedule = Schedule::default();
    install(&mut world, &mut schedule, SimConfig::default()).unwrap();
    let u = world
        .spawn(UavBundle::new(
            Uav::default()
                .with_radius(5.0)
                .with_max_overload(5.0)
                .with_speed_limits(f64::MIN_POSITIVE, 200.0),
            DVec3::ZERO,
            flight(50.0, 0.0, 0.0),
        ))
        .id();
    schedule.run(&mut world);
    assert!(
        world
            .resource::<SimLog>()
            .events
            .iter()
            .any(|e| e.entity == u
                && matches!(
                    e.kind,
                    SimEventKind::Rejected(SimError::Invalid {
                        what: "UAV min_speed",
                        ..
                    })
                ))
    );
}
