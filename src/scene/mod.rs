//! Scene files: the serde-facing RON schema (degrees and units in the field
//! names, optional fields, `deny_unknown_fields`), its validation into SI
//! and radians (`validate.rs`), and spawning into a plugin world.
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
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::sim::{ObstacleBundle, SimConfig, UavBundle, Verification};
use crate::verify::VerifyConfig;

mod check;
pub mod events;
pub mod generators;
pub mod overrides;
mod sensor_section;
pub mod sweep_section;
mod validate;
use validate::validate;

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
    /// An override (`--set`, `--seed`: [`overrides`]) cannot be applied.
    #[error("{path}: {what}: {message}")]
    Override {
        /// The file.
        path: String,
        /// The override as given (`guidance.gain=Fixed(3)`, `--seed`).
        what: String,
        /// What is wrong.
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
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub enum GainSpec {
    /// A fixed N.
    Fixed(f64),
    /// A point in [N_min, N_max].
    FromBounds(f64),
}

/// Guidance defaults.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct GuidanceSpec {
    /// Default gain policy (default `FromBounds(0.5)`).
    #[serde(default)]
    pub gain: Option<GainSpec>,
    /// Default maximum overload, g (default 5).
    #[serde(default)]
    pub max_overload_g: Option<f64>,
    /// Default largest deliberate speed rate, m/s² (default none: constant
    /// speed but for the PN command's component along the velocity). With
    /// it every UAV may slow down in the escape (`escape: Grid(…, speeds:
    /// K)`) down to its lowest speed and returns to its starting speed when
    /// no manoeuvre is under way ([`crate::sim::SpeedControl`]).
    #[serde(default)]
    pub max_speed_rate_mps2: Option<f64>,
    /// Convergence tolerance, degrees (default 0.1).
    #[serde(default)]
    pub convergence_tolerance_deg: Option<f64>,
    /// Look-ahead horizon on the time to contact with R_p, s (default 60;
    /// omit for the default).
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
    /// When no tangent of any threat is clear, turn to the reachable
    /// velocity, of a grid of turns, whose first conflict comes latest
    /// (default `Grid(headings: 6, climbs: 2)`; `Off` flies the tangent
    /// whose conflict comes latest; [`crate::sim::SimConfig::escape`]).
    #[serde(default)]
    pub escape: Option<EscapeSpec>,
}

/// The escape when no tangent is clear ([`crate::plan::escape`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub enum EscapeSpec {
    /// No escape: fly the tangent whose first conflict comes latest.
    Off,
    /// (2·headings + 1)·(2·climbs + 1) candidate turns, spread evenly over
    /// the turn the UAV can fly before its most imminent threat's contact
    /// ([`crate::plan::EscapeGrid`]).
    Grid {
        /// Heading steps each way, at most 64.
        headings: u32,
        /// Flight-path steps each way, at most 16.
        climbs: u32,
        /// Slower speeds, at most 8 (default 0: the current speed only);
        /// only for UAVs with a speed rate (`max_speed_rate_mps2`).
        #[serde(default)]
        speeds: u32,
    },
}

/// Verifier settings.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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
    /// A well-clear volume between UAVs, whose losses of separation are
    /// counted and listed (default none).
    #[serde(default)]
    pub well_clear: Option<WellClearSpec>,
}

/// A well-clear volume: two UAVs have lost separation while their centres
/// are closer than `horizontal_m` horizontally and `vertical_m`
/// vertically (detect-and-avoid's well-clear is 4 000 ft and 450 ft:
/// `(horizontal_m: 1219.2, vertical_m: 137.16)`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct WellClearSpec {
    /// Horizontal threshold, m (in (0, 100 000]).
    pub horizontal_m: f64,
    /// Vertical threshold, m (in (0, 100 000]).
    pub vertical_m: f64,
}

/// The three alert levels' thresholds ([`crate::plan::Alerter`]), each
/// level's fields defaulting to DAIDALUS's DO-365 alerter on spheres:
/// preventive 1.5 R_p and 55 s, corrective R_p and 55 s, warning R_p and
/// 25 s. A more severe level's volume and time may not exceed the level
/// before it.
///
/// Against other UAVs the levels use well-clear cylinders between
/// centres when the scene sets `verify.well_clear` (or `well_clear:
/// true` with every level's `well_clear` given): by default the
/// corrective and warning levels' is `verify.well_clear` and the
/// preventive one's as wide and 700/450 times as tall (DO-365's shape).
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct AlertingSpec {
    /// Level 1.
    #[serde(default)]
    pub preventive: Option<AlertLevelSpec>,
    /// Level 2.
    #[serde(default)]
    pub corrective: Option<AlertLevelSpec>,
    /// Level 3.
    #[serde(default)]
    pub warning: Option<AlertLevelSpec>,
    /// Judge UAV pairs by well-clear cylinders (default: true when
    /// `verify.well_clear` is set or a level gives its `well_clear`).
    #[serde(default)]
    pub well_clear: Option<bool>,
}

