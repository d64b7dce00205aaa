//! The flight-scene plugin: bevy_ecs systems that drive many UAVs, each a
//! ball collider in a rapier world, past moving obstacles and each other,
//! every fixed step, with the guidance core's cone check and PN law.
//!
//! # Use
//!
//! ```
//! use bevy_ecs::prelude::*;
//! use glam::DVec3;
//! use pn_avoid::sim::*;
//!
//! let mut world = World::new();
//! let mut schedule = Schedule::default();
//! install(&mut world, &mut schedule, SimConfig { dt: 0.01, ..Default::default() }).unwrap();
//! world.spawn(UavBundle::new(
//!     Uav::default().with_radius(5.0).with_max_overload(5.0).with_goal(DVec3::new(4_000.0, 0.0, 0.0)),
//!     DVec3::ZERO,
//!     Flight { speed: 100.0, heading: 0.0, flight_path: 0.0 },
//! ));
//! world.spawn(ObstacleBundle::new(Obstacle::still(100.0), DVec3::new(2_000.0, 10.0, 0.0)));
//! for _ in 0..100 {
//!     schedule.run(&mut world);
//! }
//! let log = world.resource::<SimLog>();
//! assert!(log.events.iter().any(|e| matches!(e.kind, SimEventKind::ManeuverStarted { .. })));
//! ```
//!
//! The events are bevy messages too: a system of yours ordered after
//! [`SimSystems::Record`] reads each one once.
//!
//! ```
//! use bevy_ecs::prelude::*;
//! use pn_avoid::prelude::*;
//!
//! #[derive(Resource, Default)]
//! struct Started(usize);
//!
//! fn count(mut events: MessageReader<SimEvent>, mut started: ResMut<Started>) {
//!     for e in events.read() {
//!         if matches!(e.kind, SimEventKind::ManeuverStarted { .. }) {
//!             started.0 += 1;
//!         }
//!     }
//! }
//!
//! let mut world = World::new();
//! let mut schedule = Schedule::default();
//! install(&mut world, &mut schedule, SimConfig { dt: 0.05, ..Default::default() }).unwrap();
//! schedule.add_systems(count.after(SimSystems::Record));
//! world.init_resource::<Started>();
//! // the log is not needed when the messages are read
//! world.resource_mut::<SimLog>().keep = false;
//! world.spawn(UavBundle::new(
//!     Uav::default().with_radius(5.0),
//!     DVec3::ZERO,
//!     Flight { speed: 100.0, heading: 0.0, flight_path: 0.0 },
//! ));
//! // a crosser on a collision course (it reaches the track at 20 s, as the UAV does)
//! world.spawn(ObstacleBundle::new(
//!     Obstacle::moving(50.0, DVec3::new(0.0, 20.0, 0.0)),
//!     DVec3::new(2_000.0, -400.0, 0.0),
//! ));
//! for _ in 0..500 {
//!     schedule.run(&mut world);
//! }
//! assert_eq!(world.resource::<Started>().0, 1);
//! assert!(world.resource::<SimLog>().events.is_empty());
//! ```
//!
//! Alert levels (DAIDALUS's three, [`crate::plan::Alerter`]) are each
//! UAV's [`Alert`] component once [`SimConfig::alerting`] is set; a
//! [`sensor::SensorModel`] ([`SimConfig::sensor`], or a UAV's own,
//! [`Uav::with_sensor`]) makes the guidance and the alerts see a noisy,
//! late or incomplete picture while the verifier keeps the truth.
//!
//! ```
//! use bevy_ecs::prelude::*;
//! use glam::DVec3;
//! use pn_avoid::plan::{AlertLevel, Alerter};
//! use pn_avoid::sim::*;
//!
//! let mut world = World::new();
//! let mut schedule = Schedule::default();
//! let cfg = SimConfig { dt: 0.05, alerting: Some(Alerter::default()), ..Default::default() };
//! install(&mut world, &mut schedule, cfg).unwrap();
//! let uav = world
//!     .spawn(UavBundle::new(
//!         Uav::default().with_radius(5.0),
//!         DVec3::ZERO,
//!         Flight { speed: 100.0, heading: 0.0, flight_path: 0.0 },
//!     ))
//!     .id();
//! // head-on, 2 km ahead: R_p = (100 + 5)(1 + 0.005) = 105.525 m is
//! // entered after (2 000 − 105.525)/100 = 18.94 s, within
//! // the warning level's 25 s
//! world.spawn(ObstacleBundle::new(Obstacle::still(100.0), DVec3::new(2_000.0, 0.0, 0.0)));
//! schedule.run(&mut world);
//! let alert = world.get::<Alert>(uav).unwrap();
//! assert_eq!(alert.level, AlertLevel::Warning);
//! let expected = (2_000.0 - 105.0 * 1.005) / 100.0;
//! assert!((alert.against[0].time_to_loss - expected).abs() < 1e-9);
//! ```
//!
//! In a `bevy_app` app, `PnAvoidPlugin` (feature `app`) adds the same
//! systems to the app's `FixedUpdate` and ties `Time<Fixed>` to the step
//! (module `plugin`).
//!
//! # What runs each step, in order ([`SimSystems`])
//!
//! 1. `Sync`: a rapier ball collider for each newly spawned UAV and
//!    obstacle, removal for despawned ones and for UAVs that reached their
//!    goal; when bodies were created, the verifier observes the state
//!    before the step (so the first interval of every body is swept too).
//! 2. `Sense`: each UAV's [`Neighbors`] candidates from rapier's broad-phase
//!    BVH, queried every [`SimConfig::sense_every`] steps with a
//!    speed-bounded reach, one descent per group of nearby UAVs (in
//!    parallel; [`sense::sense_neighbors`]). Never an all-pairs loop.
//! 3. `Guide`: for every UAV, in parallel (row by row over the tables'
//!    columns, `contiguous_par_iter_mut`), the bodies within
//!    [`SimConfig::sensing_range`] among its candidates (read in place,
//!    [`Neighbors::sensed`]), threat evaluation and schedule, the cone
//!    check and the PN command ([`guide`]); the decisions beyond the
//!    paper's law (plan search, holding, pair sides, gain) are the pure
//!    functions of [`crate::plan`]. Then, with alerting on, each UAV's
//!    [`Alert`] from the same state (`sim::alert`).
//! 4. `Actuate`: the commanded rates integrate each UAV's [`Flight`] over dt
//!    (speed clamped to its limits), and its body moves by the mean of the
//!    old and new velocity times dt — the trapezoidal step of
//!    [`crate::guidance::integrate`] — and gets the new velocity; obstacles
//!    move with their path's velocity. Both write [`Motion`] and move their
//!    collider.
//! 5. `Step`: rapier's collision pipeline (broad-phase BVH update for the
//!    moved colliders, narrow phase); with [`PhysicsStep::WhenSensed`] it
//!    runs instead at the start of the next `Sense` that queries the BVH.
//! 6. `Writeback`: the new positions and velocities into the sensing table,
//!    which is what the others sense next step.
//! 7. `Record`: the independent verifier ([`crate::verify`], resource
//!    [`Verification`]) observes every body's new centre, velocity and
//!    radius; this step's events go into [`SimLog`]; the clock advances.
//!
//! A user's own systems can run before `Sense` (to change goals or spawn
//! bodies) or after `Writeback` (to read the new state).
//!
//! # Bodies
//!
//! Every UAV and obstacle is a **standalone ball collider** in the rapier
//! world of [`Physics`] (its handle in [`PhysicsHandle`], its entity in the
//! collider's `user_data`, see [`Physics::entity_of`]); its position and
//! velocity live in [`Motion`]. The plugin moves the colliders itself and
//! runs only rapier's collision pipeline, which keeps the broad-phase BVH
//! that sensing and users' scene queries (ray casts, intersection tests on
//! `Physics::world`) use; colliders are at the bodies' positions after
//! every step.
//!
//! Why no rigid bodies: rapier's dynamics never ran (the bodies were
//! kinematic and made no contacts, so `PhysicsPipeline::step` only ran an
//! empty constraint solve: 0.73 µs per body at 10 000 UAVs). A kinematic
//! body per UAV then only mirrored its collider's pose, and moving it cost
//! its world mass properties twice a step (in `set_translation` and when
//! rapier moved its collider after it): 16 % of the 10 000-UAV crossing's
//! instructions, 0.80 → 0.62 µs per UAV-step (BENCHMARKS.md). A body's
//! velocity is in [`Motion`], no longer in rapier.

