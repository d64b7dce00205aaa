//! The plan search: which tangent, of which threat, a UAV among several
//! threats steers to, and when the manoeuvre under way stands. Every
//! candidate is judged by its *target velocity* — the UAV velocity its
//! tangent asks for (the relative velocity turned onto the tangent, plus
//! the threat's velocity) — against the other bodies, as constant-velocity
//! bodies.
//!
//! Work per decision is bounded by the bodies a UAV tracks (the plugin
//! keeps at most `sim::sense::MAX_TRACKED`, 1 024): at most 4 options per
//! threat, each tested against every tracked body.

use nalgebra::Vector3;

use super::body::{Body, Own, PlanConfig, Threat};
use super::pair::pair_side;
use crate::guidance::cone::{TIE_TOLERANCE, collision_predicted};
use crate::guidance::{
    ConeCheck, Plane, PlaneDecomposition, Side, TangentOption, avoidance_vector, gains_feasible,
};

/// The plan under way stands while its target velocity misses every other
/// predicted threat by this fraction of R_p ([`plan_holds`]); a new plan
/// must miss every body by R_p itself ([`plan_maneuver`]). Without the gap,
/// two plans each at the edge of the other's threat replaced each other
/// every step (found by the sphere scene). Measured with 1.0 instead (no
/// gap), before the engaged-pair rule of [`plan_maneuver`]: 6 collisions
/// instead of 1 in `scenes/sphere_1000.ron`, UAVs still flying at 400 s.
/// With the final rules the gap is about neutral: 1.0 gives 5 collisions
/// instead of 7 there, and 1 instead of 0 in the 1 000-UAV crossing flows.
pub const PLAN_HYSTERESIS: f64 = 0.8;

/// The relative velocity after turning onto `side`'s tangent at the
/// tangent's angle `theta` (rad) in its plane, m/s.
pub fn turned_rel_velocity(geom: &PlaneDecomposition, side: Side, theta: f64) -> Vector3<f64> {
    match side.plane() {
        Plane::Horizontal => {
            let h = geom.rel_horizontal_speed;
            Vector3::new(h * theta.cos(), h * theta.sin(), geom.rel_velocity.z)
        }
        Plane::Vertical => {
            let (sh, ch) = geom.rel_heading.sin_cos();
            let v = geom.rel_speed;
            Vector3::new(v * theta.cos() * ch, v * theta.cos() * sh, v * theta.sin())
        }
    }
}

/// The UAV velocity a manoeuvre on `side`'s tangent of `threat` aims at
/// (the relative velocity turned onto the tangent, plus the threat's
/// velocity), m/s; `None` when that tangent does not exist.
pub fn target_velocity(
    geom: &PlaneDecomposition,
    check: &ConeCheck,
    side: Side,
    threat: &impl Body,
) -> Option<Vector3<f64>> {
    check
        .option(side)
        .map(|o| turned_rel_velocity(geom, side, o.target) + threat.velocity())
}

/// The time to contact (s) with `inflate` × the summed radii when flying
/// `velocity` puts `own` on collision course (cone and horizon) with
/// `body`, else `None`. Contact, not the closest approach: a slow
/// convergence touches long before its closest approach, and the first
/// conflict is the touch.
pub fn conflict_time(
    own: &Own,
    velocity: &Vector3<f64>,
    body: &impl Body,
    inflate: f64,
    horizon: f64,
) -> Option<f64> {
    let los = body.position() - own.state.position;
    let rel = velocity - body.velocity();
    let r = (body.radius() + own.radius) * inflate;
    collision_predicted(&los, &rel, r, horizon).then(|| {
        let c = los.norm_squared() - r * r;
        crate::guidance::cone::contact_time(c, los.dot(&rel), rel.norm_squared())
    })
}

