//! `pn-avoid batch`: a sweep over whole scenes (scene files × generator
//! seeds × field values), sharded and merged as the single-encounter
//! sweeps are; writes DIR/batch.json and DIR/runs.csv.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use pn_avoid::sweep::batch::{self, Batch, BatchRecord, Vary};

use super::checks::{canonical, distinct_outputs, fingerprint, parallel_runs};
use super::shard;

/// What batch.json says of the batch, beside its aggregate: shards of one
/// batch have the same.
#[derive(serde::Serialize, serde::Deserialize, PartialEq)]
struct BatchMeta {
    batch: Batch,
    /// Each scene file's fingerprint (FNV-1a of its bytes).
    scene_fingerprints: Vec<String>,
    runs_requested: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shard: Option<String>,
    #[serde(default)]
    runs_missing: u64,
}

/// The arguments of `pn-avoid batch`.
pub struct Args {
    pub scenes: Vec<PathBuf>,
    pub seeds: Option<String>,
    pub vary: Vec<String>,
    pub set: Vec<String>,
    pub shard: Option<String>,
    pub out: PathBuf,
    pub threads: Option<usize>,
}

fn parse_seeds(s: &str) -> Option<(u64, u64)> {
    let (a, b) = s.split_once("..")?;
    Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
}

pub fn run(a: Args) -> ExitCode {
    let fail = |m: String| {
        eprintln!("error: {m}");
        ExitCode::from(2)
    };
    let seeds = match a.seeds.as_deref().map(|s| parse_seeds(s).ok_or(s)) {
        None => None,
        Some(Ok(r)) => Some(r),
        Some(Err(s)) => return fail(format!("--seeds {s:?}: expected FIRST..LAST, e.g. 1..20")),
    };
    let vary = match a
        .vary
        .iter()
        .map(|v| Vary::parse(v))
        .collect::<Result<Vec<_>, _>>()
    {
        Ok(v) => v,
        Err(e) => return fail(format!("--vary {e}")),
    };
    let spec = Batch {
        scenes: a.scenes,
        seeds,
        vary,
        set: a.set,
    };
    let runs = match spec.validate() {
        Ok(n) => n,
        Err(e) => return fail(e),
    };
    let mut prints = Vec::new();
    for s in &spec.scenes {
        match fingerprint(s) {
            Ok(p) => prints.push(p),
            Err(c) => return c,
        }
    }
    let inputs: Vec<&Path> = spec.scenes.iter().map(PathBuf::as_path).collect();
    if let Err(c) = distinct_outputs(&inputs, &[a.out.join("batch.json"), a.out.join("runs.csv")]) {
        return c;
    }
    let (i, k) = match shard::shard_of(a.shard.as_deref()) {
        Ok(s) => s,
        Err(m) => return fail(m),
    };
    // each run on one thread; the runs in parallel (the result is the
    // same whatever the count: each run is its own world)
    let threads = match parallel_runs(a.threads) {
        Ok(n) => n,
        Err(code) => return code,
    };
    let indices: Vec<u64> = pn_avoid::sweep::shard_indices(runs, i, k).collect();
    let bar = super::progress_bar(indices.len() as u64, "runs");
    let done = std::sync::atomic::AtomicU64::new(0);
    let results: Vec<Result<BatchRecord, String>> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads.min(indices.len()).max(1))
            .map(|w| {
                let (indices, spec, done, bar) = (&indices, &spec, &done, &bar);
                scope.spawn(move || {
                    indices
                        .iter()
                        .skip(w)
                        .step_by(threads.max(1))
                        .map(|&ix| {
                            let r = batch::run_one(spec, ix).map_err(|e| format!("run {ix}: {e}"));
                            let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                            bar.set_position(d);
                            r
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("a batch worker panicked"))
            .collect()
    });
    bar.finish_and_clear();
    let mut records = Vec::with_capacity(results.len());
    for r in results {
        match r {
            Ok(r) => records.push(r),
            Err(e) => return fail(e),
        }
    }
    records.sort_by_key(|r| r.index);
    let meta = BatchMeta {
        batch: spec,
        scene_fingerprints: prints,
        runs_requested: runs,
        shard: (k > 1).then(|| format!("{i}/{k}")),
        runs_missing: 0,
    };
    write(&a.out, &meta, &records)
}

/// Writes batch.json and runs.csv; prints the figures; the exit code (1
/// when a run collided).
fn write(out: &Path, meta: &BatchMeta, records: &[BatchRecord]) -> ExitCode {
    let agg = batch::aggregate(records);
    let mut json = serde_json::to_value(meta).expect("meta serialises");
    json["kind"] = "batch".into();
    json["aggregate"] = serde_json::to_value(&agg).expect("aggregate serialises");
    let text = serde_json::to_string_pretty(&json).expect("serialises");
    if let Err(e) = std::fs::create_dir_all(out)
        .and_then(|_| std::fs::write(out.join("batch.json"), &text))
        .and_then(|_| std::fs::write(out.join("runs.csv"), batch::records_csv(records)))
    {
        eprintln!("error: cannot write to {}: {e}", out.display());
        return ExitCode::from(2);
    }
    for (scene, runs, colliding) in &agg.per_scene {
        println!("{scene}: {runs} runs, {colliding} with a collision");
    }
    // by setting, when more than one was run
    let m = |c: Option<f64>| c.map_or("-".to_string(), |c| format!("{c:.3} m"));
    if agg.per_setting.len() > 1 {
        for s in &agg.per_setting {
            println!(
                "  {}: {} runs, {} colliding (rate {:.4}, 95 % {:.4}–{:.4}); clearance least {}, median {}",
                if s.set.is_empty() {
                    "(as written)"
                } else {
                    &s.set
                },
                s.counts.runs,
                s.counts.runs_colliding,
                s.counts.collision_rate,
                s.counts.collision_rate_95[0],
                s.counts.collision_rate_95[1],
                m(s.counts.closest_clearance_m),
                m(s.counts.median_closest_clearance_m)
            );
        }
    }
    println!(
        "{} runs, {} with a collision (rate {:.4}, 95 % {:.4}–{:.4}), closest clearance {}; wrote {}",
        agg.all.runs,
        agg.all.runs_colliding,
        agg.all.collision_rate,
        agg.all.collision_rate_95[0],
        agg.all.collision_rate_95[1],
        agg.all
            .closest_clearance_m
            .map_or("-".to_string(), |c| format!("{c:.3} m")),
        out.display()
    );
    if agg.all.runs_colliding > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Whether `dir` holds a batch's output (not a single-encounter sweep's).
pub fn is_batch(dir: &Path) -> bool {
    dir.join("batch.json").is_file()
}

/// `pn-avoid merge` of a batch's shards: one batch (the same meta but for
/// the shard), each run once, complete unless `allow_partial`.
pub fn merge(shards: &[PathBuf], out: &Path, allow_partial: bool) -> ExitCode {
    let fail = |m: String| {
        eprintln!("error: {m}");
        ExitCode::from(2)
    };
    if let Some(c) = canonical(out)
        && let Some(d) = shards.iter().find(|d| canonical(d).as_ref() == Some(&c))
    {
        return fail(format!(
            "--out {} is the shard {}: refusing to overwrite it",
            out.display(),
            d.display()
        ));
    }
    let mut metas: Vec<BatchMeta> = Vec::new();
    let mut parts = Vec::new();
    for dir in shards {
        let read = |f: &str| {
            std::fs::read_to_string(dir.join(f))
                .map_err(|e| format!("{}: {e}", dir.join(f).display()))
        };
        let meta = read("batch.json").and_then(|t| {
            serde_json::from_str::<BatchMeta>(&t)
                .map_err(|e| format!("{}: {e}", dir.join("batch.json").display()))
        });
        let records = read("runs.csv").and_then(|t| {
            batch::parse_records_csv(&t)
                .map_err(|e| format!("{}: {e}", dir.join("runs.csv").display()))
        });
        match (meta, records) {
            (Ok(m), Ok(r)) => {
                if let Some(bad) = r.iter().find(|r| r.index >= m.runs_requested) {
                    return fail(format!(
                        "{}: run {} is beyond the batch's {} runs",
                        dir.join("runs.csv").display(),
                        bad.index,
                        m.runs_requested
                    ));
                }
                metas.push(m);
                parts.push(r);
            }
            (Err(e), _) | (_, Err(e)) => return fail(e),
        }
    }
    let same = |m: &BatchMeta, f: &BatchMeta| {
        m.batch == f.batch
            && m.scene_fingerprints == f.scene_fingerprints
            && m.runs_requested == f.runs_requested
    };
    if metas.iter().any(|m| !same(m, &metas[0])) {
        return fail("shards of different batches (scenes, seeds, values or files differ)".into());
    }
    let records = match batch::merge(parts) {
        Ok(r) => r,
        Err(e) => return fail(e),
    };
    let first = metas.swap_remove(0);
    let missing = first.runs_requested - records.len() as u64;
    if missing > 0 {
        if !allow_partial {
            return fail(format!(
                "the shards hold {} of the batch's {} runs ({missing} missing); merge every \
                 shard, or pass --allow-partial for a result marked partial",
                records.len(),
                first.runs_requested
            ));
        }
        eprintln!("warning: partial result: {missing} of the batch's runs are missing");
    }
    let meta = BatchMeta {
        shard: None,
        runs_missing: missing,
        ..first
    };
    write(out, &meta, &records)
}
