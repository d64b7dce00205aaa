//! One UAV's decision for one step, from the bodies it senses: threat
//! selection, the plan, the manoeuvre's PN command, the escape, the turn
//! back to the goal (the rules of the module documentation of
//! [`super`]); [`super::guide_uavs`] runs it for every UAV with the
//! schedule's certificates.

use bevy_ecs::prelude::*;
use glam::DVec3;

use crate::guidance::cone::predicted_or_window;
use crate::guidance::{
    ConeCheck, GAIN_LOWER_BOUND, GuidanceError, ManeuverConfig, ManeuverStatus, ObstacleState,
    OverloadLimit, PlaneDecomposition, Side, UavState, avoidance_vector, collision_cone_check,
    cone::collision_predicted, maneuver_step, plane_decomposition, resume_command,
};
use crate::plan::{
    Escape, Maneuver, Own, SpeedChange, Threat, cancelling_pair_fix, choose_side, escape,
    escape_is_due, gain_for, pair_side, plan_holds, plan_maneuver,
};
use crate::sim::components::{Flight, Guidance, Mode, Motion, Neighbor, Neighbors, Uav};
use crate::sim::convert::to_na;
use crate::sim::{EndReason, Physics, SimConfig, SimEventKind};

/// Every body a UAV senses: a slice, or read from the sensing table on
/// first use.
pub(super) enum AllSensed<'a> {
    Slice(&'a [Neighbor]),
    Lazy {
        table: SensingTable<'a>,
        buf: &'a mut Vec<Neighbor>,
        filled: bool,
        /// The largest change of the UAV's own velocity in one step that
        /// every live certificate covers, m/s (`None`: they assume it
        /// keeps its velocity). See [`AllSensed::certifies`].
        own_dv: Option<f64>,
        /// The leaves of the bodies read and certified this step, which
        /// the evaluated ones do not include (see [`AllSensed::any_due`]).
        certified: &'a [u32],
    },
}

/// Where a UAV's sensed bodies are read from: its candidates in the
/// sensing table, those within `range` of `position` but itself
/// ([`Neighbors::sensed`]).
pub(super) struct SensingTable<'a> {
    pub(super) neighbors: &'a Neighbors,
    pub(super) physics: &'a Physics,
    pub(super) me: Entity,
    pub(super) position: DVec3,
    pub(super) range: f64,
}

impl<'a> SensingTable<'a> {
    fn bodies(&self) -> impl Iterator<Item = &'a Neighbor> + 'a {
        self.neighbors
            .sensed(self.physics, self.me, self.position, self.range)
    }
}

impl AllSensed<'_> {
    /// Do the schedule's certificates cover a change of the UAV's own
    /// velocity by `dv` (m/s) this step? Then no body certified threat-free
    /// can be predicted a threat at the next step, and a turn need only be
    /// checked against the bodies evaluated this step (those due). Every
    /// live certificate was issued under the bound on both bodies'
    /// accelerations once the UAV's velocity changes: a UAV that was
    /// still has its certificates renewed on its first step moving
    /// (`super::guide_uavs`), and a change beyond the bound voids them all.
    fn certifies(&self, dv: f64) -> bool {
        matches!(self, AllSensed::Lazy { own_dv: Some(b), .. } if dv <= *b)
    }

    /// Is `test` true of some body due this step: one of `evaluated`, or
    /// one certified this step (read in place from the sensing table)? The
    /// bodies a turn within the certificates' bound is checked against
    /// ([`AllSensed::certifies`]), as when every due body was copied for
    /// the evaluation.
    fn any_due(&self, evaluated: &[Neighbor], mut test: impl FnMut(&Neighbor) -> bool) -> bool {
        evaluated.iter().any(&mut test)
            || matches!(self, AllSensed::Lazy { table, certified, .. }
                if certified.iter().filter_map(|&leaf| table.physics.sensed(leaf)).any(test))
    }

    /// Is `test` true of some sensed body? Read in place when the bodies
    /// were not gathered yet (a turn back to the goal is checked once, at
    /// the end of a step that planned nothing: copying every body first
    /// was 7 % of the guidance at the end of the 1 000-UAV crossing).
    fn any(&mut self, test: impl FnMut(&Neighbor) -> bool) -> bool {
        match self {
            AllSensed::Lazy {
                table,
                filled: false,
                ..
            } => table.bodies().any(test),
            _ => self.get().iter().any(test),
        }
    }

    pub(super) fn get(&mut self) -> &[Neighbor] {
        match self {
            AllSensed::Slice(s) => s,
            AllSensed::Lazy {
                table, buf, filled, ..
            } => {
                if !*filled {
                    buf.clear();
                    buf.extend(table.bodies().copied());
                    *filled = true;
                }
                buf
            }
        }
    }
}