mod alert;
mod components;
pub(crate) mod convert;
mod edits;
pub mod guide;
pub mod limits;
mod physics;
#[cfg(feature = "app")]
mod plugin;
pub mod sense;
pub mod sensor;
mod sensor_model;
#[allow(unsafe_code)]
mod simd;
#[cfg(feature = "transform")]
pub mod transform;

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;
use thiserror::Error;

pub use components::*;
pub use physics::{Actuated, Physics, Rejected};
#[cfg(feature = "app")]
pub use plugin::{PnAvoidError, PnAvoidPlugin};
#[cfg(feature = "transform")]
pub use transform::{from_y_up, to_y_up};

use crate::guidance::{DEFAULT_CONVERGENCE_TOLERANCE, GuidanceError, STANDARD_GRAVITY, Side};

/// The plugin's system sets, run in this order every step.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SimSystems {
    /// Create and remove the bodies' rapier colliders.
    Sync,
    /// Keep each UAV's [`Neighbors`] candidates from the BVH.
    Sense,
    /// Threat selection and PN guidance, in parallel.
    Guide,
    /// Integrate flight states, move the bodies.
    Actuate,
    /// The rapier step.
    Step,
    /// The new positions into the sensing table.
    Writeback,
    /// The verifier observes the new state; events into [`SimLog`]; clock.
    Record,
}

