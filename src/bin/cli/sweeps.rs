//! `pn-avoid sweep` and `pn-avoid merge`: a Monte Carlo sweep of single
//! encounters (sharded if need be) and the merge of its shards.

use std::path::PathBuf;
use std::process::ExitCode;

use super::checks::{canonical, distinct_outputs, fingerprint, parallel_runs};
use super::{progress_bar, shard};

/// What `sweep.json` holds.
#[derive(serde::Serialize, serde::Deserialize)]
struct SweepMeta {
    scene: String,
    /// A fingerprint of the scene file's bytes (FNV-1a, 64 bits, hex):
    /// shards of different scenes with the same name do not merge.
    scene_fingerprint: String,
    seed: u64,
    runs_requested: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shard: Option<String>,
    /// Runs of the sweep missing from this result (a merge of some of its
    /// shards, with `--allow-partial`); 0 for a complete one.
    #[serde(default)]
    runs_missing: u64,
}

/// Writes sweep.json, runs.csv and the histogram; the exit code.
fn write_sweep(
    out: &std::path::Path,
    meta: &SweepMeta,
    records: &[pn_avoid::sweep::RunRecord],
    no_plots: bool,
) -> ExitCode {
    let agg = pn_avoid::sweep::aggregate(&meta.scene, meta.seed, records);
    let mut json = serde_json::to_value(meta).expect("meta serialises");
    json["aggregate"] = serde_json::to_value(&agg).expect("aggregate serialises");
    let text = serde_json::to_string_pretty(&json).expect("serialises");
    if let Err(e) = std::fs::create_dir_all(out)
        .and_then(|_| std::fs::write(out.join("sweep.json"), &text))
        .and_then(|_| std::fs::write(out.join("runs.csv"), pn_avoid::sweep::runs_csv(records)))
    {
        eprintln!("error: cannot write to {}: {e}", out.display());
        return ExitCode::from(2);
    }
    if !no_plots && let Err(e) = pn_avoid::report::plots::clearance_histogram(out, &agg) {
        eprintln!("error: plotting: {e}");
        return ExitCode::from(2);
    }
    let c = |c: &pn_avoid::sweep::Counts| {
        format!(
            "{:>6} runs {:>6} collisions {:>6} overload violations {:>6} not converged {:>6} no manoeuvre",
            c.runs, c.collisions, c.overload_violations, c.not_converged, c.no_maneuver
        )
    };
    println!("inside bounds : {}", c(&agg.inside_bounds));
    println!("outside bounds: {}", c(&agg.outside_bounds));
    println!(
        "planes: {} horizontal, {} vertical; {} moving obstacles",
        agg.horizontal, agg.vertical, agg.moving_obstacle
    );
    let q = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4}"));
    println!(
        "min clearance / R_p: min {} p01 {} median {} max {}",
        q(agg.min_clearance_fraction.min),
        q(agg.min_clearance_fraction.p01),
        q(agg.min_clearance_fraction.p50),
        q(agg.min_clearance_fraction.max)
    );
    println!(
        "completion time, s: median {} max {}",
        q(agg.completion_s.p50),
        q(agg.completion_s.max)
    );
    println!(
        "{} runs, collision rate {:.4}; wrote {}",
        agg.runs,
        agg.collision_rate,
        out.display()
    );
    if agg.all.collisions > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// `pn-avoid sweep`'s arguments.
pub struct SweepArgs {
    pub path: PathBuf,
    pub runs: u64,
    pub seed: u64,
    pub shard: Option<String>,
    pub out: PathBuf,
    pub threads: Option<usize>,
    pub no_plots: bool,
    /// Multipliers of the scene's sensor noise and biases (`--noise-levels`).
    pub noise_levels: Option<String>,
    /// `--set` assignments.
    pub set: Vec<String>,
}

