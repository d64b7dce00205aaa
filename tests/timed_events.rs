//! Timed events happen at their step: `scenes/timed_events.ron` spawns an
//! obstacle into a UAV's path (avoided), spawns two UAVs (one is removed,
//! one gets a new goal and reaches it), turns one obstacle and removes it,
//! and sends another along waypoints; `trajectories.csv` shows each body
//! from its spawn to its removal and each change from its step. A run
//! under `until_goals` waits for pending events; a goal set after arrival
//! is reported as not applied; bad events are refused naming the field.

use std::collections::HashMap;

use pn_avoid::run::{Summary, run, run_with};

/// The run's summary and trajectory rows by body: (t, x, y, z).
fn flown(path: &str) -> (Summary, HashMap<String, Vec<[f64; 4]>>) {
    let scene = pn_avoid::scene::load(std::path::Path::new(path)).unwrap();
    let mut csv = Vec::new();
    let s = run_with(&scene, Some(&mut csv), 1, None, |_, _| {}).unwrap();
    let mut rows: HashMap<String, Vec<[f64; 4]>> = HashMap::new();
    let mut r = csv::Reader::from_reader(csv.as_slice());
    for rec in r.records() {
        let rec = rec.unwrap();
        let f = |i: usize| rec[i].parse::<f64>().unwrap();
        rows.entry(rec[1].to_string())
            .or_default()
            .push([f(0), f(2), f(3), f(4)]);
    }
    (s, rows)
}

#[test]
fn each_event_happens_at_its_step() {
    let (s, rows) = flown("scenes/timed_events.ron");
    let at: Vec<(f64, &str, &str)> = s
        .events
        .iter()
        .map(|e| (e.at_s, e.action, e.name.as_str()))
        .collect();
    assert_eq!(
        at,
        [
            (5.0, "spawn_obstacle", "ball"),
            (10.0, "spawn_uav", "b"),
            (12.0, "spawn_uav", "c"),
            (20.0, "set_velocity", "rock"),
            (25.0, "remove", "c"),
            (30.0, "set_goal", "b"),
            (50.0, "remove", "rock"),
            (75.0, "set_waypoints", "ball"),
        ]
    );
    assert!(s.events.iter().all(|e| e.applied && e.note.is_none()));
    let uav = |n: &str| s.uavs.iter().find(|u| u.name == n).unwrap();
    // spawned bodies: there from their step, where they were spawned
    let b = &rows["b"];
    assert_eq!(b[0], [10.0, 0.0, 2000.0, 500.0]);
    assert_eq!(uav("b").spawned_s, Some(10.0));
    assert_eq!(rows["ball"][0], [5.0, 3000.0, 0.0, 0.0]);
    assert_eq!(rows["c"][0][0], 12.0);
    // a removed UAV: no row from its removal on, its final state at it
    // (40 m/s north for 13 s)
    let c = uav("c");
    assert_eq!((c.spawned_s, c.removed_s), (Some(12.0), Some(25.0)));
    assert!(rows["c"].iter().all(|r| r[0] < 25.0));
    assert!((c.final_position_m[1] - (-2000.0 + 40.0 * 13.0)).abs() < 1e-6);
    // an obstacle turned at 20 s, removed at 50 s
    let rock = &rows["rock"];
    for r in rock {
        let y = if r[0] <= 20.0 {
            3000.0
        } else {
            3000.0 - 20.0 * (r[0] - 20.0)
        };
        assert!((r[2] - y).abs() < 1e-6, "rock at {}: {}", r[0], r[2]);
    }
    assert!(rock.iter().all(|r| r[0] < 50.0) && rock.last().unwrap()[0] > 49.9);
    // an obstacle sent along waypoints at 75 s: 10 m/s toward (3000, 500)
    for r in rows["ball"].iter().filter(|r| r[0] > 75.0) {
        let y = (10.0 * (r[0] - 75.0)).min(500.0);
        assert!((r[2] - y).abs() < 1e-6, "ball at {}: {}", r[0], r[2]);
    }
    // the obstacle spawned in a's path is avoided, from its spawn on
    let a = uav("a");
    assert_eq!(a.maneuvers[0].threat, "ball");
    assert_eq!(a.maneuvers[0].start_s, 5.0);
    assert_eq!(a.reached_goal, Some(true));
    let pass = s
        .encounters
        .iter()
        .find(|e| (e.uav.as_str(), e.other.as_str()) == ("a", "ball"))
        .unwrap();
    assert!(pass.min_clearance_m > 0.0, "{pass:?}");
    assert_eq!(s.collisions, 0);
    // b flies to its new goal
    let fb = uav("b").final_position_m;
    let d = ((fb[0] - 3000.0).powi(2) + (fb[1] - 1000.0).powi(2) + (fb[2] - 500.0).powi(2)).sqrt();
    assert!(d < 15.0, "b ends {d} m from its new goal");
    assert_eq!(uav("b").reached_goal, Some(true));
}

