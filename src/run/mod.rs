//! Running a scene: the plugin world built from a scene, stepped to the
//! end, and the run summarised from the plugin's records and the
//! verifier's ([`Summary`]); the trajectories written on the way. The
//! CLI's reports ([`crate::report`]) and the sweeps ([`crate::sweep`]) both
//! run scenes through here.

use std::collections::HashMap;

use bevy_ecs::prelude::*;
use serde::Serialize;

use crate::scene::Scene;
use crate::sim::{
    Flight, Guidance, Mode, Motion, SimEventKind, SimLog, Uav, Verification, install,
};

mod alerts;
mod events;
use alerts::AlertLog;
pub use alerts::{AlertSummary, AlerterSettings, CylinderM, PerLevel};
pub use events::EventSummary;
use events::{Bodies, uav_summary};

/// One recorded sample of one UAV (the figures' input, `plots`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// Time, s.
    pub t: f64,
    /// Position, m.
    pub position: [f64; 3],
    /// Heading, degrees.
    pub heading_deg: f64,
    /// Flight-path angle, degrees.
    pub flight_path_deg: f64,
    /// Avoidance-vector angle θ, degrees, during a manoeuvre.
    pub theta_deg: Option<f64>,
    /// The plane θ is measured in: in the horizontal one it is a heading,
    /// in the vertical one a flight-path angle.
    pub theta_plane: Option<crate::guidance::Plane>,
    /// Commanded normal overload, g.
    pub overload_g: f64,
    /// The UAV's overall alert level (`None` without alerting).
    pub alert: crate::plan::AlertLevel,
}

/// One obstacle's samples (the figures' input, `plots`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ObstacleTrack {
    /// Name.
    pub name: String,
    /// Radius, m.
    pub radius: f64,
    /// Samples: time (s) and centre (m).
    pub points: Vec<[f64; 4]>,
}

impl ObstacleTrack {
    /// Its centre at time `t` (s), interpolated between samples (clamped
    /// to its first and last); `None` without samples.
    pub fn at(&self, t: f64) -> Option<[f64; 3]> {
        let k = self.points.partition_point(|p| p[0] < t);
        let (a, b) = match (k.checked_sub(1), self.points.get(k)) {
            (Some(i), Some(b)) => (self.points[i], *b),
            (None, Some(b)) => (*b, *b),
            (Some(i), None) => (self.points[i], self.points[i]),
            (None, None) => return None,
        };
        let f = if b[0] > a[0] {
            ((t - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0)
        } else {
            0.0
        };
        Some([1, 2, 3].map(|i| a[i] + f * (b[i] - a[i])))
    }
}

/// What a run keeps for its figures.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Tracks {
    /// Per UAV of the run, in the summary's order (until it arrives).
    pub uavs: Vec<Vec<TrackPoint>>,
    /// Each UAV's radius, m, in the same order.
    pub uav_radii: Vec<f64>,
    /// Per obstacle of the run, in spawn order.
    pub obstacles: Vec<ObstacleTrack>,
}

/// One manoeuvre in the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ManeuverSummary {
    /// The threat's name.
    pub threat: String,
    /// Start time, s.
    pub start_s: f64,
    /// "horizontal" or "vertical".
    pub plane: &'static str,
    /// "left", "right", "up" or "down".
    pub side: &'static str,
    /// Navigation gain N.
    pub gain_n: f64,
    /// N_min of the encounter when the manoeuvre started.
    pub n_min: Option<f64>,
    /// N_max of the encounter when the manoeuvre started (`null`: unbounded).
    pub n_max: Option<f64>,
    /// First time |η| reached the convergence tolerance, s (`null`: never).
    pub converged_s: Option<f64>,
    /// First time the law stopped because the straight relative line
    /// already missed R_p, s (`null`: never). Not convergence: |η| can
    /// still be above the tolerance then.
    pub cleared_s: Option<f64>,
    /// End time, s (`null`: still under way when the run ended).
    pub end_s: Option<f64>,
    /// Why it ended: "passed", "lost", "replaced", "goal_reached"
    /// (`null`: still under way).
    pub end_reason: Option<&'static str>,
}

