//! Scene files: the serde-facing RON schema (degrees and units in the field
//! names, optional fields, `deny_unknown_fields`), its validation into SI
//! and radians, and spawning into a plugin world.
//!
//! ```ron
//! (
//!     name: "example",
//!     dt_s: 0.01,
//!     duration_s: 100.0,
//!     guidance: (gain: Fixed(2.6), max_overload_g: 5.0),
//!     uavs: [(name: "uav", position_m: (0, 0, 0), speed_mps: 244, heading_deg: 137,
//!             flight_path_deg: 35, radius_m: 0)],
//!     obstacles: [(name: "rock", position_m: (-10000, 10000, 10000), radius_m: 2000)],
//! )
//! ```

use std::path::Path;

use bevy_ecs::prelude::*;
use glam::DVec3;
use serde::Deserialize;
use thiserror::Error;

use crate::sim::limits::{MAX_COORDINATE, MAX_DT, MAX_GRAVITY, MAX_OVERLOAD_G, MAX_SPEED};
use crate::sim::scenarios::{
    Antipodal, CrossingFlows, Fleet, Grid, Layout, ObstacleBox, Occupancy,
};
use crate::sim::{
    Flight, GainPolicy, Obstacle, ObstacleBundle, SimConfig, Uav, UavBundle, Verification,
};
use crate::verify::VerifyConfig;

/// Largest scene file read, bytes.
pub const MAX_FILE_BYTES: u64 = 16 << 20;
/// Most bodies (UAVs + obstacles, generated ones included) in a scene.
pub const MAX_BODIES: usize = 200_000;
/// Longest UAV or obstacle name, bytes.
pub const MAX_NAME_BYTES: usize = 64;
/// Most steps a scene may ask for.
pub const MAX_STEPS: u64 = 100_000_000;

/// Why a scene could not be loaded.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SceneError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The file is larger than [`MAX_FILE_BYTES`] (`bytes` is its size, or
    /// what was read of a stream before the limit was passed).
    #[error("{path}: {bytes} bytes or more is larger than the limit of {MAX_FILE_BYTES} bytes")]
    TooLarge {
        /// The file.
        path: String,
        /// Its size.
        bytes: u64,
    },
    /// The file is not valid UTF-8 text.
    #[error("{path}: not a text file (invalid UTF-8 at byte {at})")]
    NotText {
        /// The file.
        path: String,
        /// First invalid byte.
        at: usize,
    },
    /// RON syntax or schema error, with its position.
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What RON said.
        message: String,
    },
    /// A value is invalid.
    #[error("{path}: {entity}: field `{field}`: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// Which entity ("scene" for scene-wide fields).
        entity: String,
        /// Which field.
        field: &'static str,
        /// What is wrong.
        message: String,
    },
}

/// The navigation-gain policy, as written in a scene.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub enum GainSpec {
    /// A fixed N.
    Fixed(f64),
    /// A point in [N_min, N_max].
    FromBounds(f64),
}

/// Guidance defaults.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuidanceSpec {
    /// Default gain policy (default `FromBounds(0.5)`).
    #[serde(default)]
    pub gain: Option<GainSpec>,
    /// Default maximum overload, g (default 5).
    #[serde(default)]
    pub max_overload_g: Option<f64>,
    /// Convergence tolerance, degrees (default 0.1).
    #[serde(default)]
    pub convergence_tolerance_deg: Option<f64>,
    /// Look-ahead horizon, s (default 60; omit for the default).
    #[serde(default)]
    pub horizon_s: Option<f64>,
    /// Sensing range, m (default 5 000).
    #[serde(default)]
    pub sensing_range_m: Option<f64>,
    /// Safety margin, fraction of R_p (default 0.005).
    #[serde(default)]
    pub margin: Option<f64>,
    /// Plan each manoeuvre against every predicted threat (default true);
    /// false flies the paper's one-threat-at-a-time law
    /// ([`crate::sim::SimConfig::multi_threat`]).
    #[serde(default)]
    pub multi_threat: Option<bool>,
}

