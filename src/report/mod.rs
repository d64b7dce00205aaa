//! Running a scene and reporting it: the summary (JSON), the trajectories
//! and encounters (CSV) and the plots ([`plots`]), built from the plugin's
//! records and the verifier's.

#[cfg(feature = "plots")]
pub mod plots;

use std::collections::HashMap;

use bevy_ecs::prelude::*;
use serde::Serialize;

use crate::scene::Scene;
use crate::sim::{
    Flight, Guidance, Mode, Motion, SimEventKind, SimLog, Uav, Verification, install,
};

/// One recorded sample of one UAV (the figures' input, `plots`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackPoint {
    /// Time, s.
    pub t: f64,
    /// Position, m.
    pub position: [f64; 3],
    /// Heading, degrees.
    pub heading_deg: f64,
    /// Avoidance-vector angle θ, degrees, during a manoeuvre.
    pub theta_deg: Option<f64>,
    /// Commanded normal overload, g.
    pub overload_g: f64,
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
    /// Steps in which the demanded overload exceeded the maximum (the
    /// command was saturated).
    pub saturated_steps: u64,
    /// Reached its goal (`null` without a goal).
    pub reached_goal: Option<bool>,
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
}

/// The run's summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scene name.
    pub scene: String,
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
}

/// Runs a scene to its end (its duration, or until every goal is reached
/// when `until_goals`), calling `progress(step, steps)` after each step.
pub fn run(scene: &Scene, progress: impl FnMut(u64, u64)) -> Summary {
    run_with(scene, None, 1, None, progress).expect("no trajectory writer, no I/O error")
}

/// Header of `trajectories.csv`.
pub const TRAJECTORY_HEADER: &str = "t_s,name,x_m,y_m,z_m,speed_mps,heading_deg,flight_path_deg,theta_deg,eta_deg,overload_g,mode\n";

