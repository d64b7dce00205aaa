//! Unit tests of the guide system and the sensing it reads.

use super::decide::WINDOWS;
use super::*;
use crate::guidance::cone::collision_predicted;
use crate::scene::generators::CrossingFlows;
use crate::sim::components::PhysicsHandle;
use crate::sim::convert::to_na;
use crate::sim::sense::{sense_neighbors, sense_reach};
use crate::sim::{SimClock, SimConfig, install};
use glam::DVec3;
use rapier3d_f64::parry::partitioning::BvhNode;
use rapier3d_f64::prelude::ColliderBuilder;

/// Runs `steps` steps, sending every UAV to a goal 5 km to its left
/// every 40 steps (from step 20): a turn at its overload limit from
/// straight flight.
fn run_turning(world: &mut World, schedule: &mut Schedule, steps: usize) {
    for step in 0..steps {
        if step % 40 == 20 {
            let mut q = world.query::<(&mut Uav, &Flight, &Motion)>();
            for (mut u, f, m) in q.iter_mut(world) {
                let left = f.heading + std::f64::consts::FRAC_PI_2;
                u.goal = Some(m.position + 5_000.0 * DVec3::new(left.cos(), left.sin(), 0.0));
            }
        }
        schedule.run(world);
    }
}

/// The window search finds the longest of [`WINDOWS`] that holds, for
/// every threshold.
/// The due steps keep fitting their byte when the clock runs on with
/// no new lists (the guidance alone on a frozen scene, as the
/// avoidance benchmark runs it, or a long `sense_every`): after 600
/// steps most candidates are still certified, not all read every step.
#[test]
fn the_schedule_outlives_its_lists() {
    let (mut world, mut schedule) = crossing(200, 20, 1350.0);
    for _ in 0..30 {
        schedule.run(&mut world);
    }
    let mut guide = Schedule::default();
    guide.add_systems(guide_uavs);
    let certified = |world: &mut World| {
        let step = world.resource::<SimClock>().step;
        let mut q = world.query::<&Neighbors>();
        let (c, n) = q.iter(world).fold((0, 0), |(c, n), nb| {
            (c + nb.certified_beyond(step), n + nb.candidates())
        });
        c as f64 / n.max(1) as f64
    };
    let at_start = certified(&mut world);
    for _ in 0..600 {
        guide.run(&mut world);
        world.resource_mut::<SimClock>().step += 1;
    }
    let at_end = certified(&mut world);
    assert!(
        at_start > 0.8 && at_end > 0.8,
        "certified {at_start:.3} at the start, {at_end:.3} after 600 steps"
    );
}

#[test]
fn longest_window_is_the_longest_that_holds() {
    for limit in 0..100 {
        let expect = WINDOWS.iter().copied().filter(|&w| w <= limit).max();
        assert_eq!(
            longest_window(|k| k <= limit),
            expect.unwrap_or(0),
            "{limit}"
        );
    }
}

/// A crossing-flow scene installed with the default configuration.
fn crossing(uavs: usize, obstacles: usize, block: f64) -> (World, Schedule) {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    install(&mut world, &mut schedule, SimConfig::default()).unwrap();
    CrossingFlows {
        uavs,
        obstacles,
        block,
        ..Default::default()
    }
    .spawn(&mut world);
    (world, schedule)
}