const ONE: &str = r#"(name: "u", position_m: (0, 0, 0), speed_mps: 100, heading_deg: 0,
    flight_path_deg: 0, radius_m: 5, goal_m: (1000, 0, 0))"#;

fn scene(events: &str) -> Result<pn_avoid::scene::Scene, String> {
    let text = format!(
        r#"(name: "e", dt_s: 0.1, duration_s: 100.0, until_goals: true, uavs: [{ONE}],
            obstacles: [(name: "o", position_m: (0, 5000, 0), radius_m: 10)],
            events: [{events}])"#
    );
    pn_avoid::scene::parse("e.ron", &text).map_err(|e| e.to_string())
}

#[test]
fn until_goals_waits_for_pending_events() {
    // u arrives at 10 s; a UAV spawned at 30 s still flies to its goal
    let s = run(
        &scene(
            r#"(at_s: 30, action: SpawnUav(name: "late", position_m: (0, 1000, 0),
                speed_mps: 100, heading_deg: 0, flight_path_deg: 0, radius_m: 5,
                goal_m: (1000, 1000, 0))),
               (at_s: 20, action: SetGoal(name: "u", goal_m: (0, 0, 0)))"#,
        )
        .unwrap(),
        |_, _| {},
    );
    assert!(s.t_end_s > 39.0 && s.t_end_s < 42.0, "{}", s.t_end_s);
    let late = s.uavs.iter().find(|u| u.name == "late").unwrap();
    assert_eq!(late.reached_goal, Some(true));
    // the goal set after u had arrived: reported, not applied
    let g = s.events.iter().find(|e| e.action == "set_goal").unwrap();
    assert!(!g.applied && g.note.as_deref().unwrap().contains("arrived"));
    assert_eq!(s.events[0].action, "set_goal", "applied in time order");
}

#[test]
fn bad_events_are_refused_naming_the_field() {
    let spawn = |name: &str, speed: &str| {
        format!(
            r#"(at_s: 1, action: SpawnUav(name: "{name}", position_m: (0, 100, 0),
                speed_mps: {speed}, heading_deg: 0, flight_path_deg: 0, radius_m: 5))"#
        )
    };
    for (events, says) in [
        (
            "(at_s: -1, action: Remove(\"u\"))".to_string(),
            "events[0]: field `at_s`",
        ),
        ("(at_s: 100, action: Remove(\"u\"))".into(), "field `at_s`"),
        ("(at_s: NaN, action: Remove(\"u\"))".into(), "field `at_s`"),
        (
            "(at_s: 1, action: Remove(\"nobody\"))".into(),
            "no UAV or obstacle named \"nobody\"",
        ),
        (
            "(at_s: 2, action: Remove(\"o\")), (at_s: 1, action: Remove(\"o\"))".into(),
            "events[0]: field `name`",
        ),
        (spawn("u", "50"), "already used"),
        (
            // removed before it is spawned
            format!("(at_s: 0.5, action: Remove(\"x\")), {}", spawn("x", "50")),
            "events[0]: field `name`: no UAV or obstacle named \"x\" at 0.5 s",
        ),
        (spawn("x", "0"), "field `speed_mps`"),
        (
            "(at_s: 1, action: SetGoal(name: \"o\", goal_m: (0, 0, 0)))".into(),
            "no UAV named \"o\"",
        ),
        (
            "(at_s: 1, action: SetVelocity(name: \"o\", velocity_mps: (1e9, 0, 0)))".into(),
            "field `velocity_mps`",
        ),
        (
            "(at_s: 1, action: SetWaypoints(name: \"o\", waypoints_m: [], speed_mps: 1))".into(),
            "field `waypoints_m`",
        ),
        (
            "(at_s: 1, action: SetWaypoints(name: \"u\", waypoints_m: [(0,0,0)], speed_mps: 1))"
                .into(),
            "no obstacle named \"u\"",
        ),
        ("(at_s: 1, action: Explode(\"u\"))".into(), "Explode"),
    ] {
        let e = scene(&events).unwrap_err();
        assert!(e.contains(says), "{events}: {e}");
    }
    // and through the CLI: exit 2
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_pn-avoid"))
        .args([
            "run",
            "scenes/timed_events.ron",
            "--no-plots",
            "--out",
            std::env::temp_dir()
                .join("pn_avoid_bad_event")
                .to_str()
                .unwrap(),
            "--set",
            "events.4.action=Remove(\"nobody\")",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("events[4]") && err.contains("nobody"), "{err}");
}
