//! The `pn-avoid` command line: run a scene file and report what happened.
//!
//! Exit codes: 0 nothing collided, 1 the verifier found a collision, 2 bad
//! input or usage.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "pn-avoid",
    version,
    about = "UAV obstacle avoidance by proportional navigation: run RON scenes"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene; write DIR/summary.json and DIR/encounters.csv.
    Run {
        /// The scene file (RON).
        scene: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Also write the summary here (`-` for standard output).
        #[arg(long)]
        summary: Option<String>,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match cli.command {
        Command::Run {
            scene,
            out,
            summary,
        } => run(scene, out, summary),
    }
}

fn run(path: PathBuf, out: PathBuf, summary_to: Option<String>) -> ExitCode {
    let scene = match pn_avoid::scene::load(&path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let bodies = scene.uavs.len() + scene.obstacles.len();
    eprintln!(
        "{}: {} steps of {} s, {} listed bodies",
        scene.name, scene.steps, scene.config.dt, bodies
    );
    let summary = pn_avoid::report::run(&scene, |_, _| {});
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
    if let Err(e) = std::fs::create_dir_all(&out)
        .and_then(|_| std::fs::write(out.join("summary.json"), &json))
        .and_then(|_| {
            std::fs::write(
                out.join("encounters.csv"),
                pn_avoid::report::encounters_csv(&summary),
            )
        })
    {
        eprintln!("error: cannot write to {}: {e}", out.display());
        return ExitCode::from(2);
    }
    match summary_to.as_deref() {
        Some("-") => println!("{json}"),
        Some(p) => {
            if let Err(e) = std::fs::write(p, &json) {
                eprintln!("error: cannot write {p}: {e}");
                return ExitCode::from(2);
            }
        }
        None => {}
    }
    println!(
        "{:<16} {:>10} {:>10} {:>10} {:>8}",
        "uav", "peak g", "at s", "manoeuv.", "goal"
    );
    for u in summary.uavs.iter().take(20) {
        println!(
            "{:<16} {:>10.4} {:>10.2} {:>10} {:>8}",
            u.name,
            u.peak_overload_g,
            u.peak_overload_time_s,
            u.maneuvers.len(),
            u.reached_goal.map_or("-".to_string(), |b| b.to_string())
        );
    }
    if summary.uavs.len() > 20 {
        println!("... and {} more UAVs", summary.uavs.len() - 20);
    }
    let worst = summary
        .encounters
        .iter()
        .min_by(|a, b| a.min_clearance_m.total_cmp(&b.min_clearance_m));
    if let Some(w) = worst {
        println!(
            "closest encounter: {} – {}: {:.3} m clearance at {:.2} s ({})",
            w.uav, w.other, w.min_clearance_m, w.time_s, w.verdict
        );
    }
    println!(
        "{} steps, t = {:.2} s, {} encounters, {} collisions; wrote {}",
        summary.steps,
        summary.t_end_s,
        summary.encounters.len(),
        summary.collisions,
        out.display()
    );
    if summary.collisions > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