/// Verifier settings.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VerifySpec {
    /// Verification radius, m (default 100, at most 100 000).
    #[serde(default)]
    pub radius_m: Option<f64>,
    /// Collision tolerance, m (default 0.001; at most 1 m, and applied at
    /// most as 1 % of a pair's summed radii).
    #[serde(default)]
    pub collision_tolerance_m: Option<f64>,
    /// Tangent band, fraction of the summed radii (default 0.01, at most
    /// 0.05).
    #[serde(default)]
    pub tangent_band: Option<f64>,
}

/// One UAV.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavSpec {
    /// Unique name.
    pub name: String,
    /// Position, m.
    pub position_m: (f64, f64, f64),
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Heading, degrees from +X toward +Y.
    pub heading_deg: f64,
    /// Flight-path angle, degrees.
    pub flight_path_deg: f64,
    /// Radius, m.
    pub radius_m: f64,
    /// Maximum overload, g (default: the guidance default).
    #[serde(default)]
    pub max_overload_g: Option<f64>,
    /// Gain policy (default: the guidance default).
    #[serde(default)]
    pub gain: Option<GainSpec>,
    /// Goal waypoint, m (default none: hold course after a manoeuvre).
    #[serde(default)]
    pub goal_m: Option<(f64, f64, f64)>,
}

/// One obstacle.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Unique name.
    pub name: String,
    /// Position, m.
    pub position_m: (f64, f64, f64),
    /// Radius, m.
    pub radius_m: f64,
    /// Constant velocity, m/s (default still).
    #[serde(default)]
    pub velocity_mps: Option<(f64, f64, f64)>,
    /// Instead of a velocity: waypoints to fly through in order, m, from
    /// `position_m` (at most [`MAX_WAYPOINTS`]).
    #[serde(default)]
    pub waypoints_m: Option<Vec<(f64, f64, f64)>>,
    /// Speed along the waypoints, m/s (required with `waypoints_m`).
    #[serde(default)]
    pub waypoint_speed_mps: Option<f64>,
    /// Start over at the first waypoint after the last (default false: stop
    /// at the last).
    #[serde(default)]
    pub cyclic: Option<bool>,
}

/// Most waypoints per obstacle.
pub const MAX_WAYPOINTS: usize = 10_000;

/// A generator of many bodies (see [`crate::sim::scenarios`]). Generated
/// UAVs take the guidance defaults' gain and maximum overload, a radius of
/// `uav_radius_m` (default 5 m) and speed limits of 0.5–1.5 × their speed;
/// generated bodies are named `gen{k}-uav{i}` and `gen{k}-obs{i}`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum GeneratorSpec {
    /// Two perpendicular flows crossing a square with wandering obstacles
    /// ([`CrossingFlows`]).
    CrossingFlows {
        /// UAVs.
        uavs: usize,
        /// Moving obstacles.
        obstacles: usize,
        /// Seed.
        seed: u64,
        /// Side of each block, m.
        block_m: f64,
        /// UAV speed, m/s.
        speed_mps: f64,
    },
    /// UAVs evenly on a horizontal ring, each flying to the opposite point.
    Ring(AntipodalSpec),
    /// UAVs evenly on a sphere, each flying to its antipode.
    Sphere(AntipodalSpec),
    /// A block of UAVs on a grid (across-track × along-track × vertical),
    /// all flying along `heading_deg` for `distance_m`.
    Grid {
        /// Counts (across, along, vertical).
        counts: (usize, usize, usize),
        /// Spacing, m.
        spacing_m: f64,
        /// Block centre, m.
        centre_m: (f64, f64, f64),
        /// Heading, degrees.
        heading_deg: f64,
        /// Distance to each UAV's goal, m.
        distance_m: f64,
        /// UAV speed, m/s.
        speed_mps: f64,
        /// Seed of the jitter.
        seed: u64,
        /// Random displacement, fraction of the spacing in [0, 0.25] (default 0).
        #[serde(default)]
        jitter: Option<f64>,
        /// UAV radius, m (default 5).
        #[serde(default)]
        uav_radius_m: Option<f64>,
    },
    /// Obstacles at random places in a box with random constant velocities,
    /// clear of every body placed before them (so list them after the UAVs'
    /// generators).
    Obstacles {
        /// Obstacles.
        count: usize,
        /// Seed.
        seed: u64,
        /// Lower corner of the box, m.
        min_m: (f64, f64, f64),
        /// Upper corner of the box, m.
        max_m: (f64, f64, f64),
        /// Radius range, m.
        radius_m: (f64, f64),
        /// Speed range, m/s.
        speed_mps: (f64, f64),
        /// Move only horizontally (default false: any 3-D direction).
        #[serde(default)]
        horizontal: Option<bool>,
    },
}