/// The certificate lengths tried, in steps. (64 was tried too: in the
/// 10 000-UAV crossing and sphere benches not one of 9.4 and 0.39 million
/// certificates held for 64 steps — at 3.2 s the acceleration bound alone
/// moves a body 190 m — and testing for it cost every 32-step certificate
/// a second test.)
pub(super) const WINDOWS: [u32; 6] = [1, 2, 4, 8, 16, 32];

/// The longest of [`WINDOWS`] for which `holds` (a test that, true for a
/// window, is true for every shorter one) is true, or 0: a search that
/// tries 32 steps first (one or two tests for most bodies: 35 % of the
/// crossing's certificates hold for 32 steps, 40 % for 16, 19 % for 8).
pub(super) fn longest_window(holds: impl Fn(u32) -> bool) -> u32 {
    // (spelled out: with a range iterator the guidance took 5 % more
    // instructions)
    let w = |i: usize| WINDOWS[i];
    if holds(w(5)) {
        w(5)
    } else if holds(w(4)) {
        w(4)
    } else if holds(w(3)) {
        w(3)
    } else if holds(w(2)) {
        w(2)
    } else if holds(w(1)) {
        w(1)
    } else if holds(w(0)) {
        w(0)
    } else {
        0
    }
}

/// R_p against a body at squared centre distance `d2` (m²), of summed
/// radii `rp_true` (m): `inflate` × the summed radii, but the summed radii
/// themselves inside the margin — there the cone of the inflated sphere
/// does not exist, and without this the guidance dropped its threat on
/// entering the margin and flew straight into R_p (found by the
/// late-sensing sweep).
fn expanded_radius(rp_true: f64, inflate: f64, d2: f64) -> f64 {
    let rp = rp_true * inflate;
    if d2 <= rp * rp && d2 > rp_true * rp_true {
        rp_true
    } else {
        rp
    }
}

/// One UAV's side of the schedule's cheap exact filter, built once per
/// step for the walk over its due bodies ([`Certifier::certificate`]).
pub(super) struct Certifier<'a> {
    /// The UAV's position, m.
    pub(super) position: DVec3,
    /// Its velocity, m/s.
    pub(super) velocity: DVec3,
    /// Its radius, m.
    pub(super) radius: f64,
    /// The body it is avoiding, which is always evaluated in full.
    pub(super) threat: Option<Entity>,
    /// The bound on the relative acceleration the certificates assume,
    /// m/s².
    pub(super) rel_accel: f64,
    pub(super) cfg: &'a SimConfig,
}

impl Certifier<'_> {
    /// Before a sensed body is copied for [`guide_core`]: the steps its
    /// certificate lasts (the longest of [`WINDOWS`] whose
    /// [`ThreatFreeWindow`] holds, or 0) when no collision is predicted
    /// with it; `None` for a body `guide_core` must evaluate in full — a
    /// predicted threat, the current threat, or a body inside R_p
    /// ([`expanded_radius`], as `guide_core` takes it).
    ///
    /// [`ThreatFreeWindow`]: crate::guidance::cone::ThreatFreeWindow
    pub(super) fn certificate(&self, n: &Neighbor) -> Option<u32> {
        let cfg = self.cfg;
        let los = n.position - self.position;
        let d2 = los.length_squared();
        let rp = expanded_radius(n.radius + self.radius, 1.0 + cfg.margin, d2);
        if self.threat == Some(n.entity) || d2 <= rp * rp {
            return None;
        }
        let w = predicted_or_window(
            &to_na(los),
            &to_na(self.velocity - n.velocity),
            rp,
            cfg.horizon,
            self.rel_accel,
        )?;
        Some(longest_window(|k| w.holds(f64::from(k) * cfg.dt)))
    }
}