/// The manoeuvre under way (`own.maneuver`, whose threat was evaluated as
/// `current`: its index among `bodies`, geometry and check), still turning
/// toward its tangent, stands: its target velocity ([`target_velocity`]) is
/// clear of every predicted threat but its own, at [`PLAN_HYSTERESIS`] ×
/// R_p. (Once the velocity is on or outside the tangent, the manoeuvre
/// holds it, and every other predicted threat is a conflict.)
pub fn plan_holds<B: Body>(
    own: &Own,
    current: Option<&(usize, PlaneDecomposition, ConeCheck)>,
    bodies: &[B],
    threats: &[Threat],
    cfg: &PlanConfig,
) -> bool {
    let (Some((ci, geom, check)), Some(m)) = (current, own.maneuver) else {
        return false;
    };
    let Some(v) = target_velocity(geom, check, m.side, &bodies[*ci]) else {
        return false;
    };
    threats.iter().all(|t| {
        t.index == *ci
            || conflict_time(
                own,
                &v,
                &bodies[t.index],
                cfg.inflate() * PLAN_HYSTERESIS,
                cfg.horizon,
            )
            .is_none()
    })
}

/// The plan for a new manoeuvre: the first tangent, of any predicted
/// threat (`threats`, evaluated over `bodies`), whose target velocity is
/// clear of every sensed body (`all`) but its own threat — the most
/// imminent threat's (`primary`) tangents first, then the others', each in
/// order of needed change (ties: the more imminent threat, then
/// [`Side::PRIORITY`]); against another UAV that is the most imminent
/// threat, or that avoids this UAV or is avoided by it, only the side the
/// pair agrees on ([`pair_side`]: a pair choosing differently cancels).
/// When no tangent is clear, the one whose first conflict (its time to
/// contact, [`conflict_time`]) comes latest: falling back to the single-threat rules
/// there instead left 2 008 collisions in `scenes/sphere_1000.ron`, against
/// 1 with this rule. `None` only when no threat has a tangent.
///
/// Candidates the UAV can reach in time ([`reachable`]) come first: a clear
/// reachable one, else the reachable one whose first conflict comes
/// latest, and only when no candidate is reachable the rule above over
/// all of them. Without it a UAV converged on one tangent of an obstacle
/// switched to the opposite one (25° away, 1.7 s before contact, 3 g at
/// 100 m/s) because the first had a conflict with another body, saturated
/// and flew into the obstacle (`crossing_flows_1000` with seed 17).
pub fn plan_maneuver<B: Body>(
    own: &Own,
    threats: &[Threat],
    primary: usize,
    bodies: &[B],
    all: &[B],
    cfg: &PlanConfig,
) -> Option<Plan> {
    let by_change = |a: &(usize, f64, TangentOption), b: &(usize, f64, TangentOption)| {
        let (x, y) = (a.2.change.abs(), b.2.change.abs());
        if (x - y).abs() <= TIE_TOLERANCE {
            a.1.total_cmp(&b.1)
        } else {
            x.total_cmp(&y)
        }
    };
    // (threat, its closest approach, option): against another UAV only
    // the reciprocal side, which the pair agrees on
    let options_of = |k: usize| {
        let t = &threats[k];
        let body = &bodies[t.index];
        // (a pair already engaged: the other avoids this UAV, or this UAV
        // it; free sides there let the lower UAV flip while the higher
        // followed, and the two stayed cancelling)
        let engaged = body.intent().is_some_and(|i| i.threat == own.id)
            || own.maneuver.is_some_and(|m| m.threat == body.id());
        let only = (body.is_uav() && (k == primary || engaged))
            .then(|| pair_side(own, body, t.rp, cfg.horizon, &t.check));
        t.check
            .options
            .iter()
            .flatten()
            .filter(move |o| only.is_none_or(|s| o.side == s))
            .map(move |o| (k, t.t_ca, *o))
    };
    // stable sorts keep the priority order among equal changes
    let mut first: Vec<_> = options_of(primary).collect();
    first.sort_by(by_change);
    let mut rest: Vec<_> = (0..threats.len())
        .filter(|&k| k != primary)
        .flat_map(options_of)
        .collect();
    rest.sort_by(by_change);
    // the first clear candidate, else the one whose first conflict (its
    // closest approach) comes latest
    let inflate = cfg.inflate();
    let primary_contact = contact_time(&threats[primary]);
    // per class (reachable, not): the first clear, and the latest conflict
    let mut clear: [Option<Plan>; 2] = [None, None];
    let mut latest: [Option<Plan>; 2] = [None, None];
    for (k, _, o) in first.into_iter().chain(rest) {
        let t = &threats[k];
        let class = usize::from(!reachable(own, t, &o, primary_contact, cfg));
        if clear[class].is_some() {
            continue;
        }
        let body = &bodies[t.index];
        let Some(v) = target_velocity(&t.geom, &t.check, o.side, body) else {
            continue;
        };
        // its first conflict, or any time at or before the class's latest
        // so far: such a candidate can no longer be chosen (the latest
        // must come strictly later), so the scan stops there — the choice
        // is the full scan's, at a fraction of its cost where every
        // candidate conflicts (the sphere's centre)
        let beaten = latest[class].map_or(f64::NEG_INFINITY, |l| l.first_conflict);
        let mut first_conflict = f64::INFINITY;
        for n in all.iter().filter(|n| n.id() != body.id()) {
            if let Some(t) = conflict_time(own, &v, n, inflate, cfg.horizon) {
                first_conflict = first_conflict.min(t);
                if first_conflict <= beaten {
                    break;
                }
            }
        }
        let plan = Plan {
            threat: k,
            side: o.side,
            first_conflict,
            reachable: class == 0,
        };
        if first_conflict == f64::INFINITY {
            if class == 0 {
                return Some(plan);
            }
            clear[1] = Some(plan);
        } else if latest[class].is_none_or(|l| first_conflict > l.first_conflict) {
            latest[class] = Some(plan);
        }
    }
    latest[0].or(clear[1]).or(latest[1])
}

