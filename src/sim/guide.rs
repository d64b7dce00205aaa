//! Sensing and guidance for every UAV, every step: the ECS glue. The
//! rules that decide beyond the paper's law are pure functions in
//! [`crate::plan`]; this module evaluates the threats (with the schedule)
//! and applies the decision.
//!
//! # Threat selection
//!
//! Every step, for every UAV, each sensed body (obstacle or other UAV, with
//! R_p = (its radius + the UAV's)(1 + [`SimConfig::margin`])) goes through the guidance core's cone check
//! with the look-ahead [`SimConfig::horizon`]. The bodies it predicts a
//! collision with (exact 3-D test, contact with R_p within the horizon) are
//! the *threats*; the most imminent is the one with the smallest time to
//! closest approach (ties: lower entity index).
//!
//! * A manoeuvre stays latched on its threat, plane and side until it ends
//!   (the tangent point is passed, [`crate::guidance::maneuver`]) or its
//!   threat is no longer sensed — even while the velocity sits on the cone's
//!   edge, where the cone test itself flickers.
//! * **Several threats** ([`SimConfig::multi_threat`], default on). A
//!   manoeuvre's *target velocity* is the UAV velocity its tangent asks for
//!   (the relative velocity turned onto the tangent, plus the threat's
//!   velocity). While the UAV still turns toward it, the manoeuvre stands as
//!   long as that target is clear of every other predicted threat (at
//!   [`crate::plan::PLAN_HYSTERESIS`] × R_p); once the velocity is on or outside the
//!   tangent, any other predicted threat is a conflict. On a conflict, or
//!   when no manoeuvre is under way, the new plan is the first tangent —
//!   the most imminent threat's first, then every other threat's, each in
//!   order of needed change — whose target is clear of every sensed body
//!   at R_p; when none is, the one whose first conflict comes latest
//!   ([`crate::plan::plan_maneuver`]). Tangents the UAV can still reach
//!   in time (the paper's gain bounds feasible, [`crate::plan::reachable`])
//!   are ranked before all others. Found by the sphere scene: under the single-threat
//!   rules alone a UAV among hundreds of threats switched to whichever was
//!   most imminent every step or two and never turned far enough for any
//!   (`scenes/sphere_1000.ron`: 2 608 collisions, 1 with the plan search).
//! * Single-threat rules (the paper's law; all of it with `multi_threat`
//!   off, else only when no threat has a tangent): with no manoeuvre under way the most imminent threat starts one;
//!   it is replaced when another threat is predicted whose closest approach
//!   comes before the current threat's, or whenever another threat is
//!   predicted while the current one is already handled (its manoeuvre is
//!   `Tracking` or `Clear`). Without the second rule a UAV gliding along
//!   one threat's tangent ignores a second, later threat until the first is
//!   passed (found by the 1 000-UAV test). Against an obstacle the side is
//!   the first tangent, in order of needed change, whose resulting velocity
//!   is clear of every other sensed body (else the side already turned to).
//! * **UAV pairs agree on their sides** ([`crate::plan::pair_side`]): both must turn their
//!   common relative velocity the same way — the same horizontal side,
//!   opposite vertical sides. Each UAV announces its manoeuvre
//!   ([`super::Neighbor::intent`], like TCAS coordinating its resolution
//!   senses); a UAV starting against one that already avoids it takes the
//!   matching side; two starting in the same step both compute the lower
//!   entity's choice from the same inputs; and a pair found on cancelling
//!   sides is fixed by the higher entity. Against another UAV, the plan
//!   search above offers only that agreed side for the most imminent
//!   threat.
//!
//! What is guaranteed: against one threat at a time, everything the guidance
//! core guarantees (N inside its bounds: the pass stays outside R_p, no
//! saturation), for constant-velocity threats seen early enough. What is
//! not: with several threats whose manoeuvres conflict, or threats that
//! appear inside the completion-time horizon, or other UAVs that manoeuvre
//! themselves (each treats the others as constant-velocity bodies), the law
//! is a heuristic — the verifier, not this module, says what happened.
//!
//! Symmetric head-on encounters between UAVs resolve by the tie rule: both
//! see the same needed change left and right, both pick right, and they
//! separate; no deadlock and no mirrored turns into each other.

use bevy_ecs::change_detection::{ContiguousMut, DetectChanges, Tick};
use bevy_ecs::prelude::*;

use super::components::{
    DUE_NEVER, DUE_REBASE, Flight, Guidance, Mode, Motion, Neighbor, Neighbors, Uav,
};
use super::simd::{DUE_BLOCK, due_mask, prefetch};
use super::{Physics, SimConfig};