/// A sensor model as written: every field optional, the perfect sensor's
/// value by default; each UAV draws its own noise and bias from `seed`.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// σ of the white noise on each axis of a sensed position, m (default 0).
    #[serde(default)]
    pub position_sigma_m: Option<f64>,
    /// σ of the white noise on each axis of a sensed velocity, m/s (default 0).
    #[serde(default)]
    pub velocity_sigma_mps: Option<f64>,
    /// σ of each UAV's constant position bias, per axis, m (default 0).
    #[serde(default)]
    pub position_bias_m: Option<f64>,
    /// σ of each UAV's constant velocity bias, per axis, m/s (default 0).
    #[serde(default)]
    pub velocity_bias_mps: Option<f64>,
    /// Latency, s: a whole number of steps, at most 1 000 (default 0).
    #[serde(default)]
    pub latency_s: Option<f64>,
    /// Dead-reckon what is seen late over the latency, along the velocity
    /// seen (default false: a body is seen where it was).
    #[serde(default)]
    pub compensate_latency: Option<bool>,
    /// Detection range, m (default: the sensing range).
    #[serde(default)]
    pub range_m: Option<f64>,
    /// Probability of seeing a body within range at a step, in (0, 1]
    /// (default 1).
    #[serde(default)]
    pub detection_probability: Option<f64>,
    /// The streams' seed (default 0).
    #[serde(default)]
    pub seed: Option<u64>,
}

/// One alert level's thresholds.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct AlertLevelSpec {
    /// The separation volume's radius, a multiple of R_p (in (0, 100]).
    #[serde(default)]
    pub volume_scale: Option<f64>,
    /// Alerting time, s (in [0, 1e6]): the level holds when separation
    /// would be lost within it.
    #[serde(default)]
    pub alerting_time_s: Option<f64>,
    /// The level's well-clear cylinder against UAVs (default: from
    /// `verify.well_clear`, see [`AlertingSpec`]).
    #[serde(default)]
    pub well_clear: Option<WellClearSpec>,
}

/// One UAV.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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
    /// Largest deliberate speed rate, m/s² (default: the guidance default;
    /// its cruise speed is `speed_mps`).
    #[serde(default)]
    pub max_speed_rate_mps2: Option<f64>,
    /// Gain policy (default: the guidance default).
    #[serde(default)]
    pub gain: Option<GainSpec>,
    /// Goal waypoint, m (default none: hold course after a manoeuvre).
    #[serde(default)]
    pub goal_m: Option<(f64, f64, f64)>,
    /// Whether it avoids (default true). `false`: a non-cooperative
    /// intruder that flies its course (to its goal, or straight on)
    /// through everything; the others still see and avoid it.
    #[serde(default = "yes")]
    pub avoids: bool,
    /// Its own sensor model, over the scene's `sensor` (default: the
    /// scene's; `sensor: ()` senses perfectly in a noisy scene).
    #[serde(default)]
    pub sensor: Option<SensorSpec>,
}

fn yes() -> bool {
    true
}

/// One obstacle.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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

/// A generator of many bodies (see [`crate::scene::generators`]). Generated
/// UAVs take the guidance defaults' gain and maximum overload, a radius of
/// `uav_radius_m` (default 5 m) and speed limits of 0.5–1.5 × their speed;
/// generated bodies are named `gen{k}-uav{i}` and `gen{k}-obs{i}`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub enum GeneratorSpec {
    /// Two perpendicular flows crossing a square with wandering obstacles
    /// ([`CrossingFlows`](crate::scene::generators::CrossingFlows)).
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
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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
    /// Its seed.
    pub fn seed(&self) -> u64 {
        match self {
            GeneratorSpec::CrossingFlows { seed, .. }
            | GeneratorSpec::Grid { seed, .. }
            | GeneratorSpec::Obstacles { seed, .. } => *seed,
            GeneratorSpec::Ring(a) | GeneratorSpec::Sphere(a) => a.seed,
        }
    }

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
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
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
    /// Alert levels (default none: no alerting). `alerting: ()` takes
    /// DAIDALUS's DO-365 shape ([`crate::plan::Alerter`]'s default).
    #[serde(default)]
    pub alerting: Option<AlertingSpec>,
    /// Guidance bands for every UAV every step (default false;
    /// [`crate::sim::SimConfig::bands`]): for the API's
    /// [`crate::sim::GuidanceBands`] and for measuring their cost; a run's
    /// outputs are the same with and without.
    #[serde(default)]
    pub bands: bool,
    /// Time between a UAV's band updates, s: a whole number of steps, at
    /// most 100 000 (default: every step;
    /// [`crate::sim::SimConfig::bands_every`]); only with `bands: true`.
    #[serde(default)]
    pub bands_every_s: Option<f64>,
    /// Imperfect sensing for every UAV (default none: perfect;
    /// [`crate::sim::sensor::SensorModel`]).
    #[serde(default)]
    pub sensor: Option<SensorSpec>,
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
    pub sweep: Option<sweep_section::SweepSpec>,
    /// Timed events ([`events`]): spawn, remove, change a goal or an
    /// obstacle's motion at a time.
    #[serde(default)]
    pub events: Vec<events::EventSpec>,
}

