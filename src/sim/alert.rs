//! The alert stage ([`SimConfig::alerting`], [`SimConfig::bands`]):
//! every UAV's alert level against each body it senses and overall
//! ([`Alert`]) and its guidance bands ([`GuidanceBands`]), from the state
//! at the start of the step — what the guidance saw — with the pure
//! [`crate::plan::Alerter`] and [`crate::plan::bands`], through the same
//! sensor model ([`SimConfig::sensor`]); the sensed bodies are gathered
//! once for both. It reads and decides nothing the guidance uses: a run
//! with alerting or bands on flies exactly as one without.

use bevy_ecs::prelude::*;

use super::components::{
    Alert, AlertAgainst, Flight, Guidance, GuidanceBands, Mode, Motion, Neighbors, Uav,
};
use super::convert::to_na;
use super::{Physics, SimConfig};
use crate::guidance::{OverloadLimit, UavState};
use crate::plan::{AlertLevel, Own};

/// Per-thread buffers.
#[derive(Default)]
struct Scratch {
    bodies: Vec<super::Neighbor>,
    alerts: Vec<crate::plan::BodyAlert>,
}

/// Writes each UAV's [`Alert`] and [`GuidanceBands`] (in parallel; each
/// UAV writes only its own); clears them when they are off.
#[allow(clippy::type_complexity)]
pub fn assess_alerts(
    physics: Res<Physics>,
    cfg: Res<SimConfig>,
    clock: Res<super::SimClock>,
    mut q: Query<
        (
            Entity,
            &Uav,
            &Flight,
            &Motion,
            &Neighbors,
            &Guidance,
            &mut Alert,
            &mut GuidanceBands,
        ),
        Without<super::Rejected>,
    >,
) {
    let clear_alert = |a: &mut Mut<Alert>| {
        if a.level != AlertLevel::None || !a.against.is_empty() {
            a.level = AlertLevel::None;
            a.against.clear();
        }
    };
    let clear_bands = |b: &mut Mut<GuidanceBands>| {
        if **b != GuidanceBands::default() {
            **b = GuidanceBands::default();
        }
    };
    if cfg.alerting.is_none() && !cfg.bands {
        for (.., mut a, mut b) in &mut q {
            clear_alert(&mut a);
            clear_bands(&mut b);
        }
        return;
    }
    let (physics, cfg) = (&*physics, &*cfg);
    let plan_cfg = cfg.plan_config();
    let step = clock.step;
    q.par_iter_mut().for_each_init(
        Scratch::default,
        |sc, (me, uav, flight, motion, nb, g, mut alert, mut bands)| {
            if g.mode == Mode::Arrived || cfg.alerting.is_none() {
                clear_alert(&mut alert);
            }
            if g.mode == Mode::Arrived || !cfg.bands {
                clear_bands(&mut bands);
            }
            if g.mode == Mode::Arrived {
                return;
            }
            // this UAV's turn for its bands (every step with 1)
            let bands_due = cfg.bands
                && (step + u64::from(me.index_u32())).is_multiple_of(u64::from(cfg.bands_every));
            if cfg.alerting.is_none() && !bands_due {
                return;
            }
            sc.bodies.clear();
            super::sensor::sensed_bodies(
                cfg.sensor_of(uav),
                &super::sensor::Observer {
                    me,
                    position: motion.position,
                    step,
                    dt: cfg.dt,
                },
                nb,
                physics,
                cfg.sensing_range,
                &mut sc.bodies,
            );
            let state = UavState::new(
                to_na(motion.position),
                flight.speed,
                flight.heading,
                flight.flight_path,
            );
            let own = Own {
                id: me.to_bits(),
                state,
                velocity: to_na(motion.velocity),
                radius: uav.radius,
                limit: OverloadLimit::new(uav.max_overload).with_gravity(cfg.gravity),
                maneuver: None,
            };
            if let Some(alerter) = cfg.alerting {
                let alert = &mut *alert;
                alert.level = alerter.alerts(&own, &sc.bodies, &plan_cfg, &mut sc.alerts);
                alert.against.clear();
                alert.against.extend(sc.alerts.iter().map(|b| AlertAgainst {
                    entity: sc.bodies[b.index].entity,
                    level: b.level,
                    time_to_loss: b.time_to_loss,
                }));
            }
            if bands_due {
                *bands = GuidanceBands {
                    bands: crate::plan::bands(
                        &own,
                        &sc.bodies,
                        &plan_cfg,
                        uav.min_speed,
                        uav.max_speed,
                    ),
                    step,
                };
            }
        },
    );
}