/// One UAV in the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UavSummary {
    /// Name.
    pub name: String,
    /// Final position, m.
    pub final_position_m: [f64; 3],
    /// Final heading, degrees.
    pub final_heading_deg: f64,
    /// Final flight-path angle, degrees.
    pub final_flight_path_deg: f64,
    /// Final speed, m/s.
    pub final_speed_mps: f64,
    /// Peak commanded normal overload, g.
    pub peak_overload_g: f64,
    /// Its time, s.
    pub peak_overload_time_s: f64,
    /// Its maximum overload (the limit), g.
    pub max_overload_g: f64,
    /// Steps in which the demanded overload exceeded the maximum (the
    /// command was saturated).
    pub saturated_steps: u64,
    /// Steps it flew toward an escape velocity (no tangent was clear;
    /// `guidance.escape`).
    pub escape_steps: u32,
    /// Reached its goal (`null` without a goal).
    pub reached_goal: Option<bool>,
    /// When a timed event spawned it, s (`null`: there from the start).
    pub spawned_s: Option<f64>,
    /// When a timed event removed it, s (`null`: not removed); its final
    /// state is then the one at its removal.
    pub removed_s: Option<f64>,
    /// Its manoeuvres.
    pub maneuvers: Vec<ManeuverSummary>,
}

/// One encounter in the summary (from the verifier).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EncounterSummary {
    /// The UAV.
    pub uav: String,
    /// The other body.
    pub other: String,
    /// Minimum centre distance, m.
    pub min_distance_m: f64,
    /// Minimum surface gap, m (negative: penetration).
    pub min_clearance_m: f64,
    /// Time of the minimum, s.
    pub time_s: f64,
    /// "collision", "tangent_miss" or "clear_miss".
    pub verdict: &'static str,
    /// Flying straight on from first sight, they would have collided.
    pub would_have_collided: Option<bool>,
    /// The UAV's most severe alert against the other body (`null` without
    /// alerting; `none` when it never alerted).
    pub max_alert: Option<&'static str>,
    /// Time the UAV spent at each alert level against it, s (`null`
    /// without alerting).
    pub alert_time_s: Option<PerLevel<f64>>,
    /// The UAV's position at the minimum, m.
    pub uav_position_m: [f64; 3],
}

/// The verifier's thresholds that decided the verdicts (written into the
/// summary, so a reader knows what "collision" meant for this run).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VerifierSettings {
    /// Pairs whose surfaces came this close are encounters, m.
    pub radius_m: f64,
    /// Configured collision tolerance, m.
    pub collision_tolerance_m: f64,
    /// The applied tolerance never exceeds this fraction of a pair's
    /// summed radii.
    pub collision_tolerance_max_fraction: f64,
    /// Tangent band applied, a fraction of the summed radii.
    pub tangent_band: f64,
    /// Whether the verifier observed the run (always true for the CLI).
    pub enabled: bool,
    /// The well-clear volume between UAVs, if any.
    pub well_clear: Option<WellClearSettings>,
}

/// The version of `summary.json`'s layout: raised when a field changes
/// meaning or is removed (new fields keep it).
pub const SUMMARY_SCHEMA_VERSION: u32 = 2;

/// The first questions about a run, answered at the top of the summary
/// (so that a large `summary.json` need not be read through).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyFigures {
    /// Encounters the verifier judged collisions.
    pub collisions: usize,
    /// Encounters judged tangent misses.
    pub tangent_misses: usize,
    /// Encounters in all (pairs that came within the verification radius).
    pub encounters: usize,
    /// The encounter of least clearance (`null` without encounters).
    pub closest: Option<Closest>,
    /// UAVs in the scene.
    pub uavs: usize,
    /// Manoeuvres started, all UAVs.
    pub maneuvers: usize,
    /// Steps at the overload limit, all UAVs.
    pub saturated_steps: u64,
    /// Steps flown toward an escape velocity, all UAVs.
    pub escape_steps: u64,
    /// UAVs with a goal, and how many reached it.
    pub goals: usize,
    /// UAVs that reached their goal.
    pub goals_reached: usize,
    /// Losses of separation against the well-clear volume (`null` when
    /// the scene sets none).
    pub losses_of_separation: Option<usize>,
    /// UAV–body pairs that reached each alert level (at least it;
    /// `null` without alerting).
    pub alert_pairs: Option<PerLevel<usize>>,
}