/// [`run`], also writing one `trajectories.csv` row per UAV every `every`
/// steps (at least 1) to `trajectory` (header [`TRAJECTORY_HEADER`]): the
/// state at time t and the command computed from it (θ, η and overload of
/// the manoeuvre, empty when there is none), until the UAV arrives.
pub fn run_with(
    scene: &Scene,
    mut trajectory: Option<&mut dyn std::io::Write>,
    every: u64,
    mut tracks: Option<&mut Vec<Vec<TrackPoint>>>,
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
    let (uavs, obstacles) = scene.spawn(&mut world);
    let name_of: HashMap<Entity, String> = uavs
        .iter()
        .chain(obstacles.iter())
        .map(|(n, e)| (*e, n.clone()))
        .collect();
    let mut peak: HashMap<Entity, (f64, f64, u64)> =
        uavs.iter().map(|(_, e)| (*e, (0.0, 0.0, 0))).collect();
    let dt = scene.config.dt;
    let mut steps = 0;
    let mut before: Vec<(Motion, Flight, bool)> = Vec::new();
    while steps < scene.steps {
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
        }
        schedule.run(&mut world);
        if let Some(tr) = tracks.as_mut().filter(|_| record) {
            tr.resize(uavs.len(), Vec::new());
            for (k, ((_, e), (m, f, arrived))) in uavs.iter().zip(&before).enumerate() {
                if *arrived {
                    continue;
                }
                let g = world.get::<Guidance>(*e).expect("UAV has Guidance");
                tr[k].push(TrackPoint {
                    t: steps as f64 * dt,
                    position: m.position.to_array(),
                    heading_deg: f.heading.to_degrees(),
                    theta_deg: g.theta.map(f64::to_degrees),
                    overload_g: g.overload,
                });
            }
        }
        if let Some(w) = trajectory.as_mut().filter(|_| record) {
            let t0 = steps as f64 * dt;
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
                ])
                .map_err(csv_io)?;
            }
        }
        steps += 1;
        let t = steps as f64 * dt;
        let mut all_arrived = true;
        let mut any_goal = false;
        for (_, e) in &uavs {
            let g = world.get::<Guidance>(*e).expect("UAV has Guidance");
            let p = peak.get_mut(e).expect("tracked");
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
        if scene.until_goals && any_goal && all_arrived {
            break;
        }
    }

    if let Some(w) = trajectory.as_mut() {
        w.flush()?;
    }
    // manoeuvres from the log
    let mut maneuvers: HashMap<Entity, Vec<ManeuverSummary>> = HashMap::new();
    let mut rejected = Vec::new();
    let name = |e: &Entity| name_of.get(e).cloned().unwrap_or_else(|| format!("{e}"));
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
                start_s: ev.time,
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
                    m.converged_s.get_or_insert(ev.time);
                }
            }
            SimEventKind::Cleared { .. } => {
                if let Some(m) = list.last_mut() {
                    m.cleared_s.get_or_insert(ev.time);
                }
            }
            SimEventKind::ManeuverEnded { reason, .. } => {
                if let Some(m) = list.last_mut()
                    && m.end_s.is_none()
                {
                    m.end_s = Some(ev.time);
                    m.end_reason = Some(reason.name());
                }
            }
            _ => {}
        }
    }
    let mut uav_summaries = Vec::with_capacity(uavs.len());
    for (n, e) in &uavs {
        let m = world.get::<Motion>(*e).expect("UAV has Motion");
        let f = world.get::<Flight>(*e).expect("UAV has Flight");
        let g = world.get::<Guidance>(*e).expect("UAV has Guidance");
        let has_goal = world.get::<Uav>(*e).is_some_and(|u| u.goal.is_some());
        let (po, pt, saturated_steps) = peak[e];
        uav_summaries.push(UavSummary {
            name: n.clone(),
            final_position_m: m.position.to_array(),
            final_heading_deg: f.heading.to_degrees(),
            final_flight_path_deg: f.flight_path.to_degrees(),
            final_speed_mps: f.speed,
            peak_overload_g: po,
            peak_overload_time_s: pt,
            saturated_steps,
            reached_goal: has_goal.then_some(g.mode == Mode::Arrived),
            maneuvers: maneuvers.remove(e).unwrap_or_default(),
        });
    }
    let by_bits: HashMap<u64, String> = name_of
        .iter()
        .map(|(e, n)| (e.to_bits(), n.clone()))
        .collect();
    let v = &world.resource::<Verification>().verifier;
    let encounters: Vec<EncounterSummary> = v
        .records()
        .iter()
        .map(|r| EncounterSummary {
            uav: by_bits.get(&r.uav).cloned().unwrap_or_default(),
            other: by_bits.get(&r.other).cloned().unwrap_or_default(),
            min_distance_m: r.min_distance,
            min_clearance_m: r.min_clearance,
            time_s: r.time,
            verdict: r.verdict.name(),
            would_have_collided: r.would_have_collided,
            uav_position_m: r.positions.0.to_array(),
        })
        .collect();
    let verification = world.resource::<Verification>();
    let vc = verification.verifier.config;
    Ok(Summary {
        scene: scene.name.clone(),
        verifier: VerifierSettings {
            radius_m: vc.radius,
            collision_tolerance_m: vc.collision_tolerance,
            collision_tolerance_max_fraction: crate::verify::MAX_TOLERANCE_FRACTION,
            tangent_band: vc.tangent_band_applied(),
            enabled: verification.enabled,
        },
        dt_s: dt,
        steps,
        t_end_s: steps as f64 * dt,
        collisions: v.collisions(),
        rejected,
        uavs: uav_summaries,
        encounters,
    })
}

/// A CSV error as an I/O error (what the writers return).
fn csv_io(e: csv::Error) -> std::io::Error {
    std::io::Error::other(e)
}

/// The encounters as CSV text (header and one row each), quoted where a
/// field needs it.
pub fn encounters_csv(s: &Summary) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let row = |w: &mut csv::Writer<Vec<u8>>, r: [String; 7]| {
        w.write_record(r).expect("writing to memory");
    };
    row(
        &mut w,
        [
            "uav",
            "other",
            "min_distance_m",
            "min_clearance_m",
            "time_s",
            "verdict",
            "would_have_collided",
        ]
        .map(String::from),
    );
    for e in &s.encounters {
        row(
            &mut w,
            [
                e.uav.clone(),
                e.other.clone(),
                e.min_distance_m.to_string(),
                e.min_clearance_m.to_string(),
                e.time_s.to_string(),
                e.verdict.to_string(),
                e.would_have_collided.map_or("".into(), |b| b.to_string()),
            ],
        );
    }
    String::from_utf8(w.into_inner().expect("writing to memory")).expect("UTF-8 fields")
}