fn obstacle_of(n: &Neighbor) -> ObstacleState {
    ObstacleState {
        position: to_na(n.position),
        velocity: to_na(n.velocity),
        manoeuvres: n.cooperates(),
    }
}

/// The guidance of one UAV for one step (see the module documentation):
/// threat selection, the manoeuvre's PN command, or the turn back to the
/// goal. Writes the command and the state into `g`; never panics on bad
/// numbers (errors are recorded in `g.error` and the UAV holds course).
pub fn guide_one(
    me: Entity,
    uav: &Uav,
    flight: &Flight,
    motion: &Motion,
    neighbors: &[Neighbor],
    g: &mut Guidance,
    cfg: &SimConfig,
) {
    guide_core(
        me,
        uav,
        flight,
        flight.velocity(),
        motion,
        neighbors,
        &mut AllSensed::Slice(neighbors),
        g,
        cfg,
        false,
    );
}

/// [`guide_one`] evaluating the threats among `neighbors` (all sensed
/// bodies but those certified threat-free), with every sensed body in
/// `all`. `prefiltered`: the caller kept in `neighbors` only the bodies
/// [`Certifier::certificate`] leaves to a full evaluation (the schedule); else each
/// goes through the cone test first. `v_uav` is `flight.velocity()`,
/// computed once by the caller (trigonometry is a large part of a cruising
/// UAV's cost).
#[allow(clippy::too_many_arguments)]
pub(super) fn guide_core(
    me: Entity,
    uav: &Uav,
    flight: &Flight,
    v_uav: DVec3,
    motion: &Motion,
    neighbors: &[Neighbor],
    all: &mut AllSensed<'_>,
    g: &mut Guidance,
    cfg: &SimConfig,
    prefiltered: bool,
) {
    // the current manoeuvre already made its threat safe last step
    let current_handled = matches!(
        g.status,
        Some(ManeuverStatus::Tracking | ManeuverStatus::Clear)
    );
    g.rates = Default::default();
    g.overload = 0.0;
    g.saturated = false;
    g.theta = None;
    g.eta = None;
    g.status = None;
    g.error = None;
    if g.mode == Mode::Arrived {
        return;
    }
    if goal_reached(uav, motion, v_uav, cfg) {
        end_maneuver(g, EndReason::GoalReached);
        g.mode = Mode::Arrived;
        g.events.push(SimEventKind::GoalReached);
        return;
    }
    let state = UavState::new(
        to_na(motion.position),
        flight.speed,
        flight.heading,
        flight.flight_path,
    );
    let limit = OverloadLimit::new(uav.max_overload).with_gravity(cfg.gravity);
    let inflate = 1.0 + cfg.margin;

    // Evaluate every neighbour: the most imminent predicted threat, and the
    // current threat's geometry.
    let neighbors = if uav.avoids { neighbors } else { &[] };
    let mut nothing = AllSensed::Slice(&[]);
    let all = if uav.avoids { all } else { &mut nothing };
    // every predicted threat, in neighbour order
    let mut threats: Vec<Threat> = Vec::new();
    let mut current: Option<(usize, PlaneDecomposition, ConeCheck)> = None;
    for (i, n) in neighbors.iter().enumerate() {
        let los = n.position - motion.position;
        let d2 = los.length_squared();
        let rp = expanded_radius(n.radius + uav.radius, inflate, d2);
        // Cheap exact filter first: only bodies that are predicted threats
        // (or the current one) need the full decomposition. (With the
        // schedule the caller filtered them: `Certifier`.)
        if !prefiltered
            && g.threat != Some(n.entity)
            && d2 > rp * rp
            && !collision_predicted(&to_na(los), &to_na(v_uav - n.velocity), rp, cfg.horizon)
        {
            continue;
        }
        let geom = match plane_decomposition(&state, &obstacle_of(n), rp) {
            Ok(geom) => geom,
            Err(GuidanceError::InsideExpandedRadius { .. }) => {
                g.events
                    .push(SimEventKind::InsideExpandedRadius { other: n.entity });
                continue;
            }
            Err(e) => {
                g.error = Some(e);
                continue;
            }
        };
        let check = match collision_cone_check(&geom, cfg.horizon) {
            Ok(c) => c,
            Err(e) => {
                g.error = Some(e);
                continue;
            }
        };
        if g.threat == Some(n.entity) {
            current = Some((i, geom, check));
        }
        if check.collision_predicted {
            threats.push(Threat {
                index: i,
                rp,
                t_ca: check.time_to_closest_approach.unwrap_or(f64::INFINITY),
                geom,
                check,
            });
        }
    }
    // the most imminent (ties: lower entity index)
    let best = (0..threats.len()).min_by(|&a, &b| {
        let (a, b) = (&threats[a], &threats[b]);
        a.t_ca.total_cmp(&b.t_ca).then_with(|| {
            neighbors[a.index]
                .entity
                .to_bits()
                .cmp(&neighbors[b.index].entity.to_bits())
        })
    });

    // The current manoeuvre: still under way?
    if g.mode == Mode::Avoiding && current.is_none() {
        end_maneuver(g, EndReason::Lost);
    }
    let current_tca = current
        .as_ref()
        .and_then(|(_, _, c)| c.time_to_closest_approach)
        .unwrap_or(f64::INFINITY);

    // Start, keep or replace the manoeuvre: (neighbour, geometry, check, side).
    let avoiding = g.mode == Mode::Avoiding;
    let mt = cfg.multi_threat;
    let own = Own {
        id: me.to_bits(),
        state,
        velocity: to_na(motion.velocity),
        radius: uav.radius,
        limit,
        maneuver: match (avoiding, g.threat, g.side) {
            (true, Some(t), Some(side)) => Some(Maneuver {
                threat: t.to_bits(),
                side,
            }),
            _ => None,
        },
    };
    let plan_cfg = cfg.plan_config();
    let slow = uav.speed_control.map(|c| SpeedChange {
        min_speed: uav.min_speed,
        max_rate: c.max_rate,
    });
    let mut decision: Option<(usize, PlaneDecomposition, ConeCheck, Side)> = None;
    let mut escaped: Option<Escape> = None;
    if let Some((ci, geom, check)) = current.as_ref()
        && let Some(want) = cancelling_pair_fix(&own, &neighbors[*ci], check)
    {
        decision = Some((*ci, *geom, *check, want));
    }
    if decision.is_none()
        && let Some(bi) = best
    {
        let entity_of = |k: usize| neighbors[threats[k].index].entity;
        let same_plan = |k: usize, side: Side| {
            avoiding && g.threat == Some(entity_of(k)) && g.side == Some(side)
        };
        let chosen = if mt
            && avoiding
            && !current_handled
            && plan_holds(&own, current.as_ref(), neighbors, &threats, &plan_cfg)
        {
            None
        } else if let Some(plan) = mt
            .then(|| plan_maneuver(&own, &threats, bi, neighbors, all.get(), &plan_cfg))
            .flatten()
        {
            // no clear tangent and its conflict is near: a reachable
            // velocity whose first conflict comes later, if there is one
            let within = threats[bi]
                .check
                .time_to_contact
                .unwrap_or(cfg.horizon)
                .min(cfg.horizon);
            escaped = cfg
                .escape
                .filter(|_| escape_is_due(&own, plan.first_conflict))
                .and_then(|grid| escape(&own, all.get(), &plan_cfg, grid, within, slow))
                .filter(|e| e.first_conflict > plan.first_conflict);
            (escaped.is_none() && !same_plan(plan.threat, plan.side))
                .then_some((plan.threat, plan.side))
        } else {
            // the single-threat rules: the most imminent threat, when no
            // manoeuvre is under way, or when it comes before the current
            // threat or the current threat is already handled
            let b = &threats[bi];
            let other = entity_of(bi);
            let start =
                !avoiding || (g.threat != Some(other) && (b.t_ca < current_tca || current_handled));
            start.then(|| {
                let side = if neighbors[b.index].cooperates() {
                    pair_side(&own, &neighbors[b.index], b.rp, cfg.horizon, &b.check)
                } else {
                    let prefer = g.side.filter(|_| avoiding);
                    choose_side(&own, b, &neighbors[b.index], all.get(), &plan_cfg, prefer)
                };
                (bi, side)
            })
        };
        decision = chosen.map(|(k, side)| {
            let t = &threats[k];
            (t.index, t.geom, t.check, side)
        });
    }
    if let Some(e) = escaped {
        end_maneuver(g, EndReason::Replaced);
        g.escapes += 1;
        // toward a point far along the escape velocity: the turn back's
        // law, within the overload, as fast as a step allows
        let aim = state.position + e.velocity.normalize() * 1.0e9;
        // (at the limit by design, not a law's demand beyond it: escape
        // steps are counted apart from saturated ones)
        match resume_command(&state, &aim, &limit, cfg.dt) {
            Ok(c) => {
                g.rates = c.rates;
                g.overload = c.overload;
                if let Some(sc) = uav.speed_control {
                    g.rates.speed_rate = speed_rate_to(e.speed, flight.speed, sc.max_rate, cfg.dt);
                }
            }
            Err(e) => g.error = Some(e),
        }
        return;
    }
    if let Some((index, geom, check, side)) = decision {
        let other = neighbors[index].entity;
        let av = avoidance_vector(&geom, side);
        let (gain, bounds) = match &av {
            Ok(av) => gain_for(
                uav.gain,
                &state,
                &geom,
                av,
                &limit,
                cfg.convergence_tolerance,
            ),
            Err(_) => (GAIN_LOWER_BOUND + 1.0, None),
        };
        let replaced = g.threat.filter(|_| g.mode == Mode::Avoiding);
        if let Some(old) = replaced {
            g.events.push(SimEventKind::ManeuverEnded {
                threat: old,
                reason: EndReason::Replaced,
            });
        }
        g.mode = Mode::Avoiding;
        g.threat = Some(other);
        g.side = Some(side);
        g.gain = Some(gain);
        g.converged = false;
        g.cleared = false;
        g.maneuvers += 1;
        g.events.push(SimEventKind::ManeuverStarted {
            threat: other,
            side,
            gain,
            n_min: bounds.map(|b| b.0),
            n_max: bounds.and_then(|b| b.1),
            eta0: av.as_ref().map_or(0.0, |a| a.eta.abs()),
            replaced,
        });
        current = Some((index, geom, check));
    }

    if g.mode == Mode::Avoiding
        && let (Some((_, geom, _)), Some(side), Some(gain)) = (current.as_ref(), g.side, g.gain)
    {
        let mcfg = ManeuverConfig {
            gain,
            limit,
            convergence_tolerance: cfg.convergence_tolerance,
        };
        match maneuver_step(&state, geom, side, &mcfg, cfg.dt) {
            Ok(step) if step.status == ManeuverStatus::Passed => {
                end_maneuver(g, EndReason::Passed);
            }
            Ok(step) => {
                g.status = Some(step.status);
                g.theta = step.avoidance.map(|a| a.theta);
                g.eta = step.avoidance.map(|a| a.eta);
                if let Some(c) = step.command {
                    g.rates = c.rates;
                    g.overload = c.overload;
                    g.saturated = c.saturated;
                }
                // convergence (|η| within the tolerance) and the law's stop
                // on a straight line already clear are reported apart
                if let Some(t) = g.threat {
                    if !g.converged && step.status == ManeuverStatus::Tracking {
                        g.converged = true;
                        g.events.push(SimEventKind::Converged { threat: t });
                    }
                    if !g.cleared && step.status == ManeuverStatus::Clear {
                        g.cleared = true;
                        g.events.push(SimEventKind::Cleared { threat: t });
                    }
                }
                return;
            }
            Err(e) => {
                g.error = Some(e);
                return;
            }
        }
    }

    // No manoeuvre: turn toward the goal, or hold course; back to the
    // cruise speed (a change that would create a threat waits, as a turn
    // does)
    let recover = uav.speed_control.map_or(0.0, |c| {
        speed_rate_to(c.cruise, flight.speed, c.max_rate, cfg.dt)
    });
    let course = Course {
        state: &state,
        velocity: v_uav,
        motion,
        uav,
        cfg,
    };
    if let Some(goal) = uav.goal {
        if g.mode == Mode::Cruise && straight_at(goal, motion, v_uav) {
            hold_course(g, recover, &course, (neighbors, all));
            return;
        }
        match resume_command(&state, &to_na(goal), &limit, cfg.resume_time_constant).map(|mut c| {
            c.rates.speed_rate += recover;
            c
        }) {
            Ok(c) if turn_is_unsafe(&course, &c.rates, (neighbors, all)) => {
                // hold course this step: the turn would aim at a neighbour
                g.rates = Default::default();
                g.mode = if c.angle_to_goal <= cfg.convergence_tolerance {
                    Mode::Cruise
                } else {
                    Mode::Resuming
                };
            }
            Ok(c) => {
                g.rates = c.rates;
                g.overload = c.overload;
                g.saturated = c.saturated;
                if g.mode == Mode::Resuming && c.angle_to_goal <= cfg.convergence_tolerance {
                    g.mode = Mode::Cruise;
                }
            }
            Err(e) => g.error = Some(e),
        }
    } else {
        if g.mode == Mode::Resuming {
            g.mode = Mode::Cruise;
        }
        hold_course(g, recover, &course, (neighbors, all));
    }
}

