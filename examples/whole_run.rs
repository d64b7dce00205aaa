//! The cost of every step of a whole run, not a window: runs a benchmark
//! scene (`benches/common.rs`) from its first step until every UAV has
//! arrived (or `--max-steps`), on one thread with the verifier off, once
//! with the PN guidance and once with ORCA (dodgy_3d raw, on the same
//! candidates), and times each step and its avoidance computation (the
//! `Guide` set for PN; the `Guide` set plus the ORCA system for ORCA).
//!
//! Prints, per variant: the mean over the whole run, the worst 1-second
//! window (of scene time) and the benchmark window (steps 100–300, as
//! `cargo bench --bench step` times), in µs per UAV-step (the scene's UAV
//! count, as the benchmarks count it), and the avoidance computation's
//! ORCA/PN ratio in each second of scene time.
//! Writes every step to a CSV and draws the cost against scene time.
//!
//! `cargo run --release --example whole_run -- [crossing|sphere] N [--max-steps K] [--when-sensed] [--pn-only] [--csv FILE] [--png FILE]`
//!
//! `--when-sensed`: both variants run rapier's collision pipeline only
//! before a due BVH query (`PhysicsStep::WhenSensed`, as scene runs do).
//! `--pn-only`: PN alone, no ORCA run and no ratio (ORCA's run of the
//! 10 000-UAV scenes takes a quarter of an hour).

use std::time::Instant;

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::SingleThreadedExecutor;
use plotters::prelude::*;
use pn_avoid::sim::*;

#[path = "../benches/common.rs"]
mod common;

/// Time marks around the avoidance computation of a step.
#[derive(Resource, Default)]
struct Marks(Vec<Instant>);

fn mark(mut m: ResMut<Marks>) {
    m.0.push(Instant::now());
}

/// One measured step.
#[derive(Clone, Copy)]
struct Step {
    t_s: f64,
    /// UAVs not yet arrived at the start of the step.
    active: usize,
    step_s: f64,
    avoid_s: f64,
}

fn run(kind: common::Kind, n: usize, orca: bool, max_steps: usize, when: PhysicsStep) -> Vec<Step> {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    schedule.set_executor(SingleThreadedExecutor::new());
    let cfg = SimConfig {
        physics_step: when,
        ..common::bench_config()
    };
    install(&mut world, &mut schedule, cfg).unwrap();
    world.resource_mut::<Verification>().enabled = false;
    world.init_resource::<Marks>();
    common::spawn_scene(kind, n, &mut world);
    if orca {
        common::use_orca(&mut world, &mut schedule);
    }
    // marks before Guide and before Actuate, after ORCA's system (which
    // runs between them)
    schedule.add_systems(mark.after(SimSystems::Sense).before(SimSystems::Guide));
    schedule.add_systems(
        mark.after(SimSystems::Guide)
            .after(common::orca_uavs)
            .before(SimSystems::Actuate),
    );
    let dt = world.resource::<SimConfig>().dt;
    let mut out = Vec::new();
    let mut flying = world.query::<&Guidance>();
    for k in 0..max_steps {
        let active = flying
            .iter(&world)
            .filter(|g| g.mode != Mode::Arrived)
            .count();
        if active == 0 {
            break;
        }
        world.resource_mut::<Marks>().0.clear();
        let t = Instant::now();
        schedule.run(&mut world);
        let step_s = t.elapsed().as_secs_f64();
        let m = &world.resource::<Marks>().0;
        out.push(Step {
            t_s: k as f64 * dt,
            active,
            step_s,
            avoid_s: (m[m.len() - 1] - m[0]).as_secs_f64(),
        });
    }
    out
}

/// µs per UAV-step over `steps` of a scene of `n` UAVs, as the benchmarks
/// count it: (total time) / (n × steps). (Per UAV still flying, the last
/// seconds of a run — a handful of UAVs left, the step's fixed costs
/// shared among them — would dominate every worst window.)
fn per_uav(steps: &[Step], n: usize, f: impl Fn(&Step) -> f64) -> f64 {
    1e6 * steps.iter().map(f).sum::<f64>() / (n * steps.len()).max(1) as f64
}