/// The cone check and gain bounds of one UAV against one body (what
/// `pn-avoid check` and `pn-avoid gains` print). Angles in degrees.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckRow {
    /// The UAV.
    pub name: String,
    /// The body checked against.
    pub threat: String,
    /// Horizontal LOS angle σ1, degrees.
    pub sigma1_deg: f64,
    /// Vertical LOS angle σ2, degrees.
    pub sigma2_deg: f64,
    /// Horizontal cone half-angle ε1, degrees (`null` inside the footprint).
    pub eps1_deg: Option<f64>,
    /// Vertical cone half-angle ε2, degrees.
    pub eps2_deg: f64,
    /// The paper's planar tests, eqs (1)–(2), both hold.
    pub planar_predicts_collision: bool,
    /// The exact 3-D test within the look-ahead.
    pub collision_predicted: bool,
    /// Time to closest approach on straight lines, s.
    pub t_ca_s: Option<f64>,
    /// Chosen plane.
    pub plane: Option<&'static str>,
    /// Chosen side.
    pub side: Option<&'static str>,
    /// Initial avoidance-vector angle θ0, degrees.
    pub avoidance_angle_deg: Option<f64>,
    /// |η0|, degrees.
    pub eta0_deg: Option<f64>,
    /// Initial tangent length, m.
    pub tangent_length_m: Option<f64>,
    /// Longest admissible completion time, s.
    pub t_max_s: Option<f64>,
    /// Lower gain bound (N must exceed it).
    pub n_min: Option<f64>,
    /// Upper gain bound from the maximum overload (`null`: unbounded).
    pub n_max: Option<f64>,
}

/// [`CheckRow`] for a UAV against a body (expanded radius `rp`, m), with
/// look-ahead `horizon` (s), the overload limit and the convergence
/// tolerance (rad) whose sine is eq. (23)'s ε.
#[allow(clippy::too_many_arguments)]
pub fn check_row(
    name: &str,
    uav: &crate::guidance::UavState,
    threat: &str,
    obstacle: &crate::guidance::ObstacleState,
    rp: f64,
    horizon: f64,
    limit: &crate::guidance::OverloadLimit,
    tolerance: f64,
) -> Result<CheckRow, crate::guidance::GuidanceError> {
    use crate::guidance::{
        avoidance_vector, collision_cone_check, gain_bounds, plane_decomposition,
    };
    let g = plane_decomposition(uav, obstacle, rp)?;
    let c = collision_cone_check(&g, horizon)?;
    let mut row = CheckRow {
        name: name.to_string(),
        threat: threat.to_string(),
        sigma1_deg: g.sigma1.to_degrees(),
        sigma2_deg: g.sigma2.to_degrees(),
        eps1_deg: g.eps1.map(f64::to_degrees),
        eps2_deg: g.eps2.to_degrees(),
        planar_predicts_collision: c.planar_predicts_collision,
        collision_predicted: c.collision_predicted,
        t_ca_s: c.time_to_closest_approach,
        plane: None,
        side: None,
        avoidance_angle_deg: None,
        eta0_deg: None,
        tangent_length_m: None,
        t_max_s: None,
        n_min: None,
        n_max: None,
    };
    if let Some(opt) = c.smallest_change() {
        row.plane = Some(opt.side.plane().name());
        row.side = Some(opt.side.name());
        row.avoidance_angle_deg = Some(opt.target.to_degrees());
        row.eta0_deg = Some(opt.change.abs().to_degrees());
        if let Ok(av) = avoidance_vector(&g, opt.side) {
            row.tangent_length_m = Some(av.tangent_length);
            if let Ok(b) = gain_bounds(uav, &g, &av, limit, tolerance.sin()) {
                row.t_max_s = Some(b.t_max);
                row.n_min = Some(b.n_min.n_min);
                row.n_max = b.n_max;
            }
        }
    }
    Ok(row)
}