/// Every certificate the schedule holds is sound: right after the
/// guidance, no candidate within the sensing range that is certified
/// beyond the next step (other than the current threat) is a predicted
/// threat in the state the guidance saw — in crossing traffic where
/// every 40 steps each UAV is sent to a goal 90° to its left, so that
/// it turns at its overload limit from straight flight (which must void
/// the certificates that assumed it keeps its velocity).
#[test]
fn no_certified_candidate_is_a_predicted_threat() {
    #[derive(Resource, Default)]
    struct Checked(u64, u64);
    fn check(
        physics: Res<Physics>,
        cfg: Res<SimConfig>,
        clock: Res<SimClock>,
        mut checked: ResMut<Checked>,
        q: Query<(Entity, &Uav, &Motion, &Neighbors, &Guidance)>,
    ) {
        for (me, uav, m, nb, g) in &q {
            if g.mode == Mode::Arrived {
                continue;
            }
            let now = clock.step - nb.due_base;
            for (&leaf, &due) in nb.leaves.iter().zip(&nb.dues) {
                let Some(n) = physics.sensed(leaf) else {
                    continue;
                };
                let los = n.position - m.position;
                // (due next step: evaluated now, threat or not, or
                // at the end of a certificate)
                if u64::from(due) <= now + 1
                    || n.entity == me
                    || g.threat == Some(n.entity)
                    || los.length_squared() > cfg.sensing_range * cfg.sensing_range
                {
                    continue;
                }
                let rp = (n.radius + uav.radius) * (1.0 + cfg.margin);
                let rel = m.velocity - n.velocity;
                assert!(
                    los.length_squared() > rp * rp
                        && !collision_predicted(&to_na(los), &to_na(rel), rp, cfg.horizon),
                    "step {}: {me} certified {n:?} until {} but it is a threat",
                    clock.step,
                    nb.due_base + u64::from(due)
                );
                checked.0 += 1;
            }
            checked.1 += u64::from(nb.still);
        }
    }
    let (mut world, mut schedule) = crossing(300, 30, 1500.0);
    world.init_resource::<Checked>();
    schedule.add_systems(
        check
            .after(crate::sim::SimSystems::Guide)
            .before(crate::sim::SimSystems::Actuate),
    );
    run_turning(&mut world, &mut schedule, 400);
    let c = world.resource::<Checked>();
    // (certificates checked, and UAV-steps holding certificates that
    // assume the UAV keeps its velocity)
    println!(
        "checked {} certificates, {} UAV-steps holding still ones",
        c.0, c.1
    );
    assert!(c.0 > 1_000_000 && c.1 > 10_000, "{} {}", c.0, c.1);
}

/// A UAV that holds certificates assuming it keeps its velocity re-reads
/// every candidate the first step its velocity changed: right after
/// that step's guidance every due step is fresh (the step after a
/// window of 0 or one of [`WINDOWS`] steps from now), none left over
/// from before.
#[test]
fn a_uav_that_starts_turning_rereads_every_candidate() {
    #[derive(Resource, Default)]
    struct Before(std::collections::HashMap<Entity, (DVec3, bool)>, u64);
    fn before(mut b: ResMut<Before>, q: Query<(Entity, &Neighbors)>) {
        b.0 = q
            .iter()
            .map(|(e, nb)| (e, (nb.velocity, nb.still)))
            .collect();
    }
    fn after(
        mut b: ResMut<Before>,
        clock: Res<SimClock>,
        q: Query<(Entity, &Motion, &Neighbors, &Guidance)>,
    ) {
        for (e, m, nb, g) in &q {
            let Some(&(v, still)) = b.0.get(&e) else {
                continue;
            };
            if !still || v == m.velocity || g.mode == Mode::Arrived {
                continue;
            }
            let now = clock.step - nb.due_base;
            for &due in nb.dues.iter().filter(|&&d| d != DUE_NEVER) {
                let w = u64::from(due) - (now + 1);
                assert!(
                    w == 0 || WINDOWS.contains(&(w as u32)),
                    "step {}: {e} kept a due step from before its turn",
                    clock.step
                );
            }
            b.1 += 1;
        }
    }
    let (mut world, mut schedule) = crossing(300, 30, 1500.0);
    world.init_resource::<Before>();
    schedule.add_systems((
        before
            .after(crate::sim::SimSystems::Sense)
            .before(crate::sim::SimSystems::Guide),
        after
            .after(crate::sim::SimSystems::Guide)
            .before(crate::sim::SimSystems::Actuate),
    ));
    run_turning(&mut world, &mut schedule, 200);
    let turned = world.resource::<Before>().1;
    assert!(turned > 100, "{turned}");
}