pub fn sweep(args: SweepArgs) -> ExitCode {
    let SweepArgs {
        path,
        runs,
        seed,
        shard,
        out,
        threads,
        no_plots,
        noise_levels,
        set,
    } = args;
    let overrides = pn_avoid::scene::overrides::Overrides { seed: None, set };
    let scene = match pn_avoid::scene::load_with(&path, &overrides) {
        Ok(l) => l.scene,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let Some(spec) = scene.sweep.clone() else {
        eprintln!("error: {}: no `sweep` section", path.display());
        return ExitCode::from(2);
    };
    // the assignments are part of what the sweep ran: shards with other
    // ones do not merge
    let print = match fingerprint(&path) {
        Ok(p) if overrides.set.is_empty() => p,
        Ok(p) => {
            let h = overrides
                .set
                .iter()
                .flat_map(|s| s.bytes().chain([0]))
                .fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
                    (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
                });
            format!("{p}+{h:016x}")
        }
        Err(c) => return c,
    };
    if let Err(c) = distinct_outputs(&[&path], &[out.join("sweep.json"), out.join("runs.csv")]) {
        return c;
    }
    if runs == 0 || runs > pn_avoid::sweep::MAX_RUNS {
        eprintln!("error: --runs must be in 1..={}", pn_avoid::sweep::MAX_RUNS);
        return ExitCode::from(2);
    }
    let (i, k) = match shard::shard_of(shard.as_deref()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    // each run on one thread; the runs in parallel (the result is the
    // same whatever the count: each run is its own world)
    let threads = match parallel_runs(threads) {
        Ok(n) => n,
        Err(code) => return code,
    };
    let levels = match noise_levels.as_deref().map(|t| parse_levels(t, &scene, k)) {
        None => None,
        Some(Ok(l)) => Some(l),
        Some(Err(e)) => {
            eprintln!("error: --noise-levels: {e}");
            return ExitCode::from(2);
        }
    };
    let indices: Vec<u64> = pn_avoid::sweep::shard_indices(runs, i, k).collect();
    if let Some((base, levels)) = &levels {
        let mut rows = Vec::new();
        for &level in levels {
            let mut s = scene.clone();
            s.config.sensor = Some(base.scaled(level));
            let bar = progress_bar(indices.len() as u64, "runs");
            let records = pn_avoid::sweep::run_many(&s, &spec, seed, &indices, threads, |d| {
                bar.set_position(d)
            });
            bar.finish_and_clear();
            let agg = pn_avoid::sweep::aggregate(&scene.name, seed, &records);
            let q = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4}"));
            println!(
                "noise level {level}: position σ {} m, velocity σ {} m/s: {} runs, {} collisions \
                 (rate {:.4}, 95 % {:.4}–{:.4}); clearance / R_p min {} p01 {} median {}",
                base.position_sigma * level,
                base.velocity_sigma * level,
                agg.runs,
                agg.all.collisions,
                agg.collision_rate,
                agg.collision_rate_95[0],
                agg.collision_rate_95[1],
                q(agg.min_clearance_fraction.min),
                q(agg.min_clearance_fraction.p01),
                q(agg.min_clearance_fraction.p50),
            );
            rows.push(serde_json::json!({
                "level": level,
                "position_sigma_m": base.position_sigma * level,
                "velocity_sigma_mps": base.velocity_sigma * level,
                "position_bias_m": base.position_bias * level,
                "velocity_bias_mps": base.velocity_bias * level,
                "runs": agg.runs,
                "collisions": agg.all.collisions,
                "collision_rate": agg.collision_rate,
                "collision_rate_95": agg.collision_rate_95,
                "min_clearance_fraction": agg.min_clearance_fraction,
                "min_clearance_m": agg.min_clearance_m,
            }));
        }
        let text = serde_json::to_string_pretty(&serde_json::json!({
            "scene": scene.name, "seed": seed, "runs": runs, "levels": rows,
        }))
        .expect("serialises");
        if let Err(e) =
            std::fs::create_dir_all(&out).and_then(|_| std::fs::write(out.join("noise.json"), text))
        {
            eprintln!("error: cannot write to {}: {e}", out.display());
            return ExitCode::from(2);
        }
    }
    let bar = progress_bar(indices.len() as u64, "runs");
    let records = pn_avoid::sweep::run_many(&scene, &spec, seed, &indices, threads, |d| {
        bar.set_position(d)
    });
    bar.finish_and_clear();
    let meta = SweepMeta {
        scene: scene.name.clone(),
        scene_fingerprint: print,
        seed,
        runs_requested: runs,
        shard: (k > 1).then(|| format!("{i}/{k}")),
        runs_missing: 0,
    };
    write_sweep(&out, &meta, &records, no_plots)
}

