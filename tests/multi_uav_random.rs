//! Random multi-UAV scenes: two grid blocks crossing at a random angle
//! through random moving obstacles (seeds 1–4). With several agents the PN
//! law is a heuristic (README, "Guarantees and limits"), so this is a
//! regression test of these scenes, not a guarantee: it asserts they stay
//! collision-free with every UAV at its goal, that the verifier's count,
//! the summary and the encounters agree, that every collision is a
//! negative surface gap and that no state is NaN. (The 1 000-UAV crossing
//! flows with seeds 2 and 6, checked here until the plan search ranked
//! reachable tangents first, are now among the 20 seeds of
//! `dense_traffic_seeds.rs`, with the same checks; seed 6 has had one
//! collision since that change, −0.20 m, pinned there.)
//!
//! Investigated: the crossing-flow collisions were each one UAV between two
//! obstacles close together: under the one-threat law it avoided the more
//! imminent one along a tangent that led into the other, which it then met
//! inside its completion-time horizon. The plan search picks a tangent
//! clear of both. The grid scenes have none.

use pn_avoid::scene::generators::SplitMix64;

fn scene_text(seed: u64) -> String {
    let mut r = SplitMix64::new(seed);
    let angle = r.range(60.0, 180.0);
    let (a, b) = (angle.to_radians().cos(), angle.to_radians().sin());
    let d = 3000.0;
    format!(
        r#"(
    name: "random_{seed}",
    dt_s: 0.05,
    duration_s: 200.0,
    until_goals: true,
    guidance: (max_overload_g: 3.0, horizon_s: 8.0, sensing_range_m: 800.0),
    generators: [
        Grid(counts: (8, 8, 1), spacing_m: 120.0, centre_m: (-{d}, 0, 100), heading_deg: 0,
             distance_m: {dd}, speed_mps: {s1}, seed: {seed}, jitter: 0.2),
        Grid(counts: (8, 8, 1), spacing_m: 120.0, centre_m: ({x}, {y}, 100), heading_deg: {h},
             distance_m: {dd}, speed_mps: {s2}, seed: {seed2}, jitter: 0.2),
        Obstacles(count: 15, seed: {seed3}, min_m: (-800, -800, 50), max_m: (800, 800, 150),
                  radius_m: (15, 40), speed_mps: (0, 10), horizontal: true),
    ],
)"#,
        dd = 2.0 * d,
        s1 = r.range(40.0, 80.0),
        s2 = r.range(40.0, 80.0),
        x = -a * d,
        y = -b * d,
        h = angle,
        seed2 = seed + 100,
        seed3 = seed + 200,
    )
}

#[test]
fn random_multi_uav_scenes_report_every_collision() {
    let mut total = 0;
    let mut all_reached = true;
    let texts = (1..=4u64).map(|s| (format!("grids seed {s}"), scene_text(s)));
    for (seed, text) in texts {
        let scene = pn_avoid::scene::parse("random.ron", &text).unwrap();
        let s = pn_avoid::run::run(&scene, |_, _| {});
        let collided: Vec<_> = s
            .encounters
            .iter()
            .filter(|e| e.verdict == "collision")
            .collect();
        assert_eq!(s.collisions, collided.len());
        for e in &s.encounters {
            assert!(e.min_clearance_m.is_finite() && e.min_distance_m.is_finite());
            assert_eq!(e.verdict == "collision", e.min_clearance_m < 0.0, "{e:?}");
        }
        for u in &s.uavs {
            assert!(
                u.final_position_m.iter().all(|x| x.is_finite()),
                "{}",
                u.name
            );
        }
        let reached = s
            .uavs
            .iter()
            .filter(|u| u.reached_goal == Some(true))
            .count();
        all_reached &= reached == s.uavs.len();
        let closest = s
            .encounters
            .iter()
            .map(|e| e.min_clearance_m)
            .fold(f64::INFINITY, f64::min);
        println!(
            "{seed}: {} UAVs, {} steps, {} encounters, {} collisions, closest gap {closest:.3} m, {reached} reached their goals",
            s.uavs.len(),
            s.steps,
            s.encounters.len(),
            s.collisions
        );
        for e in collided {
            println!(
                "  collision {} – {}: {:.3} m at {:.2} s",
                e.uav, e.other, e.min_clearance_m, e.time_s
            );
        }
        total += s.collisions;
    }
    println!("{total} collisions over the 4 scenes");
    assert_eq!(total, 0, "collisions over the 4 scenes");
    assert!(all_reached, "a UAV did not reach its goal");
}