/// What [`plan_maneuver`] chose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// The threat's index in `threats`.
    pub threat: usize,
    /// The tangent.
    pub side: Side,
    /// Its target velocity's first conflict ([`conflict_time`], s);
    /// infinite when clear of every body.
    pub first_conflict: f64,
    /// The UAV can reach it in time ([`reachable`]).
    pub reachable: bool,
}

/// The time until the straight relative line of `threat` first touches its
/// R_p, s (infinite when it never does).
fn contact_time(threat: &Threat) -> f64 {
    threat.check.time_to_contact.unwrap_or(f64::INFINITY)
}

/// Can the UAV reach option `o` of `threat` in time? The paper's own test:
/// the gain bounds of its avoidance vector are feasible (some N completes
/// the manoeuvre before the tangent point, eq. 23, within the maximum
/// overload; [`crate::guidance::gain_bounds`]). For a threat other than
/// the primary one, the turn must also end before the primary threat's
/// first contact with R_p (`primary_contact`, s): the relative velocity
/// turns at most at a_max / |v_rel| (its horizontal part at a_max /
/// |v_rel,h|), so the change needs at least |change| · |v_rel| / a_max
/// seconds. A tangent within the convergence tolerance is reached.
pub fn reachable(
    own: &Own,
    threat: &Threat,
    o: &TangentOption,
    primary_contact: f64,
    cfg: &PlanConfig,
) -> bool {
    let speed = match o.side.plane() {
        Plane::Horizontal => threat.geom.rel_horizontal_speed,
        Plane::Vertical => threat.geom.rel_speed,
    };
    let needed = o.change.abs() * speed / own.limit.max_normal_accel();
    if needed > contact_time(threat).min(primary_contact) {
        return false;
    }
    // on the tangent already (the bounds are not defined there: η0 below
    // the completion threshold)
    o.change.abs() <= cfg.convergence_tolerance
        || avoidance_vector(&threat.geom, o.side).is_ok_and(|av| {
            gains_feasible(
                &own.state,
                &threat.geom,
                &av,
                &own.limit,
                cfg.convergence_tolerance.sin(),
            )
        })
}

