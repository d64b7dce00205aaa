//! A run's recorded tracks, read back from its output directory
//! (`trajectories.csv` and `summary.json`): what the replay and the
//! Tacview export both draw from.

use std::collections::HashMap;
use std::path::Path;

use super::ReplayError;

/// What a body is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// A UAV (it may avoid or not).
    Uav,
    /// An obstacle.
    Obstacle,
}

/// One row of `trajectories.csv`: a body's state at a time (degrees, as
/// the file has them).
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Centre, m.
    pub position: [f64; 3],
    /// Speed, m/s.
    pub speed: f64,
    /// Heading ψ, degrees.
    pub heading_deg: f64,
    /// Flight-path angle φ, degrees.
    pub flight_path_deg: f64,
    /// θ of the manoeuvre's command, degrees (none without one).
    pub theta_deg: Option<f64>,
    /// η of the manoeuvre's command, degrees.
    pub eta_deg: Option<f64>,
    /// Commanded overload, g.
    pub overload_g: Option<f64>,
    /// The guidance mode (`Cruise`, `Avoiding`, `Resuming`, `Obstacle`).
    pub mode: String,
}

/// A manoeuvre of a UAV, from the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct ManeuverSpan {
    /// The body it avoided.
    pub threat: String,
    /// Start, s.
    pub start_s: f64,
    /// End, s (none: under way at the end).
    pub end_s: Option<f64>,
    /// `horizontal` or `vertical`.
    pub plane: String,
    /// `left`, `right`, `up` or `down`.
    pub side: String,
}

/// One body's recorded track.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Its name in the scene.
    pub name: String,
    /// UAV or obstacle.
    pub kind: BodyKind,
    /// Radius, m.
    pub radius: f64,
    /// Its rows, in time order.
    pub samples: Vec<Sample>,
    /// Its overload limit, g (UAVs; from the summary).
    pub max_overload_g: Option<f64>,
    /// Whether it reached its goal (UAVs with one).
    pub reached_goal: Option<bool>,
    /// Its manoeuvres.
    pub maneuvers: Vec<ManeuverSpan>,
}

/// An encounter of the summary: a pair's closest approach.
#[derive(Debug, Clone, PartialEq)]
pub struct Encounter {
    /// The UAV.
    pub uav: String,
    /// The other body.
    pub other: String,
    /// Time of the closest approach, s.
    pub time_s: f64,
    /// Centre distance there, m.
    pub min_distance_m: f64,
    /// Clearance (distance minus both radii), m: negative when they touched.
    pub min_clearance_m: f64,
    /// The verifier's verdict (`collision`, `clear`, …).
    pub verdict: String,
    /// The UAV's position there, m.
    pub uav_position_m: [f64; 3],
}

/// A run read back: its tracks in order of first appearance and its
/// encounters.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The scene's name.
    pub scene: String,
    /// The recording's times, s, ascending (every time some row has).
    pub times: Vec<f64>,
    /// Every body with at least one row.
    pub tracks: Vec<Track>,
    /// The summary's encounters.
    pub encounters: Vec<Encounter>,
    /// The run's time step, s.
    pub dt_s: f64,
}

/// Reads `dir/trajectories.csv` and `dir/summary.json` (as `pn-avoid run`
/// writes them).
pub fn read_run(dir: &Path) -> Result<Recording, ReplayError> {
    let csv_path = dir.join("trajectories.csv");
    let json_path = dir.join("summary.json");
    for p in [&json_path, &csv_path] {
        if !p.is_file() {
            return Err(ReplayError::Missing {
                path: p.clone(),
                hint: if p == &csv_path {
                    "run the scene with `--trajectory-every K` (or `--html`), which writes it"
                } else {
                    "give the output directory of `pn-avoid run`"
                },
            });
        }
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&read(&json_path)?).map_err(|e| ReplayError::Parse {
            path: json_path.clone(),
            what: e.to_string(),
        })?;
    let mut rec = from_csv(&csv_path)?;
    rec.scene = summary["scene"].as_str().unwrap_or("").to_string();
    rec.dt_s = summary["dt_s"].as_f64().unwrap_or(0.0);
    let by_name: HashMap<String, usize> = rec
        .tracks
        .iter()
        .enumerate()
        .map(|(i, t)| (t.name.clone(), i))
        .collect();
    for u in summary["uavs"].as_array().into_iter().flatten() {
        let Some(&i) = u["name"].as_str().and_then(|n| by_name.get(n)) else {
            continue;
        };
        let t = &mut rec.tracks[i];
        t.max_overload_g = u["max_overload_g"].as_f64();
        t.reached_goal = u["reached_goal"].as_bool();
        for m in u["maneuvers"].as_array().into_iter().flatten() {
            t.maneuvers.push(ManeuverSpan {
                threat: m["threat"].as_str().unwrap_or("").to_string(),
                start_s: m["start_s"].as_f64().unwrap_or(0.0),
                end_s: m["end_s"].as_f64(),
                plane: m["plane"].as_str().unwrap_or("").to_string(),
                side: m["side"].as_str().unwrap_or("").to_string(),
            });
        }
    }
    for e in summary["encounters"].as_array().into_iter().flatten() {
        let p = &e["uav_position_m"];
        rec.encounters.push(Encounter {
            uav: e["uav"].as_str().unwrap_or("").to_string(),
            other: e["other"].as_str().unwrap_or("").to_string(),
            time_s: e["time_s"].as_f64().unwrap_or(0.0),
            min_distance_m: e["min_distance_m"].as_f64().unwrap_or(f64::NAN),
            min_clearance_m: e["min_clearance_m"].as_f64().unwrap_or(f64::NAN),
            verdict: e["verdict"].as_str().unwrap_or("").to_string(),
            uav_position_m: [0, 1, 2].map(|k| p[k].as_f64().unwrap_or(0.0)),
        });
    }
    Ok(rec)
}