/// A schedule label for users who want a dedicated schedule
/// (`Schedule::new(PnAvoidSchedule)`); any schedule works.
#[derive(ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct PnAvoidSchedule;

/// The longest [`SimConfig::bands_every`], steps.
pub const MAX_BANDS_EVERY: u32 = 100_000;

/// Scene-wide settings (a resource). SI units and radians.
#[derive(Resource, Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Fixed time step, s (default 0.01).
    pub dt: f64,
    /// Gravity for overloads, m/s² (default standard gravity; no body is
    /// pulled by it: the rapier world has zero gravity).
    pub gravity: f64,
    /// Sensing range, m (default 5 000): bodies farther than this are not
    /// seen.
    pub sensing_range: f64,
    /// Look-ahead horizon on the time to contact with R_p, s (default 60).
    pub horizon: f64,
    /// |η| below which a manoeuvre counts as converged, rad (default 0.1°).
    pub convergence_tolerance: f64,
    /// Time constant of the turn back toward the goal, s (default 2).
    pub resume_time_constant: f64,
    /// A goal counts as reached when the UAV's path over a step passes within
    /// this distance of it, m (default 10).
    pub goal_tolerance: f64,
    /// Safety margin: the guidance avoids spheres of radius
    /// `(r_obs + r_uav)(1 + margin)` (default 0.005). The PN pass is tangent
    /// to the sphere it avoids; in discrete time it can graze it by about a
    /// millimetre (the 1 000-UAV test saw 1.4 mm at dt = 0.05 s, 100 m/s),
    /// which this margin absorbs while keeping the pass inside the
    /// verifier's tangent band (1 % of the summed radii). 0 reproduces the
    /// paper's R_p exactly.
    pub margin: f64,
    /// Query the BVH every this many steps (default 15, at least 1). A query
    /// reaches `sensing_range + 1.25 · 2 v_max · sense_every · dt + 1 m`
    /// (v_max: the fastest body), so that no body can come within
    /// `sensing_range` before the next query; in between, each step keeps
    /// the candidates within `sensing_range` at their current positions.
    /// [`Neighbors`] is thus the same as with a query every step
    /// (`tests/determinism_threads.rs` checks the states are bit-identical),
    /// unless a body accelerates beyond 1.25 v_max within the window; a
    /// newly spawned body triggers a fresh query at once. Longer windows
    /// mean fewer BVH descents but more candidates; the time-to-threat
    /// schedule makes the far ones cheap. On one core (both runs pinned
    /// side by side), 15 against 10 took 8–13 % less time per step in the
    /// 10 000-UAV crossing and sphere scenes and about the same in the
    /// 1 000-UAV crossing; 20 was 3 % faster again in the 10 000-UAV
    /// crossing but 5–8 % slower in the 1 000-UAV one (10 against 5 had
    /// been 15 % faster).
    pub sense_every: u32,
    /// How neighbours are found: through rapier's BVH (default), or by
    /// testing every body (a baseline for benchmarks; quadratic).
    pub sensing: Sensing,
    /// Skip neighbours certified threat-free for the next steps (default
    /// true; see [`guide::guide_uavs`]): the same threats, found with
    /// fewer reads. Off: every sensed body is tested every step.
    pub schedule_threats: bool,
    /// Plan each manoeuvre against every predicted threat at once
    /// (default true; see [`guide`]): a manoeuvre under way stands while its
    /// target velocity is clear of every other predicted threat, and a new
    /// one takes the first tangent (of any threat) whose target velocity is
    /// clear of every sensed body. Off: the paper's law, one threat at a
    /// time, the most imminent driving.
    pub multi_threat: bool,
    /// With [`Self::multi_threat`]: when no tangent of any threat is clear
    /// and the best one's conflict is within a full turn's time
    /// ([`crate::plan::escape_is_due`]), turn to the velocity, of this
    /// grid of turns reachable within the overload before the most
    /// imminent threat's contact, whose first conflict comes latest, if it comes later than the best tangent's
    /// ([`crate::plan::escape`]); re-chosen every step (default
    /// `Some(EscapeGrid::default())`: 6 heading and 2 climb steps each way,
    /// 65 candidates, at the current speed; with
    /// [`crate::plan::EscapeGrid::speeds`], slower speeds too for UAVs with
    /// a [`SpeedControl`]). `None`: fly the best tangent.
    pub escape: Option<crate::plan::EscapeGrid>,
    /// When rapier's collision pipeline (the BVH refit and the narrow
    /// phase) runs (default [`PhysicsStep::EveryStep`]). The plugin itself
    /// reads the BVH only when a UAV's sensing query is due; a user who
    /// does not query rapier every step can skip the rest
    /// ([`PhysicsStep::WhenSensed`]): the same candidates, the same run.
    pub physics_step: PhysicsStep,
    /// Alert levels ([`crate::plan::Alerter`], DAIDALUS's three-level
    /// shape): each UAV's [`Alert`] is written every step (default
    /// `None`: no alerting, the [`Alert`] components stay empty). It
    /// changes nothing the guidance decides.
    pub alerting: Option<crate::plan::Alerter>,
    /// Guidance bands: each UAV's [`GuidanceBands`] against the bodies it
    /// senses, at the guidance's margin and horizon, every
    /// [`SimConfig::bands_every`] steps (default `false`: the components
    /// stay empty). It changes nothing the guidance decides. About 9 µs
    /// per UAV against 20 sensed bodies (BENCHMARKS.md); every step they
    /// cost many times the step itself in dense traffic (about 14× in
    /// `crossing_flows_1000.ron`; once a second, about 1.8×).
    pub bands: bool,
    /// Steps between a UAV's band updates while [`SimConfig::bands`] is on
    /// (default 1: every step; at most [`MAX_BANDS_EVERY`]). With `k` > 1
    /// UAV `i` (its entity index) updates on the steps `s` with
    /// `(s + i) % k == 0`, so the work is spread evenly over the steps,
    /// and its [`GuidanceBands::step`] says which step's state they are of
    /// (DAIDALUS is run at the surveillance rate, typically 1 Hz: 20 steps
    /// of 0.05 s). About `1/k` of the every-step cost.
    pub bands_every: u32,
    /// Imperfect sensing ([`sensor::SensorModel`]: noise, bias, latency,
    /// detection range and probability, seeded per UAV) of what the
    /// guidance and the alerting see; the verifier keeps the truth
    /// (default `None`: perfect; a perfect model is the same).
    pub sensor: Option<sensor::SensorModel>,
}

