//! A small fixed-step integrator of one UAV against one obstacle under the
//! full law (cone check → choice of tangent → PN manoeuvre → pass → hold
//! course). It is the pure-maths reference the plugin is compared with, and
//! what the paper's Table 1 simulation is reproduced with.
//!
//! Discretisation (the same as the plugin's actuation): the command is
//! computed from the state at the start of the step and held for `dt`
//! (zero-order hold); speed, heading and flight-path angle advance by
//! rate·dt; the position advances by `dt` times the mean of the old and new
//! velocity (trapezoidal, second order for a constant-rate turn); the
//! obstacle moves with its constant velocity.

use nalgebra::Vector3;

use super::cone::{Side, collision_cone_check};
use super::error::{GuidanceError, positive};
use super::geometry::{ObstacleState, UavState, plane_decomposition};
use super::maneuver::{ManeuverConfig, ManeuverStatus, maneuver_step};
use super::pn::{UavRates, validate_gain};

/// Settings of [`simulate_encounter`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncounterConfig {
    /// The manoeuvre law's parameters.
    pub maneuver: ManeuverConfig,
    /// Time step, s.
    pub dt: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Look-ahead horizon on the time to contact with R_p, s.
    pub horizon: f64,
}

/// One recorded step (the state at time `t`, and the command chosen there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// UAV state.
    pub uav: UavState,
    /// Obstacle centre, m.
    pub obstacle: Vector3<f64>,
    /// Manoeuvre status, `None` while cruising (no manoeuvre latched).
    pub status: Option<ManeuverStatus>,
    /// Avoidance-vector angle θ, rad, while the manoeuvre has one.
    pub theta: Option<f64>,
    /// η, rad, while the manoeuvre has one.
    pub eta: Option<f64>,
    /// Commanded normal overload, g.
    pub overload: f64,
    /// Normal overload the law demanded before saturation, g.
    pub demanded_overload: f64,
    /// The command was saturated.
    pub saturated: bool,
    /// Horizontal distance to the obstacle centre, m.
    pub horizontal_distance: f64,
    /// 3-D distance to the obstacle centre, m.
    pub distance: f64,
}

/// The manoeuvre of an encounter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManeuverRecord {
    /// The chosen tangent.
    pub side: Side,
    /// Start time, s.
    pub start: f64,
    /// |η0| at the start, rad.
    pub eta0: f64,
    /// First time |η| <= the convergence tolerance, s.
    pub converged: Option<f64>,
    /// Time the manoeuvre ended (passed), s.
    pub end: Option<f64>,
}

/// Summary of [`simulate_encounter`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncounterSummary {
    /// The (first) manoeuvre, if any was started.
    pub maneuver: Option<ManeuverRecord>,
    /// Number of manoeuvres started.
    pub maneuvers: usize,
    /// Peak commanded normal overload, g, and its time, s.
    pub peak_overload: (f64, f64),
    /// The overload limit was hit at some step.
    pub ever_saturated: bool,
    /// Minimum sampled horizontal distance to the obstacle centre, m, and time.
    pub min_horizontal_distance: (f64, f64),
    /// Minimum 3-D distance to the obstacle centre, m, and time, refined
    /// between samples by the closest approach of the two straight segments.
    pub min_distance: (f64, f64),
    /// The final state.
    pub final_uav: UavState,
    /// Time of the final state, s.
    pub t_end: f64,
}

/// A whole integrated encounter.
#[derive(Debug, Clone, PartialEq)]
pub struct EncounterRun {
    /// Every step's sample (step 0 is the initial state).
    pub samples: Vec<Sample>,
    /// The summary.
    pub summary: EncounterSummary,
}