/// A loss of separation between two UAVs ([`crate::verify::WellClear`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LossSummary {
    /// One UAV.
    pub uav: String,
    /// The other.
    pub other: String,
    /// When it began, s.
    pub start_s: f64,
    /// When it ended, s.
    pub end_s: f64,
    /// Least horizontal distance between the centres, m.
    pub min_horizontal_m: f64,
    /// Least vertical distance between the centres, m.
    pub min_vertical_m: f64,
}

/// A well-clear volume as applied, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WellClearSettings {
    /// Horizontal threshold, m.
    pub horizontal_m: f64,
    /// Vertical threshold, m.
    pub vertical_m: f64,
}

/// The closest encounter of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Closest {
    /// The UAV.
    pub uav: String,
    /// The other body.
    pub other: String,
    /// Minimum surface gap (negative: penetration), m.
    pub min_clearance_m: f64,
    /// Its time, s.
    pub time_s: f64,
    /// The verdict.
    pub verdict: &'static str,
}

/// Where a summary came from (filled by the command line, which knows the
/// file; `null` for a run through the library).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Provenance {
    /// pn-avoid's version.
    pub pn_avoid_version: &'static str,
    /// The git commit it was built from, when known at build time.
    pub git_commit: Option<&'static str>,
    /// The scene file as given.
    pub scene_file: String,
    /// SHA-256 of the scene file's bytes, hex.
    pub scene_sha256: String,
    /// `--seed`, when given.
    pub seed_override: Option<u64>,
    /// The `--set` assignments, in the order applied.
    pub overrides: Vec<String>,
    /// Each generator's seed as run, in the file's order.
    pub seeds: Vec<u64>,
    /// The scene file as run (overrides applied), in its JSON form: saved
    /// as a `.json` file it is a scene that gives the same run. Fields it
    /// leaves `null` take the defaults of [`ResolvedConfig`].
    pub scene: serde_json::Value,
    /// The settings the run used, defaults filled in.
    pub config: ResolvedConfig,
    /// Worker threads.
    pub threads: usize,
    /// Wall-clock time of the run, s (the one field that differs between
    /// two runs of the same scene, with `threads`).
    pub wall_time_s: f64,
}

/// The simulation settings a run used, defaults filled in (degrees at
/// this edge, as in scene files).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResolvedConfig {
    /// Time step, s.
    pub dt_s: f64,
    /// Gravity, m/s².
    pub gravity_mps2: f64,
    /// Sensing range, m.
    pub sensing_range_m: f64,
    /// Look-ahead horizon, s.
    pub horizon_s: f64,
    /// Convergence tolerance, degrees.
    pub convergence_tolerance_deg: f64,
    /// Safety margin, fraction of R_p.
    pub margin: f64,
    /// Planning against every predicted threat.
    pub multi_threat: bool,
    /// The escape's grid of turns, if on.
    pub escape: Option<crate::plan::EscapeGrid>,
    /// Time constant of the turn back to the goal, s.
    pub resume_time_constant_s: f64,
    /// Distance at which a goal counts as reached, m.
    pub goal_tolerance_m: f64,
    /// Steps between BVH queries.
    pub sense_every: u32,
    /// Steps the run was allowed.
    pub steps: u64,
    /// Whether it stopped once every goal was reached.
    pub until_goals: bool,
    /// The alerter's thresholds (`null`: no alerting).
    pub alerting: Option<AlerterSettings>,
    /// Whether every UAV's guidance bands were computed.
    pub bands: bool,
    /// Time between a UAV's band updates, s (the step without
    /// `bands_every_s`).
    pub bands_every_s: f64,
    /// The sensor model (`null`: perfect sensing).
    pub sensor: Option<SensorSettings>,
}