/// When rapier's collision pipeline runs ([`SimConfig::physics_step`]).
///
/// The pipeline refits the broad-phase BVH for the colliders the actuation
/// moved and updates the narrow phase. Sensing descends the BVH only when a
/// UAV's query is due (every [`SimConfig::sense_every`] steps, or at once
/// after a body was created), and nothing else in the plugin reads rapier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PhysicsStep {
    /// At the end of every step (`Step`) and after bodies are created: the
    /// rapier world (BVH, contacts, scene queries) is current whenever a
    /// user's system reads it.
    #[default]
    EveryStep,
    /// Only at the start of a `Sense` whose query is due, for the colliders
    /// moved since (rapier accumulates them): between those steps rapier's
    /// BVH and contacts are as of the last query, the bodies' [`Motion`] and
    /// the sensing table are current. A user's system that queries rapier
    /// in between calls [`Physics::refresh`] first. The candidates, and so
    /// the run, are the same as with [`PhysicsStep::EveryStep`]
    /// (`tests/physics_step.rs`).
    WhenSensed,
}

/// The neighbour search of [`SimConfig::sensing`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Sensing {
    /// Rapier's broad-phase BVH, candidates reused for
    /// [`SimConfig::sense_every`] steps.
    #[default]
    Bvh,
    /// Every body against every UAV, every step: O(n²), for comparison.
    AllPairs,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt: 0.01,
            gravity: STANDARD_GRAVITY,
            sensing_range: 5_000.0,
            horizon: 60.0,
            convergence_tolerance: DEFAULT_CONVERGENCE_TOLERANCE,
            resume_time_constant: 2.0,
            goal_tolerance: 10.0,
            margin: 0.005,
            sense_every: 15,
            sensing: Sensing::Bvh,
            schedule_threats: true,
            multi_threat: true,
            escape: Some(crate::plan::EscapeGrid::default()),
            physics_step: PhysicsStep::EveryStep,
            alerting: None,
            bands: false,
            bands_every: 1,
            sensor: None,
        }
    }
}