/// The grouped search finds, for every UAV, exactly the leaves (and in
/// the same order) that a descent of its own finds.
#[test]
fn grouped_search_matches_one_descent_per_uav() {
    let (mut world, mut schedule) = crossing(700, 70, 2000.0);
    for _ in 0..23 {
        schedule.run(&mut world);
    }
    // every UAV due now: a new search of all, with this step's reach
    world.resource_mut::<Physics>().generation += 1;
    let mut sense = Schedule::default();
    sense.add_systems(sense_neighbors);
    sense.run(&mut world);
    let cfg = world.resource::<SimConfig>().clone();
    let mut q = world.query::<(&PhysicsHandle, &Motion, &Guidance, &Neighbors)>();
    let physics = world.resource::<Physics>();
    let reach = sense_reach(&cfg, physics.max_speed);
    let bvh = physics.world.query_pipeline().bvh;
    let (mut uavs, mut leaves) = (0, 0);
    for (h, m, g, nb) in q.iter(&world) {
        if g.mode == Mode::Arrived {
            continue;
        }
        let own = Physics::slot(h.collider) as u32;
        let p = m.position;
        // another body of the plugin's, its centre within reach
        let within_reach = |&l: &u32| {
            l != own
                && physics
                    .sensed(l)
                    .is_some_and(|n| (n.position - p).length_squared() <= reach * reach)
        };
        let expected: Vec<u32> = bvh
            .leaves(|node: &BvhNode| {
                let b = node.aabb();
                let d = (b.mins - p).max(DVec3::ZERO) + (p - b.maxs).max(DVec3::ZERO);
                d.length_squared() <= reach * reach
            })
            .filter(within_reach)
            .collect();
        let got = nb.leaves.clone();
        assert_eq!(got, expected, "UAV at {p}");
        // and that is every body within reach (all pairs)
        let mut all: Vec<u32> = (0..physics.table.len() as u32)
            .filter(within_reach)
            .collect();
        let mut sorted = got.clone();
        sorted.sort_unstable();
        all.sort_unstable();
        assert_eq!(sorted, all, "UAV at {p}: not every body within reach");
        uavs += 1;
        leaves += got.len();
    }
    assert!(
        uavs > 600 && leaves > 20 * uavs,
        "{uavs} UAVs, {leaves} leaves"
    );
    assert_eq!(world.resource::<SimClock>().step, 23);
}

/// A collider added to the rapier world from outside (no body of the
/// plugin's, beyond its sensing table) lies among the UAVs in the BVH
/// but is never a candidate, through searches that carry the schedule
/// over.
#[test]
fn foreign_colliders_are_skipped() {
    let (mut world, mut schedule) = crossing(40, 4, 600.0);
    schedule.run(&mut world);
    let p = {
        let mut q = world.query::<(&Motion, &Uav)>();
        q.iter(&world).next().unwrap().0.position
    };
    let mut physics = world.resource_mut::<Physics>();
    let slot = physics
        .world
        .insert_collider(ColliderBuilder::ball(3.0).translation(p), None);
    assert!(Physics::slot(slot) >= physics.table.len());
    for _ in 0..25 {
        schedule.run(&mut world);
    }
    let physics = world.resource::<Physics>();
    assert!(
        physics
            .world
            .query_pipeline()
            .intersect_point(p)
            .any(|(h, _)| h == slot),
        "the foreign collider is in the BVH"
    );
    let mut q = world.query::<&Neighbors>();
    let (mut lists, mut found) = (0, 0);
    for nb in q.iter(&world) {
        lists += usize::from(!nb.leaves.is_empty());
        found += nb
            .leaves
            .iter()
            .filter(|&&leaf| leaf as usize == Physics::slot(slot))
            .count();
    }
    assert!(lists > 30, "{lists} UAVs with candidates");
    assert_eq!(found, 0, "the foreign collider is a candidate");
}