/// The bodies evaluated this step, and every sensed body.
type Sensed<'n, 'a> = (&'n [Neighbor], &'n mut AllSensed<'a>);

/// Where a UAV is and how it flies, for checking a change of course or
/// speed ([`turn_is_unsafe`]).
struct Course<'a> {
    state: &'a UavState,
    /// Its velocity, m/s (`flight.velocity()`).
    velocity: DVec3,
    motion: &'a Motion,
    uav: &'a Uav,
    cfg: &'a SimConfig,
}

/// Hold course, changing speed at `speed_rate` (the return to the cruise
/// speed) unless that would create a threat ([`turn_is_unsafe`]).
fn hold_course(g: &mut Guidance, speed_rate: f64, course: &Course<'_>, bodies: Sensed<'_, '_>) {
    let rates = crate::guidance::UavRates {
        speed_rate,
        ..Default::default()
    };
    if !turn_is_unsafe(course, &rates, bodies) {
        g.rates = rates;
    }
}

/// The speed rate that brings `speed` to `target` within a step, at most
/// `max_rate` (m/s²) either way (exactly 0 at the target).
fn speed_rate_to(target: f64, speed: f64, max_rate: f64, dt: f64) -> f64 {
    ((target - speed) / dt).clamp(-max_rate, max_rate)
}

