//! Through the plugin: a fast moving obstacle crossing the UAV's path, and a
//! symmetric head-on pair of UAVs. Both pass without penetrating R_p
//! (checked every step on the bodies' positions), and reach their goals.

use bevy_ecs::prelude::*;
use glam::DVec3;
use pn_avoid::guidance::Side;
use pn_avoid::sim::*;

fn world_with(cfg: SimConfig) -> (World, Schedule) {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    install(&mut world, &mut schedule, cfg).unwrap();
    (world, schedule)
}

fn started(world: &World, who: Entity) -> Vec<Side> {
    world
        .resource::<SimLog>()
        .events
        .iter()
        .filter(|e| e.entity == who)
        .filter_map(|e| match e.kind {
            SimEventKind::ManeuverStarted { side, .. } => Some(side),
            _ => None,
        })
        .collect()
}

#[test]
fn moving_obstacle_crossing_the_path_is_avoided() {
    let (mut world, mut schedule) = world_with(SimConfig {
        dt: 0.02,
        sensing_range: 10_000.0,
        horizon: 60.0,
        ..Default::default()
    });
    let uav = world
        .spawn(UavBundle::new(
            Uav::default()
                .with_radius(5.0)
                .with_max_overload(4.0)
                .with_goal(DVec3::new(9_000.0, 0.0, 0.0)),
            DVec3::ZERO,
            Flight {
                speed: 100.0,
                heading: 0.0,
                flight_path: 0.0,
            },
        ))
        .id();
    // 60 m/s across the UAV's track: both would be at (3000, 0, 0) at t = 30 s
    let v_obs = DVec3::new(0.0, 60.0, 0.0);
    let obs = world
        .spawn(ObstacleBundle::new(
            Obstacle::moving(200.0, v_obs),
            DVec3::new(3_000.0, -1_800.0, 0.0),
        ))
        .id();
    let rp = 205.0;
    let mut min_d = f64::INFINITY;
    for _ in 0..10_000 {
        schedule.run(&mut world);
        if world.get::<Guidance>(uav).unwrap().mode == Mode::Arrived {
            break;
        }
        let d = (world.get::<Motion>(uav).unwrap().position
            - world.get::<Motion>(obs).unwrap().position)
            .length();
        min_d = min_d.min(d);
    }
    let sides = started(&world, uav);
    println!("moving obstacle: manoeuvres {sides:?}, min distance {min_d:.3} m (R_p {rp} m)");
    assert!(!sides.is_empty(), "the crossing obstacle is a threat");
    assert!(min_d >= rp, "penetrated R_p: {min_d}");
    // the obstacle moved with its velocity throughout
    assert_eq!(world.get::<Motion>(obs).unwrap().velocity, v_obs);
    assert_eq!(world.get::<Guidance>(uav).unwrap().mode, Mode::Arrived);
}

#[test]
fn head_on_pair_both_turn_right_and_pass() {
    let (mut world, mut schedule) = world_with(SimConfig {
        dt: 0.02,
        sensing_range: 10_000.0,
        horizon: 60.0,
        ..Default::default()
    });
    let spawn = |world: &mut World, x: f64, heading: f64| {
        world
            .spawn(UavBundle::new(
                Uav::default()
                    .with_radius(10.0)
                    .with_max_overload(3.0)
                    .with_goal(DVec3::new(-x, 0.0, 0.0)),
                DVec3::new(x, 0.0, 0.0),
                Flight {
                    speed: 100.0,
                    heading,
                    flight_path: 0.0,
                },
            ))
            .id()
    };
    let a = spawn(&mut world, -3_000.0, 0.0);
    let b = spawn(&mut world, 3_000.0, std::f64::consts::PI);
    let rp = 20.0;
    let mut min_d = f64::INFINITY;
    let mut lateral_a = 0.0f64;
    for _ in 0..10_000 {
        schedule.run(&mut world);
        let (pa, pb) = (
            world.get::<Motion>(a).unwrap().position,
            world.get::<Motion>(b).unwrap().position,
        );
        let arrived = |e| world.get::<Guidance>(e).unwrap().mode == Mode::Arrived;
        if arrived(a) && arrived(b) {
            break;
        }
        if !arrived(a) && !arrived(b) {
            min_d = min_d.min((pa - pb).length());
            lateral_a = lateral_a.min(pa.y);
        }
    }
    let (sa, sb) = (started(&world, a), started(&world, b));
    println!(
        "head-on: A {sa:?}, B {sb:?}, min separation {min_d:.3} m, A's lateral offset {lateral_a:.2} m"
    );
    // the documented tie rule: both turn right, so they separate
    assert_eq!(sa.first(), Some(&Side::Right));
    assert_eq!(sb.first(), Some(&Side::Right));
    assert!(lateral_a < 0.0, "A (flying +X) turned right, toward −Y");
    assert!(min_d >= rp, "penetrated: {min_d}");
    for e in [a, b] {
        assert_eq!(world.get::<Guidance>(e).unwrap().mode, Mode::Arrived);
    }
}