/// Runs the guidance of every UAV, in parallel, on the bodies it senses
/// ([`Neighbors::sensed`], read in place into a per-thread buffer that
/// stays in cache). Each UAV reads only its own components and the sensing
/// table (not written before `Writeback`), and writes only its own
/// [`Guidance`] and [`Neighbors`], so the result is the same whatever the
/// thread count.
///
/// **Time-to-threat schedule.** A neighbour the cheap cone test clears gets
/// a certificate ([`crate::guidance::cone::collision_impossible_within`])
/// for the longest of 1, 2, 4, …, 32 steps in which no motion
/// within the acceleration bound can make it a predicted threat, and it is
/// not read again until then; a candidate beyond the sensing range is not
/// read until it could be within it. The bound is per body 1.25 × the
/// largest UAV's normal overload × g; between two bodies twice that, or
/// once while the UAV itself keeps its velocity: a UAV whose velocity did
/// not change since its last guidance (bit for bit: a cruising UAV's)
/// certifies against the neighbour's acceleration alone, and the first
/// step its velocity differs voids those certificates (in the 10 000-UAV
/// crossing, 95 % of the UAVs cruise, and their certificates last about
/// twice as long). (The overload limits only the normal part
/// of a command; a saturated PN command can also change the speed, which
/// took the total 0.1–0.6 % beyond the normal limit in the crossing flows —
/// hence the 1.25.) `Writeback` checks every
/// body's velocity change against that bound; one that exceeds it (an
/// obstacle turning at a waypoint, a speed change beyond the overload)
/// voids every certificate, as do a changed [`SimConfig`] and a UAV whose
/// [`Flight`] was changed from outside. The current threat is evaluated
/// every step. So the guidance sees exactly the threats it would see
/// testing every neighbour every step (`tests/threat_schedule.rs` checks
/// bit-identical states); the bodies it did not read are read when a
/// manoeuvre picks its side or a turn back to the goal is checked.
#[allow(clippy::type_complexity)]
pub fn guide_uavs(
    physics: Res<Physics>,
    cfg: Res<SimConfig>,
    clock: Res<super::SimClock>,
    actuated: Option<Res<super::Actuated>>,
    ticks: bevy_ecs::system::SystemChangeTick,
    // (a UAV rejected at spawn or by an edit has no body: it is not
    // guided, whatever candidates it last had)
    mut q: Query<
        (
            Entity,
            &Uav,
            Ref<Flight>,
            &Motion,
            &mut Neighbors,
            &mut Guidance,
        ),
        Without<super::Rejected>,
    >,
) {
    let cfg_changed = cfg.is_changed();
    let cfg = &*cfg;
    let physics = &*physics;
    let step = clock.step;
    let epoch = physics.accel_epoch;
    let actuated = actuated.map(|a| a.0);
    let schedule = cfg.schedule_threats && cfg.sensing == super::Sensing::Bvh;
    let this_run = ticks.this_run();
    // one UAV: its components, and the tick its flight state last changed
    #[allow(clippy::too_many_arguments)]
    let guide = |sc: &mut Scratch,
                 me: Entity,
                 uav: &Uav,
                 flight: &Flight,
                 flight_changed: Tick,
                 motion: &Motion,
                 nb: &mut Neighbors,
                 g: &mut Guidance| {
        let Scratch {
            eval,
            slots,
            certified,
            all,
        } = sc;
        eval.clear();
        if g.mode == Mode::Arrived || !uav.avoids {
            guide_one(me, uav, flight, motion, eval, g, cfg);
            return;
        }
        // (a sensor's noise is beyond what the certificates bound)
        let sensor = cfg.sensor_of(uav);
        if !schedule || sensor.is_some() {
            super::sensor::sensed_bodies(
                sensor,
                &super::sensor::Observer {
                    me,
                    position: motion.position,
                    step,
                    dt: cfg.dt,
                },
                nb,
                physics,
                cfg.sensing_range,
                eval,
            );
            guide_one(me, uav, flight, motion, eval, g, cfg);
            return;
        }
        // the velocity, without trigonometry when the actuation was the
        // last to set the flight state (see `Actuated`)
        let v_uav = match actuated {
            Some(t) if !flight_changed.is_newer_than(t, this_run) => motion.velocity,
            _ => flight.velocity(),
        };
        // certificates are void after a jolt, a new configuration, or a
        // flight state changed from outside the plugin
        let own_jolt = v_uav != motion.velocity
            && (v_uav - motion.velocity).length() > physics.accel_bound * cfg.dt;
        // and those that assumed the UAV keeps its velocity, once it
        // changed (bit for bit: the actuation keeps a cruising UAV's)
        let moved = v_uav != nb.velocity;
        if nb.epoch != epoch || cfg_changed || own_jolt || (moved && nb.still) {
            nb.dues.fill(0);
            nb.epoch = epoch;
        }
        // the bound on the relative acceleration: the neighbour's alone
        // while the UAV keeps its velocity, both bodies' otherwise
        let rel_accel = if moved {
            2.0 * physics.accel_bound
        } else {
            physics.accel_bound
        };
        nb.velocity = v_uav;
        nb.still = !moved;
        slots.clear();
        certified.clear();
        let range = cfg.sensing_range;
        let certifier = Certifier {
            position: motion.position,
            velocity: v_uav,
            radius: uav.radius,
            threat: g.threat,
            rel_accel,
            cfg,
        };
        // steps since the due steps' base (the lists, and their base,
        // are renewed every `sense_every` steps; when that is long, or
        // the clock runs on without sensing, the base moves up here)
        if step.saturating_sub(nb.due_base) >= DUE_REBASE {
            let shift = (step - nb.due_base).min(u64::from(DUE_NEVER)) as u8;
            for d in &mut nb.dues {
                *d = d.saturating_sub(shift);
            }
            nb.due_base = step;
        }
        let now = step.saturating_sub(nb.due_base) as u8;
        let due_after = |skip: u32| (u32::from(now) + 1 + skip).min(u32::from(DUE_NEVER)) as u8;
        // sixteen due steps compared at once, then the few due walked
        // in increasing order (about 4 of 104 in the crossing scene)
        for lo in (0..nb.dues.len()).step_by(DUE_BLOCK) {
            let hi = (lo + DUE_BLOCK).min(nb.dues.len());
            let mut mask = due_mask(&nb.dues[lo..hi], now);
            while mask != 0 {
                let k = lo + mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let (due, leaf) = (&mut nb.dues[k], nb.leaves[k]);
                let Some(n) = physics.sensed(leaf) else {
                    // a removed body (a new one in its slot rebuilds the list)
                    *due = DUE_NEVER;
                    continue;
                };
                let d2 = (n.position - motion.position).length_squared();
                if d2 <= range * range {
                    // certified here, or copied for a full evaluation
                    match certifier.certificate(n) {
                        Some(skip) => {
                            *due = due_after(skip);
                            certified.push(leaf);
                        }
                        None => {
                            eval.push(*n);
                            slots.push(k);
                        }
                    }
                } else {
                    // out of range: not read again until it may be within it
                    let s = (v_uav - n.velocity).length();
                    let d = d2.sqrt();
                    let skip = longest_window(|k| {
                        let t = f64::from(k) * cfg.dt;
                        d - s * t - 0.5 * rel_accel * t * t > range
                    });
                    *due = due_after(skip);
                }
            }
        }
        if eval.is_empty() && at_rest(uav, flight, motion, v_uav, g, cfg) {
            return;
        }
        let mut sensed = AllSensed::Lazy {
            table: SensingTable {
                neighbors: nb,
                physics,
                me,
                position: motion.position,
                range: cfg.sensing_range,
            },
            buf: all,
            filled: false,
            own_dv: moved.then_some(physics.accel_bound * cfg.dt),
            certified,
        };
        guide_core(
            me,
            uav,
            flight,
            v_uav,
            motion,
            eval,
            &mut sensed,
            g,
            cfg,
            true,
        );
        // (evaluated in full: read again next step)
        for &k in slots.iter() {
            nb.dues[k] = due_after(0);
        }
    };
    // Row by row over the tables' columns, so that the next UAV's lists
    // (its due steps and candidates, on the heap) can be asked for while
    // this one is guided: fetched only when the scan reached them, they
    // were its longest waits (the loads of the first due steps and of the
    // first leaf read, a third of the guidance loop's samples in `perf`,
    // 10 000-UAV crossing). Every UAV's `Guidance` and `Neighbors` count
    // as changed each step.
    let Ok(rows) = q.contiguous_par_iter_mut() else {
        unreachable!("the guidance's components are stored in tables");
    };
    // bevy_ecs 0.20.1's contiguous fetch of `&T` debug-asserts that the
    // batch's slice is as long as its whole table, which a batch of part
    // of a table is not: with debug assertions (a user's debug build, with
    // two threads and two UAVs in a table) guiding panicked. Whole tables
    // per batch keep it true there; release builds batch freely (the
    // results are the same whatever the batches: the determinism tests).
    #[cfg(debug_assertions)]
    let rows = rows.batching_strategy(
        bevy_ecs::batching::BatchingStrategy::new().min_batch_size(u32::MAX as usize),
    );
    rows.for_each_init(
        Scratch::default,
        |sc, (mes, uavs, flights, motions, nbs, gs)| {
            let flight_changed = flights.changed_ticks_slice();
            let flights = flights.into_inner();
            let (nbs, _) = ContiguousMut::split(nbs);
            let (gs, _) = ContiguousMut::split(gs);
            for i in 0..mes.len() {
                if let Some(next) = nbs.get(i + 1) {
                    prefetch(next.dues.as_ptr());
                    for line in next.leaves.chunks(16) {
                        prefetch(line.as_ptr());
                    }
                }
                guide(
                    sc,
                    mes[i],
                    &uavs[i],
                    &flights[i],
                    flight_changed[i],
                    &motions[i],
                    &mut nbs[i],
                    &mut gs[i],
                );
            }
        },
    );
}

/// Per-thread buffers of [`guide_uavs`].
#[derive(Default)]
struct Scratch {
    /// The neighbours evaluated this step.
    eval: Vec<Neighbor>,
    /// Their index among the candidates.
    slots: Vec<usize>,
    /// The leaves of the bodies certified this step (read, not copied).
    certified: Vec<u32>,
    /// Every sensed body, filled when needed.
    all: Vec<Neighbor>,
}

mod decide;
pub use decide::guide_one;
use decide::{AllSensed, Certifier, SensingTable, at_rest, guide_core, longest_window};

#[cfg(test)]
mod tests;
