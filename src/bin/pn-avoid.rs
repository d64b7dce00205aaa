//! The `pn-avoid` command line: run a scene file and report what happened.
//!
//! Exit codes: 0 nothing collided, 1 the verifier found a collision, 2 bad
//! input or usage.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use pn_avoid::scene::overrides::Overrides;

#[path = "cli/bands.rs"]
mod bands;
#[path = "cli/batch.rs"]
mod batch;
#[path = "cli/checks.rs"]
mod checks;
#[path = "cli/compare.rs"]
mod compare;
#[path = "cli/figures.rs"]
mod figures;
#[path = "cli/shard.rs"]
mod shard;
#[path = "cli/sweeps.rs"]
mod sweeps;
#[path = "cli/view.rs"]
mod view;
use checks::{check_threads, create_output, distinct_outputs, sha256};

#[derive(Parser)]
#[command(
    name = "pn-avoid",
    version,
    about = "UAV obstacle avoidance by proportional navigation: run RON or JSON scenes"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene; write DIR/summary.json, DIR/trajectories.csv and
    /// DIR/encounters.csv.
    Run {
        /// The scene file (RON, or JSON when it ends in `.json`).
        scene: PathBuf,
        #[command(flatten)]
        overrides: OverrideArgs,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Also write the summary here (`-` for standard output).
        #[arg(long)]
        summary: Option<String>,
        /// Do not draw the plots.
        #[arg(long)]
        no_plots: bool,
        /// Also write each figure as SVG (for papers; the overview of a
        /// large scene makes a large file).
        #[arg(long)]
        svg: bool,
        /// Write a trajectory row per UAV every this many steps; 0: no
        /// trajectories.csv (default: 1 for scenes of up to 100 listed
        /// UAVs, else 0 — 10 000 UAVs every step would be gigabytes).
        #[arg(long)]
        trajectory_every: Option<u64>,
        /// Worker threads for the parallel guidance (default: all cores).
        /// The result is the same whatever the count.
        #[arg(long)]
        threads: Option<usize>,
        /// Also write DIR/replay.html (a 3-D replay for the browser) and
        /// DIR/run.acmi (Tacview), as `pn-avoid view DIR` does; writes
        /// trajectories.csv too (default for more than 100 UAVs: every
        /// K-th step, K such that it holds at most about 1.2 million rows).
        #[arg(long)]
        html: bool,
    },
    /// Write DIR/replay.html (a self-contained 3-D replay: open it in a
    /// browser, no server needed) and DIR/run.acmi (ACMI 2.2 for Tacview)
    /// from the output directory of `pn-avoid run` (it needs its
    /// trajectories.csv and summary.json).
    View {
        /// The run's output directory.
        dir: PathBuf,
        /// At most this many body samples (frames × bodies) in the page;
        /// the recorded times are thinned to fit.
        #[arg(long, default_value_t = pn_avoid::report::replay::ReplayOptions::default().max_samples)]
        max_samples: usize,
    },
    /// A UAV's guidance bands at a time of the scene's run: the intervals
    /// of heading, flight-path angle and speed whose straight line is in
    /// conflict within the horizon with a body it senses then, and the
    /// conflict-free ones (exact, from the collision cones).
    Bands {
        /// The scene file (RON, or JSON when it ends in `.json`).
        scene: PathBuf,
        #[command(flatten)]
        overrides: OverrideArgs,
        /// The UAV's name.
        #[arg(long)]
        uav: String,
        /// The time, s (rounded to the step).
        #[arg(long)]
        at: f64,
        /// Print JSON instead of a table (angles in degrees; an unbounded
        /// speed range ends in `null`).
        #[arg(long)]
        json: bool,
        /// Also draw the bands, coloured by alert level, to this PNG file.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Validate a scene and print, for each UAV against its first threat,
    /// the geometry, the collision check and the gain bounds.
    Check {
        /// The scene file (RON, or JSON when it ends in `.json`).
        scene: PathBuf,
        #[command(flatten)]
        overrides: OverrideArgs,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// A Monte Carlo sweep of random single encounters from the scene's
    /// `sweep` ranges; writes DIR/sweep.json, DIR/runs.csv and
    /// DIR/clearance_histogram.png. Exit 1 when any run collided.
    Sweep {
        /// The scene file (RON) with a `sweep` section.
        scene: PathBuf,
        /// Runs in the whole sweep.
        #[arg(long)]
        runs: u64,
        /// Seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Run only shard I of K (runs with index ≡ I mod K), e.g. `3/8`,
        /// or `slurm`: the task of a Slurm job array (I from
        /// SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN, K from
        /// SLURM_ARRAY_TASK_COUNT); combine the shards' directories with
        /// `pn-avoid merge`.
        #[arg(long)]
        shard: Option<String>,
        /// Output directory.
        #[arg(long, default_value = "sweep_out")]
        out: PathBuf,
        /// Parallel runs (default: all cores). The result is the same
        /// whatever the count.
        #[arg(long)]
        threads: Option<usize>,
        /// Do not draw the histogram.
        #[arg(long)]
        no_plots: bool,
        /// Also run the whole sweep at each of these multiples of the
        /// scene's sensor noise and biases (`sensor` section; e.g.
        /// `0,0.5,1,2`), the same draws at every level, and write
        /// DIR/noise.json: collision rate with its 95 % interval and the
        /// clearance quantiles per level. Level 0 is the noiseless sweep.
        #[arg(long, value_name = "L1,L2,…")]
        noise_levels: Option<String>,
        /// Change a field of the scene before it is validated, PATH=VALUE
        /// (repeatable, as `run --set`; e.g. `sensor=(position_sigma_m:
        /// 20)`). Shards merge only with the same assignments.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// A sweep over whole scenes: every scene file, for every generator
    /// seed of `--seeds` and every combination of `--vary` values, run to
    /// its end; writes DIR/batch.json (the key figures over the runs, with
    /// the collision rate's 95 % interval) and DIR/runs.csv (each run's
    /// key figures). Exit 1 when any run collided.
    Batch {
        /// The scene files (RON, or JSON when they end in `.json`).
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
        /// Run each scene for every generator seed FIRST..LAST (inclusive;
        /// as `run --seed`: the k-th generator gets seed + k).
        #[arg(long, value_name = "FIRST..LAST")]
        seeds: Option<String>,
        /// Vary a field: PATH=V1|V2|… (repeatable: every combination runs;
        /// values as `--set` takes them).
        #[arg(long, value_name = "PATH=V1|V2|…")]
        vary: Vec<String>,
        /// Set a field in every run, PATH=VALUE (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// Run only shard I of K (runs with index ≡ I mod K), or `slurm`
        /// (as `sweep --shard`); combine with `pn-avoid merge`.
        #[arg(long)]
        shard: Option<String>,
        /// Output directory.
        #[arg(long, default_value = "batch_out")]
        out: PathBuf,
        /// Parallel runs (default: all cores). The result is the same
        /// whatever the count.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Combine the output directories of a sweep's (or a batch's) shards
    /// into the result one machine would have written.
    Merge {
        /// The shards' output directories.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "sweep_out")]
        out: PathBuf,
        /// Do not draw the histogram.
        #[arg(long)]
        no_plots: bool,
        /// Merge even when runs are missing; sweep.json then records how
        /// many (`runs_missing`).
        #[arg(long)]
        allow_partial: bool,
    },
    /// The key figures of two runs side by side, and the UAVs whose
    /// outcome changed. Exit 0 when nothing changed, 1 when something did,
    /// 2 on bad input.
    Compare {
        /// Run A: its output directory or its summary.json.
        a: PathBuf,
        /// Run B: its output directory or its summary.json.
        b: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print the JSON Schema of scene files (for editors: the JSON form;
    /// RON scenes have the same fields).
    Schema,
    /// N_min, N_max and t_max for one UAV against one obstacle.
    Gains {
        /// UAV speed, m/s.
        #[arg(long)]
        speed_mps: f64,
        /// UAV heading, degrees.
        #[arg(long)]
        heading_deg: f64,
        /// UAV flight-path angle, degrees.
        #[arg(long, default_value_t = 0.0)]
        flight_path_deg: f64,
        /// Obstacle centre relative to the UAV, m: X,Y,Z.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        obstacle_m: Vec<f64>,
        /// Obstacle velocity, m/s: X,Y,Z (default still).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        obstacle_velocity_mps: Vec<f64>,
        /// Expanded radius R_p = r_obs + r_uav, m.
        #[arg(long)]
        radius_m: f64,
        /// Maximum overload, g.
        #[arg(long, default_value_t = 5.0)]
        max_overload_g: f64,
        /// Gravity, m/s².
        #[arg(long, default_value_t = pn_avoid::guidance::STANDARD_GRAVITY)]
        gravity_mps2: f64,
        /// Convergence tolerance (its sine is ε of eq. 23), degrees.
        #[arg(long, default_value_t = 0.1)]
        tolerance_deg: f64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Changes to the scene made at load time (`scene::overrides`).
#[derive(clap::Args)]
struct OverrideArgs {
    /// Change a field of the scene before it is validated, PATH=VALUE
    /// (repeatable, applied in order): e.g. `guidance.gain=Fixed(3)`,
    /// `uavs.north.speed_mps=120`, `generators.0.seed=7`. Values are
    /// written as in the scene file (RON) or as JSON.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
    /// Seed every generator: the k-th (from 0) gets SEED + k.
    #[arg(long)]
    seed: Option<u64>,
}

impl OverrideArgs {
    fn into_overrides(self) -> pn_avoid::scene::overrides::Overrides {
        pn_avoid::scene::overrides::Overrides {
            seed: self.seed,
            set: self.set,
        }
    }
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
        Command::Sweep {
            scene,
            runs,
            seed,
            shard,
            out,
            threads,
            no_plots,
            noise_levels,
            set,
        } => sweeps::sweep(sweeps::SweepArgs {
            set,
            path: scene,
            runs,
            seed,
            shard,
            out,
            threads,
            no_plots,
            noise_levels,
        }),
        Command::Batch {
            scenes,
            seeds,
            vary,
            set,
            shard,
            out,
            threads,
        } => batch::run(batch::Args {
            scenes,
            seeds,
            vary,
            set,
            shard,
            out,
            threads,
        }),
        Command::Merge {
            shards,
            out,
            no_plots,
            allow_partial,
        } => {
            if shards.iter().any(|d| batch::is_batch(d)) {
                batch::merge(&shards, &out, allow_partial)
            } else {
                sweeps::merge(shards, out, no_plots, allow_partial)
            }
        }
        Command::Run {
            scene,
            overrides,
            out,
            summary,
            trajectory_every,
            no_plots,
            svg,
            threads,
            html,
        } => {
            if let Some(n) = threads {
                if let Err(code) = check_threads(n) {
                    return code;
                }
                bevy_tasks::ComputeTaskPool::get_or_init(|| {
                    bevy_tasks::TaskPoolBuilder::new().num_threads(n).build()
                });
            }
            let overrides = overrides.into_overrides();
            let formats = pn_avoid::report::plots::Formats { svg };
            let opts = RunOutputs {
                summary_to: summary,
                every: trajectory_every,
                no_plots,
                formats,
                html,
            };
            run(scene, &overrides, out, opts)
        }
        Command::View { dir, max_samples } => view::view(&dir, max_samples),
        Command::Bands {
            scene,
            overrides,
            uav,
            at,
            json,
            plot,
        } => bands::bands_command(
            &scene,
            &overrides.into_overrides(),
            &uav,
            at,
            json,
            plot.as_deref(),
        ),
        Command::Check {
            scene,
            overrides,
            json,
        } => check(scene, &overrides.into_overrides(), json),
        Command::Compare { a, b, json } => compare::compare(&a, &b, json),
        Command::Schema => {
            let schema = pn_avoid::scene::json_schema();
            println!(
                "{}",
                serde_json::to_string_pretty(&schema).expect("a schema prints")
            );
            ExitCode::SUCCESS
        }
        Command::Gains {
            speed_mps,
            heading_deg,
            flight_path_deg,
            obstacle_m,
            obstacle_velocity_mps,
            radius_m,
            max_overload_g,
            gravity_mps2,
            tolerance_deg,
            json,
        } => gains(
            speed_mps,
            heading_deg,
            flight_path_deg,
            &obstacle_m,
            &obstacle_velocity_mps,
            radius_m,
            max_overload_g,
            gravity_mps2,
            tolerance_deg,
            json,
        ),
    }
}

#[allow(clippy::too_many_arguments)]
fn gains(
    speed_mps: f64,
    heading_deg: f64,
    flight_path_deg: f64,
    obstacle_m: &[f64],
    obstacle_velocity_mps: &[f64],
    radius_m: f64,
    max_overload_g: f64,
    gravity_mps2: f64,
    tolerance_deg: f64,
    json: bool,
) -> ExitCode {
    use nalgebra::Vector3;
    use pn_avoid::guidance::{ObstacleState, OverloadLimit, UavState};
    let velocity = if obstacle_velocity_mps.is_empty() {
        &[0.0, 0.0, 0.0][..]
    } else {
        obstacle_velocity_mps
    };
    if obstacle_m.len() != 3 || velocity.len() != 3 {
        eprintln!("error: --obstacle-m and --obstacle-velocity-mps take X,Y,Z");
        return ExitCode::from(2);
    }
    // the ranges `run` enforces on scene files (sim::limits)
    use pn_avoid::sim::limits::{MAX_COORDINATE, MAX_GRAVITY, MAX_OVERLOAD_G, MAX_SPEED};
    let in_range = |v: f64, lo: f64, hi: f64| v.is_finite() && v > lo && v <= hi;
    let problems = [
        (
            "--speed-mps",
            speed_mps,
            in_range(speed_mps, 0.0, MAX_SPEED),
            "in (0, 10000] m/s",
        ),
        (
            "--heading-deg",
            heading_deg,
            heading_deg.is_finite(),
            "finite",
        ),
        (
            "--flight-path-deg",
            flight_path_deg,
            flight_path_deg.is_finite() && flight_path_deg.abs() <= 90.0,
            "in [-90, 90]",
        ),
        (
            "--radius-m",
            radius_m,
            in_range(radius_m, 0.0, MAX_COORDINATE),
            "in (0, 1e9] m",
        ),
        (
            "--max-overload-g",
            max_overload_g,
            in_range(max_overload_g, 0.0, MAX_OVERLOAD_G),
            "in (0, 100] g",
        ),
        (
            "--gravity-mps2",
            gravity_mps2,
            in_range(gravity_mps2, 0.0, MAX_GRAVITY),
            "in (0, 250] m/s²",
        ),
        (
            "--tolerance-deg",
            tolerance_deg,
            in_range(tolerance_deg, 0.0, 0.5f64.to_degrees())
                && tolerance_deg < 0.5f64.to_degrees(),
            "in (0, 28.6) degrees",
        ),
    ];
    if let Some((flag, v, _, expected)) = problems.iter().find(|p| !p.2) {
        eprintln!("error: {flag} must be {expected}, got {v}");
        return ExitCode::from(2);
    }
    if obstacle_m
        .iter()
        .any(|c| !(c.is_finite() && c.abs() <= MAX_COORDINATE))
    {
        eprintln!("error: --obstacle-m must be finite, each coordinate within 1e9 m");
        return ExitCode::from(2);
    }
    let w = velocity.iter().map(|c| c * c).sum::<f64>().sqrt();
    if !(w.is_finite() && w <= MAX_SPEED) {
        eprintln!("error: --obstacle-velocity-mps must be finite, at most 10000 m/s");
        return ExitCode::from(2);
    }
    let v3 = |v: &[f64]| Vector3::new(v[0], v[1], v[2]);
    let uav = UavState::new(
        Vector3::zeros(),
        speed_mps,
        heading_deg.to_radians(),
        flight_path_deg.to_radians(),
    );
    let obs = ObstacleState::moving(v3(obstacle_m), v3(velocity));
    let limit = OverloadLimit::new(max_overload_g).with_gravity(gravity_mps2);
    match pn_avoid::report::check_row(
        "uav",
        &uav,
        "obstacle",
        &obs,
        radius_m,
        f64::INFINITY,
        &limit,
        tolerance_deg.to_radians(),
    ) {
        Ok(row) => {
            print_rows(&[row], json);
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn print_rows(rows: &[pn_avoid::report::CheckRow], json: bool) {
    if json {
        let v = serde_json::json!({ "uavs": rows });
        println!("{}", serde_json::to_string_pretty(&v).expect("serialises"));
        return;
    }
    let f = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4}"));
    println!(
        "{:<12} {:<12} {:>9} {:>9} {:>8} {:>8} {:>6} {:>6} {:>10} {:>5} {:>9} {:>8} {:>11} {:>8} {:>7} {:>9}",
        "uav",
        "threat",
        "σ1 °",
        "σ2 °",
        "ε1 °",
        "ε2 °",
        "eq1-2",
        "3-D",
        "plane",
        "side",
        "θ0 °",
        "η0 °",
        "tangent m",
        "t_max s",
        "N_min",
        "N_max"
    );
    for r in rows {
        println!(
            "{:<12} {:<12} {:>9.4} {:>9.4} {:>8} {:>8.4} {:>6} {:>6} {:>10} {:>5} {:>9} {:>8} {:>11} {:>8} {:>7} {:>9}",
            r.name,
            r.threat,
            r.sigma1_deg,
            r.sigma2_deg,
            f(r.eps1_deg),
            r.eps2_deg,
            r.planar_predicts_collision,
            r.collision_predicted,
            r.plane.unwrap_or("-"),
            r.side.unwrap_or("-"),
            f(r.avoidance_angle_deg),
            f(r.eta0_deg),
            f(r.tangent_length_m),
            f(r.t_max_s),
            f(r.n_min),
            f(r.n_max)
        );
    }
}

fn check(path: PathBuf, overrides: &Overrides, json: bool) -> ExitCode {
    match pn_avoid::scene::load_with(&path, overrides) {
        Ok(pn_avoid::scene::Loaded { scene, .. }) => {
            let rows = pn_avoid::report::check_scene(&scene);
            print_rows(&rows, json);
            let pairs = scene.uavs.len() * (scene.uavs.len() + scene.obstacles.len());
            if !json && pairs > pn_avoid::report::CHECK_ALL_PAIRS {
                println!(
                    "(large scene: threats searched within the sensing range, {} m)",
                    scene.config.sensing_range
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// `pn-avoid run`. Every output path is checked before the simulation:
/// none may be the scene file (nor another output), and each is created
/// then. Exit codes: 2 for bad input, an output that cannot be written or
/// a body the plugin refused; otherwise 1 when the verifier found a
/// collision, 0 when not. The verdict line is printed before the outputs
/// are written, so a failed write (exit 2) never hides it.
fn run(path: PathBuf, overrides: &Overrides, out: PathBuf, opts: RunOutputs) -> ExitCode {
    use std::io::Write;
    let RunOutputs {
        summary_to,
        every,
        no_plots,
        formats,
        html,
    } = opts;
    let (scene, file) = match pn_avoid::scene::load_with(&path, overrides) {
        Ok(l) => (l.scene, l.file),
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let scene_sha256 = match sha256(&path) {
        Ok(h) => h,
        Err(code) => return code,
    };
    let started = std::time::Instant::now();
    let bodies = scene.uavs.len() + scene.obstacles.len();
    eprintln!(
        "{}: {} steps of {} s, {} listed bodies",
        scene.name, scene.steps, scene.config.dt, bodies
    );
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("error: cannot create {}: {e}", out.display());
        return ExitCode::from(2);
    }
    let listed = scene.uavs.len();
    let every = every.unwrap_or(if listed <= 100 {
        1
    } else if html {
        // the replay needs the rows: at most about 1.2 million of them
        (scene.steps * bodies as u64).div_ceil(1_200_000).max(1)
    } else {
        0
    });
    if html && every == 0 {
        eprintln!("error: --html needs trajectories.csv: --trajectory-every must be at least 1");
        return ExitCode::from(2);
    }
    let summary_path = summary_to
        .as_deref()
        .filter(|p| *p != "-")
        .map(PathBuf::from);
    let (summary_file, encounters_file, trajectory_file) = (
        out.join("summary.json"),
        out.join("encounters.csv"),
        out.join("trajectories.csv"),
    );
    let mut outputs = vec![summary_file.clone(), encounters_file.clone()];
    if every > 0 {
        outputs.push(trajectory_file.clone());
    }
    if html {
        outputs.extend([out.join("replay.html"), out.join("run.acmi")]);
    }
    outputs.extend(summary_path.clone());
    if let Err(code) = distinct_outputs(&[&path], &outputs) {
        return code;
    }
    let open = |p: &std::path::Path| create_output(p);
    let (mut summary_out, mut encounters_out) = match (open(&summary_file), open(&encounters_file))
    {
        (Ok(a), Ok(b)) => (a, b),
        (Err(c), _) | (_, Err(c)) => return c,
    };
    let mut extra_summary = match summary_path.as_deref().map(open).transpose() {
        Ok(f) => f,
        Err(c) => return c,
    };
    let mut writer = if every > 0 {
        match open(&trajectory_file) {
            Ok(f) => Some(std::io::BufWriter::new(f)),
            Err(c) => return c,
        }
    } else {
        eprintln!(
            "(no trajectories.csv for {listed} UAVs; --trajectory-every K writes every K-th step)"
        );
        None
    };
    let sink = writer.as_mut().map(|w| w as &mut dyn std::io::Write);
    let mut tracks = pn_avoid::run::Tracks::default();
    let keep = (!no_plots).then_some(&mut tracks);
    // plots need samples even when no trajectories.csv is written
    let every = if every == 0 && !no_plots {
        (scene.steps / 500).max(1)
    } else {
        every
    };
    // under `until_goals` the step count is only a cap (a run usually
    // ends well before it): no bar toward it and no eta, the count alone
    let bar = if scene.until_goals {
        let bar = indicatif::ProgressBar::new_spinner();
        bar.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "{{spinner}} [{{elapsed_precise}}] {{pos}} steps (until every goal is reached, at most {})",
                scene.steps
            ))
            .expect("valid template"),
        );
        bar
    } else {
        progress_bar(scene.steps, "steps")
    };
    let result =
        pn_avoid::run::run_with(&scene, sink, every, keep, |step, _| bar.set_position(step));
    bar.finish_and_clear();
    let mut summary = match result {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: writing trajectories: {e}");
            return ExitCode::from(2);
        }
    };
    summary.provenance = Some(pn_avoid::run::Provenance {
        pn_avoid_version: env!("CARGO_PKG_VERSION"),
        git_commit: option_env!("PN_AVOID_GIT_COMMIT"),
        scene_file: path.display().to_string(),
        scene_sha256,
        seed_override: overrides.seed,
        overrides: overrides.set.clone(),
        seeds: file.generators.iter().map(|g| g.seed()).collect(),
        scene: serde_json::to_value(&file).unwrap_or_default(),
        config: pn_avoid::run::ResolvedConfig::of(&scene),
        threads: bevy_tasks::ComputeTaskPool::get().thread_num(),
        wall_time_s: started.elapsed().as_secs_f64(),
    });
    if !summary.rejected.is_empty() {
        for r in &summary.rejected {
            eprintln!("error: body refused by the plugin: {r}");
        }
        return ExitCode::from(2);
    }
    // the human-readable table: on standard output, or on standard error
    // when the summary JSON goes to standard output (`--summary -`), so
    // that the JSON can be piped
    let mut table: Vec<String> = Vec::new();
    table.push(format!(
        "{:<16} {:>10} {:>10} {:>10} {:>8}",
        "uav", "peak g", "at s", "manoeuv.", "goal"
    ));
    for u in summary.uavs.iter().take(20) {
        table.push(format!(
            "{:<16} {:>10.4} {:>10.2} {:>10} {:>8}",
            u.name,
            u.peak_overload_g,
            u.peak_overload_time_s,
            u.maneuvers.len(),
            u.reached_goal.map_or("-".to_string(), |b| b.to_string())
        ));
    }
    if summary.uavs.len() > 20 {
        table.push(format!("... and {} more UAVs", summary.uavs.len() - 20));
    }
    if let Some(w) = &summary.key.closest {
        table.push(format!(
            "closest encounter: {} – {}: {:.3} m clearance at {:.2} s ({})",
            w.uav, w.other, w.min_clearance_m, w.time_s, w.verdict
        ));
    }
    if let (Some(w), Some(n)) = (
        summary.verifier.well_clear,
        summary.key.losses_of_separation,
    ) {
        table.push(format!(
            "losses of separation (well clear: {} m horizontal, {} m vertical): {n}",
            w.horizontal_m, w.vertical_m
        ));
    }
    table.push(format!(
        "{} steps, t = {:.2} s, {} encounters, {} collisions",
        summary.steps,
        summary.t_end_s,
        summary.encounters.len(),
        summary.collisions,
    ));
    let to_stdout = summary_to.as_deref() != Some("-");
    for line in &table {
        if to_stdout {
            println!("{line}");
        } else {
            eprintln!("{line}");
        }
    }
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
    let written = writer
        .as_mut()
        .map_or(Ok(()), std::io::Write::flush)
        .and_then(|_| summary_out.write_all(json.as_bytes()))
        .and_then(|_| {
            encounters_out.write_all(pn_avoid::report::encounters_csv(&summary).as_bytes())
        })
        .and_then(|_| {
            extra_summary
                .as_mut()
                .map_or(Ok(()), |f| f.write_all(json.as_bytes()))
        });
    if let Err(e) = written {
        eprintln!(
            "error: writing the outputs in {}: {e} (the run's verdict above stands)",
            out.display()
        );
        return ExitCode::from(2);
    }
    if !no_plots && let Err(e) = figures::draw(&out, &summary, &tracks, formats) {
        eprintln!("error: plotting: {e} (the run's verdict above stands)");
        return ExitCode::from(2);
    }
    if html
        && let Err(code) =
            view::write_both(&out, pn_avoid::report::replay::ReplayOptions::default())
    {
        return code;
    }
    if summary_to.as_deref() == Some("-") {
        println!("{json}");
    }
    if to_stdout {
        println!("wrote {}", out.display());
    } else {
        eprintln!("wrote {}", out.display());
    }
    if summary.collisions > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// What `pn-avoid run` writes besides summary.json and encounters.csv.
struct RunOutputs {
    /// Also the summary here (`-`: standard output).
    summary_to: Option<String>,
    /// A trajectory row every this many steps (None: the default).
    every: Option<u64>,
    no_plots: bool,
    formats: pn_avoid::report::plots::Formats,
    /// replay.html and run.acmi.
    html: bool,
}

/// A progress bar over `len` `unit`s on standard error; indicatif draws
/// nothing when that is not a terminal.
fn progress_bar(len: u64, unit: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{spinner}} [{{elapsed_precise}}] {{wide_bar}} {{pos}}/{{len}} {unit} (eta {{eta}})"
        ))
        .expect("valid template"),
    );
    bar
}
