//! A long run: 10 000 UAVs (two crossing flows, 1 000 moving obstacles)
//! shuttling between the two ends of their route for 10 000 steps, the
//! verifier on, with the resident memory printed at the start and every
//! 1 000 steps. A user system (beside the plugin, before its Sync set) turns
//! each arrived UAV around (its guidance turns it, within its overload, back
//! along its route), so bodies are removed and re-created all the time;
//! another drains the event log every step and the verifier's finished
//! encounters every 100 steps, as a long-running user would: the log and
//! the verifier's per-pair records are what a run accumulates by design.
//! `--keep` keeps them instead, to show that growth.
//!
//! `cargo run --release --example long_run -- [UAVS] [STEPS]`

use bevy_ecs::prelude::*;
use glam::DVec3;
use pn_avoid::scene::generators::CrossingFlows;
use pn_avoid::sim::*;

/// The two ends of a UAV's route.
#[derive(Component)]
struct Route(DVec3, DVec3);

fn turn_around(mut q: Query<(&mut Uav, &mut Guidance, &mut Route)>) {
    for (mut uav, mut g, mut route) in &mut q {
        if g.mode == Mode::Arrived {
            let (a, b) = (route.0, route.1);
            *route = Route(b, a);
            uav.goal = Some(a);
            g.mode = Mode::Resuming;
        }
    }
}

#[derive(Resource, Default)]
struct Drained {
    events: u64,
    encounters: u64,
    collisions: u64,
    keep: bool,
}

fn drain(
    mut log: ResMut<SimLog>,
    mut v: ResMut<Verification>,
    clock: Res<SimClock>,
    mut drained: ResMut<Drained>,
) {
    if drained.keep {
        return;
    }
    drained.events += log.events.len() as u64;
    log.events.clear();
    if clock.step.is_multiple_of(100) {
        let done = v.verifier.drain_finished(clock.time - 1.0);
        drained.encounters += done.len() as u64;
        drained.collisions += done
            .iter()
            .filter(|r| r.verdict == pn_avoid::verify::Verdict::Collision)
            .count() as u64;
    }
}

fn rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kib| kib / 1024.0)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let steps: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let keep = args.iter().any(|a| a == "--keep");
    let mut world = World::new();
    let mut schedule = Schedule::default();
    let cfg = SimConfig {
        dt: 0.05,
        sensing_range: 600.0,
        horizon: 6.0,
        ..Default::default()
    };
    install(&mut world, &mut schedule, cfg).unwrap();
    world.insert_resource(Drained {
        keep,
        ..Default::default()
    });
    schedule.add_systems((
        turn_around.before(SimSystems::Sync),
        drain.after(SimSystems::Record),
    ));
    let uavs = CrossingFlows {
        uavs: n,
        obstacles: n / 10,
        block: 3000.0 * (n as f64 / 1000.0).sqrt(),
        ..Default::default()
    }
    .spawn(&mut world);
    for e in uavs {
        let start = world.get::<Motion>(e).unwrap().position;
        let goal = world.get::<Uav>(e).unwrap().goal.unwrap();
        world.entity_mut(e).insert(Route(start, goal));
    }
    println!("step 0: RSS {:.1} MiB", rss_mib());
    let t0 = std::time::Instant::now();
    for k in 1..=steps {
        schedule.run(&mut world);
        if k == 1 || k % 1000 == 0 || k == steps {
            let v = &world.resource::<Verification>().verifier;
            let d = world.resource::<Drained>();
            println!(
                "step {k}: RSS {:.1} MiB; verifier holds {} encounters ({} collisions), drained {} ({} collisions); {} events drained; {:.0} s",
                rss_mib(),
                v.records().len(),
                v.collisions(),
                d.encounters,
                d.collisions,
                d.events,
                t0.elapsed().as_secs_f64()
            );
        }
    }
}