/// The fields of the `Ring` and `Sphere` generators.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AntipodalSpec {
    /// UAVs.
    pub uavs: usize,
    /// Radius of the ring or sphere, m.
    pub radius_m: f64,
    /// UAV speed, m/s.
    pub speed_mps: f64,
    /// Seed of the jitter.
    pub seed: u64,
    /// Centre, m (default the origin).
    #[serde(default)]
    pub centre_m: Option<(f64, f64, f64)>,
    /// Random displacement, fraction of the spacing in [0, 0.25] (default 0).
    #[serde(default)]
    pub jitter: Option<f64>,
    /// UAV radius, m (default 5).
    #[serde(default)]
    pub uav_radius_m: Option<f64>,
}

impl GeneratorSpec {
    /// Bodies it makes (an upper bound for `Obstacles`).
    fn bodies(&self) -> usize {
        match self {
            GeneratorSpec::CrossingFlows {
                uavs, obstacles, ..
            } => uavs.saturating_add(*obstacles),
            GeneratorSpec::Ring(a) | GeneratorSpec::Sphere(a) => a.uavs,
            GeneratorSpec::Grid { counts, .. } => {
                counts.0.saturating_mul(counts.1).saturating_mul(counts.2)
            }
            GeneratorSpec::Obstacles { count, .. } => *count,
        }
    }
}

/// A scene file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Name.
    pub name: String,
    /// What it shows.
    #[serde(default)]
    pub description: String,
    /// Time step, s.
    pub dt_s: f64,
    /// Simulated time, s (with `until_goals`, the cap).
    pub duration_s: f64,
    /// Stop early once every UAV with a goal has reached it.
    #[serde(default)]
    pub until_goals: bool,
    /// Gravity, m/s² (default 9.80665).
    #[serde(default)]
    pub gravity_mps2: Option<f64>,
    /// Guidance defaults.
    #[serde(default)]
    pub guidance: Option<GuidanceSpec>,
    /// Verifier settings.
    #[serde(default)]
    pub verify: Option<VerifySpec>,
    /// UAVs.
    #[serde(default)]
    pub uavs: Vec<UavSpec>,
    /// Obstacles.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// Generators.
    #[serde(default)]
    pub generators: Vec<GeneratorSpec>,
    /// Ranges for `pn-avoid sweep` ([`crate::sweep`]).
    #[serde(default)]
    pub sweep: Option<crate::sweep::SweepSpec>,
}

/// Entities with their names.
pub type Named = Vec<(String, Entity)>;

/// A validated scene, SI and radians.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Name.
    pub name: String,
    /// Simulation settings.
    pub config: SimConfig,
    /// Verifier settings.
    pub verify: VerifyConfig,
    /// Steps to run (the cap with `until_goals`).
    pub steps: u64,
    /// Stop once every goal is reached.
    pub until_goals: bool,
    /// UAVs: name and bundle (generated ones included).
    pub uavs: Vec<(String, UavBundle)>,
    /// Obstacles: name and bundle (generated ones included).
    pub obstacles: Vec<(String, ObstacleBundle)>,
    /// The sweep ranges, if the scene has a `sweep` section.
    pub sweep: Option<crate::sweep::Sweep>,
}

