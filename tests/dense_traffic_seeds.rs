//! Dense traffic (issue 18), every scene of its list that fits CI's time,
//! run to the end with the scene files as committed but for their seeds
//! (densities, speeds and overloads as they are): 0 verifier collisions,
//! every UAV at its goal, none beyond its maximum overload.
//!
//! * `crossing_flows_1000` (100 obstacles wandering at 5–20 m/s) with
//!   every generator seed from 1 to 20;
//! * `sphere_1000` with the seed pairs (1, 2), (3, 4), (5, 6), (7, 8),
//!   (9, 10) (UAV generator, obstacle generator);
//! * `ring_64`, the same ring with 256 UAVs, `grids_head_on`;
//! * with speed changes (`max_speed_rate_mps2`, the escape's `speeds`):
//!   the same sphere seed pairs, and the sphere scaled to 3 000 UAVs,
//!   which collides without them.
//!
//! The speed limits hold by construction (the actuator clamps every
//! step's speed to the UAV's limits, `sim::physics`); the overload is
//! asserted.
//!
//! History (escape and horizon are `SimConfig::escape` and
//! `SimConfig::horizon`): with the horizon on the closest approach and no
//! escape, crossing seeds 6 and 7 collided (−0.20 m, −1.01 m), the sphere
//! seed pairs 3, 0, 2, 4, 3 times and the 256-UAV ring 84 times; with the
//! horizon on the contact, crossing seed 9 still collided (−1.65 m) and
//! the sphere pair (5, 6) 3 times, which the escape clears (seed 9 is
//! asserted below).

use pn_avoid::run::Summary;
use pn_avoid::scene;

/// The scene file with `from` replaced by `to` (each must occur once).
fn edited(path: &str, edits: &[(&str, String)]) -> String {
    let mut text = std::fs::read_to_string(path).unwrap();
    for (from, to) in edits {
        assert_eq!(text.matches(from).count(), 1, "{path}: {from}");
        text = text.replace(from, to);
    }
    text
}

fn run(label: &str, text: &str) -> Summary {
    let sc = scene::parse(label, text).unwrap();
    pn_avoid::run::run(&sc, |_, _| {})
}

/// What is wrong with a run: its collisions, UAVs beyond their overload
/// or not home; empty when it is clean.
fn faults(label: &str, text: &str, summary: &Summary, uavs: usize) -> Vec<String> {
    let mut out = Vec::new();
    assert_eq!(summary.uavs.len(), uavs, "{label}");
    // the scene's maximum overload, g
    assert!(text.contains("max_overload_g: 3.0"), "{label}");
    let limit = 3.0;
    let collided: Vec<String> = summary
        .encounters
        .iter()
        .filter(|e| e.verdict == "collision")
        .map(|e| {
            format!(
                "{} – {} {:.2} m at {:.2} s",
                e.uav, e.other, e.min_clearance_m, e.time_s
            )
        })
        .collect();
    assert_eq!(collided.len(), summary.collisions, "{label}");
    for e in &summary.encounters {
        assert!(e.min_clearance_m.is_finite() && e.min_distance_m.is_finite());
        assert_eq!(e.verdict == "collision", e.min_clearance_m < 0.0, "{e:?}");
    }
    if !collided.is_empty() {
        out.push(format!(
            "{label}: {} collisions: {}",
            collided.len(),
            collided.join("; ")
        ));
    }
    for u in &summary.uavs {
        if u.peak_overload_g > limit * (1.0 + 1e-9) {
            out.push(format!(
                "{label}: {} reached {} g",
                u.name, u.peak_overload_g
            ));
        }
        if u.reached_goal != Some(true) {
            out.push(format!("{label}: {} did not arrive", u.name));
        }
        assert!(
            u.final_position_m.iter().all(|x| x.is_finite()),
            "{}",
            u.name
        );
    }
    out
}

fn crossing(seed: u64) -> String {
    edited(
        "scenes/crossing_flows_1000.ron",
        &[("seed: 1,", format!("seed: {seed},"))],
    )
}

