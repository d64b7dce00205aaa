//! Replaying a run: a 3-D page for the browser ([`write_replay`],
//! `replay.html`) and a Tacview recording ([`write_acmi`], `run.acmi`),
//! both from a run's output directory (`trajectories.csv` and
//! `summary.json`, [`read_run`]).
//!
//! `pn-avoid view OUT_DIR` and `pn-avoid run … --html` write both.

mod acmi;
mod html;
mod tracks;

use std::path::{Path, PathBuf};

pub use acmi::{METRES_PER_DEGREE, to_acmi};
pub use html::replay_html;
pub use tracks::{
    BodyKind, Encounter, ManeuverSpan, Recording, Sample, Track, parse_trajectories, read_run,
};

/// Why a replay could not be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// A file the replay needs is not there.
    #[error("{} is missing: {hint}", path.display())]
    Missing {
        /// The file.
        path: PathBuf,
        /// How to get it.
        hint: &'static str,
    },
    /// A file is not what `pn-avoid run` writes.
    #[error("{}: {what}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line.
        what: String,
    },
    /// Reading or writing failed.
    #[error("{}: {what}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's message.
        what: String,
    },
}

/// How much of a run goes into the page.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplayOptions {
    /// At most this many body samples (frames × bodies; default
    /// 1 200 000): the recording's times are thinned to every k-th (and
    /// the last) to fit, so that a 10 000-UAV run still makes a page that
    /// a browser loads and plays smoothly. Positions between frames are
    /// interpolated.
    pub max_samples: usize,
    /// At most this many frames (default 1 000), however few the bodies.
    pub max_frames: usize,
    /// The closest encounters listed and marked (default 200; every
    /// collision always is).
    pub max_encounters: usize,
}

impl Default for ReplayOptions {
    fn default() -> Self {
        Self {
            max_samples: 1_200_000,
            max_frames: 1_000,
            max_encounters: 200,
        }
    }
}

/// What went into a page.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayStats {
    /// The page's size, bytes.
    pub bytes: usize,
    /// Frames kept.
    pub frames: usize,
    /// Bodies.
    pub bodies: usize,
    /// Every `stride`-th recorded time was kept.
    pub stride: usize,
    /// The frames' times, s.
    pub frame_times: Vec<f64>,
}

/// Reads the run in `dir` and writes `dir/replay.html`.
pub fn write_replay(dir: &Path, opts: &ReplayOptions) -> Result<ReplayStats, ReplayError> {
    let rec = read_run(dir)?;
    let (page, stats) = replay_html(&rec, opts);
    write(&dir.join("replay.html"), page.as_bytes())?;
    Ok(stats)
}

/// Reads the run in `dir` and writes `dir/run.acmi` (Tacview, ACMI 2.2
/// text); returns its size in bytes.
pub fn write_acmi(dir: &Path) -> Result<usize, ReplayError> {
    let text = to_acmi(&read_run(dir)?);
    write(&dir.join("run.acmi"), text.as_bytes())?;
    Ok(text.len())
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), ReplayError> {
    std::fs::write(path, bytes).map_err(|e| ReplayError::Io {
        path: path.to_path_buf(),
        what: e.to_string(),
    })
}