/// Integrates one UAV against one obstacle under the full law (module
/// documentation). No goal: after the pass the UAV holds its course, as in the
/// paper. Inside R_p (which a correct law never reaches) the UAV holds course
/// and the penetration shows in `min_distance`.
///
/// Errors: invalid inputs, or a speed driven to zero by the commanded speed
/// change (possible with fast obstacles, eq. 24).
pub fn simulate_encounter(
    uav: UavState,
    obstacle: ObstacleState,
    expanded_radius: f64,
    cfg: &EncounterConfig,
) -> Result<EncounterRun, GuidanceError> {
    uav.validate()?;
    validate_gain(cfg.maneuver.gain)?;
    cfg.maneuver.limit.validate()?;
    let dt = positive("time step dt", cfg.dt)?;
    let duration = positive("duration", cfg.duration)?;
    positive("expanded radius R_p", expanded_radius)?;
    // validates the obstacle and that the UAV starts outside R_p
    plane_decomposition(&uav, &obstacle, expanded_radius)?;

    let steps = (duration / dt).round() as usize;
    let mut samples = Vec::with_capacity(steps + 1);
    let mut uav = uav;
    let mut obs = obstacle;
    let mut latched: Option<Side> = None;
    let mut record: Option<ManeuverRecord> = None;
    let mut maneuvers = 0usize;
    let mut peak = (0.0f64, 0.0f64);
    let mut ever_saturated = false;
    let mut min_h = (f64::INFINITY, 0.0);
    let mut min_d = (f64::INFINITY, 0.0);

    for k in 0..=steps {
        let t = k as f64 * dt;
        let los = obs.position - uav.position;
        let (h, d) = (los.x.hypot(los.y), los.norm());
        if h < min_h.0 {
            min_h = (h, t);
        }
        if d < min_d.0 {
            min_d = (d, t);
        }
        let mut sample = Sample {
            t,
            uav,
            obstacle: obs.position,
            status: None,
            theta: None,
            eta: None,
            overload: 0.0,
            demanded_overload: 0.0,
            saturated: false,
            horizontal_distance: h,
            distance: d,
        };
        let mut rates = UavRates::default();
        if let Ok(geom) = plane_decomposition(&uav, &obs, expanded_radius) {
            if latched.is_none() {
                let check = collision_cone_check(&geom, cfg.horizon)?;
                if check.collision_predicted
                    && let Some(opt) = check.smallest_change()
                {
                    latched = Some(opt.side);
                    maneuvers += 1;
                    if record.is_none() {
                        record = Some(ManeuverRecord {
                            side: opt.side,
                            start: t,
                            eta0: opt.change.abs(),
                            converged: None,
                            end: None,
                        });
                    }
                }
            }
            if let Some(side) = latched {
                let step = maneuver_step(&uav, &geom, side, &cfg.maneuver, dt)?;
                sample.status = Some(step.status);
                sample.theta = step.avoidance.map(|a| a.theta);
                sample.eta = step.avoidance.map(|a| a.eta);
                if let Some(c) = step.command {
                    sample.overload = c.overload;
                    sample.demanded_overload = c.demanded_overload;
                    sample.saturated = c.saturated;
                    ever_saturated |= c.saturated;
                }
                rates = step.rates();
                let first = maneuvers == 1;
                if let Some(rec) = record.as_mut().filter(|_| first) {
                    if rec.converged.is_none()
                        && matches!(
                            step.status,
                            ManeuverStatus::Tracking | ManeuverStatus::Clear
                        )
                    {
                        rec.converged = Some(t);
                    }
                    if step.status == ManeuverStatus::Passed {
                        rec.end = Some(t);
                    }
                }
                if step.status == ManeuverStatus::Passed {
                    latched = None;
                }
            }
        }
        if sample.overload > peak.0 {
            peak = (sample.overload, t);
        }
        samples.push(sample);
        if k == steps {
            break;
        }
        // advance
        let v0 = uav.velocity();
        let o0 = obs.position;
        let mut next = uav;
        next.speed += rates.speed_rate * dt;
        if next.speed <= 0.0 || !next.speed.is_finite() {
            return Err(GuidanceError::Infeasible {
                reason: "the commanded speed change drove the UAV's speed to zero",
            });
        }
        (next.heading, next.flight_path) = rates.advance_angles(next.heading, next.flight_path, dt);
        let v1 = next.velocity();
        next.position += (v0 + v1) * (0.5 * dt);
        obs.position += obs.velocity * dt;
        // refine the 3-D minimum between the samples (straight segments)
        let rel0 = o0 - uav.position;
        let rel1 = obs.position - next.position;
        let dr = rel1 - rel0;
        let dd = dr.norm_squared();
        if dd > 0.0 {
            let s = (-rel0.dot(&dr) / dd).clamp(0.0, 1.0);
            let m = (rel0 + dr * s).norm();
            if m < min_d.0 {
                min_d = (m, t + s * dt);
            }
        }
        uav = next;
    }

    let last = samples.last().expect("at least one sample");
    let summary = EncounterSummary {
        maneuver: record,
        maneuvers,
        peak_overload: peak,
        ever_saturated,
        min_horizontal_distance: min_h,
        min_distance: min_d,
        final_uav: last.uav,
        t_end: last.t,
    };
    Ok(EncounterRun { samples, summary })
}