/// Would the velocity after one step of `rates` be on collision course (cone
/// and horizon) with a neighbour the current velocity is not on collision
/// course with? Turning back toward a goal must not create a threat at short
/// range (found by the crossing-flow scenes: UAVs resuming into each other);
/// nor may speeding back up to the cruise speed. Checked against the
/// bodies evaluated this step when the schedule's certificates cover the
/// change ([`AllSensed::certifies`]), else against every sensed body.
fn turn_is_unsafe(
    course: &Course<'_>,
    rates: &crate::guidance::UavRates,
    (evaluated, all): Sensed<'_, '_>,
) -> bool {
    let Course {
        state,
        velocity,
        motion,
        uav,
        cfg,
    } = course;
    if *rates == crate::guidance::UavRates::default() {
        return false;
    }
    let (heading, flight_path) = rates.advance_angles(state.heading, state.flight_path, cfg.dt);
    let speed = if rates.speed_rate == 0.0 {
        state.speed
    } else {
        (state.speed + rates.speed_rate * cfg.dt).clamp(uav.min_speed, uav.max_speed)
    };
    let next = crate::guidance::geometry::velocity_from_angles(speed, heading, flight_path);
    let now = to_na(*velocity);
    let creates_threat = |n: &Neighbor| {
        let los = to_na(n.position - motion.position);
        let w = to_na(n.velocity);
        let rp = (n.radius + uav.radius) * (1.0 + cfg.margin);
        collision_predicted(&los, &(next - w), rp, cfg.horizon)
            && !collision_predicted(&los, &(now - w), rp, cfg.horizon)
    };
    if all.certifies((next - now).norm()) {
        all.any_due(evaluated, creates_threat)
    } else {
        all.any(creates_threat)
    }
}

