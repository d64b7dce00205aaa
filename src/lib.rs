//! Multi-body UAV flight scenes on bevy_ecs: many UAVs avoid moving
//! obstacles and each other with a 3-D collision-cone check and
//! proportional navigation (PN) onto the tangent of the expanded obstacle
//! sphere, the navigation gain bounded by the avoidance completion time and
//! the UAV's maximum overload; an independent verifier certifies every
//! encounter.
//!
//! # Layers
//!
//! | module | what | depends on |
//! |---|---|---|
//! | [`guidance`] | the paper's law for one UAV and one body: cone check, avoidance vector, PN command, gain bounds, integration | nalgebra |
//! | [`plan`] | the rules beyond the paper for many bodies: threat choice, plan search, holding, UAV-pair sides, gain policy | `guidance` |
//! | [`sim`] | the bevy_ecs plugin: components, systems, rapier broad phase, runtime edits, events | `guidance`, `plan`, `verify` |
//! | [`verify`] | the independent verifier (parry shape casts on every sampled interval) | parry (through rapier), glam |
//! | [`scene`] | scene files (RON): schema, validation, spawning | `sim` |
//! | [`run`] | running a scene to its end into a [`run::Summary`] | `scene`, `sim` |
//! | [`report`], [`sweep`] | the CLI's reports and figures; Monte Carlo sweeps | `run`, `scene`, `guidance` |
//!
//! `guidance` and `plan` are pure functions over plain types; `verify`
//! depends on neither, so that its verdicts do not share a bug with the
//! guidance. Units are SI and angles radians everywhere in the API;
//! degrees appear only in scene files, the CLI and reports.
//!
//! # Embedding the plugin
//!
//! [`sim::install`] adds the resources and systems to a world and a
//! schedule; each run of the schedule is one step of [`sim::SimConfig::dt`].
//! A UAV is a [`sim::Uav`] with a [`sim::Flight`] (speed, heading ψ,
//! flight-path angle φ) and a [`sim::Motion`] (position, velocity); an
//! obstacle an [`sim::Obstacle`] with a `Motion`.
//!
//! ```
//! use bevy_ecs::prelude::*;
//! use pn_avoid::prelude::*;
//!
//! let mut world = World::new();
//! let mut schedule = Schedule::default();
//! install(&mut world, &mut schedule, SimConfig { dt: 0.05, ..Default::default() }).unwrap();
//! let uav = world
//!     .spawn(UavBundle::new(
//!         Uav::default().with_radius(5.0).with_goal(DVec3::new(4_000.0, 0.0, 0.0)),
//!         DVec3::ZERO,
//!         Flight { speed: 100.0, heading: 0.0, flight_path: 0.0 },
//!     ))
//!     .id();
//! // a UAV spawned with only a velocity takes its flight state from it
//! world.spawn((
//!     Uav::default().with_radius(5.0),
//!     Motion { position: DVec3::new(4_000.0, 300.0, 0.0), velocity: DVec3::new(-80.0, 0.0, 0.0) },
//! ));
//! world.spawn(ObstacleBundle::new(Obstacle::still(100.0), DVec3::new(2_000.0, 10.0, 0.0)));
//! for _ in 0..400 {
//!     schedule.run(&mut world);
//! }
//! // the guidance's events, and the verifier's certificate of each encounter
//! let log = world.resource::<SimLog>();
//! assert!(log.events.iter().any(|e| e.entity == uav
//!     && matches!(e.kind, SimEventKind::ManeuverStarted { .. })));
//! for e in world.resource::<Verification>().encounters() {
//!     assert!(e.record.min_clearance > 0.0, "{e:?}");
//! }
//! ```
//!
//! In a `bevy_app` app, [`sim::PnAvoidPlugin`] (feature `app`) does the same
//! in `FixedUpdate` and ties bevy's fixed timestep to `dt`. Events are also
//! bevy messages (`MessageReader<SimEvent>`). Feature `transform` copies
//! each body's `Motion` into its `Transform` (Y-up) for rendering.
//!
//! # Features
//!
//! - `cli` (default): the `pn-avoid` command line (clap, indicatif), with `plots`;
//! - `plots`: PNG figures of a run ([`report`]'s plots, plotters);
//! - `parallel` (default): bevy's multi-threaded executor; the results are
//!   the same without it;
//! - `app`: the `bevy_app` plugin;
//! - `transform`: the `Transform` sync.
//!
//! A library user takes `default-features = false` and the features it
//! needs.

#![warn(missing_docs)]
// `unsafe` only in `sim::simd` (one SIMD compare, one prefetch hint)
#![deny(unsafe_code)]

pub mod guidance;
pub mod plan;
pub mod report;
pub mod run;
pub mod scene;
pub mod sim;
pub mod sweep;
pub mod verify;

/// The vector type of the `sim`, `verify` and `scene` APIs (glam's, the one
/// bevy uses).
pub use glam;

/// What an embedder needs: `use pn_avoid::prelude::*;`.
pub mod prelude {
    pub use glam::DVec3;

    pub use crate::scene::Scene;
    pub use crate::sim::{
        Encounter, Flight, GainPolicy, Guidance, Mode, Motion, Neighbors, Obstacle, ObstacleBundle,
        ObstaclePath, Rejected, Sensing, SimClock, SimConfig, SimError, SimEvent, SimEventKind,
        SimLog, SimSystems, SpeedControl, Uav, UavBundle, Verification, install,
    };
    #[cfg(feature = "app")]
    pub use crate::sim::{PnAvoidError, PnAvoidPlugin};
    pub use crate::verify::{EncounterRecord, Verdict};
}