fn read(p: &Path) -> Result<Vec<u8>, ReplayError> {
    std::fs::read(p).map_err(|e| ReplayError::Io {
        path: p.to_path_buf(),
        what: e.to_string(),
    })
}

/// The tracks of a `trajectories.csv` file.
fn from_csv(path: &Path) -> Result<Recording, ReplayError> {
    parse_trajectories(path, &read(path)?)
}

/// The tracks of `trajectories.csv` text (header
/// [`crate::run::TRAJECTORY_HEADER`], as [`crate::run::run_with`] writes
/// it), in order of first appearance; `path` names it in errors. Scene,
/// time step, manoeuvres and encounters are left empty (they are the
/// summary's, [`read_run`]).
pub fn parse_trajectories(path: &Path, bytes: &[u8]) -> Result<Recording, ReplayError> {
    let bad = |line: u64, what: String| ReplayError::Parse {
        path: path.to_path_buf(),
        what: format!("line {line}: {what}"),
    };
    let mut r = csv::Reader::from_reader(bytes);
    let header: Vec<String> = r
        .headers()
        .map_err(|e| bad(1, e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let expected: Vec<&str> = crate::run::TRAJECTORY_HEADER.trim().split(',').collect();
    if header != expected {
        return Err(bad(1, format!("header is not {}", expected.join(","))));
    }
    let mut tracks: Vec<Track> = Vec::new();
    let mut index: HashMap<String, usize> = HashMap::new();
    let mut times: Vec<f64> = Vec::new();
    for (k, row) in r.records().enumerate() {
        let line = k as u64 + 2;
        let row = row.map_err(|e| bad(line, e.to_string()))?;
        let num = |i: usize| -> Result<f64, ReplayError> {
            let s = &row[i];
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    bad(
                        line,
                        format!("{} = {s:?} is not a finite number", expected[i]),
                    )
                })
        };
        let opt = |i: usize| -> Result<Option<f64>, ReplayError> {
            if row[i].is_empty() {
                Ok(None)
            } else {
                num(i).map(Some)
            }
        };
        let sample = Sample {
            t: num(0)?,
            position: [num(2)?, num(3)?, num(4)?],
            speed: num(5)?,
            heading_deg: num(6)?,
            flight_path_deg: num(7)?,
            theta_deg: opt(8)?,
            eta_deg: opt(9)?,
            overload_g: opt(10)?,
            mode: row[11].to_string(),
        };
        let kind = match &row[12] {
            "uav" => BodyKind::Uav,
            "obstacle" => BodyKind::Obstacle,
            other => return Err(bad(line, format!("kind {other:?} is not uav or obstacle"))),
        };
        if times.last().is_none_or(|&l| sample.t > l) {
            times.push(sample.t);
        } else if sample.t < *times.last().expect("not empty") {
            return Err(bad(line, "times go backwards".into()));
        }
        let name = row[1].to_string();
        let i = *index.entry(name.clone()).or_insert_with(|| {
            tracks.push(Track {
                name,
                kind,
                radius: 0.0,
                samples: Vec::new(),
                max_overload_g: None,
                reached_goal: None,
                maneuvers: Vec::new(),
            });
            tracks.len() - 1
        });
        tracks[i].radius = num(13)?;
        tracks[i].samples.push(sample);
    }
    if tracks.is_empty() {
        return Err(bad(2, "no rows: nothing to replay".into()));
    }
    Ok(Recording {
        scene: String::new(),
        times,
        tracks,
        encounters: Vec::new(),
        dt_s: 0.0,
    })
}
