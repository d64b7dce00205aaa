//! Timed events, as BlueSky's scenario commands: at a time, spawn a UAV
//! or an obstacle, remove a body, change a UAV's goal, or change an
//! obstacle's velocity or waypoints. As written in a scene's `events`
//! list ([`EventSpec`]) and validated ([`TimedEvent`]); the run
//! ([`crate::run`]) applies each at the start of the step at its time.
//!
//! ```ron
//! events: [
//!     (at_s: 20.0, action: SpawnUav(name: "late", position_m: (0, -3000, 0),
//!         speed_mps: 80, heading_deg: 90, flight_path_deg: 0, radius_m: 5,
//!         goal_m: (0, 3000, 0))),
//!     (at_s: 30.0, action: SetVelocity(name: "rock", velocity_mps: (0, 20, 0))),
//!     (at_s: 45.0, action: Remove("rock")),
//! ]
//! ```
//!
//! Names are unique over the whole run (a removed body's name is not
//! reused), and every event's body must exist at its time: listed,
//! generated (`gen{k}-uav{i}`) or spawned by an earlier event. A spawned
//! body is checked as a listed one (the same fields, defaults and
//! bounds); one the plugin refuses at its spawn (e.g. inside an obstacle
//! at that time) is reported as any refused body.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::check::{Check, UavDefaults};
use super::{MAX_WAYPOINTS, ObstacleSpec, SceneError, UavSpec};
use crate::sim::limits::MAX_SPEED;
use crate::sim::{ObstacleBundle, ObstaclePath, UavBundle};

/// Most events in a scene.
pub const MAX_EVENTS: usize = 100_000;

/// One timed event, as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct EventSpec {
    /// When, s (from 0, before `duration_s`); applied at the start of the
    /// step at this time (rounded to the step grid).
    pub at_s: f64,
    /// What happens.
    pub action: ActionSpec,
}

/// What a timed event does.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub enum ActionSpec {
    /// A new UAV (the fields of a listed one).
    SpawnUav(UavSpec),
    /// A new obstacle (the fields of a listed one).
    SpawnObstacle(ObstacleSpec),
    /// Removes the UAV or obstacle of this name.
    Remove(String),
    /// A UAV's new goal (`None`: none, hold course).
    SetGoal {
        /// The UAV.
        name: String,
        /// The goal, m.
        #[serde(default)]
        goal_m: Option<(f64, f64, f64)>,
    },
    /// An obstacle's new constant velocity (its waypoints, if any, dropped).
    SetVelocity {
        /// The obstacle.
        name: String,
        /// Velocity, m/s.
        velocity_mps: (f64, f64, f64),
    },
    /// An obstacle's new waypoints, flown from where it is.
    SetWaypoints {
        /// The obstacle.
        name: String,
        /// The waypoints, m (1 to [`MAX_WAYPOINTS`]).
        waypoints_m: Vec<(f64, f64, f64)>,
        /// Speed along them, m/s.
        speed_mps: f64,
        /// Start over at the first after the last (default false).
        #[serde(default)]
        cyclic: Option<bool>,
    },
}

/// A validated event's action.
#[derive(Debug, Clone)]
pub enum Action {
    /// Spawn this UAV.
    SpawnUav(String, Box<UavBundle>),
    /// Spawn this obstacle.
    SpawnObstacle(String, Box<ObstacleBundle>),
    /// Remove the body of this name.
    Remove(String),
    /// Set the UAV's goal.
    SetGoal(String, Option<DVec3>),
    /// Set the obstacle's path (from its current position).
    SetPath(String, ObstaclePath),
}

impl Action {
    /// The body it concerns.
    pub fn name(&self) -> &str {
        match self {
            Action::SpawnUav(n, _)
            | Action::SpawnObstacle(n, _)
            | Action::Remove(n)
            | Action::SetGoal(n, _)
            | Action::SetPath(n, _) => n,
        }
    }

    /// Its kind, as `summary.json` names it.
    pub fn kind(&self) -> &'static str {
        match self {
            Action::SpawnUav(..) => "spawn_uav",
            Action::SpawnObstacle(..) => "spawn_obstacle",
            Action::Remove(_) => "remove",
            Action::SetGoal(..) => "set_goal",
            Action::SetPath(_, ObstaclePath::Constant(_)) => "set_velocity",
            Action::SetPath(..) => "set_waypoints",
        }
    }
}

/// A validated event.
#[derive(Debug, Clone)]
pub struct TimedEvent {
    /// The step at whose start it applies.
    pub step: u64,
    /// Its index in the scene's `events` list.
    pub index: usize,
    /// What it does.
    pub action: Action,
}

/// The bodies alive at a point of the run, by name.
pub(super) struct Names {
    /// UAVs alive.
    pub uavs: std::collections::HashSet<String>,
    /// Obstacles alive.
    pub obstacles: std::collections::HashSet<String>,
    /// Every name used so far.
    pub used: std::collections::HashSet<String>,
}