/// A sensor model as applied ([`crate::sim::sensor::SensorModel`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SensorSettings {
    /// Position noise σ per axis, m.
    pub position_sigma_m: f64,
    /// Velocity noise σ per axis, m/s.
    pub velocity_sigma_mps: f64,
    /// Position bias σ per axis, m.
    pub position_bias_m: f64,
    /// Velocity bias σ per axis, m/s.
    pub velocity_bias_mps: f64,
    /// Latency, steps.
    pub latency_steps: u32,
    /// Whether what is seen late is dead-reckoned over the latency.
    pub compensate_latency: bool,
    /// Detection range, m (`null`: unlimited).
    pub range_m: Option<f64>,
    /// Detection probability per body and step.
    pub detection_probability: f64,
    /// Seed.
    pub seed: u64,
}

impl ResolvedConfig {
    /// The settings of `scene`.
    pub fn of(scene: &Scene) -> Self {
        let c = &scene.config;
        ResolvedConfig {
            dt_s: c.dt,
            gravity_mps2: c.gravity,
            sensing_range_m: c.sensing_range,
            horizon_s: c.horizon,
            convergence_tolerance_deg: c.convergence_tolerance.to_degrees(),
            margin: c.margin,
            multi_threat: c.multi_threat,
            escape: c.escape,
            resume_time_constant_s: c.resume_time_constant,
            goal_tolerance_m: c.goal_tolerance,
            sense_every: c.sense_every,
            steps: scene.steps,
            until_goals: scene.until_goals,
            alerting: c.alerting.as_ref().map(AlerterSettings::of),
            bands: c.bands,
            bands_every_s: f64::from(c.bands_every) * c.dt,
            sensor: c.active_sensor().map(|s| SensorSettings {
                position_sigma_m: s.position_sigma,
                velocity_sigma_mps: s.velocity_sigma,
                position_bias_m: s.position_bias,
                velocity_bias_mps: s.velocity_bias,
                latency_steps: s.latency_steps,
                compensate_latency: s.compensate_latency,
                range_m: s.range.is_finite().then_some(s.range),
                detection_probability: s.detection_probability,
                seed: s.seed,
            }),
        }
    }
}

/// The run's summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// [`SUMMARY_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Scene name.
    pub scene: String,
    /// The key figures.
    pub key: KeyFigures,
    /// Where it came from.
    pub provenance: Option<Provenance>,
    /// The verifier's thresholds.
    pub verifier: VerifierSettings,
    /// Time step, s.
    pub dt_s: f64,
    /// Steps run.
    pub steps: u64,
    /// Final time, s.
    pub t_end_s: f64,
    /// Encounters the verifier judged collisions.
    pub collisions: usize,
    /// Bodies the plugin refused at spawn, with the reason (empty for a
    /// validated scene; the CLI exits 2 when it is not, since a refused
    /// body was never simulated or verified).
    pub rejected: Vec<String>,
    /// UAVs.
    pub uavs: Vec<UavSummary>,
    /// Encounters.
    pub encounters: Vec<EncounterSummary>,
    /// Losses of separation against the well-clear volume, in the order
    /// they began (empty without one).
    pub loss_of_separation: Vec<LossSummary>,
    /// Each UAV's alerts against each body, in the order they began
    /// (empty without alerting).
    pub alerts: Vec<AlertSummary>,
    /// The scene's timed events, as they happened (in the order applied).
    pub events: Vec<EventSummary>,
}

/// A time on the step grid (or refined between samples) as it would be
/// written: rounded to 12 significant digits, so that step × dt prints as
/// `43.4`, not `43.400000000000006`. Far below any figure's resolution
/// (steps are at least 10⁻⁹ of a run of 10⁸ steps apart).
pub fn tidy_time(t: f64) -> f64 {
    if t == 0.0 || !t.is_finite() {
        return t;
    }
    format!("{t:.11e}").parse().unwrap_or(t)
}

