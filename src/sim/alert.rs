//! The alert stage ([`SimConfig::alerting`]): every UAV's alert level
//! against each body it senses and overall ([`Alert`]), from the state at
//! the start of the step — what the guidance saw — with the pure
//! [`crate::plan::Alerter`], through the same sensor model
//! ([`SimConfig::sensor`]). It reads and decides nothing the guidance
//! uses: a run with alerting on flies exactly as one without.

use bevy_ecs::prelude::*;

use super::components::{Alert, AlertAgainst, Flight, Guidance, Mode, Motion, Neighbors, Uav};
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

/// Writes each UAV's [`Alert`] (in parallel; each UAV writes only its
/// own); clears them when alerting is off.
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
        ),
        Without<super::Rejected>,
    >,
) {
    let Some(alerter) = cfg.alerting else {
        for (.., mut a) in &mut q {
            if a.level != AlertLevel::None || !a.against.is_empty() {
                a.level = AlertLevel::None;
                a.against.clear();
            }
        }
        return;
    };
    let (physics, cfg) = (&*physics, &*cfg);
    let plan_cfg = cfg.plan_config();
    let step = clock.step;
    q.par_iter_mut().for_each_init(
        Scratch::default,
        |sc, (me, uav, flight, motion, nb, g, mut alert)| {
            let alert = &mut *alert;
            alert.level = AlertLevel::None;
            alert.against.clear();
            if g.mode == Mode::Arrived {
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
            alert.level = alerter.alerts(&own, &sc.bodies, &plan_cfg, &mut sc.alerts);
            alert.against.extend(sc.alerts.iter().map(|b| AlertAgainst {
                entity: sc.bodies[b.index].entity,
                level: b.level,
                time_to_loss: b.time_to_loss,
            }));
        },
    );
}