/// Why a configuration or a spawned entity was rejected.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A setting or component field was non-finite or out of range.
    #[error("{what} = {value} is invalid: {expected}")]
    Invalid {
        /// Which field.
        what: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// A UAV entity has no [`Flight`] component and no velocity in its
    /// [`Motion`] to take it from.
    #[error(
        "UAV entity has no Flight component and a zero or non-finite Motion velocity to derive it from"
    )]
    MissingFlight,
    /// [`SimConfig::alerting`]'s thresholds are out of range or order.
    #[error(transparent)]
    Alerter(#[from] crate::plan::AlerterError),
}

fn check(what: &'static str, value: f64, ok: bool, expected: &'static str) -> Result<(), SimError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SimError::Invalid {
            what,
            value,
            expected,
        })
    }
}

impl SimConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), SimError> {
        check(
            "dt",
            self.dt,
            self.dt > 0.0 && self.dt <= limits::MAX_DT,
            "in (0, 10] s",
        )?;
        check(
            "gravity",
            self.gravity,
            self.gravity > 0.0 && self.gravity <= limits::MAX_GRAVITY,
            "in (0, 250] m/s²",
        )?;
        check(
            "sensing_range",
            self.sensing_range,
            self.sensing_range > 0.0 && self.sensing_range <= limits::MAX_COORDINATE,
            "in (0, 1e9] m",
        )?;
        if self.horizon.is_nan() || self.horizon <= 0.0 {
            return Err(SimError::Invalid {
                what: "horizon",
                value: self.horizon,
                expected: "> 0 s (may be infinite)",
            });
        }
        check(
            "convergence_tolerance",
            self.convergence_tolerance,
            self.convergence_tolerance > 0.0 && self.convergence_tolerance < 0.5,
            "in (0, 0.5) rad",
        )?;
        check(
            "resume_time_constant",
            self.resume_time_constant,
            self.resume_time_constant > 0.0,
            "> 0 s",
        )?;
        check(
            "goal_tolerance",
            self.goal_tolerance,
            self.goal_tolerance > 0.0,
            "> 0 m",
        )?;
        if self.bands_every == 0 || self.bands_every > MAX_BANDS_EVERY {
            return Err(SimError::Invalid {
                what: "bands_every",
                value: f64::from(self.bands_every),
                expected: "in [1, 100 000] steps",
            });
        }
        if self.sense_every == 0 {
            return Err(SimError::Invalid {
                what: "sense_every",
                value: 0.0,
                expected: ">= 1 step",
            });
        }
        check(
            "margin",
            self.margin,
            (0.0..1.0).contains(&self.margin),
            "in [0, 1)",
        )?;
        if let Some(a) = &self.alerting {
            a.validate()?;
        }
        if let Some(s) = &self.sensor {
            s.validate()?;
        }
        Ok(())
    }

    /// The scene's sensor model when it is not perfect.
    pub fn active_sensor(&self) -> Option<&sensor::SensorModel> {
        self.sensor.as_ref().filter(|s| !s.is_perfect())
    }

    /// The sensor model `uav` senses through, when it is not perfect: its
    /// own ([`Uav::sensor`]) or the scene's.
    pub fn sensor_of<'a>(&'a self, uav: &'a Uav) -> Option<&'a sensor::SensorModel> {
        match &uav.sensor {
            Some(own) => Some(&**own).filter(|s| !s.is_perfect()),
            None => self.active_sensor(),
        }
    }

    /// The pure planning layer's settings.
    pub fn plan_config(&self) -> crate::plan::PlanConfig {
        crate::plan::PlanConfig {
            margin: self.margin,
            horizon: self.horizon,
            convergence_tolerance: self.convergence_tolerance,
        }
    }
}

