//! The rules pn-avoid adds to the paper for many UAVs, as pure functions
//! over plain types (no ECS, no rapier): they depend on
//! [`crate::guidance`] only and are unit-tested without a `World`. The
//! plugin (`sim::guide`) evaluates the threats and calls these.
//!
//! Entry points:
//! - [`Body`] (a sensed body; [`PlainBody`] as data), [`Own`] (the UAV that
//!   plans, with its [`Maneuver`] under way), [`PlanConfig`] (checked by
//!   [`PlanConfig::validate`]), [`Threat`];
//! - [`plan_maneuver`]: the tangent, of any threat, a new manoeuvre
//!   steers to ([`Plan`]); [`escape`]: the reachable velocity whose first
//!   conflict comes latest, when no tangent is clear; [`plan_holds`]: whether the manoeuvre under way stands;
//!   [`choose_side`]: the single-threat rule's side;
//! - [`pair_side`], [`cancelling_pair_fix`], [`reciprocal_side`] and
//!   [`pair_mirror`]: how two UAVs avoiding each other agree on their
//!   sides;
//! - [`bands`] (and [`heading_bands`], [`flight_path_bands`],
//!   [`speed_bands`]): the conflict-free intervals of heading, flight-path
//!   angle and speed, exactly from the collision cone (DAIDALUS's
//!   guidance bands), with the same conflict test as the escape;
//! - [`Alerter`] ([`AlertLevel`]): DAIDALUS's three-level alerter on the
//!   same conflict test, or against UAVs on a well-clear [`Cylinder`]; [`alert_bands`]: the bands labelled with the
//!   level each reaches, and recovery bands when none is below corrective;
//! - [`gain_for`] with [`GainPolicy`]: the navigation gain a new
//!   manoeuvre flies, from the encounter's bounds.
//!
//! Work per decision is bounded: at most 4 options per threat, each tested
//! against every body the UAV tracks, and the plugin keeps at most
//! `sim::sense::MAX_TRACKED` (1 024) bodies per UAV — at most 4 096
//! candidates × 1 024 bodies per decision, whatever the scene; the
//! escape adds at most [`EscapeGrid::candidates`] (65 by default, at most
//! 129 × 33 × 9 = 38 313 with 8 slower speeds, the scene's validated
//! bound) × 1 024.

mod alert;
mod alert_bands;
mod bands;
mod body;
mod cylinder;
mod escape;
mod gain;
mod pair;
mod search;

pub use alert::{
    AlertLevel, AlertThreshold, Alerter, AlerterError, BodyAlert, MAX_ALERTING_TIME,
    PREVENTIVE_VERTICAL_RATIO,
};
pub use alert_bands::{AlertBands, LevelBand, LevelBands, alert_bands};
pub use bands::{Band, Bands, bands, flight_path_bands, heading_bands, speed_bands};
pub use body::{Body, Maneuver, Own, PlainBody, PlanConfig, PlanConfigError, Threat};
pub use cylinder::{Cylinder, MAX_CYLINDER_SIZE};
pub use escape::{Escape, EscapeGrid, SpeedChange, escape, escape_is_due};
pub use gain::{GainPolicy, gain_for};
pub use pair::{cancelling_pair_fix, pair_mirror, pair_side, reciprocal_side};
pub use search::{
    PLAN_HYSTERESIS, Plan, choose_side, conflict_time, plan_holds, plan_maneuver, reachable,
    target_velocity, turned_rel_velocity,
};