/// The worst window of `w` consecutive steps, µs per UAV-step, and where
/// it starts (s).
fn worst(steps: &[Step], n: usize, w: usize, f: impl Fn(&Step) -> f64 + Copy) -> (f64, f64) {
    steps
        .windows(w.min(steps.len()).max(1))
        .map(|win| (per_uav(win, n, f), win[0].t_s))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a })
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let opt = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let kind_name = args.first().map_or("crossing", String::as_str).to_string();
    let kind = if kind_name == "sphere" {
        common::Kind::Sphere
    } else {
        common::Kind::Crossing
    };
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let max_steps: usize = opt("--max-steps")
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    let when = if args.iter().any(|a| a == "--when-sensed") {
        PhysicsStep::WhenSensed
    } else {
        PhysicsStep::EveryStep
    };
    bevy_tasks::ComputeTaskPool::get_or_init(|| {
        bevy_tasks::TaskPoolBuilder::new().num_threads(1).build()
    });
    let dt = common::bench_config().dt;
    let per_second = (1.0 / dt).round() as usize;
    let pn_only = args.iter().any(|a| a == "--pn-only");
    let variants: &[(&str, bool)] = if pn_only {
        &[("PN", false)]
    } else {
        &[("PN", false), ("ORCA", true)]
    };
    let mut runs = Vec::new();
    for &(name, orca) in variants {
        let steps = run(kind, n, orca, max_steps, when);
        let total = |s: &Step| s.step_s;
        let avoid = |s: &Step| s.avoid_s;
        let window = &steps[100.min(steps.len())..300.min(steps.len())];
        let (w, at) = worst(&steps, n, per_second, total);
        let (wa, at_a) = worst(&steps, n, per_second, avoid);
        println!(
            "{kind_name} {n}, {name}: {} steps ({:.1} s scene time), {:.2} s wall",
            steps.len(),
            steps.len() as f64 * dt,
            steps.iter().map(total).sum::<f64>()
        );
        println!(
            "  step      µs/UAV-step: whole run {:.3}, worst 1 s {:.3} (from {:.1} s), steps 100-300 {:.3}",
            per_uav(&steps, n, total),
            w,
            at,
            per_uav(window, n, total)
        );
        println!(
            "  avoidance µs/UAV-step: whole run {:.3}, worst 1 s {:.3} (from {:.1} s), steps 100-300 {:.3}",
            per_uav(&steps, n, avoid),
            wa,
            at_a,
            per_uav(window, n, avoid)
        );
        runs.push((name, steps));
    }
    // the avoidance ratio by phase: per second of scene time
    if let [(_, pn), (_, orca)] = &runs[..] {
        let ratios: Vec<f64> = pn
            .chunks(per_second)
            .zip(orca.chunks(per_second))
            .map(|(a, b)| per_uav(b, n, |s| s.avoid_s) / per_uav(a, n, |s| s.avoid_s))
            .collect();
        if !ratios.is_empty() {
            let min = ratios.iter().copied().fold(f64::INFINITY, f64::min);
            let at = ratios.iter().position(|&r| r == min).unwrap_or(0);
            println!(
                "  avoidance ORCA/PN per 1 s of scene time (both running): lowest {min:.2} (at {at} s), whole run {:.2}",
                per_uav(orca, n, |s| s.avoid_s) / per_uav(pn, n, |s| s.avoid_s)
            );
        }
    }
    if let Some(path) = opt("--csv") {
        let mut w = csv::Writer::from_path(&path).expect("csv file");
        w.write_record(["variant", "t_s", "active_uavs", "step_us", "avoidance_us"])
            .unwrap();
        for (name, steps) in &runs {
            for s in steps {
                w.write_record([
                    name.to_string(),
                    format!("{:.2}", s.t_s),
                    s.active.to_string(),
                    format!("{:.1}", s.step_s * 1e6),
                    format!("{:.1}", s.avoid_s * 1e6),
                ])
                .unwrap();
            }
        }
        w.flush().unwrap();
    }
    if let Some(path) = opt("--png") {
        plot(
            &path,
            &format!("{kind_name}, {n} UAVs"),
            &runs,
            n,
            per_second,
        )
        .expect("plot");
        println!("  figure: {path}");
    }
}

/// A curve of the figure: its label, colour and (time, µs) points.
type Series = (String, RGBColor, Vec<(f64, f64)>);

/// Cost per UAV-step against scene time, 1-second means, log scale.
fn plot(
    path: &str,
    title: &str,
    runs: &[(&str, Vec<Step>)],
    n: usize,
    per_second: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    let _ = plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        include_bytes!("../assets/DejaVuSans.ttf"),
    );
    let series: Vec<Series> = runs
        .iter()
        .flat_map(|(name, steps)| {
            let mean = |f: fn(&Step) -> f64| {
                steps
                    .chunks(per_second)
                    .map(|c| (c[0].t_s, per_uav(c, n, f).max(1e-3)))
                    .collect::<Vec<_>>()
            };
            let colour = if *name == "PN" { BLUE } else { RED };
            let faint = if *name == "PN" {
                RGBColor(120, 170, 255)
            } else {
                RGBColor(255, 150, 120)
            };
            [
                (format!("{name}: whole step"), colour, mean(|s| s.step_s)),
                (format!("{name}: avoidance"), faint, mean(|s| s.avoid_s)),
            ]
        })
        .collect();
    let t_max = series
        .iter()
        .flat_map(|s| s.2.iter().map(|p| p.0))
        .fold(1.0, f64::max);
    let y_max = series
        .iter()
        .flat_map(|s| s.2.iter().map(|p| p.1))
        .fold(1.0, f64::max);
    let root = BitMapBackend::new(path, (1200, 650)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{title}: cost per UAV-step over the whole run (1 s means, one core)"),
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_max, (0.01..y_max * 2.0).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("scene time, s")
        .y_desc("µs per UAV-step (scene's UAV count)")
        .label_style(("sans-serif", 14))
        .draw()?;
    for (name, colour, points) in series {
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))?
            .label(name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    root.present()?;
    Ok(())
}