/// Simulation time (a resource): the step about to run and its start time.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Default)]
pub struct SimClock {
    /// Steps completed.
    pub step: u64,
    /// Time of the current state, s.
    pub time: f64,
}

/// What happened to a UAV.
#[derive(Debug, Clone, PartialEq)]
pub enum SimEventKind {
    /// A manoeuvre started against `threat`.
    ManeuverStarted {
        /// The threat.
        threat: Entity,
        /// The tangent chosen.
        side: Side,
        /// The gain N.
        gain: f64,
        /// N_min of the encounter at the start (completion-time bound), when
        /// it could be computed.
        n_min: Option<f64>,
        /// N_max (overload bound); `None` when unbounded or not computed.
        n_max: Option<f64>,
        /// |η0|, rad.
        eta0: f64,
        /// It replaced a manoeuvre against this other threat.
        replaced: Option<Entity>,
    },
    /// |η| fell to the convergence tolerance for the first time in this
    /// manoeuvre (the velocity is on the avoidance vector).
    Converged {
        /// The threat.
        threat: Entity,
    },
    /// The law stopped commanding for the first time in this manoeuvre
    /// because the straight relative line already misses R_p (|η| may
    /// still be above the tolerance: this is not convergence).
    Cleared {
        /// The threat.
        threat: Entity,
    },
    /// The manoeuvre ended.
    ManeuverEnded {
        /// The threat.
        threat: Entity,
        /// Why.
        reason: EndReason,
    },
    /// The UAV reached its goal.
    GoalReached,
    /// The UAV is inside another body's expanded radius (the verifier
    /// judges collisions; this is the guidance's own observation).
    InsideExpandedRadius {
        /// The other body.
        other: Entity,
    },
    /// A guidance computation failed; the UAV held course this step.
    Error(GuidanceError),
    /// A spawned entity was rejected (no body was created for it), or an
    /// edit of a running one failed the same checks (its body left the
    /// scene; module `edits`).
    Rejected(SimError),
    /// A change of [`SimConfig`] that cannot take effect while running
    /// (its `dt`, or a configuration that fails [`SimConfig::validate`])
    /// was undone; `entity` is `Entity::PLACEHOLDER`.
    ConfigEditRefused(SimError),
}

/// Why a manoeuvre ended ([`SimEventKind::ManeuverEnded`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EndReason {
    /// The closest approach in the manoeuvre plane is behind.
    Passed,
    /// The threat is no longer sensed or evaluated.
    Lost,
    /// A manoeuvre against another threat replaced it.
    Replaced,
    /// The UAV reached its goal.
    GoalReached,
}

impl EndReason {
    /// Lower-case snake-case name, as used in reports.
    pub fn name(self) -> &'static str {
        match self {
            EndReason::Passed => "passed",
            EndReason::Lost => "lost",
            EndReason::Replaced => "replaced",
            EndReason::GoalReached => "goal_reached",
        }
    }
}

/// One event: kept in [`SimLog`] and written as a bevy message
/// (`MessageReader<SimEvent>`) at the end of its step.
#[derive(Message, Debug, Clone, PartialEq)]
pub struct SimEvent {
    /// Step at which it happened.
    pub step: u64,
    /// Time, s.
    pub time: f64,
    /// The UAV (or rejected entity).
    pub entity: Entity,
    /// What happened.
    pub kind: SimEventKind,
}

/// Everything that happened, in step order and, within a step, in entity
/// order (a resource): what the CLI reports from. Users may clear it, or
/// set `keep` to false and read the events as messages instead
/// (`MessageReader<SimEvent>`), so that a long run's memory stays bounded.
///
/// The messages: each step's events are written as [`SimEvent`] messages
/// at its end (`Record`). With [`install`], the plugin updates
/// `Messages<SimEvent>` at the start of each step, so a reader in the same
/// schedule sees every event once and a message lives for two steps; with
/// the `bevy_app` plugin, the app's message update does it (per frame,
/// after a fixed tick), as for any message.
#[derive(Resource, Debug, Clone, PartialEq)]
pub struct SimLog {
    /// The events.
    pub events: Vec<SimEvent>,
    /// Whether events are kept in `events` (default true).
    pub keep: bool,
}