/// Up to this many UAV × body pairs, [`check_scene`] looks at every pair;
/// beyond it, only at bodies within the sensing range (as the simulation
/// does).
pub const CHECK_ALL_PAIRS: usize = 4_000_000;

/// For each UAV of the scene (generated ones included), the check against
/// its first threat: the body (obstacle or other UAV) with the smallest
/// predicted time to closest approach, or, when none is predicted, the
/// nearest. Bodies beyond the sensing range are considered only while the
/// scene has at most [`CHECK_ALL_PAIRS`] UAV × body pairs.
pub fn check_scene(scene: &Scene) -> Vec<CheckRow> {
    use crate::guidance::{ObstacleState, OverloadLimit, UavState};
    use crate::sim::convert::to_na;
    // scene obstacles move at constant velocity (waypoint paths are not
    // written in scene files)
    let velocity = |o: &crate::sim::Obstacle| match o.path {
        crate::sim::ObstaclePath::Constant(v) => to_na(v),
        crate::sim::ObstaclePath::Waypoints { .. } => nalgebra::Vector3::zeros(),
    };
    let mut bodies: Vec<(String, ObstacleState, f64)> = scene
        .obstacles
        .iter()
        .map(|(n, b)| {
            let o = ObstacleState::moving(to_na(b.motion.position), velocity(&b.obstacle));
            (n.clone(), o, b.obstacle.radius)
        })
        .collect();
    for (n, b) in &scene.uavs {
        bodies.push((
            n.clone(),
            ObstacleState::uav(to_na(b.motion.position), to_na(b.flight.velocity())),
            b.uav.radius,
        ));
    }
    // all pairs for small scenes; within the sensing range (as the
    // simulation senses) when that would be too many
    let all_pairs = scene.uavs.len().saturating_mul(bodies.len()) <= CHECK_ALL_PAIRS;
    let cell = scene.config.sensing_range;
    let key = |p: &nalgebra::Vector3<f64>| {
        let c = p / cell;
        (c.x.floor() as i64, c.y.floor() as i64, c.z.floor() as i64)
    };
    let mut grid: std::collections::HashMap<(i64, i64, i64), Vec<usize>> = Default::default();
    if !all_pairs {
        for (i, (_, o, _)) in bodies.iter().enumerate() {
            grid.entry(key(&o.position)).or_default().push(i);
        }
    }
    let mut rows = Vec::new();
    for (n, b) in &scene.uavs {
        let candidates: Vec<usize> = if all_pairs {
            (0..bodies.len()).collect()
        } else {
            let (x, y, z) = key(&to_na(b.motion.position));
            let mut c = Vec::new();
            for i in x - 1..=x + 1 {
                for j in y - 1..=y + 1 {
                    for k in z - 1..=z + 1 {
                        c.extend(grid.get(&(i, j, k)).into_iter().flatten().copied());
                    }
                }
            }
            c.sort_unstable();
            c.retain(|&i| (bodies[i].1.position - to_na(b.motion.position)).norm() <= cell);
            c
        };
        let uav = UavState::new(
            to_na(b.motion.position),
            b.flight.speed,
            b.flight.heading,
            b.flight.flight_path,
        );
        let limit = OverloadLimit::new(b.uav.max_overload).with_gravity(scene.config.gravity);
        let mut best: Option<(bool, f64, CheckRow)> = None;
        for (m, o, r) in candidates.iter().map(|&i| &bodies[i]).filter(|x| &x.0 != n) {
            let rp = (r + b.uav.radius) * (1.0 + scene.config.margin);
            let Ok(row) = check_row(
                n,
                &uav,
                m,
                o,
                rp,
                scene.config.horizon,
                &limit,
                scene.config.convergence_tolerance,
            ) else {
                continue;
            };
            let key = (
                row.collision_predicted,
                if row.collision_predicted {
                    row.t_ca_s.unwrap_or(f64::INFINITY)
                } else {
                    (o.position - uav.position).norm()
                },
            );
            let better = best
                .as_ref()
                .is_none_or(|(p, k, _)| (key.0 && !p) || (key.0 == *p && key.1 < *k));
            if better {
                best = Some((key.0, key.1, row));
            }
        }
        if let Some((_, _, row)) = best {
            rows.push(row);
        }
    }
    rows
}
