//! Dense traffic (issue 18): the 1 000-UAV crossing flows
//! (`scenes/crossing_flows_1000.ron`, 100 obstacles wandering at 5–20 m/s)
//! with every generator seed from 1 to 20, run to the end: every UAV at
//! its goal, none beyond its maximum overload, and 0 verifier collisions —
//! except seed 9, which keeps one UAV–obstacle collision (−1.65 m),
//! pinned here so that any change shows: the target is 0 and is not met
//! yet. Before the horizon bounded the time to contact (it bounded the
//! closest approach), seeds 6 and 7 collided instead (−0.20 m and
//! −1.01 m); before the plan search ranked the tangents a UAV can still
//! reach first, 5 of these 20 seeds collided: 6 UAV–obstacle collisions,
//! the worst −39.1 m. The scene is the committed file with only its seed
//! changed: densities, speeds and overloads as they are.

use pn_avoid::scene;

fn crossing(seed: u64) -> String {
    std::fs::read_to_string("scenes/crossing_flows_1000.ron")
        .unwrap()
        .replace("seed: 1,", &format!("seed: {seed},"))
}

#[test]
fn crossing_flows_seeds_1_to_20_collide_only_where_known() {
    let mut failures = Vec::new();
    for seed in 1..=20u64 {
        let text = crossing(seed);
        assert!(text.contains(&format!("seed: {seed},")));
        let sc = scene::parse(&format!("crossing seed {seed}"), &text).unwrap();
        let summary = pn_avoid::run::run(&sc, |_, _| {});
        assert_eq!(summary.uavs.len(), 1000);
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
        assert_eq!(collided.len(), summary.collisions);
        for e in &summary.encounters {
            assert!(e.min_clearance_m.is_finite() && e.min_distance_m.is_finite());
            assert_eq!(e.verdict == "collision", e.min_clearance_m < 0.0, "{e:?}");
        }
        let known = usize::from(seed == 9);
        if collided.len() != known {
            failures.push(format!(
                "seed {seed}: {} collisions, {known} known: {}",
                collided.len(),
                collided.join("; ")
            ));
        }
        // the scene's maximum overload, g
        let limit = 3.0;
        assert!(text.contains("max_overload_g: 3.0"));
        for u in &summary.uavs {
            assert!(
                u.peak_overload_g <= limit * (1.0 + 1e-9),
                "seed {seed}: {} reached {} g",
                u.name,
                u.peak_overload_g
            );
            assert_eq!(
                u.reached_goal,
                Some(true),
                "seed {seed}: {} did not arrive",
                u.name
            );
            assert!(
                u.final_position_m.iter().all(|x| x.is_finite()),
                "{}",
                u.name
            );
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