#[test]
fn crossing_flows_seeds_1_to_20_are_collision_free() {
    let mut failures = Vec::new();
    for seed in 1..=20u64 {
        let text = crossing(seed);
        let label = format!("crossing seed {seed}");
        failures.extend(faults(&label, &text, &run(&label, &text), 1000));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `sphere_1000.ron` with the `k`-th seed pair, (2k + 1, 2k + 2), and
/// the further `edits`; its label.
fn sphere_pair(k: u64, edits: &[(&str, String)]) -> (String, String) {
    let (uavs, obstacles) = (2 * k + 1, 2 * k + 2);
    let mut all = vec![
        ("seed: 1, jitter", format!("seed: {uavs}, jitter")),
        (
            "count: 100, seed: 2,",
            format!("count: 100, seed: {obstacles},"),
        ),
    ];
    all.extend_from_slice(edits);
    (
        format!("sphere seeds ({uavs}, {obstacles})"),
        edited("scenes/sphere_1000.ron", &all),
    )
}

#[test]
fn sphere_seed_pairs_are_collision_free() {
    let mut failures = Vec::new();
    for k in 0..5u64 {
        let (label, text) = sphere_pair(k, &[]);
        failures.extend(faults(&label, &text, &run(&label, &text), 1000));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn rings_and_head_on_grids_are_collision_free() {
    let ring = std::fs::read_to_string("scenes/ring_64.ron").unwrap();
    let ring_256 = edited("scenes/ring_64.ron", &[("uavs: 64,", "uavs: 256,".into())]);
    let grids = std::fs::read_to_string("scenes/grids_head_on.ron").unwrap();
    let mut failures = Vec::new();
    for (label, text, uavs) in [
        ("ring_64", &ring, 64),
        ("ring of 256", &ring_256, 256),
        ("grids_head_on", &grids, 400),
    ] {
        failures.extend(faults(label, text, &run(label, text), uavs));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The escape is what clears crossing seed 9: without it one UAV flies
/// its best tangent into an obstacle.
#[test]
fn the_escape_clears_the_crossing_seed_the_tangents_do_not() {
    let text = crossing(9);
    let with = run("with escape", &text);
    let off = text.replace(
        "sensing_range_m: 600.0)",
        "sensing_range_m: 600.0, escape: Off)",
    );
    assert_ne!(off, text, "the edit applies");
    let without = run("escape off", &off);
    assert_eq!(with.collisions, 0);
    assert!(with.key.escape_steps > 0);
    assert_eq!(without.key.escape_steps, 0);
    assert!(
        without.collisions > 0,
        "seed 9 collides without the escape (the test tests something)"
    );
}

/// `sphere_1000.ron`'s guidance with speed changes: a speed rate of
/// 10 m/s² and an escape that may also slow down, in 4 steps
/// (`guidance.max_speed_rate_mps2`, `escape: Grid(…, speeds: 4)`).
const SPEED_CHANGES: (&str, &str) = (
    "sensing_range_m: 800.0)",
    "sensing_range_m: 800.0, max_speed_rate_mps2: 10.0, \
     escape: Grid(headings: 6, climbs: 2, speeds: 4))",
);

/// `sphere_1000.ron` with 3 000 UAVs at the same spacing (radius 8 660 m,
/// 300 obstacles in a box √3 times as wide, 700 s), with the further
/// `extra` edits (e.g. [`SPEED_CHANGES`]).
fn sphere_3000(extra: &[(&str, String)]) -> String {
    let mut edits = vec![
        (
            "uavs: 1000, radius_m: 5000.0",
            "uavs: 3000, radius_m: 8660.0".to_string(),
        ),
        ("count: 100,", "count: 300,".into()),
        (
            "min_m: (-3000, -3000, -3000), max_m: (3000, 3000, 3000)",
            "min_m: (-5196, -5196, -5196), max_m: (5196, 5196, 5196)".into(),
        ),
        ("duration_s: 400.0", "duration_s: 700.0".into()),
    ];
    edits.extend_from_slice(extra);
    edited("scenes/sphere_1000.ron", &edits)
}

/// With speed changes the UAVs return to their cruise speed (50 m/s)
/// between manoeuvres and may slow down where every turn meets someone:
/// the sphere seed pairs above stay collision-free, and so does the
/// 3 000-UAV sphere, which collides without them (next test). The speed
/// limits (0.5–1.5 × 50 m/s) hold by construction, the overload is
/// asserted. The 3 000-UAV sphere is clean on these seeds only: its
/// seed pairs (3, 4), (5, 6), (7, 8) have 2 collisions each
/// (BENCHMARKS.md, "The 3 000-UAV sphere on other seeds"), so a change
/// of any decision there can make this run collide, as the |w|² rewrite
/// reverted in be3c7c2 did.
#[test]
fn speed_changes_keep_the_spheres_collision_free() {
    let mut failures = Vec::new();
    for k in 0..5u64 {
        let (label, text) = sphere_pair(k, &[(SPEED_CHANGES.0, SPEED_CHANGES.1.into())]);
        let label = format!("{label}, speed changes");
        let s = run(&label, &text);
        assert!(s.key.escape_steps > 0, "{label}");
        failures.extend(faults(&label, &text, &s, 1000));
    }
    let text = sphere_3000(&[(SPEED_CHANGES.0, SPEED_CHANGES.1.into())]);
    let label = "3 000-UAV sphere, speed changes";
    failures.extend(faults(label, &text, &run(label, &text), 3000));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The 3 000-UAV sphere at constant speed (but for PN's own component
/// along the velocity) collides: the test above tests something.
#[test]
fn the_3000_uav_sphere_collides_without_speed_changes() {
    let text = sphere_3000(&[]);
    let s = run("3 000-UAV sphere", &text);
    assert!(s.collisions > 0, "{:?}", s.key);
}

/// Its collisions without speed changes are grazes (0.06–0.66 m deep on
/// R_p = 10 m): the guidance plans against each neighbour's straight
/// line while the neighbour manoeuvres too. A margin of 5 % (0.5 m of
/// R_p instead of 0.05) keeps the same sphere collision-free without
/// speed changes (BENCHMARKS.md, "A margin against the neighbours'
/// manoeuvres").
#[test]
fn a_five_percent_margin_clears_the_3000_uav_sphere() {
    let text = sphere_3000(&[(
        "sensing_range_m: 800.0)",
        "sensing_range_m: 800.0, margin: 0.05)".into(),
    )]);
    let label = "3 000-UAV sphere, 5 % margin";
    let failures = faults(label, &text, &run(label, &text), 3000);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