impl Default for SimLog {
    fn default() -> Self {
        Self {
            events: Vec::new(),
            keep: true,
        }
    }
}

/// The events of the step under way, until `Record` moves them into the
/// log and the messages (a resource).
#[derive(Resource, Debug, Default)]
pub(crate) struct PendingEvents(pub(crate) Vec<SimEvent>);

/// The verifier's state in the ECS (a resource): switch it off with
/// `enabled = false`; read its records with [`Verification::encounters`]
/// (the verifier's own [`crate::verify::Verifier::records`] keys the bodies
/// by `Entity::to_bits`: it is independent of bevy).
#[derive(Resource, Debug, Clone)]
pub struct Verification {
    /// Whether it observes each step (default true).
    pub enabled: bool,
    /// The verifier.
    pub verifier: crate::verify::Verifier,
}

impl Default for Verification {
    fn default() -> Self {
        Self {
            enabled: true,
            verifier: crate::verify::Verifier::new(crate::verify::VerifyConfig::default()),
        }
    }
}

impl Verification {
    /// Every encounter so far, ordered by (uav, other), with its bodies as
    /// entities. A body spawned by [`crate::scene::Scene::spawn`] carries
    /// its scene name as a bevy [`bevy_ecs::name::Name`].
    pub fn encounters(&self) -> Vec<Encounter> {
        self.verifier
            .records()
            .into_iter()
            .map(|record| Encounter {
                uav: Entity::from_bits(record.uav),
                other: Entity::from_bits(record.other),
                record,
            })
            .collect()
    }
}

/// One encounter the verifier recorded ([`Verification::encounters`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encounter {
    /// The UAV (for a UAV pair, the one of lower entity bits).
    pub uav: Entity,
    /// The other body.
    pub other: Entity,
    /// The record: distances, times, contact and verdict.
    pub record: crate::verify::EncounterRecord,
}

/// Every live body's centre, velocity and radius (nothing of the guidance),
/// as the verifier sees them.
#[allow(clippy::type_complexity)]
fn verifier_samples(
    q: &Query<(Entity, &Motion, Option<&Uav>, Option<&Obstacle>), With<PhysicsHandle>>,
    buffer: &mut Vec<crate::verify::BodySample>,
) {
    buffer.clear();
    for (e, m, u, o) in q {
        let (radius, is_uav) = match (u, o) {
            (Some(u), _) => (u.radius, true),
            (None, Some(o)) => (o.radius, false),
            (None, None) => continue,
        };
        buffer.push(crate::verify::BodySample {
            id: e.to_bits(),
            position: m.position,
            velocity: m.velocity,
            radius,
            is_uav,
        });
    }
}

/// Feeds the verifier the state after this step.
#[allow(clippy::type_complexity)]
fn verify_step(
    clock: Res<SimClock>,
    cfg: Res<SimConfig>,
    mut verification: ResMut<Verification>,
    q: Query<(Entity, &Motion, Option<&Uav>, Option<&Obstacle>), With<PhysicsHandle>>,
    mut buffer: Local<Vec<crate::verify::BodySample>>,
) {
    if !verification.enabled {
        return;
    }
    verifier_samples(&q, &mut buffer);
    let t = (clock.step + 1) as f64 * cfg.dt;
    verification.verifier.observe(t, &buffer);
}

/// Feeds the verifier the state before this step when bodies were created
/// in it (the first step included): their start is a sample, so the
/// verifier sweeps their first interval like every other. Without it a
/// body passing through another within its first step was a clear miss.
/// The bodies already there are at the place of the last sample, so they
/// only get a zero-length interval. Bodies were created when the physics'
/// insertion count moved (one comparison a step, no scan of the bodies).
#[allow(clippy::type_complexity)]
fn verify_spawned(
    clock: Res<SimClock>,
    physics: Res<Physics>,
    mut verification: ResMut<Verification>,
    q: Query<(Entity, &Motion, Option<&Uav>, Option<&Obstacle>), With<PhysicsHandle>>,
    mut seen: Local<u64>,
    mut buffer: Local<Vec<crate::verify::BodySample>>,
) {
    let created = std::mem::replace(&mut *seen, physics.generation) != physics.generation;
    if !verification.enabled || !created {
        return;
    }
    verifier_samples(&q, &mut buffer);
    verification.verifier.observe(clock.time, &buffer);
}

