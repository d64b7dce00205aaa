//! Deliberate speed changes (`Uav::speed_control`, the scene's
//! `max_speed_rate_mps2` and the escape's `speeds`): a UAV off its cruise
//! speed returns to it at the rate given and not beyond; without speed
//! control the speed holds; bad rates and cruise speeds are refused,
//! naming the field.

mod common;

use bevy_ecs::prelude::*;
use pn_avoid::prelude::*;

fn world() -> (World, Schedule) {
    common::world_with(SimConfig {
        dt: 0.05,
        ..Default::default()
    })
}

fn level(speed: f64) -> Flight {
    Flight {
        speed,
        heading: 0.0,
        flight_path: 0.0,
    }
}

/// Alone, flying straight at its goal at 30 m/s with a cruise speed of
/// 50 m/s at 5 m/s²: the speed grows by 0.25 m/s a step (to rounding),
/// reaches 50 m/s after 4 s and holds it exactly; the course is
/// unchanged. A UAV with a goal but no speed control, and one with speed
/// control but no goal, do the same or hold speed as they should.
#[test]
fn a_slow_uav_returns_to_its_cruise_speed_at_its_rate() {
    let (mut world, mut schedule) = world();
    let goal = DVec3::new(1.0e5, 0.0, 0.0);
    let fast = world
        .spawn(UavBundle::new(
            Uav::default().with_goal(goal).with_speed_control(50.0, 5.0),
            DVec3::ZERO,
            level(30.0),
        ))
        .id();
    let fixed = world
        .spawn(UavBundle::new(
            Uav::default().with_goal(goal + DVec3::Y * 1.0e4),
            DVec3::Y * 1.0e4,
            level(30.0),
        ))
        .id();
    let free = world
        .spawn(UavBundle::new(
            Uav::default().with_speed_control(50.0, 5.0),
            DVec3::Y * -1.0e4,
            level(30.0),
        ))
        .id();
    let speed = |w: &World, e: Entity| w.get::<Flight>(e).unwrap().speed;
    let mut last = 30.0;
    for step in 1..=200 {
        schedule.run(&mut world);
        let s = speed(&world, fast);
        let expected = (30.0 + 0.25 * f64::from(step)).min(50.0);
        assert!(
            (s - expected).abs() < 1e-9,
            "step {step}: {s} against {expected}"
        );
        assert!(s >= last && s <= 50.0, "step {step}: {s} after {last}");
        last = s;
        assert_eq!(speed(&world, fixed), 30.0, "step {step}");
        assert!((speed(&world, free) - expected).abs() < 1e-9, "step {step}");
        let f = world.get::<Flight>(fast).unwrap();
        assert_eq!((f.heading, f.flight_path), (0.0, 0.0), "step {step}");
    }
    assert_eq!(speed(&world, fast), 50.0);
    assert!(
        world
            .resource::<SimLog>()
            .events
            .iter()
            .all(|e| !matches!(e.kind, SimEventKind::Rejected(_)))
    );
}

/// A rate that is not positive and finite, or above 100 g, and a cruise
/// speed outside the UAV's limits are refused at spawn, naming the field.
#[test]
fn bad_speed_control_is_refused_naming_the_field() {
    let cases: [(SpeedControl, &str); 6] = [
        (
            SpeedControl {
                cruise: 50.0,
                max_rate: 0.0,
            },
            "UAV speed_control.max_rate",
        ),
        (
            SpeedControl {
                cruise: 50.0,
                max_rate: -1.0,
            },
            "UAV speed_control.max_rate",
        ),
        (
            SpeedControl {
                cruise: 50.0,
                max_rate: f64::NAN,
            },
            "UAV speed_control.max_rate",
        ),
        (
            SpeedControl {
                cruise: 50.0,
                max_rate: 1.0e4,
            },
            "UAV speed_control.max_rate",
        ),
        (
            SpeedControl {
                cruise: 80.0,
                max_rate: 5.0,
            },
            "UAV speed_control.cruise",
        ),
        (
            SpeedControl {
                cruise: 10.0,
                max_rate: 5.0,
            },
            "UAV speed_control.cruise",
        ),
    ];
    for (control, field) in cases {
        let (mut world, mut schedule) = world();
        let mut uav = Uav::default().with_speed_limits(20.0, 60.0);
        uav.speed_control = Some(control);
        let u = world
            .spawn(UavBundle::new(uav, DVec3::ZERO, level(30.0)))
            .id();
        schedule.run(&mut world);
        let rejected = world.resource::<SimLog>().events.iter().any(|e| {
            e.entity == u
                && matches!(e.kind, SimEventKind::Rejected(SimError::Invalid { what, .. }) if what == field)
        });
        assert!(rejected, "{control:?}: not refused as {field}");
    }
}

/// The scene's fields: a rate that is not in (0, 100 g], an escape with
/// slower speeds but no UAV that may change its speed, and more than 8
/// speeds exit 2 naming the field; a valid one reports the escape's
/// speeds in the summary's provenance.
#[test]
fn scene_speed_fields_are_checked_and_reported() {
    let out = common::tmp("speed_control", "bad");
    let escape = "guidance.escape=Grid(headings: 6, climbs: 2, speeds: 2)";
    let bad: [(&[&str], &str); 5] = [
        (&["guidance.max_speed_rate_mps2=0"], "max_speed_rate_mps2"),
        (&["guidance.max_speed_rate_mps2=-3"], "max_speed_rate_mps2"),
        (&["guidance.max_speed_rate_mps2=1e6"], "max_speed_rate_mps2"),
        (&[escape], "speeds 2 needs a speed rate"),
        (
            &[
                "guidance.escape=Grid(headings: 6, climbs: 2, speeds: 9)",
                "guidance.max_speed_rate_mps2=5",
            ],
            "speeds at most 8",
        ),
    ];
    for (sets, needle) in bad {
        let mut c = std::process::Command::new(common::BIN);
        c.args(["run", "scenes/head_on.ron", "--no-plots"]);
        for s in sets {
            c.args(["--set", s]);
        }
        let o = c.arg("--out").arg(&out).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{sets:?}: {err}");
        assert!(err.contains(needle), "{sets:?}: {err}");
    }
    let good = common::tmp("speed_control", "good");
    let s = common::run_scene(
        "scenes/head_on.ron",
        &[],
        &[escape, "guidance.max_speed_rate_mps2=5"],
        &good,
        &[0],
    );
    let grid = &s["provenance"]["config"]["escape"];
    assert_eq!(grid["speeds"], 2, "{grid}");
    assert_eq!(grid["headings"], 6, "{grid}");
}
