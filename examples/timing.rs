use bevy_ecs::prelude::*;
use bevy_ecs::schedule::SingleThreadedExecutor;
use pn_avoid::sim::scenarios::CrossingFlows;
use pn_avoid::sim::*;
use std::time::Instant;
fn main() {
    let n: usize = std::env::args().nth(1).unwrap().parse().unwrap();
    let steps: usize = std::env::args().nth(2).unwrap().parse().unwrap();
    bevy_tasks::ComputeTaskPool::get_or_init(|| {
        bevy_tasks::TaskPoolBuilder::new().num_threads(1).build()
    });
    let mut world = World::new();
    let mut schedule = Schedule::default();
    schedule.set_executor(SingleThreadedExecutor::new());
    install(
        &mut world,
        &mut schedule,
        SimConfig {
            dt: 0.05,
            sensing_range: std::env::args()
                .nth(3)
                .map(|s| s.parse().unwrap())
                .unwrap_or(600.0),
            horizon: 6.0,
            ..Default::default()
        },
    )
    .unwrap();
    let scale = (n as f64 / 1000.0).sqrt();
    CrossingFlows {
        uavs: n,
        obstacles: n / 10,
        block: 3000.0 * scale,
        ..Default::default()
    }
    .spawn(&mut world);
    let mut times = vec![];
    for _ in 0..steps {
        let t = Instant::now();
        schedule.run(&mut world);
        times.push(t.elapsed().as_secs_f64());
    }
    let mut q = world.query::<&Neighbors>();
    let (mut tot, mut cnt) = (0usize, 0usize);
    for n in q.iter(&world) {
        tot += n.0.len();
        cnt += 1;
    }
    println!("mean neighbours per UAV: {:.1}", tot as f64 / cnt as f64);
    times.sort_by(f64::total_cmp);
    let med = times[times.len() / 2];
    println!(
        "{n} UAVs: median step {:.3} ms = {:.3} us/UAV-step",
        med * 1e3,
        med * 1e6 / n as f64
    );
}