/// The goal is within the tolerance of this step's path.
fn goal_reached(uav: &Uav, motion: &Motion, v_uav: DVec3, cfg: &SimConfig) -> bool {
    uav.goal.is_some_and(|goal| {
        let step = v_uav * cfg.dt;
        // far from it (the path's distance is at least |goal − start| −
        // |step|, and (a + b)² ≤ 2(a² + b²); twice that again for
        // rounding): no square root (most UAV-steps)
        let tol = cfg.goal_tolerance;
        (goal - motion.position).length_squared() <= 4.0 * (step.length_squared() + tol * tol)
            && segment_distance(motion.position, step, goal) <= tol
    })
}

/// Flying straight at `goal` (within 1e-9 rad): nothing to turn.
fn straight_at(goal: DVec3, motion: &Motion, v_uav: DVec3) -> bool {
    let d = goal - motion.position;
    v_uav.dot(d) > 0.0
        && v_uav.cross(d).length_squared() <= 1e-18 * v_uav.length_squared() * d.length_squared()
}

/// A cruising UAV with nothing to read this step and flying straight at
/// its goal at its cruise speed: [`guide_core`] would change nothing (no
/// threat, no turn, no speed change, its command and state already at
/// rest), so it is skipped. Most UAV-steps
/// of an uncrowded scene (the 10 000-UAV sphere: about 40 % of the
/// guidance's instructions, against a full pass).
pub(super) fn at_rest(
    uav: &Uav,
    flight: &Flight,
    motion: &Motion,
    v_uav: DVec3,
    g: &Guidance,
    cfg: &SimConfig,
) -> bool {
    g.mode == Mode::Cruise
        && uav.speed_control.is_none_or(|c| flight.speed == c.cruise)
        && g.threat.is_none()
        && g.rates == Default::default()
        && g.overload == 0.0
        && !g.saturated
        && g.theta.is_none()
        && g.eta.is_none()
        && g.status.is_none()
        && g.error.is_none()
        && uav
            .goal
            .is_some_and(|goal| straight_at(goal, motion, v_uav))
        && !goal_reached(uav, motion, v_uav, cfg)
}

/// Distance from `point` to the segment from `start` along `step`.
fn segment_distance(start: DVec3, step: DVec3, point: DVec3) -> f64 {
    let len2 = step.length_squared();
    let s = if len2 > 0.0 {
        ((point - start).dot(step) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (start + step * s - point).length()
}

fn end_maneuver(g: &mut Guidance, reason: EndReason) {
    if g.mode == Mode::Avoiding
        && let Some(t) = g.threat
    {
        g.events
            .push(SimEventKind::ManeuverEnded { threat: t, reason });
    }
    g.mode = Mode::Resuming;
    g.threat = None;
    g.side = None;
    g.gain = None;
}
