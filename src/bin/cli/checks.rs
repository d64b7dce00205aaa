//! The checks the commands make before they work: output paths that
//! must not be inputs or each other and must be writable, the scene
//! file's fingerprint, the thread count.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The canonical form of `p`, also for a file that does not exist yet (its
/// directory's canonical form joined with its name); `None` when neither
/// can be resolved.
pub fn canonical(p: &Path) -> Option<PathBuf> {
    if let Ok(c) = std::fs::canonicalize(p) {
        return Some(c);
    }
    let name = p.file_name()?;
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::canonicalize(dir).ok().map(|d| d.join(name))
}

/// Refuses an output path that names an input or another output (after
/// resolving links and `..`): the message and exit code 2.
pub fn distinct_outputs(inputs: &[&Path], outputs: &[PathBuf]) -> Result<(), ExitCode> {
    let inputs: Vec<(PathBuf, &Path)> = inputs
        .iter()
        .filter_map(|p| canonical(p).map(|c| (c, *p)))
        .collect();
    let mut seen: Vec<PathBuf> = Vec::new();
    for o in outputs {
        let Some(c) = canonical(o) else { continue };
        if let Some((_, i)) = inputs.iter().find(|(ci, _)| *ci == c) {
            eprintln!(
                "error: output {} is the input {}: refusing to overwrite it",
                o.display(),
                i.display()
            );
            return Err(ExitCode::from(2));
        }
        if seen.contains(&c) {
            eprintln!("error: output {} is named twice", o.display());
            return Err(ExitCode::from(2));
        }
        seen.push(c);
    }
    Ok(())
}

/// Creates (truncates) an output file before the run, so that an
/// unwritable one is found before minutes of simulation, not after.
pub fn create_output(p: &Path) -> Result<std::fs::File, ExitCode> {
    std::fs::File::create(p).map_err(|e| {
        eprintln!("error: cannot write {}: {e}", p.display());
        ExitCode::from(2)
    })
}

/// The scene file's bytes, read bounded as the loader reads them.
fn scene_bytes(path: &Path) -> Result<Vec<u8>, ExitCode> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| {
            f.take(pn_avoid::scene::MAX_FILE_BYTES + 1)
                .read_to_end(&mut bytes)
        })
        .map_err(|e| {
            eprintln!("error: {}: {e}", path.display());
            ExitCode::from(2)
        })?;
    Ok(bytes)
}

/// SHA-256 of the scene file's bytes, hex (`summary.json`'s provenance).
pub fn sha256(path: &Path) -> Result<String, ExitCode> {
    use sha2::Digest;
    let digest = sha2::Sha256::digest(scene_bytes(path)?);
    Ok(digest.iter().map(|b| format!("{b:02x}")).collect())
}

/// The scene file's fingerprint for `sweep.json`: FNV-1a over its bytes.
pub fn fingerprint(path: &Path) -> Result<String, ExitCode> {
    let bytes = scene_bytes(path)?;
    let h = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    Ok(format!("{h:016x}"))
}

/// The most worker threads `--threads` accepts: more than this many
/// threads only waits on each other (and a count in the hundreds of
/// thousands made thread creation panic or the process abort).
pub const MAX_THREADS: usize = 1024;

/// `--threads N` is in 1..=[`MAX_THREADS`], or the message and exit code 2.
pub fn check_threads(n: usize) -> Result<(), ExitCode> {
    if (1..=MAX_THREADS).contains(&n) {
        Ok(())
    } else {
        eprintln!("error: --threads must be in 1..={MAX_THREADS}, got {n}");
        Err(ExitCode::from(2))
    }
}

/// The worker count for runs in parallel (`--threads`, default every
/// core), with bevy's task pool set to one thread: each run on one
/// thread, as `sweep` and `batch` run them.
pub fn parallel_runs(threads: Option<usize>) -> Result<usize, ExitCode> {
    let n = match threads {
        Some(n) => {
            check_threads(n)?;
            n
        }
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    bevy_tasks::ComputeTaskPool::get_or_init(|| {
        bevy_tasks::TaskPoolBuilder::new().num_threads(1).build()
    });
    Ok(n)
}