/// Checks the events in time order against the bodies alive at each, and
/// gives them sorted by step (events of one step in the file's order).
pub(super) fn validate(
    c: Check,
    specs: &[EventSpec],
    defaults: &UavDefaults,
    dt: f64,
    steps: u64,
    duration: f64,
    mut names: Names,
) -> Result<Vec<TimedEvent>, SceneError> {
    if specs.len() > MAX_EVENTS {
        return Err(c.bad(
            "scene",
            "events",
            format!("{} events exceeds the limit of {MAX_EVENTS}", specs.len()),
        ));
    }
    let mut timed = Vec::with_capacity(specs.len());
    for (k, e) in specs.iter().enumerate() {
        let who = format!("events[{k}]");
        if !(e.at_s.is_finite() && e.at_s >= 0.0 && e.at_s < duration) {
            return Err(c.bad(
                &who,
                "at_s",
                format!(
                    "must be in [0, {duration}) s (the scene's duration), got {}",
                    e.at_s
                ),
            ));
        }
        let step = ((e.at_s / dt).round() as u64).min(steps.saturating_sub(1));
        timed.push((step, k));
    }
    timed.sort_by_key(|&(step, k)| (step, k));
    let mut out = Vec::with_capacity(specs.len());
    for (step, k) in timed {
        let who = format!("events[{k}]");
        let alive = |set: &std::collections::HashSet<String>, name: &str, what: &str| {
            if set.contains(name) {
                Ok(())
            } else {
                Err(c.bad(
                    &who,
                    "name",
                    format!("no {what} named {name:?} at {} s", specs[k].at_s),
                ))
            }
        };
        let fresh = |names: &mut Names, name: &str| {
            c.name_ok(name)?;
            if names.used.insert(name.to_string()) {
                Ok(())
            } else {
                Err(c.bad(
                    &who,
                    "name",
                    format!("{name:?} is already used (names are unique over the run)"),
                ))
            }
        };
        let action = match &specs[k].action {
            ActionSpec::SpawnUav(u) => {
                fresh(&mut names, &u.name)?;
                names.uavs.insert(u.name.clone());
                Action::SpawnUav(u.name.clone(), Box::new(c.uav(u, defaults)?))
            }
            ActionSpec::SpawnObstacle(o) => {
                fresh(&mut names, &o.name)?;
                names.obstacles.insert(o.name.clone());
                Action::SpawnObstacle(o.name.clone(), Box::new(c.obstacle(o)?))
            }
            ActionSpec::Remove(name) => {
                if !(names.uavs.remove(name) || names.obstacles.remove(name)) {
                    return Err(c.bad(
                        &who,
                        "name",
                        format!("no UAV or obstacle named {name:?} at {} s", specs[k].at_s),
                    ));
                }
                Action::Remove(name.clone())
            }
            ActionSpec::SetGoal { name, goal_m } => {
                alive(&names.uavs, name, "UAV")?;
                let goal = goal_m.map(|g| c.finite3(&who, "goal_m", g)).transpose()?;
                Action::SetGoal(name.clone(), goal)
            }
            ActionSpec::SetVelocity { name, velocity_mps } => {
                alive(&names.obstacles, name, "obstacle")?;
                let v = c.finite3(&who, "velocity_mps", *velocity_mps)?;
                if v.length() > MAX_SPEED {
                    return Err(c.bad(
                        &who,
                        "velocity_mps",
                        format!("speed {} m/s exceeds {MAX_SPEED} m/s", v.length()),
                    ));
                }
                Action::SetPath(name.clone(), ObstaclePath::Constant(v))
            }
            ActionSpec::SetWaypoints {
                name,
                waypoints_m,
                speed_mps,
                cyclic,
            } => {
                alive(&names.obstacles, name, "obstacle")?;
                if waypoints_m.is_empty() || waypoints_m.len() > MAX_WAYPOINTS {
                    return Err(c.bad(
                        &who,
                        "waypoints_m",
                        format!(
                            "needs 1 to {MAX_WAYPOINTS} waypoints, got {}",
                            waypoints_m.len()
                        ),
                    ));
                }
                let points = waypoints_m
                    .iter()
                    .map(|w| c.finite3(&who, "waypoints_m", *w))
                    .collect::<Result<Vec<_>, _>>()?;
                let speed = c.bounded(&who, "speed_mps", *speed_mps, MAX_SPEED)?;
                Action::SetPath(
                    name.clone(),
                    ObstaclePath::Waypoints {
                        points,
                        speed,
                        cyclic: cyclic.unwrap_or(false),
                    },
                )
            }
        };
        out.push(TimedEvent {
            step,
            index: k,
            action,
        });
    }
    Ok(out)
}