/// Reads, parses and validates a scene file. The read itself is bounded
/// by [`MAX_FILE_BYTES`] (plus one byte to tell a file at the limit from a
/// larger one), so a device or a pipe (`/dev/zero`, `/dev/stdin`) cannot
/// make it read without end.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    use std::io::Read;
    let p = path.display().to_string();
    let io = |source| SceneError::Io {
        path: p.clone(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    if let Ok(meta) = file.metadata()
        && meta.is_file()
        && meta.len() > MAX_FILE_BYTES
    {
        return Err(SceneError::TooLarge {
            path: p,
            bytes: meta.len(),
        });
    }
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    parse_bytes(&p, &bytes)
}

/// Checks the size and the encoding of a scene file's bytes, then
/// [`parse`]s them; `path` names it in errors.
pub fn parse_bytes(path: &str, bytes: &[u8]) -> Result<Scene, SceneError> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(SceneError::TooLarge {
            path: path.to_string(),
            bytes: bytes.len() as u64,
        });
    }
    let text = std::str::from_utf8(bytes).map_err(|e| SceneError::NotText {
        path: path.to_string(),
        at: e.valid_up_to(),
    })?;
    parse(path, text)
}

/// Parses and validates scene text; `path` names it in errors.
pub fn parse(path: &str, text: &str) -> Result<Scene, SceneError> {
    // `implicit_some`: optional fields are written as plain values
    // and `Ring(uavs: …)` for a variant wrapping a struct
    let options = ron::Options::default().with_default_extension(
        ron::extensions::Extensions::IMPLICIT_SOME
            | ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES,
    );
    let file: SceneFile = options.from_str(text).map_err(|e| SceneError::Parse {
        path: path.to_string(),
        line: e.span.start.line,
        column: e.span.start.col,
        message: e.code.to_string(),
    })?;
    validate(path, file)
}