/// The JSON Schema of scene files (draft 2020-12), generated from the
/// schema types: the JSON form (`.json` scenes); RON scenes have the same
/// fields, with tuples in parentheses and optional values written plainly.
#[cfg(feature = "schema")]
pub fn json_schema() -> serde_json::Value {
    serde_json::to_value(schemars::schema_for!(SceneFile)).expect("a schema is JSON")
}

/// Entities with their names.
pub type Named = Vec<(String, Entity)>;

/// A validated scene, SI and radians.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Name.
    pub name: String,
    /// Simulation settings. Its `physics_step` is
    /// [`crate::sim::PhysicsStep::WhenSensed`] (a scene's run reads rapier
    /// through the sensing alone); set `EveryStep` before installing it in
    /// a world whose own systems query rapier every step.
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
    pub sweep: Option<sweep_section::Sweep>,
    /// Timed events, in the order they apply.
    pub events: Vec<events::TimedEvent>,
}

/// Reads, parses and validates a scene file: RON, or JSON when its name
/// ends in `.json` (the same schema). The read itself is bounded by
/// [`MAX_FILE_BYTES`] (plus one byte to tell a file at the limit from a
/// larger one), so a device or a pipe (`/dev/zero`, `/dev/stdin`) cannot
/// make it read without end.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    load_with(path, &overrides::Overrides::default()).map(|l| l.scene)
}

/// A scene loaded with overrides: the validated scene and the file as it
/// was run (overrides applied), for a run's provenance.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The validated scene.
    pub scene: Scene,
    /// The scene file with the overrides applied: written out as JSON, it
    /// is a scene file that gives the same run.
    pub file: SceneFile,
}

/// [`load`], with `overrides` applied before validation.
pub fn load_with(path: &Path, overrides: &overrides::Overrides) -> Result<Loaded, SceneError> {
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
    let text = text_of(&p, &bytes)?;
    let file = overrides::apply(&p, parse_file(&p, text)?, overrides)?;
    Ok(Loaded {
        scene: validate(&p, file.clone())?,
        file,
    })
}

/// Checks the size and the encoding of a scene file's bytes, then
/// [`parse`]s them; `path` names it in errors.
pub fn parse_bytes(path: &str, bytes: &[u8]) -> Result<Scene, SceneError> {
    parse(path, text_of(path, bytes)?)
}

fn text_of<'a>(path: &str, bytes: &'a [u8]) -> Result<&'a str, SceneError> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(SceneError::TooLarge {
            path: path.to_string(),
            bytes: bytes.len() as u64,
        });
    }
    std::str::from_utf8(bytes).map_err(|e| SceneError::NotText {
        path: path.to_string(),
        at: e.valid_up_to(),
    })
}

/// Parses and validates scene text (JSON when `path` ends in `.json`, else
/// RON); `path` names it in errors.
pub fn parse(path: &str, text: &str) -> Result<Scene, SceneError> {
    validate(path, parse_file(path, text)?)
}

/// Parses scene text into the schema, without validating it: JSON when
/// `path` ends in `.json`, else RON.
pub fn parse_file(path: &str, text: &str) -> Result<SceneFile, SceneError> {
    let json = Path::new(path)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if json {
        return serde_json::from_str(text).map_err(|e| SceneError::Parse {
            path: path.to_string(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        });
    }
    // `implicit_some`: optional fields are written as plain values
    // and `Ring(uavs: …)` for a variant wrapping a struct
    let options = ron::Options::default().with_default_extension(
        ron::extensions::Extensions::IMPLICIT_SOME
            | ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES,
    );
    options.from_str(text).map_err(|e| SceneError::Parse {
        path: path.to_string(),
        line: e.span.start.line,
        column: e.span.start.col,
        message: e.code.to_string(),
    })
}

impl Scene {
    /// Spawns the scene's bodies into a world the plugin is installed in
    /// (with this scene's [`SimConfig`]); sets the verifier's settings.
    /// Returns every UAV and obstacle entity with its name (generated ones
    /// are named `gen{k}-uav{i}` / `gen{k}-obs{i}`).
    pub fn spawn(&self, world: &mut World) -> (Named, Named) {
        world.resource_mut::<Verification>().verifier.config = self.verify;
        // each with its name, for a user's queries and for
        // `Verification::encounters`
        fn named<B: Clone>((n, b): &(String, B)) -> (B, Name) {
            (b.clone(), Name::new(n.clone()))
        }
        let obstacles = world
            .spawn_batch(self.obstacles.iter().map(named))
            .collect::<Vec<_>>();
        let uavs = world
            .spawn_batch(self.uavs.iter().map(named))
            .collect::<Vec<_>>();
        let uav_names = self.uavs.iter().map(|(n, _)| n.clone());
        let obstacle_names = self.obstacles.iter().map(|(n, _)| n.clone());
        (
            uav_names.zip(uavs).collect(),
            obstacle_names.zip(obstacles).collect(),
        )
    }
}
