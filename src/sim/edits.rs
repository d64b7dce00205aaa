//! Edits of a running scene, applied at the start of each step (`Sync`,
//! before anything reads them), so that the guidance, the sensing, rapier
//! and the verifier judge the same bodies:
//!
//! - a changed [`Uav`] or [`Obstacle`] of a body already in the scene is
//!   checked as at spawn; its new radius goes into its collider and its
//!   sensing entry (before, the verifier read the new radius while the
//!   sensing kept the old one). Every other field is read each step and
//!   takes effect at once. An edit that fails the check removes the body
//!   from the scene: [`SimEventKind::Rejected`], the entity marked, no
//!   longer sensed or stepped;
//! - removing `Uav` or `Obstacle` from an entity (without despawning it)
//!   removes its body, as despawning does;
//! - removing a flying UAV's [`Flight`] gives it the flight state of its
//!   current velocity, as at spawn (it keeps flying as it was);
//! - [`SimConfig`]: every field takes effect at the next step (the threat
//!   schedule's certificates are voided) except `dt`, which the clock, the
//!   rapier world and the bodies' integration share: a changed `dt` (0.70 s
//!   became 7.50 s in one step before) and a configuration that fails
//!   [`SimConfig::validate`] are undone, with
//!   [`SimEventKind::ConfigEditRefused`].

use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;

use super::components::{Flight, Motion, Obstacle, PhysicsHandle, Uav};
use super::physics::{Physics, Rejected, validate_obstacle, validate_uav};
use super::{PendingEvents, SimClock, SimConfig, SimError, SimEvent, SimEventKind};

/// The bodies [`apply_body_edits`] looks at.
#[derive(SystemParam)]
#[allow(clippy::type_complexity)]
pub(crate) struct Edited<'w, 's> {
    /// Every UAV or obstacle.
    bodies: Query<'w, 's, (), Or<(With<Uav>, With<Obstacle>)>>,
    /// UAVs in the scene without a flight state.
    flightless: Query<'w, 's, &'static Motion, (With<Uav>, With<PhysicsHandle>, Without<Flight>)>,
    /// Changed UAVs in the scene.
    uavs: Query<
        'w,
        's,
        (
            Entity,
            &'static Uav,
            Option<&'static Flight>,
            &'static Motion,
        ),
        (Changed<Uav>, With<PhysicsHandle>),
    >,
    /// Changed obstacles in the scene.
    obstacles: Query<
        'w,
        's,
        (Entity, &'static Obstacle, &'static Motion),
        (Changed<Obstacle>, With<PhysicsHandle>, Without<Uav>),
    >,
}

/// Applies the edits of bodies already in the scene.
pub(crate) fn apply_body_edits(
    mut commands: Commands,
    mut physics: ResMut<Physics>,
    (clock, mut pending): (Res<SimClock>, ResMut<PendingEvents>),
    (mut removed_uav, mut removed_obstacle, mut removed_flight): (
        RemovedComponents<Uav>,
        RemovedComponents<Obstacle>,
        RemovedComponents<Flight>,
    ),
    edited: Edited,
) {
    let Edited {
        bodies,
        flightless,
        uavs,
        obstacles,
    } = edited;
    let mut stalled = Vec::new();
    for entity in removed_flight.read() {
        if let Ok(motion) = flightless.get(entity) {
            match Flight::from_velocity(motion.velocity) {
                Some(f) => {
                    commands.entity(entity).insert(f);
                }
                None => stalled.push(entity),
            }
        }
    }
    let mut leave = |entity: Entity, e: Option<SimError>, physics: &mut Physics| {
        physics.remove(entity);
        if let Ok(mut c) = commands.get_entity(entity) {
            c.remove::<PhysicsHandle>();
            if e.is_some() {
                c.insert(Rejected);
            }
        }
        if let Some(e) = e {
            pending.0.push(SimEvent {
                step: clock.step,
                time: clock.time,
                entity,
                kind: SimEventKind::Rejected(e),
            });
        }
    };
    for entity in removed_uav.read().chain(removed_obstacle.read()) {
        // (despawned entities are handled by `remove_despawned`; an entity
        // that is still a body of the other kind keeps its body)
        if !bodies.contains(entity) {
            leave(entity, None, &mut physics);
        }
    }
    for entity in stalled {
        leave(entity, Some(SimError::MissingFlight), &mut physics);
    }
    for (entity, uav, flight, motion) in &uavs {
        match validate_uav(uav, flight, motion) {
            Ok(()) => {
                physics.set_radius(entity, uav.radius);
                physics.set_avoids(entity, uav.avoids);
            }
            Err(e) => leave(entity, Some(e), &mut physics),
        }
    }
    for (entity, obstacle, motion) in &obstacles {
        match validate_obstacle(obstacle, motion) {
            Ok(()) => physics.set_radius(entity, obstacle.radius),
            Err(e) => leave(entity, Some(e), &mut physics),
        }
    }
}

/// The configuration last known good: the installed one, then every
/// accepted edit (a resource).
#[derive(Resource, Debug, Clone)]
pub(crate) struct GoodConfig(pub(crate) SimConfig);

/// Undoes a change of [`SimConfig`] that cannot take effect while running.
pub(crate) fn guard_config(
    mut cfg: ResMut<SimConfig>,
    clock: Res<SimClock>,
    mut pending: ResMut<PendingEvents>,
    mut good: ResMut<GoodConfig>,
) {
    if !cfg.is_changed() || *cfg == good.0 {
        return;
    }
    let refused = if cfg.dt != good.0.dt {
        Some(SimError::Invalid {
            what: "SimConfig dt (fixed once installed)",
            value: cfg.dt,
            expected: "the dt the plugin was installed with",
        })
    } else {
        cfg.validate().err()
    };
    match refused {
        None => good.0 = cfg.clone(),
        Some(e) => {
            *cfg = good.0.clone();
            pending.0.push(SimEvent {
                step: clock.step,
                time: clock.time,
                entity: Entity::PLACEHOLDER,
                kind: SimEventKind::ConfigEditRefused(e),
            });
        }
    }
}