fn validate(path: &str, f: SceneFile) -> Result<Scene, SceneError> {
    let bad = |entity: &str, field: &'static str, message: String| SceneError::Invalid {
        path: path.to_string(),
        entity: entity.to_string(),
        field,
        message,
    };
    let positive = |entity: &str, field: &'static str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(bad(
                entity,
                field,
                format!("must be a finite number > 0, got {v:?}"),
            ))
        }
    };
    // a finite number > 0 and at most `max` (the physical ranges of
    // `sim::limits`: finite values that overflow in flight are refused)
    let bounded = |entity: &str, field: &'static str, v: f64, max: f64| {
        if v.is_finite() && v > 0.0 && v <= max {
            Ok(v)
        } else {
            Err(bad(
                entity,
                field,
                format!("must be a finite number in (0, {max}], got {v:?}"),
            ))
        }
    };
    let finite3 = |entity: &str, field: &'static str, v: (f64, f64, f64)| {
        let d = DVec3::new(v.0, v.1, v.2);
        if d.is_finite() && d.abs().max_element() <= MAX_COORDINATE {
            Ok(d)
        } else {
            Err(bad(
                entity,
                field,
                format!("must be finite, each coordinate within {MAX_COORDINATE} m, got {v:?}"),
            ))
        }
    };
    let dt = bounded("scene", "dt_s", f.dt_s, MAX_DT)?;
    let duration = positive("scene", "duration_s", f.duration_s)?;
    let steps = (duration / dt).ceil();
    if steps > MAX_STEPS as f64 {
        return Err(bad(
            "scene",
            "duration_s",
            format!("{steps} steps exceeds the limit of {MAX_STEPS}"),
        ));
    }
    let g = f.guidance.clone().unwrap_or_default();
    let defaults = SimConfig::default();
    let mut config = SimConfig {
        dt,
        ..defaults.clone()
    };
    if let Some(v) = f.gravity_mps2 {
        config.gravity = bounded("scene", "gravity_mps2", v, MAX_GRAVITY)?;
    }
    if let Some(v) = g.horizon_s {
        config.horizon = positive("guidance", "horizon_s", v)?;
    }
    if let Some(v) = g.sensing_range_m {
        config.sensing_range = bounded("guidance", "sensing_range_m", v, MAX_COORDINATE)?;
    }
    if let Some(v) = g.convergence_tolerance_deg {
        config.convergence_tolerance =
            positive("guidance", "convergence_tolerance_deg", v)?.to_radians();
    }
    if let Some(v) = g.margin {
        if !(v.is_finite() && (0.0..1.0).contains(&v)) {
            return Err(bad(
                "guidance",
                "margin",
                format!("must be in [0, 1), got {v}"),
            ));
        }
        config.margin = v;
    }
    if let Some(v) = g.multi_threat {
        config.multi_threat = v;
    }
    config
        .validate()
        .map_err(|e| bad("scene", "settings", e.to_string()))?;
    let gain_of = |entity: &str, spec: Option<GainSpec>| -> Result<GainPolicy, SceneError> {
        match spec.or(g.gain).unwrap_or(GainSpec::FromBounds(0.5)) {
            GainSpec::Fixed(n) if n.is_finite() && n > crate::guidance::GAIN_LOWER_BOUND => {
                Ok(GainPolicy::Fixed(n))
            }
            GainSpec::Fixed(n) => Err(bad(
                entity,
                "gain",
                format!(
                    "N = {n} must be a finite number > {}",
                    crate::guidance::GAIN_LOWER_BOUND
                ),
            )),
            GainSpec::FromBounds(x) if (0.0..=1.0).contains(&x) => {
                Ok(GainPolicy::FromBounds { fraction: x })
            }
            GainSpec::FromBounds(x) => Err(bad(
                entity,
                "gain",
                format!("fraction {x} must be in [0, 1]"),
            )),
        }
    };
    let default_overload = match g.max_overload_g {
        Some(v) => bounded("guidance", "max_overload_g", v, MAX_OVERLOAD_G)?,
        None => 5.0,
    };

    // names become file names (encoded, `report::plots::file_stem`) and
    // CSV fields (quoted): any text but control characters, short enough
    // that an encoded name fits a file name
    let name_ok = |name: &str| {
        if name.is_empty() || name.len() > MAX_NAME_BYTES || name.chars().any(char::is_control) {
            Err(bad(
                name,
                "name",
                format!(
                    "must be 1 to {MAX_NAME_BYTES} bytes without control characters, got {name:?}"
                ),
            ))
        } else {
            Ok(())
        }
    };
    let mut names = std::collections::HashSet::new();
    let generated: usize = f
        .generators
        .iter()
        .map(GeneratorSpec::bodies)
        .fold(0usize, |a, b| a.saturating_add(b));
    let total = f
        .uavs
        .len()
        .saturating_add(f.obstacles.len())
        .saturating_add(generated);
    if total > MAX_BODIES {
        return Err(bad(
            "scene",
            "uavs/obstacles/generators",
            format!("{total} bodies exceeds the limit of {MAX_BODIES}"),
        ));
    }
    let mut obstacles = Vec::with_capacity(f.obstacles.len());
    for o in &f.obstacles {
        name_ok(&o.name)?;
        if !names.insert(o.name.clone()) {
            return Err(bad(&o.name, "name", "duplicate name".into()));
        }
        let p = finite3(&o.name, "position_m", o.position_m)?;
        let r = bounded(&o.name, "radius_m", o.radius_m, MAX_COORDINATE)?;
        let obstacle = match &o.waypoints_m {
            None => {
                if o.waypoint_speed_mps.is_some() || o.cyclic.is_some() {
                    return Err(bad(
                        &o.name,
                        "waypoints_m",
                        "`waypoint_speed_mps` and `cyclic` need `waypoints_m`".into(),
                    ));
                }
                let v = finite3(
                    &o.name,
                    "velocity_mps",
                    o.velocity_mps.unwrap_or((0.0, 0.0, 0.0)),
                )?;
                if v.length() > MAX_SPEED {
                    return Err(bad(
                        &o.name,
                        "velocity_mps",
                        format!("speed {} m/s exceeds {MAX_SPEED} m/s", v.length()),
                    ));
                }
                Obstacle::moving(r, v)
            }
            Some(points) => {
                if o.velocity_mps.is_some() {
                    return Err(bad(
                        &o.name,
                        "velocity_mps",
                        "give either `velocity_mps` or `waypoints_m`, not both".into(),
                    ));
                }
                if points.is_empty() || points.len() > MAX_WAYPOINTS {
                    return Err(bad(
                        &o.name,
                        "waypoints_m",
                        format!("needs 1 to {MAX_WAYPOINTS} waypoints, got {}", points.len()),
                    ));
                }
                let points = points
                    .iter()
                    .map(|w| finite3(&o.name, "waypoints_m", *w))
                    .collect::<Result<Vec<_>, _>>()?;
                let speed = match o.waypoint_speed_mps {
                    Some(v) => bounded(&o.name, "waypoint_speed_mps", v, MAX_SPEED)?,
                    None => {
                        return Err(bad(
                            &o.name,
                            "waypoint_speed_mps",
                            "required with `waypoints_m`".into(),
                        ));
                    }
                };
                Obstacle::waypoints(r, points, speed, o.cyclic.unwrap_or(false))
            }
        };
        obstacles.push((o.name.clone(), ObstacleBundle::new(obstacle, p)));
    }
    let mut uavs = Vec::with_capacity(f.uavs.len());
    for u in &f.uavs {
        name_ok(&u.name)?;
        if !names.insert(u.name.clone()) {
            return Err(bad(&u.name, "name", "duplicate name".into()));
        }
        let p = finite3(&u.name, "position_m", u.position_m)?;
        let speed = bounded(&u.name, "speed_mps", u.speed_mps, MAX_SPEED)?;
        if !u.heading_deg.is_finite() {
            return Err(bad(
                &u.name,
                "heading_deg",
                format!("must be finite, got {}", u.heading_deg),
            ));
        }
        if !(u.flight_path_deg.is_finite() && u.flight_path_deg.abs() <= 90.0) {
            return Err(bad(
                &u.name,
                "flight_path_deg",
                format!("must be in [-90, 90], got {}", u.flight_path_deg),
            ));
        }
        if !(u.radius_m.is_finite() && (0.0..=MAX_COORDINATE).contains(&u.radius_m)) {
            return Err(bad(
                &u.name,
                "radius_m",
                format!("must be in [0, {MAX_COORDINATE}] m, got {}", u.radius_m),
            ));
        }
        let overload = match u.max_overload_g {
            Some(v) => bounded(&u.name, "max_overload_g", v, MAX_OVERLOAD_G)?,
            None => default_overload,
        };
        let mut uav = Uav::new(u.radius_m, overload).with_gain(gain_of(&u.name, u.gain)?);
        if let Some(goal) = u.goal_m {
            uav = uav.with_goal(finite3(&u.name, "goal_m", goal)?);
        }
        let flight = Flight {
            speed,
            heading: u.heading_deg.to_radians(),
            flight_path: u.flight_path_deg.to_radians(),
        };
        uavs.push((u.name.clone(), UavBundle::new(uav, p, flight)));
    }
    // generators, in order; `Obstacles` keeps clear of everything before it
    let mut occupied = Occupancy::new(200.0);
    for (_, o) in &obstacles {
        occupied.insert(o.motion.position, o.obstacle.radius);
    }
    for (_, u) in &uavs {
        occupied.insert(u.motion.position, u.uav.radius);
    }
    for (k, spec) in f.generators.iter().enumerate() {
        let who = format!("generators[{k}]");
        let fleet = |speed: f64, radius: Option<f64>| -> Result<Fleet, SceneError> {
            Ok(Fleet {
                speed: bounded(&who, "speed_mps", speed, MAX_SPEED)?,
                uav_radius: match radius {
                    Some(r) => bounded(&who, "uav_radius_m", r, MAX_COORDINATE)?,
                    None => Fleet::default().uav_radius,
                },
                max_overload: default_overload,
                gain: gain_of(&who, None)?,
            })
        };
        let jitter_of = |j: Option<f64>| match j {
            None => Ok(0.0),
            Some(j) if (0.0..=0.25).contains(&j) => Ok(j),
            Some(j) => Err(bad(
                &who,
                "jitter",
                format!("must be in [0, 0.25], got {j}"),
            )),
        };
        let made = match spec {
            GeneratorSpec::CrossingFlows {
                uavs: n,
                obstacles: m,
                seed,
                block_m,
                speed_mps,
            } => CrossingFlows {
                uavs: *n,
                obstacles: *m,
                seed: *seed,
                block: bounded(&who, "block_m", *block_m, MAX_COORDINATE)?,
                speed: bounded(&who, "speed_mps", *speed_mps, MAX_SPEED)?,
                max_overload: default_overload,
                gain: gain_of(&who, None)?,
                ..CrossingFlows::default()
            }
            .generate(),
            GeneratorSpec::Ring(a) | GeneratorSpec::Sphere(a) => {
                let AntipodalSpec {
                    uavs: n,
                    radius_m,
                    speed_mps,
                    seed,
                    centre_m,
                    jitter,
                    uav_radius_m,
                } = a;
                let g = Antipodal {
                    layout: if matches!(spec, GeneratorSpec::Ring(_)) {
                        Layout::Ring
                    } else {
                        Layout::Sphere
                    },
                    uavs: *n,
                    radius: bounded(&who, "radius_m", *radius_m, MAX_COORDINATE)?,
                    centre: finite3(&who, "centre_m", centre_m.unwrap_or_default())?,
                    seed: *seed,
                    jitter: jitter_of(*jitter)?,
                    fleet: fleet(*speed_mps, *uav_radius_m)?,
                };
                let gap = g.spacing() * (1.0 - 2.0 * g.jitter);
                if *n > 1 && gap <= 2.0 * g.fleet.uav_radius {
                    return Err(bad(
                        &who,
                        "radius_m",
                        format!(
                            "{n} UAVs of radius {} m do not fit: spacing {gap:.3} m",
                            g.fleet.uav_radius
                        ),
                    ));
                }
                g.generate()
            }
            GeneratorSpec::Grid {
                counts,
                spacing_m,
                centre_m,
                heading_deg,
                distance_m,
                speed_mps,
                seed,
                jitter,
                uav_radius_m,
            } => {
                if !heading_deg.is_finite() {
                    return Err(bad(
                        &who,
                        "heading_deg",
                        format!("must be finite, got {heading_deg}"),
                    ));
                }
                let g = Grid {
                    counts: [counts.0, counts.1, counts.2],
                    spacing: bounded(&who, "spacing_m", *spacing_m, MAX_COORDINATE)?,
                    centre: finite3(&who, "centre_m", *centre_m)?,
                    heading: heading_deg.to_radians(),
                    distance: bounded(&who, "distance_m", *distance_m, MAX_COORDINATE)?,
                    seed: *seed,
                    jitter: jitter_of(*jitter)?,
                    fleet: fleet(*speed_mps, *uav_radius_m)?,
                };
                let gap = g.spacing * (1.0 - 2.0 * g.jitter);
                if g.len() > 1 && gap <= 2.0 * g.fleet.uav_radius {
                    return Err(bad(
                        &who,
                        "spacing_m",
                        format!(
                            "UAVs of radius {} m do not fit: spacing {gap:.3} m",
                            g.fleet.uav_radius
                        ),
                    ));
                }
                g.generate()
            }
            GeneratorSpec::Obstacles {
                count,
                seed,
                min_m,
                max_m,
                radius_m,
                speed_mps,
                horizontal,
            } => {
                let min = finite3(&who, "min_m", *min_m)?;
                let max = finite3(&who, "max_m", *max_m)?;
                if !min.cmplt(max).all() {
                    return Err(bad(
                        &who,
                        "max_m",
                        format!("must exceed min_m on every axis, got {min_m:?} .. {max_m:?}"),
                    ));
                }
                let r0 = bounded(&who, "radius_m", radius_m.0, MAX_COORDINATE)?;
                let r1 = bounded(&who, "radius_m", radius_m.1, MAX_COORDINATE)?;
                let s_ok = |s: f64| s.is_finite() && (0.0..=MAX_SPEED).contains(&s);
                if r0 > r1 {
                    return Err(bad(
                        &who,
                        "radius_m",
                        format!("range {radius_m:?} is reversed"),
                    ));
                }
                if !(s_ok(speed_mps.0) && s_ok(speed_mps.1) && speed_mps.0 <= speed_mps.1) {
                    return Err(bad(
                        &who,
                        "speed_mps",
                        format!(
                            "must be a range of speeds in [0, {MAX_SPEED}] m/s, got {speed_mps:?}"
                        ),
                    ));
                }
                let made = ObstacleBox {
                    count: *count,
                    min,
                    max,
                    radius: (r0, r1),
                    speed: *speed_mps,
                    horizontal: horizontal.unwrap_or(false),
                    seed: *seed,
                }
                .generate(&mut occupied);
                if made.obstacles.len() < *count {
                    return Err(bad(
                        &who,
                        "count",
                        format!(
                            "placed only {} of {count} obstacles clear of each other and of \
                             the bodies before them in {} draws: the box is too small for \
                             this many obstacles of these radii",
                            made.obstacles.len(),
                            100usize.saturating_mul(*count)
                        ),
                    ));
                }
                made
            }
        };
        // ObstacleBox already registered its own obstacles
        if !matches!(spec, GeneratorSpec::Obstacles { .. }) {
            for o in &made.obstacles {
                occupied.insert(o.motion.position, o.obstacle.radius);
            }
            for u in &made.uavs {
                occupied.insert(u.motion.position, u.uav.radius);
            }
        }
        obstacles.extend(
            made.obstacles
                .into_iter()
                .enumerate()
                .map(|(i, b)| (format!("gen{k}-obs{i}"), b)),
        );
        uavs.extend(
            made.uavs
                .into_iter()
                .enumerate()
                .map(|(i, b)| (format!("gen{k}-uav{i}"), b)),
        );
    }
    // no UAV may start inside an obstacle's expanded radius
    let mut obstacle_grid = Occupancy::new(200.0);
    for (_, o) in &obstacles {
        obstacle_grid.insert(o.motion.position, o.obstacle.radius);
    }
    for (name, u) in &uavs {
        let p = u.motion.position;
        if let Some((q, r, i)) = obstacle_grid.touching(p, u.uav.radius) {
            let d = (q - p).length();
            let rp = r + u.uav.radius;
            return Err(bad(
                name,
                "position_m",
                format!(
                    "starts inside obstacle `{}`'s expanded radius ({d:.3} m < {rp:.3} m)",
                    obstacles[i].0
                ),
            ));
        }
    }
    let sweep = f
        .sweep
        .as_ref()
        .map(|s| s.validate())
        .transpose()
        .map_err(|(field, message)| bad("sweep", field, message))?
        .map(|mut s| {
            s.max_overload = default_overload;
            s
        });
    let vs = f.verify.unwrap_or_default();
    let vd = VerifyConfig::default();
    let verify = VerifyConfig {
        radius: vs.radius_m.unwrap_or(vd.radius),
        collision_tolerance: vs.collision_tolerance_m.unwrap_or(vd.collision_tolerance),
        tangent_band: vs.tangent_band.unwrap_or(vd.tangent_band),
    };
    if let Err(crate::verify::VerifyConfigError::OutOfRange {
        field,
        value,
        expected,
    }) = verify.validate()
    {
        let field = match field {
            "radius" => "radius_m",
            "collision_tolerance" => "collision_tolerance_m",
            _ => "tangent_band",
        };
        return Err(bad(
            "verify",
            field,
            format!("must be {expected}, got {value}"),
        ));
    }
    Ok(Scene {
        name: f.name,
        config,
        verify,
        steps: steps as u64,
        until_goals: f.until_goals,
        uavs,
        obstacles,
        sweep,
    })
}

impl Scene {
    /// Spawns the scene's bodies into a world the plugin is installed in
    /// (with this scene's [`SimConfig`]); sets the verifier's settings.
    /// Returns every UAV and obstacle entity with its name (generated ones
    /// are named `gen{k}-uav{i}` / `gen{k}-obs{i}`).
    pub fn spawn(&self, world: &mut World) -> (Named, Named) {
        world.resource_mut::<Verification>().verifier.config = self.verify;
        let obstacles = world
            .spawn_batch(self.obstacles.iter().map(|(_, b)| b.clone()))
            .collect::<Vec<_>>();
        let uavs = world
            .spawn_batch(self.uavs.iter().map(|(_, b)| b.clone()))
            .collect::<Vec<_>>();
        let uav_names = self.uavs.iter().map(|(n, _)| n.clone());
        let obstacle_names = self.obstacles.iter().map(|(n, _)| n.clone());
        (
            uav_names.zip(uavs).collect(),
            obstacle_names.zip(obstacles).collect(),
        )
    }
}
