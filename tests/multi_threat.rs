//! Several threats at once (`SimConfig::multi_threat`) and UAV pairs that
//! agree on their sides (`Neighbor::intent`): the convergent scenes where
//! the one-threat-at-a-time law failed.

use std::collections::HashMap;

use bevy_ecs::prelude::*;
use pn_avoid::guidance::Side;
use pn_avoid::sim::*;

/// 300 UAVs on a 3 km sphere flying to their antipodes through its centre.
const SPHERE_300: &str = r#"(
    name: "sphere_300",
    description: "300 UAVs on a sphere flying to their antipodes",
    dt_s: 0.05,
    duration_s: 400.0,
    until_goals: true,
    guidance: (max_overload_g: 3.0, horizon_s: 10.0, sensing_range_m: 800.0),
    generators: [Sphere(uavs: 300, radius_m: 3000.0, speed_mps: 50.0, seed: 1, jitter: 0.1)],
)"#;

fn run(scene: &pn_avoid::scene::Scene) -> pn_avoid::run::Summary {
    pn_avoid::run::run_with(scene, None, 1, None, |_, _| {}).expect("no trajectory file")
}

/// Two UAVs avoiding each other whose sides cancel: opposite horizontal
/// sides, or the same vertical side (both turn their common relative
/// velocity against the other's turn).
fn cancel(a: Side, b: Side) -> bool {
    matches!(
        (a, b),
        (Side::Left, Side::Right)
            | (Side::Right, Side::Left)
            | (Side::Up, Side::Up)
            | (Side::Down, Side::Down)
    )
}

#[test]
fn several_threats_cut_the_sphere_collisions_and_every_uav_arrives() {
    let mut scene = pn_avoid::scene::parse("sphere_300.ron", SPHERE_300).unwrap();
    assert!(scene.config.multi_threat, "on by default");
    let on = run(&scene);
    scene.config.multi_threat = false;
    let off = run(&scene);
    println!(
        "sphere 300: {} collisions planning against every threat, {} one threat at a time; {} / {} s",
        on.collisions, off.collisions, on.t_end_s, off.t_end_s
    );
    assert!(
        off.collisions > 0,
        "the one-threat law fails here (the scene tests something)"
    );
    assert!(
        3 * on.collisions < off.collisions,
        "planning against every threat: {} collisions, one at a time: {}",
        on.collisions,
        off.collisions
    );
    for s in [&on, &off] {
        assert!(
            s.uavs.iter().all(|u| u.reached_goal == Some(true)),
            "every UAV reaches its goal"
        );
    }
    // no UAV circles: the last one arrives within 1.5 × the straight flight
    // time (a diameter at 50 m/s)
    assert!(
        on.t_end_s < 1.5 * 6000.0 / 50.0,
        "last arrival {} s",
        on.t_end_s
    );
}

#[test]
fn the_ring_scene_has_no_collision() {
    let scene = pn_avoid::scene::load(std::path::Path::new("scenes/ring_64.ron")).unwrap();
    let s = run(&scene);
    assert_eq!(s.collisions, 0, "closest: {:?}", s.encounters.first());
    assert!(s.uavs.iter().all(|u| u.reached_goal == Some(true)));
}

/// Every step of the ring scene, no two UAVs avoiding each other stay on
/// cancelling sides for two steps in a row: the one that starts second
/// takes the side the other announced, two that start together compute the
/// same choice, and a pair found cancelling is fixed by the higher entity
/// in the next step.
#[test]
fn uav_pairs_never_stay_on_cancelling_sides() {
    let scene = pn_avoid::scene::load(std::path::Path::new("scenes/ring_64.ron")).unwrap();
    let mut world = World::new();
    let mut schedule = Schedule::default();
    install(&mut world, &mut schedule, scene.config.clone()).unwrap();
    scene.spawn(&mut world);
    let mut cancelling_before: HashMap<(Entity, Entity), usize> = HashMap::new();
    let mut pairs_seen = 0;
    for step in 0..scene.steps {
        schedule.run(&mut world);
        let mut q = world.query::<(Entity, &Guidance)>();
        let state: HashMap<Entity, (Option<Entity>, Option<Side>)> = q
            .iter(&world)
            .filter(|(_, g)| g.mode == Mode::Avoiding)
            .map(|(e, g)| (e, (g.threat, g.side)))
            .collect();
        let mut cancelling = HashMap::new();
        for (&a, &(threat, side)) in &state {
            let (Some(b), Some(sa)) = (threat, side) else {
                continue;
            };
            let Some(&(Some(back), Some(sb))) = state.get(&b) else {
                continue;
            };
            if back != a || a.to_bits() > b.to_bits() {
                continue;
            }
            pairs_seen += 1;
            if cancel(sa, sb) {
                let run = cancelling_before.get(&(a, b)).copied().unwrap_or(0) + 1;
                assert!(
                    run < 2,
                    "step {step}: {a} ({sa:?}) and {b} ({sb:?}) cancel for {run} steps"
                );
                cancelling.insert((a, b), run);
            }
        }
        cancelling_before = cancelling;
    }
    assert!(
        pairs_seen > 100,
        "the ring has mutual avoidances ({pairs_seen})"
    );
}
