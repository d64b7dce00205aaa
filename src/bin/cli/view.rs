//! `pn-avoid view DIR`: the replay page and the Tacview export of a run.

use std::path::Path;
use std::process::ExitCode;

use pn_avoid::report::replay::{ReplayOptions, write_acmi, write_replay};

/// Writes DIR/replay.html and DIR/run.acmi and says what they hold; exit
/// 2 (with the reason) when the run's files are missing or malformed.
pub fn write_both(dir: &Path, opts: ReplayOptions) -> Result<(), ExitCode> {
    let fail = |e: pn_avoid::report::replay::ReplayError| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    };
    let stats = write_replay(dir, &opts).map_err(fail)?;
    let acmi = write_acmi(dir).map_err(fail)?;
    eprintln!(
        "wrote {}: {} bodies, {} frames (every {} recorded time{}), {:.1} MB; {} ({:.1} MB, Tacview)",
        dir.join("replay.html").display(),
        stats.bodies,
        stats.frames,
        stats.stride,
        if stats.stride == 1 { "" } else { "s" },
        stats.bytes as f64 / 1e6,
        dir.join("run.acmi").display(),
        acmi as f64 / 1e6
    );
    Ok(())
}

/// `pn-avoid view`.
pub fn view(dir: &Path, max_samples: usize) -> ExitCode {
    if max_samples == 0 {
        eprintln!("error: --max-samples must be at least 1");
        return ExitCode::from(2);
    }
    let opts = ReplayOptions {
        max_samples,
        ..ReplayOptions::default()
    };
    match write_both(dir, opts) {
        Ok(()) => ExitCode::SUCCESS,
        Err(code) => code,
    }
}
