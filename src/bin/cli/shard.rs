//! `sweep --shard`: `I/K`, or the task of a Slurm job array.

/// The shard of a Slurm job array task: I = SLURM_ARRAY_TASK_ID −
/// SLURM_ARRAY_TASK_MIN (arrays need not start at 0), K =
/// SLURM_ARRAY_TASK_COUNT. An array with a step (`--array=0-9:2`) has
/// gaps in its IDs that would leave shards unrun: refused, as are missing
/// or malformed variables.
pub fn slurm_shard(var: impl Fn(&str) -> Option<String>) -> Result<(u64, u64), String> {
    let num = |name: &str| -> Result<u64, String> {
        let v =
            var(name).ok_or_else(|| format!("{name} is not set (not in a Slurm job array?)"))?;
        v.trim()
            .parse()
            .map_err(|_| format!("{name}={v:?} is not a whole number"))
    };
    let (id, min, count) = (
        num("SLURM_ARRAY_TASK_ID")?,
        num("SLURM_ARRAY_TASK_MIN")?,
        num("SLURM_ARRAY_TASK_COUNT")?,
    );
    if let Some(step) = var("SLURM_ARRAY_TASK_STEP").and_then(|s| s.trim().parse::<u64>().ok())
        && step != 1
    {
        return Err(format!(
            "SLURM_ARRAY_TASK_STEP={step}: use a contiguous array (--array=0-{})",
            count.saturating_sub(1)
        ));
    }
    match id.checked_sub(min) {
        Some(i) if i < count => Ok((i, count)),
        _ => Err(format!(
            "task {id} is outside the array of {count} tasks from {min}"
        )),
    }
}

/// `I/K` with 0 <= I < K.
pub fn parse_shard(s: &str) -> Option<(u64, u64)> {
    let (i, k) = s.split_once('/')?;
    let (i, k) = (i.trim().parse().ok()?, k.trim().parse().ok()?);
    (k >= 1 && i < k).then_some((i, k))
}

/// `--shard`: none (the whole run, 0/1), `I/K`, or `slurm`.
pub fn shard_of(arg: Option<&str>) -> Result<(u64, u64), String> {
    match arg {
        None => Ok((0, 1)),
        Some("slurm") => {
            slurm_shard(|v| std::env::var(v).ok()).map_err(|e| format!("--shard slurm: {e}"))
        }
        Some(s) => {
            parse_shard(s).ok_or_else(|| "--shard must be I/K with 0 <= I < K, or slurm".into())
        }
    }
}