/// Runs a scene to its end (its duration, or until every goal is reached
/// when `until_goals`), calling `progress(step, steps)` after each step.
pub fn run(scene: &Scene, progress: impl FnMut(u64, u64)) -> Summary {
    run_with(scene, None, 1, None, progress).expect("no trajectory writer, no I/O error")
}

/// Header of `trajectories.csv`: UAVs and obstacles (`kind`), each with
/// its radius, so that a run can be replayed from the file alone.
pub const TRAJECTORY_HEADER: &str = "t_s,name,x_m,y_m,z_m,speed_mps,heading_deg,flight_path_deg,theta_deg,eta_deg,overload_g,mode,kind,radius_m\n";

/// [`run`], also writing one `trajectories.csv` row per UAV every `every`
/// steps (at least 1) to `trajectory` (header [`TRAJECTORY_HEADER`]): the
/// state at time t and the command computed from it (θ, η and overload of
/// the manoeuvre, empty when there is none), until the UAV arrives; and
/// one row per obstacle (`kind` `obstacle`, mode `Obstacle`: its centre,
/// and the speed, heading and flight-path angle of its velocity; no
/// command).
pub fn run_with(
    scene: &Scene,
    mut trajectory: Option<&mut dyn std::io::Write>,
    every: u64,
    mut tracks: Option<&mut Tracks>,
    mut progress: impl FnMut(u64, u64),
) -> std::io::Result<Summary> {
    let every = every.max(1);
    // a CSV writer quotes what needs quoting (a name with a comma, a quote
    // or a line break cannot forge rows)
    let mut trajectory = trajectory
        .take()
        .map(|w| csv::WriterBuilder::new().has_headers(false).from_writer(w));
    if let Some(w) = trajectory.as_mut() {
        w.write_record(TRAJECTORY_HEADER.trim_end().split(','))
            .map_err(csv_io)?;
    }
    let mut world = World::new();
    let mut schedule = Schedule::default();
    install(&mut world, &mut schedule, scene.config.clone()).expect("validated scene settings");
    // with one worker thread there is nothing to run in parallel: the
    // single-threaded executor (and no contention when many runs share
    // the one-thread pool, as in sweeps)
    if bevy_tasks::ComputeTaskPool::get().thread_num() <= 1 {
        schedule.set_executor(bevy_ecs::schedule::SingleThreadedExecutor::new());
    }
    let (listed_uavs, listed_obstacles) = scene.spawn(&mut world);
    let mut bodies = Bodies::default();
    for (n, e) in listed_obstacles {
        bodies.add_obstacle(n, e);
    }
    for (n, e) in listed_uavs {
        bodies.add_uav(n, e);
    }
    let dt = scene.config.dt;
    let mut steps = 0;
    let mut before: Vec<(Motion, Flight, bool)> = Vec::new();
    let mut obstacles_before: Vec<Motion> = Vec::new();
    let mut event_log = Vec::new();
    let mut pending = scene.events.iter().peekable();
    let mut alert_log = scene.config.alerting.map(|_| AlertLog::default());
    while steps < scene.steps {
        while let Some(ev) = pending.next_if(|e| e.step <= steps) {
            event_log.push(events::apply(
                &mut world,
                &mut bodies,
                ev,
                steps as f64 * dt,
            ));
        }
        let (uavs, obstacles) = (&bodies.uavs, &bodies.obstacles);
        let record = (trajectory.is_some() || tracks.is_some()) && steps % every == 0;
        if record {
            before.clear();
            before.extend(uavs.iter().map(|(_, e)| {
                let g = world.get::<Guidance>(*e).expect("UAV has Guidance");
                (
                    *world.get::<Motion>(*e).expect("UAV has Motion"),
                    *world.get::<Flight>(*e).expect("UAV has Flight"),
                    g.mode == Mode::Arrived,
                )
            }));
            obstacles_before.clear();
            obstacles_before.extend(
                obstacles
                    .iter()
                    .map(|(_, e)| *world.get::<Motion>(*e).expect("obstacle has Motion")),
            );
        }
        schedule.run(&mut world);
        if let Some(log) = alert_log.as_mut() {
            log.observe(&world, uavs, steps as f64 * dt);
        }
        if let Some(tr) = tracks.as_mut().filter(|_| record) {
            tr.uavs.resize(bodies.every_uav.len(), Vec::new());
            for (_, e) in &bodies.every_uav[tr.uav_radii.len()..] {
                tr.uav_radii
                    .push(world.get::<Uav>(*e).map_or(0.0, |u| u.radius));
            }
            let t = steps as f64 * dt;
            for ((_, e), (m, f, arrived)) in uavs.iter().zip(&before) {
                if *arrived {
                    continue;
                }
                let k = bodies.index[e];
                let g = world.get::<Guidance>(*e).expect("UAV has Guidance");
                tr.uavs[k].push(TrackPoint {
                    t,
                    position: m.position.to_array(),
                    heading_deg: f.heading.to_degrees(),
                    flight_path_deg: f.flight_path.to_degrees(),
                    theta_deg: g.theta.map(f64::to_degrees),
                    theta_plane: g.theta.and(g.side).map(|s| s.plane()),
                    overload_g: g.overload,
                    alert: world
                        .get::<crate::sim::Alert>(*e)
                        .map_or(Default::default(), |a| a.level),
                });
            }
            for ((n, e), m) in obstacles.iter().zip(&obstacles_before) {
                let k = bodies.obstacle_index[e];
                if tr.obstacles.len() <= k {
                    tr.obstacles.resize(k + 1, ObstacleTrack::default());
                }
                let o = &mut tr.obstacles[k];
                if o.name.is_empty() {
                    o.name = n.clone();
                    o.radius = world
                        .get::<crate::sim::Obstacle>(*e)
                        .map_or(0.0, |o| o.radius);
                }
                let p = m.position;
                o.points.push([t, p.x, p.y, p.z]);
            }
        }
        if let Some(w) = trajectory.as_mut().filter(|_| record) {
            let t0 = tidy_time(steps as f64 * dt);
            let deg = |x: Option<f64>| x.map_or(String::new(), |v| v.to_degrees().to_string());
            for ((n, e), (m, f, arrived)) in uavs.iter().zip(&before) {
                if *arrived {
                    continue;
                }
                let g = world.get::<Guidance>(*e).expect("UAV has Guidance");
                let p = m.position;
                w.write_record([
                    t0.to_string(),
                    n.clone(),
                    p.x.to_string(),
                    p.y.to_string(),
                    p.z.to_string(),
                    f.speed.to_string(),
                    f.heading.to_degrees().to_string(),
                    f.flight_path.to_degrees().to_string(),
                    deg(g.theta),
                    deg(g.eta),
                    g.overload.to_string(),
                    format!("{:?}", g.mode),
                    "uav".into(),
                    world.get::<Uav>(*e).map_or(0.0, |u| u.radius).to_string(),
                ])
                .map_err(csv_io)?;
            }
            for ((n, e), m) in obstacles.iter().zip(&obstacles_before) {
                let p = m.position;
                // a still obstacle: speed and angles 0
                let f = Flight::from_velocity(m.velocity).unwrap_or(Flight {
                    speed: 0.0,
                    heading: 0.0,
                    flight_path: 0.0,
                });
                let radius = world
                    .get::<crate::sim::Obstacle>(*e)
                    .map_or(0.0, |o| o.radius);
                w.write_record([
                    t0.to_string(),
                    n.clone(),
                    p.x.to_string(),
                    p.y.to_string(),
                    p.z.to_string(),
                    f.speed.to_string(),
                    f.heading.to_degrees().to_string(),
                    f.flight_path.to_degrees().to_string(),
                    String::new(),
                    String::new(),
                    String::new(),
                    "Obstacle".into(),
                    "obstacle".into(),
                    radius.to_string(),
                ])
                .map_err(csv_io)?;
            }
        }
        steps += 1;
        let t = steps as f64 * dt;
        let mut all_arrived = true;
        let mut any_goal = false;
        for (_, e) in uavs {
            let g = world.get::<Guidance>(*e).expect("UAV has Guidance");
            let p = bodies.peak.get_mut(e).expect("tracked");
            if g.overload > p.0 {
                (p.0, p.1) = (g.overload, t - dt);
            }
            p.2 += u64::from(g.saturated);
            if world.get::<Uav>(*e).is_some_and(|u| u.goal.is_some()) {
                any_goal = true;
                all_arrived &= g.mode == Mode::Arrived;
            }
        }
        progress(steps, scene.steps);
        // (not while events are pending: they may spawn UAVs or set goals)
        if scene.until_goals && any_goal && all_arrived && pending.peek().is_none() {
            break;
        }
    }

    if let Some(w) = trajectory.as_mut() {
        w.flush()?;
    }
    // manoeuvres from the log
    let mut maneuvers: HashMap<Entity, Vec<ManeuverSummary>> = HashMap::new();
    let mut rejected = Vec::new();
    let name = |e: &Entity| {
        bodies
            .name_of
            .get(e)
            .cloned()
            .unwrap_or_else(|| format!("{e}"))
    };
    for ev in &world.resource::<SimLog>().events {
        let list = maneuvers.entry(ev.entity).or_default();
        match &ev.kind {
            SimEventKind::Rejected(e) => rejected.push(format!("{}: {e}", name(&ev.entity))),
            SimEventKind::ManeuverStarted {
                threat,
                side,
                gain,
                n_min,
                n_max,
                ..
            } => list.push(ManeuverSummary {
                threat: name(threat),
                start_s: tidy_time(ev.time),
                plane: side.plane().name(),
                side: side.name(),
                gain_n: *gain,
                n_min: *n_min,
                n_max: *n_max,
                converged_s: None,
                cleared_s: None,
                end_s: None,
                end_reason: None,
            }),
            SimEventKind::Converged { .. } => {
                if let Some(m) = list.last_mut() {
                    m.converged_s.get_or_insert(tidy_time(ev.time));
                }
            }
            SimEventKind::Cleared { .. } => {
                if let Some(m) = list.last_mut() {
                    m.cleared_s.get_or_insert(tidy_time(ev.time));
                }
            }
            SimEventKind::ManeuverEnded { reason, .. } => {
                if let Some(m) = list.last_mut()
                    && m.end_s.is_none()
                {
                    m.end_s = Some(tidy_time(ev.time));
                    m.end_reason = Some(reason.name());
                }
            }
            _ => {}
        }
    }
    let mut uav_summaries = Vec::with_capacity(bodies.every_uav.len());
    for (n, e) in &bodies.every_uav {
        let mut u = match bodies.removed.remove(e) {
            Some(u) => u,
            None => uav_summary(&world, &bodies, n, *e),
        };
        u.maneuvers = maneuvers.remove(e).unwrap_or_default();
        uav_summaries.push(u);
    }
    let by_bits: HashMap<u64, String> = bodies
        .name_of
        .iter()
        .map(|(e, n)| (e.to_bits(), n.clone()))
        .collect();
    let alerts = alert_log
        .as_ref()
        .map(|l| l.summaries(name, dt))
        .unwrap_or_default();
    let alert_of: HashMap<(&str, &str), &AlertSummary> = alerts
        .iter()
        .map(|a| ((a.uav.as_str(), a.other.as_str()), a))
        .collect();
    let v = &world.resource::<Verification>().verifier;
    let encounters: Vec<EncounterSummary> = v
        .records()
        .iter()
        .map(|r| {
            let uav = by_bits.get(&r.uav).cloned().unwrap_or_default();
            let other = by_bits.get(&r.other).cloned().unwrap_or_default();
            let alert = alert_of.get(&(uav.as_str(), other.as_str()));
            EncounterSummary {
                min_distance_m: r.min_distance,
                min_clearance_m: r.min_clearance,
                time_s: tidy_time(r.time),
                verdict: r.verdict.name(),
                would_have_collided: r.would_have_collided,
                uav_position_m: r.positions.0.to_array(),
                max_alert: alert_log
                    .as_ref()
                    .map(|_| alert.map_or(crate::plan::AlertLevel::None.name(), |a| a.max_level)),
                alert_time_s: alert_log
                    .as_ref()
                    .map(|_| alert.map_or(PerLevel::default(), |a| a.time_s)),
                uav,
                other,
            }
        })
        .collect();
    let losses: Vec<LossSummary> = v
        .losses()
        .iter()
        .map(|l| LossSummary {
            uav: by_bits.get(&l.uav).cloned().unwrap_or_default(),
            other: by_bits.get(&l.other).cloned().unwrap_or_default(),
            start_s: tidy_time(l.start),
            end_s: tidy_time(l.end),
            min_horizontal_m: l.min_horizontal,
            min_vertical_m: l.min_vertical,
        })
        .collect();
    let verification = world.resource::<Verification>();
    let vc = verification.verifier.config;
    let count = |v: &str| encounters.iter().filter(|e| e.verdict == v).count();
    let key = KeyFigures {
        collisions: v.collisions(),
        tangent_misses: count(crate::verify::Verdict::TangentMiss.name()),
        encounters: encounters.len(),
        closest: encounters
            .iter()
            .min_by(|a, b| a.min_clearance_m.total_cmp(&b.min_clearance_m))
            .map(|e| Closest {
                uav: e.uav.clone(),
                other: e.other.clone(),
                min_clearance_m: e.min_clearance_m,
                time_s: e.time_s,
                verdict: e.verdict,
            }),
        uavs: uav_summaries.len(),
        maneuvers: uav_summaries.iter().map(|u| u.maneuvers.len()).sum(),
        saturated_steps: uav_summaries.iter().map(|u| u.saturated_steps).sum(),
        escape_steps: uav_summaries
            .iter()
            .map(|u| u64::from(u.escape_steps))
            .sum(),
        goals: uav_summaries
            .iter()
            .filter(|u| u.reached_goal.is_some())
            .count(),
        goals_reached: uav_summaries
            .iter()
            .filter(|u| u.reached_goal == Some(true))
            .count(),
        losses_of_separation: vc.well_clear.map(|_| losses.len()),
        alert_pairs: alert_log.as_ref().map(|_| PerLevel {
            preventive: alerts
                .iter()
                .filter(|a| a.first_s.preventive.is_some())
                .count(),
            corrective: alerts
                .iter()
                .filter(|a| a.first_s.corrective.is_some())
                .count(),
            warning: alerts
                .iter()
                .filter(|a| a.first_s.warning.is_some())
                .count(),
        }),
    };
    Ok(Summary {
        schema_version: SUMMARY_SCHEMA_VERSION,
        scene: scene.name.clone(),
        key,
        provenance: None,
        verifier: VerifierSettings {
            radius_m: vc.radius,
            collision_tolerance_m: vc.collision_tolerance,
            collision_tolerance_max_fraction: crate::verify::MAX_TOLERANCE_FRACTION,
            tangent_band: vc.tangent_band_applied(),
            enabled: verification.enabled,
            well_clear: vc.well_clear.map(|w| WellClearSettings {
                horizontal_m: w.horizontal,
                vertical_m: w.vertical,
            }),
        },
        dt_s: dt,
        steps,
        t_end_s: tidy_time(steps as f64 * dt),
        collisions: v.collisions(),
        rejected,
        uavs: uav_summaries,
        encounters,
        loss_of_separation: losses,
        alerts,
        events: event_log,
    })
}

/// A CSV error as an I/O error (what the writers return).
fn csv_io(e: csv::Error) -> std::io::Error {
    std::io::Error::other(e)
}