/// The tangent for a new manoeuvre against `threat` (`threat_body`) under
/// the single-threat rules: options in order of needed change (ties by
/// priority); the first whose resulting UAV velocity is outside the cone of
/// every other body in `all`; when none is, `prefer` (the way the current
/// manoeuvre turns) if it is an option, else the first.
pub fn choose_side<B: Body>(
    own: &Own,
    threat: &Threat,
    threat_body: &B,
    all: &[B],
    cfg: &PlanConfig,
    prefer: Option<Side>,
) -> Side {
    let mut options: Vec<_> = threat.check.options.iter().flatten().copied().collect();
    // stable sort keeps the priority order among equal changes
    options.sort_by(|a, b| {
        let (x, y) = (a.change.abs(), b.change.abs());
        if (x - y).abs() <= TIE_TOLERANCE {
            std::cmp::Ordering::Equal
        } else {
            x.total_cmp(&y)
        }
    });
    let Some(first) = options.first() else {
        return Side::Right;
    };
    let w = threat_body.velocity();
    let inflate = cfg.inflate();
    for opt in &options {
        let v_uav = turned_rel_velocity(&threat.geom, opt.side, opt.target) + w;
        let conflict = all.iter().any(|n| {
            n.id() != threat_body.id()
                && conflict_time(own, &v_uav, n, inflate, cfg.horizon).is_some()
        });
        if !conflict {
            return opt.side;
        }
    }
    // Nothing is clear: keep turning the way the current manoeuvre turns
    // (two obstacles side by side: over or around both, instead of
    // alternating between their inner tangents).
    match prefer {
        Some(p) if options.iter().any(|o| o.side == p) => p,
        _ => first.side,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::{ObstacleState, collision_cone_check, plane_decomposition};
    use crate::plan::{Maneuver, PlainBody};

    const CFG: PlanConfig = PlanConfig {
        margin: 0.0,
        horizon: 1000.0,
        convergence_tolerance: 0.001,
    };

    fn own(id: u64, p: Vector3<f64>, v: Vector3<f64>) -> Own {
        Own::for_test(id, p, v)
    }

    fn body(id: u64, p: Vector3<f64>, v: Vector3<f64>, radius: f64) -> PlainBody {
        PlainBody {
            id,
            position: p,
            velocity: v,
            radius,
            is_uav: false,
            intent: None,
        }
    }

    /// The threats among `bodies`, as the plugin evaluates them.
    fn threats(own: &Own, bodies: &[PlainBody]) -> Vec<Threat> {
        bodies
            .iter()
            .enumerate()
            .filter_map(|(index, b)| {
                let rp = (b.radius + own.radius) * CFG.inflate();
                let obstacle = ObstacleState {
                    position: b.position,
                    velocity: b.velocity,
                    manoeuvres: b.is_uav,
                };
                let geom = plane_decomposition(&own.state, &obstacle, rp).ok()?;
                let check = collision_cone_check(&geom, CFG.horizon).ok()?;
                check.collision_predicted.then(|| Threat {
                    index,
                    rp,
                    t_ca: check.time_to_closest_approach.unwrap_or(f64::INFINITY),
                    geom,
                    check,
                })
            })
            .collect()
    }

    fn v3(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// The target velocity lies on the tangent: flown straight, the
    /// relative line never enters R_p, and with everything in one
    /// horizontal plane a horizontal tangent grazes it (closest approach =
    /// R_p). (Out of that plane a horizontal tangent grazes in projection
    /// only, and the 3-D miss is larger.)
    #[test]
    fn a_target_velocity_grazes_the_expanded_sphere() {
        let miss = |me: &Own, b: &PlainBody, v: Vector3<f64>| {
            let (los, rel) = (b.position - me.state.position, v - b.velocity);
            let s = los.dot(&rel) / rel.norm_squared();
            (los - rel * s).norm()
        };
        let me = own(1, v3(0.0, 0.0, 0.0), v3(100.0, 0.0, 0.0));
        for (b, coplanar) in [
            (
                body(2, v3(3000.0, 10.0, 0.0), v3(-20.0, 5.0, 0.0), 300.0),
                true,
            ),
            (
                body(2, v3(3000.0, 10.0, 20.0), v3(-20.0, 5.0, 3.0), 300.0),
                false,
            ),
        ] {
            let t = threats(&me, &[b]);
            assert_eq!(t.len(), 1);
            let mut horizontal = 0;
            for o in t[0].check.options.iter().flatten() {
                let v = target_velocity(&t[0].geom, &t[0].check, o.side, &b).unwrap();
                let m = miss(&me, &b, v);
                assert!(m >= t[0].rp * (1.0 - 1e-9), "{:?}: miss {m}", o.side);
                if coplanar && o.side.plane() == Plane::Horizontal {
                    horizontal += 1;
                    assert!(
                        (m - t[0].rp).abs() < 1e-6 * t[0].rp,
                        "{:?}: miss {m}",
                        o.side
                    );
                }
            }
            assert!(!coplanar || horizontal == 2);
        }
    }

    /// One threat and nothing else: the smallest change wins; a body
    /// sitting on that tangent's path moves the plan to another side,
    /// clear of both.
    #[test]
    fn the_plan_is_the_smallest_clear_change() {
        let me = own(1, v3(0.0, 0.0, 0.0), v3(100.0, 0.0, 0.0));
        // slightly left of the line of flight: turning right is smaller
        let obstacle = body(2, v3(3000.0, 50.0, 0.0), v3(0.0, 0.0, 0.0), 300.0);
        let alone = [obstacle];
        let t = threats(&me, &alone);
        let smallest = t[0].check.smallest_change().unwrap().side;
        assert_eq!(
            plan_maneuver(&me, &t, 0, &alone, &alone, &CFG).map(|p| (p.threat, p.side)),
            Some((0, smallest))
        );
        // a second body where that tangent leads
        let v = target_velocity(&t[0].geom, &t[0].check, smallest, &obstacle).unwrap();
        let blocker = body(3, v.normalize() * 6000.0, v3(0.0, 0.0, 0.0), 300.0);
        let both = [obstacle, blocker];
        let t = threats(&me, &both);
        assert_eq!(t.len(), 1, "the blocker is not a threat yet");
        let Plan {
            threat: k,
            side,
            first_conflict,
            reachable,
        } = plan_maneuver(&me, &t, 0, &both, &both, &CFG).unwrap();
        assert_eq!(first_conflict, f64::INFINITY);
        assert!(reachable);
        assert_eq!(k, 0);
        assert_ne!(side, smallest);
        let v = target_velocity(&t[0].geom, &t[0].check, side, &obstacle).unwrap();
        assert!(conflict_time(&me, &v, &blocker, CFG.inflate(), CFG.horizon).is_none());
    }

    /// Every tangent blocked: the plan whose first conflict comes latest.
    #[test]
    fn with_nothing_clear_the_latest_conflict_wins() {
        let me = own(1, v3(0.0, 0.0, 0.0), v3(100.0, 0.0, 0.0));
        let obstacle = body(2, v3(3000.0, 50.0, 0.0), v3(0.0, 0.0, 0.0), 300.0);
        let t = threats(&me, &[obstacle]);
        // one blocker on each tangent's path, at distances 4, 5, 6 and 7 km
        let mut bodies = vec![obstacle];
        for (i, o) in t[0].check.options.iter().flatten().enumerate() {
            let v = target_velocity(&t[0].geom, &t[0].check, o.side, &obstacle).unwrap();
            let d = 4000.0 + 1000.0 * i as f64;
            bodies.push(body(
                10 + i as u64,
                v.normalize() * d,
                v3(0.0, 0.0, 0.0),
                300.0,
            ));
        }
        let n = bodies.len() - 1;
        assert!(n >= 2, "{n} options");
        let t = threats(&me, &bodies);
        let plan = plan_maneuver(&me, &t, 0, &bodies, &bodies, &CFG).unwrap();
        let side = plan.side;
        // its first conflict: the blocker farthest away, about 7 km at 100 m/s
        assert!((60.0..80.0).contains(&plan.first_conflict), "{plan:?}");
        let last = t[0].check.options.iter().flatten().nth(n - 1).unwrap().side;
        assert_eq!(side, last, "the blocker farthest away");
    }

    /// The manoeuvre under way stands while its target misses every other
    /// threat; a new threat on its path ends it.
    #[test]
    fn a_plan_holds_until_a_threat_blocks_its_target() {
        let mut me = own(1, v3(0.0, 0.0, 0.0), v3(100.0, 0.0, 0.0));
        let obstacle = body(2, v3(3000.0, 50.0, 0.0), v3(0.0, 0.0, 0.0), 300.0);
        let t = threats(&me, &[obstacle]);
        let side = t[0].check.smallest_change().unwrap().side;
        me.maneuver = Some(Maneuver { threat: 2, side });
        let current = (0, t[0].geom, t[0].check);
        assert!(plan_holds(&me, Some(&current), &[obstacle], &t, &CFG));
        // a threat on the target velocity's path (and on today's too)
        let v = target_velocity(&t[0].geom, &t[0].check, side, &obstacle).unwrap();
        let closer = (v.normalize() + v3(1.0, 0.0, 0.0)).normalize() * 5000.0;
        let blocker = body(3, closer, v3(0.0, 0.0, 0.0), 800.0);
        let both = [obstacle, blocker];
        let t = threats(&me, &both);
        assert_eq!(t.len(), 2);
        assert!(!plan_holds(&me, Some(&current), &both, &t, &CFG));
        // no manoeuvre under way: nothing holds
        me.maneuver = None;
        assert!(!plan_holds(&me, Some(&current), &both, &t, &CFG));
    }

    /// The single-threat rule: the smallest change unless another body is
    /// on its path; with every option blocked, the preferred side.
    #[test]
    fn choose_side_avoids_other_bodies_and_keeps_the_preferred_turn() {
        let me = own(1, v3(0.0, 0.0, 0.0), v3(100.0, 0.0, 0.0));
        let obstacle = body(2, v3(3000.0, 50.0, 0.0), v3(0.0, 0.0, 0.0), 300.0);
        let t = threats(&me, &[obstacle])[0];
        let smallest = t.check.smallest_change().unwrap().side;
        assert_eq!(
            choose_side(&me, &t, &obstacle, &[obstacle], &CFG, None),
            smallest
        );
        let mut bodies = vec![obstacle];
        for (i, o) in t.check.options.iter().flatten().enumerate() {
            let v = target_velocity(&t.geom, &t.check, o.side, &obstacle).unwrap();
            bodies.push(body(
                10 + i as u64,
                v.normalize() * 5000.0,
                v3(0.0, 0.0, 0.0),
                300.0,
            ));
        }
        let prefer = t.check.options.iter().flatten().last().unwrap().side;
        assert_eq!(
            choose_side(&me, &t, &obstacle, &bodies, &CFG, Some(prefer)),
            prefer
        );
        assert_eq!(
            choose_side(&me, &t, &obstacle, &bodies, &CFG, None),
            smallest
        );
    }

    /// Reachability: near an obstacle only small changes can be flown in
    /// time at 3 g; far from it every tangent can. The plan prefers a
    /// reachable tangent with a late conflict to a clear one out of reach.
    #[test]
    fn unreachable_tangents_come_last() {
        let me = own(1, v3(0.0, 0.0, 0.0), v3(100.0, 0.0, 0.0));
        let near = body(2, v3(150.0, 30.0, 0.0), v3(0.0, 0.0, 0.0), 50.0);
        let t = threats(&me, &[near])[0];
        let opts: Vec<_> = t.check.options.iter().flatten().copied().collect();
        let ok: Vec<bool> = opts
            .iter()
            .map(|o| reachable(&me, &t, o, f64::INFINITY, &CFG))
            .collect();
        assert!(
            ok.iter().any(|&r| r) && ok.iter().any(|&r| !r),
            "{opts:?} {ok:?}"
        );
        let far = body(2, v3(4500.0, 20.0, 0.0), v3(0.0, 0.0, 0.0), 50.0);
        let tf = threats(&me, &[far])[0];
        assert!(tf.check.options.iter().flatten().all(|o| reachable(
            &me,
            &tf,
            o,
            f64::INFINITY,
            &CFG
        )));
        // block every reachable tangent of the near obstacle, late
        let mut bodies = vec![near];
        for (o, _) in opts.iter().zip(&ok).filter(|(_, r)| **r) {
            let v = target_velocity(&t.geom, &t.check, o.side, &near).unwrap();
            bodies.push(body(
                10 + bodies.len() as u64,
                v.normalize() * 2500.0,
                v3(0.0, 0.0, 0.0),
                100.0,
            ));
        }
        let ts = threats(&me, &bodies);
        let Plan {
            threat: k,
            side,
            reachable: r,
            ..
        } = plan_maneuver(&me, &ts, 0, &bodies, &bodies, &CFG).unwrap();
        assert!(r);
        assert_eq!(ts[k].index, 0);
        let o = ts[k].check.option(side).unwrap();
        assert!(reachable(&me, &ts[k], &o, f64::INFINITY, &CFG), "{side:?}");
    }
}