/// `pn-avoid merge`: the shards must be of one sweep (same scene name and
/// fingerprint, seed and run count), every row valid and inside the sweep,
/// and together complete — or, with `--allow-partial`, the result says how
/// many runs are missing. `--out` may not be one of the shards' folders.
pub fn merge(shards: Vec<PathBuf>, out: PathBuf, no_plots: bool, allow_partial: bool) -> ExitCode {
    if let Some(c) = canonical(&out)
        && let Some(d) = shards.iter().find(|d| canonical(d).as_ref() == Some(&c))
    {
        eprintln!(
            "error: --out {} is the shard {}: refusing to overwrite it",
            out.display(),
            d.display()
        );
        return ExitCode::from(2);
    }
    let mut metas: Vec<SweepMeta> = Vec::new();
    let mut parts = Vec::new();
    for dir in &shards {
        let read = |f: &str| {
            std::fs::read_to_string(dir.join(f))
                .map_err(|e| format!("{}: {e}", dir.join(f).display()))
        };
        let meta = read("sweep.json").and_then(|t| {
            serde_json::from_str::<SweepMeta>(&t)
                .map_err(|e| format!("{}: {e}", dir.join("sweep.json").display()))
        });
        let records = read("runs.csv").and_then(|t| {
            pn_avoid::sweep::parse_runs_csv(&t)
                .map_err(|e| format!("{}: {e}", dir.join("runs.csv").display()))
        });
        match (meta, records) {
            (Ok(m), Ok(r)) => {
                if let Some(bad) = r.iter().find(|r| r.index >= m.runs_requested) {
                    eprintln!(
                        "error: {}: run {} is beyond the sweep's {} runs",
                        dir.join("runs.csv").display(),
                        bad.index,
                        m.runs_requested
                    );
                    return ExitCode::from(2);
                }
                metas.push(m);
                parts.push(r);
            }
            (Err(e), _) | (_, Err(e)) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        }
    }
    let first = &metas[0];
    if let Some(m) = metas.iter().find(|m| {
        m.scene != first.scene
            || m.scene_fingerprint != first.scene_fingerprint
            || m.seed != first.seed
            || m.runs_requested != first.runs_requested
    }) {
        eprintln!(
            "error: shards of different sweeps: {} ({}) seed {} runs {} vs {} ({}) seed {} runs {}",
            first.scene,
            first.scene_fingerprint,
            first.seed,
            first.runs_requested,
            m.scene,
            m.scene_fingerprint,
            m.seed,
            m.runs_requested
        );
        return ExitCode::from(2);
    }
    let records = match pn_avoid::sweep::merge(parts) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let missing = first.runs_requested - records.len() as u64;
    if missing > 0 {
        if !allow_partial {
            eprintln!(
                "error: the shards hold {} of the sweep's {} runs ({missing} missing); \
                 merge every shard, or pass --allow-partial for a result marked partial",
                records.len(),
                first.runs_requested
            );
            return ExitCode::from(2);
        }
        eprintln!(
            "warning: partial result: {missing} of the sweep's {} runs are missing",
            first.runs_requested
        );
    }
    let meta = SweepMeta {
        scene: first.scene.clone(),
        scene_fingerprint: first.scene_fingerprint.clone(),
        seed: first.seed,
        runs_requested: first.runs_requested,
        shard: None,
        runs_missing: missing,
    };
    write_sweep(&out, &meta, &records, no_plots)
}

/// `--noise-levels L1,L2,…`: the scene's sensor model and the levels (each
/// finite, ≥ 0, at most 1 000; at most 64 of them; not with shards).
fn parse_levels(
    text: &str,
    scene: &pn_avoid::scene::Scene,
    shards: u64,
) -> Result<(pn_avoid::sim::sensor::SensorModel, Vec<f64>), String> {
    let Some(base) = scene.config.sensor else {
        return Err("the scene has no `sensor` section whose noise to scale".into());
    };
    if shards > 1 {
        return Err("not with --shard (run each level's sweep on its own)".into());
    }
    let levels: Vec<f64> = text
        .split(',')
        .map(|x| {
            x.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && (0.0..=1000.0).contains(v))
                .ok_or_else(|| format!("{x:?} is not a level in [0, 1000]"))
        })
        .collect::<Result<_, _>>()?;
    if levels.is_empty() || levels.len() > 64 {
        return Err(format!("1 to 64 levels, got {}", levels.len()));
    }
    Ok((base, levels))
}