/// Installs the plugin: inserts the resources ([`SimConfig`], [`SimClock`],
/// [`SimLog`], [`Physics`], [`Verification`]) into `world` and adds the systems, in the
/// [`SimSystems`] sets, to `schedule`. Run the schedule once per fixed step.
///
/// Also makes sure bevy's `ComputeTaskPool` exists, so that the parallel
/// systems work under any executor (with one worker thread they run
/// serially, on the calling thread).
pub fn install(
    world: &mut World,
    schedule: &mut Schedule,
    config: SimConfig,
) -> Result<(), SimError> {
    config.validate()?;
    insert_resources(world, config);
    add_systems(schedule);
    schedule.add_systems(
        update_messages
            .before(edits::guard_config)
            .in_set(SimSystems::Sync),
    );
    Ok(())
}

/// The resources of [`install`], for a configuration already validated.
fn insert_resources(world: &mut World, config: SimConfig) {
    bevy_tasks::ComputeTaskPool::get_or_init(bevy_tasks::TaskPool::default);
    world.insert_resource(Physics::new(config.dt));
    world.insert_resource(edits::GoodConfig(config.clone()));
    world.insert_resource(config);
    world.insert_resource(SimClock::default());
    world.insert_resource(SimLog::default());
    world.insert_resource(PendingEvents::default());
    world.init_resource::<Messages<SimEvent>>();
    world.insert_resource(Verification::default());
    world.insert_resource(physics::Actuated::default());
}

/// The systems of [`install`], in the [`SimSystems`] sets, added to
/// `schedule` beside whatever it already holds.
fn add_systems(schedule: &mut Schedule) {
    schedule.configure_sets(
        (
            SimSystems::Sync,
            SimSystems::Sense,
            SimSystems::Guide,
            SimSystems::Actuate,
            SimSystems::Step,
            SimSystems::Writeback,
            SimSystems::Record,
        )
            .chain(),
    );
    schedule.add_systems((
        (
            edits::guard_config,
            physics::remove_despawned,
            edits::apply_body_edits,
            physics::create_bodies,
            verify_spawned,
        )
            .chain()
            .in_set(SimSystems::Sync),
        (physics::refresh_for_sensing, sense::sense_neighbors)
            .chain()
            .in_set(SimSystems::Sense),
        (guide::guide_uavs, alert::assess_alerts)
            .chain()
            .in_set(SimSystems::Guide),
        (physics::actuate_uavs, physics::actuate_obstacles)
            .chain()
            .in_set(SimSystems::Actuate),
        physics::step_physics.in_set(SimSystems::Step),
        physics::write_back.in_set(SimSystems::Writeback),
        (verify_step, record).chain().in_set(SimSystems::Record),
    ));
    #[cfg(feature = "transform")]
    schedule.add_systems(transform::sync_transforms.in_set(SimSystems::Record));
}

/// Moves this step's events into the log and the messages (the guidance's
/// in entity order, after those of `Sync`) and advances the clock.
fn record(
    mut clock: ResMut<SimClock>,
    mut log: ResMut<SimLog>,
    mut pending: ResMut<PendingEvents>,
    mut messages: Option<ResMut<Messages<SimEvent>>>,
    cfg: Res<SimConfig>,
    mut q: Query<(Entity, &mut Guidance)>,
) {
    let pending = &mut pending.0;
    let start = pending.len();
    for (entity, mut g) in &mut q {
        if g.events.is_empty() {
            continue;
        }
        let (step, time) = (clock.step, clock.time);
        for kind in g.events.drain(..) {
            pending.push(SimEvent {
                step,
                time,
                entity,
                kind,
            });
        }
    }
    pending[start..].sort_by_key(|e| e.entity.to_bits());
    if let Some(m) = messages.as_mut() {
        m.write_batch(pending.iter().cloned());
    }
    if log.keep {
        log.events.append(pending);
    } else {
        pending.clear();
    }
    clock.step += 1;
    clock.time = clock.step as f64 * cfg.dt;
}

/// Advances `Messages<SimEvent>` by a step (with [`install`]; the
/// `bevy_app` plugin leaves it to the app).
fn update_messages(messages: Option<ResMut<Messages<SimEvent>>>) {
    if let Some(mut m) = messages {
        m.update();
    }
}
