//! One avoidance manoeuvre from start to end, and what the UAV does after it.
//!
//! # When a manoeuvre ends
//!
//! A manoeuvre is latched on one tangent ([`Side`], hence one plane) when the
//! cone check predicts a collision. Each step, [`maneuver_step`] classifies it:
//!
//! * [`ManeuverStatus::Converging`] — PN is turning the relative velocity onto
//!   the avoidance vector, |η| > tolerance.
//! * [`ManeuverStatus::Tracking`] — |η| <= tolerance: the relative velocity
//!   lies on the tangent. PN goes on (its command is then ≈ 0, because θ̇ ∝
//!   sin η), so the UAV follows the tangent line to the tangent point.
//! * [`ManeuverStatus::Clear`] — and, with `Tracking`, no command at all —
//!   once the straight line of the relative velocity already misses R_p
//!   ([`straight_line_clears`]): in the vertical plane as soon as that
//!   holds, and in the horizontal plane against a body that does not
//!   manoeuvre (an obstacle) too, on whichever side the line clears: an
//!   obstacle on waypoints that turns away leaves the line clear on the
//!   other side, and chasing the latched tangent would follow it (a UAV at
//!   100 m/s, N = 2.2, turned after such an obstacle for a whole 30 s run).
//!   Against another UAV the horizontal hold needs the relative velocity on
//!   or beyond its own tangent: the pair agreed on sides, and a line clear on
//!   the other side of a UAV that is turning does not stay clear. For a still
//!   or constant-velocity obstacle a straight line that misses keeps
//!   missing, so holding course is safe.
//!   It is what keeps the vertical manoeuvre sane: when the UAV does not
//!   fly in the LOS's vertical plane (ψ_rel ≠ σ1), the paper's θ = σ2 ± ε2
//!   (eq. 11–17) is the tangent in a plane the UAV is not moving in; that
//!   plane swings round as the UAV draws level with the obstacle, θ keeps
//!   moving although the 3-D pass is already clear, and chasing it demands
//!   ever larger overloads near the obstacle (found by the property tests:
//!   saturation at 5 g with N far below N_max; inside an obstacle's
//!   footprint, where that plane swings fastest, the vertical tangent is
//!   therefore the exact one of the plane of the relative motion,
//!   [`super::cone::vertical_frame`]). In the horizontal plane the
//!   projected problem is exactly planar and the law converges from inside
//!   the cone, so there this only triggers after an overshoot.
//! * [`ManeuverStatus::Passed`] — the in-plane range rate is >= 0 (ṙ for the
//!   horizontal plane, ρ̇ for the vertical one): the closest approach in the
//!   manoeuvre plane, which for a converged pass is the tangent point, is
//!   behind. This is where θ stops being meaningful — at the tangent point L
//!   = 0 and θ̇ ∝ 1/L, and after it the chosen tangent no longer points along
//!   the track — so the law hands back control *before* θ is evaluated there.
//!   In discrete time the command stops one step early, when the tangent
//!   point is less than one step ahead (`L <= v_rel dt`): within that step θ
//!   would become undefined, and no command held over it can do better than
//!   the straight tangent the UAV is already on. The manoeuvre still counts
//!   as under way (so nothing else, such as the turn back to a goal, acts
//!   at the closest approach) until the range opens.
//!   Once passed, the manoeuvre is over; it is never resumed.
//! * [`ManeuverStatus::Degenerate`] — the latched plane has no avoidance
//!   vector here (horizontal plane with r <= R_p: the UAV is above or below
//!   the obstacle inside its horizontal footprint, only possible if a pass
//!   was not converged; vertical plane with r = 0). No command: the UAV holds
//!   course for that step.
//!
//! The PN command never steers *into* the obstacle: it turns the relative
//! velocity toward the tangent, which is outside the cone, and its
//! no-overshoot guard lands on the tangent instead of crossing it
//! ([`super::pn::pn_command`]).
//!
//! # After the manoeuvre
//!
//! Without a goal the UAV holds its course (the paper's simulation: zero
//! rates). With a goal it resumes toward it with [`resume_command`], a
//! proportional turn of the velocity onto the goal direction inside the
//! overload limit. Resuming may point the UAV back at an obstacle; the layer
//! above re-runs the cone check every step, and a predicted collision starts a
//! new manoeuvre — the manoeuvre law itself is never asked to steer toward a
//! goal.

use nalgebra::Vector3;

use super::avoidance::{AvoidanceVector, avoidance_vector};
use super::cone::{Plane, Side};
use super::error::{GuidanceError, finite_vec, positive};
use super::geometry::{PlaneDecomposition, UavState, wrap_angle};
use super::pn::{OverloadLimit, PnCommand, UavRates, pn_command};

/// Where a latched manoeuvre stands (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ManeuverStatus {
    /// |η| above the tolerance: turning onto the avoidance vector.
    Converging,
    /// |η| within the tolerance: following the tangent.
    Tracking,
    /// The relative velocity is beyond the tangent (on the outside of the
    /// cone by more than the tolerance) and its straight line misses R_p:
    /// hold course until the pass.
    Clear,
    /// The closest approach in the manoeuvre plane is behind: the manoeuvre
    /// has ended.
    Passed,
    /// The latched plane is degenerate here: hold course this step.
    Degenerate,
}

/// Parameters of the PN manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManeuverConfig {
    /// Navigation gain N (> 2).
    pub gain: f64,
    /// Overload limit.
    pub limit: OverloadLimit,
    /// |η| at or below which the manoeuvre counts as converged, rad
    /// ([`super::gains::DEFAULT_CONVERGENCE_TOLERANCE`] = 0.1° by default).
    pub convergence_tolerance: f64,
}

/// The result of [`maneuver_step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManeuverStep {
    /// Status of the manoeuvre.
    pub status: ManeuverStatus,
    /// The avoidance vector (`None` when passed or degenerate).
    pub avoidance: Option<AvoidanceVector>,
    /// The PN command (`None` when passed or degenerate: hold course).
    pub command: Option<PnCommand>,
}

impl ManeuverStep {
    /// The UAV rates to apply: the PN command's, or zero (hold course).
    pub fn rates(&self) -> UavRates {
        self.command.map(|c| c.rates).unwrap_or_default()
    }
}

/// One step of a manoeuvre latched on `side`, for a step of `dt` s: its
/// status and, while it lasts, the avoidance vector and the PN command (see
/// the module documentation for when it ends).
///
/// Errors: invalid gain, limit, tolerance, dt or UAV state. Geometric
/// degeneracies are not errors here but [`ManeuverStatus::Degenerate`]; a zero
/// relative velocity is [`ManeuverStatus::Passed`] (the pair no longer closes).
pub fn maneuver_step(
    uav: &UavState,
    geom: &PlaneDecomposition,
    side: Side,
    cfg: &ManeuverConfig,
    dt: f64,
) -> Result<ManeuverStep, GuidanceError> {
    positive("convergence tolerance", cfg.convergence_tolerance)?;
    let ended = ManeuverStep {
        status: ManeuverStatus::Passed,
        avoidance: None,
        command: None,
    };
    if geom.relative_velocity_is_zero() {
        return Ok(ended);
    }
    let av = match avoidance_vector(geom, side) {
        Ok(av) => av,
        Err(GuidanceError::DegeneratePlane { .. }) => {
            // Horizontal plane: r <= R_p or no horizontal relative motion;
            // vertical plane: r = 0. Still report a pass when opening.
            let opening = match side.plane() {
                Plane::Horizontal => {
                    geom.r > 0.0 && super::avoidance::horizontal_range_rate(geom)? >= 0.0
                }
                Plane::Vertical => super::avoidance::range_rate(geom) >= 0.0,
            };
            let status = if opening {
                ManeuverStatus::Passed
            } else {
                ManeuverStatus::Degenerate
            };
            return Ok(ManeuverStep {
                status,
                avoidance: None,
                command: None,
            });
        }
        Err(e) => return Err(e),
    };
    if av.range_rate >= 0.0 {
        return Ok(ended);
    }
    let converged = av.eta.abs() <= cfg.convergence_tolerance;
    // The tangent point is reached within this step: θ is about to become
    // undefined (L → 0, θ̇ ∝ 1/L), so no command is given; the manoeuvre
    // ends at the next step, when the range opens.
    if av.tangent_length <= av.rel_speed * dt {
        return Ok(ManeuverStep {
            status: if converged {
                ManeuverStatus::Tracking
            } else {
                ManeuverStatus::Converging
            },
            avoidance: Some(av),
            command: None,
        });
    }
    // The straight line already misses (horizontal, against another UAV:
    // and the velocity is on or beyond the tangent): nothing left to steer.
    // See the module docs.
    let outside = side.sign() * av.eta <= cfg.convergence_tolerance;
    let may_hold = outside || side.plane() == Plane::Vertical || !geom.threat_manoeuvres;
    if may_hold && straight_line_clears(geom, side.plane()) {
        return Ok(ManeuverStep {
            status: if converged {
                ManeuverStatus::Tracking
            } else {
                ManeuverStatus::Clear
            },
            avoidance: Some(av),
            command: None,
        });
    }
    let command = pn_command(uav, geom, &av, cfg.gain, &cfg.limit, dt)?;
    let status = if converged {
        ManeuverStatus::Tracking
    } else {
        ManeuverStatus::Converging
    };
    Ok(ManeuverStep {
        status,
        avoidance: Some(av),
        command: Some(command),
    })
}

/// The plane's exact sufficient test for a miss on the current straight
/// line: horizontal, the projected line misses the projected disc
/// (|ψ_rel − σ1| >= ε1, eq. 1 negated); vertical, the 3-D line misses the
/// sphere (angle(v_rel, LOS) >= ε2), which `φ_rel` on the far side of σ2 ± ε2
/// implies but does not require when ψ_rel ≠ σ1.
pub fn straight_line_clears(geom: &PlaneDecomposition, plane: Plane) -> bool {
    match plane {
        Plane::Horizontal => geom
            .eps1
            .is_some_and(|e1| wrap_angle(geom.rel_heading - geom.sigma1).abs() >= e1),
        Plane::Vertical => {
            let v = geom.rel_velocity;
            geom.los.cross(&v).norm().atan2(geom.los.dot(&v)) >= geom.eps2
        }
    }
}

/// The command that turns the UAV back toward a goal after a manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResumeCommand {
    /// Rates to apply (speed rate 0: the speed is held).
    pub rates: UavRates,
    /// Normal overload commanded, g.
    pub overload: f64,
    /// The proportional demand exceeded the limit and was scaled down.
    pub saturated: bool,
    /// Remaining angle between velocity and goal direction, rad.
    pub angle_to_goal: f64,
    /// Distance to the goal, m.
    pub distance: f64,
}

/// Resume toward `goal` (m): heading and flight-path rates
/// `ψ̇ = wrap(ψ_goal − ψ)/τ`, `φ̇ = (φ_goal − φ)/τ` with time constant
/// `time_constant` (s), scaled down together so that the normal acceleration
/// `v sqrt((ψ̇ cos φ)² + φ̇²)` stays within `limit`. The speed is held. At the
/// goal itself (distance 0) the rates are zero, and so they are while the
/// goal lies inside one of the two tightest horizontal turn circles (radius
/// `v² cos φ / (n_max g)`), which no turn can reach: the UAV flies straight
/// until it can turn onto the goal instead of orbiting it.
///
/// This is not part of the paper; it is the "what next" of the module
/// documentation.
pub fn resume_command(
    uav: &UavState,
    goal: &Vector3<f64>,
    limit: &OverloadLimit,
    time_constant: f64,
) -> Result<ResumeCommand, GuidanceError> {
    uav.validate()?;
    finite_vec("goal", goal)?;
    limit.validate()?;
    positive("resume time constant", time_constant)?;
    let d = goal - uav.position;
    let distance = d.norm();
    if distance == 0.0 {
        return Ok(ResumeCommand {
            rates: UavRates::default(),
            overload: 0.0,
            saturated: false,
            angle_to_goal: 0.0,
            distance,
        });
    }
    // A goal inside one of the two tightest horizontal turn circles cannot
    // be reached by turning (the UAV would orbit it): fly straight until it
    // is outside them.
    let turn_radius = uav.speed * uav.speed * uav.flight_path.cos() / limit.max_normal_accel();
    let (sh, ch) = uav.heading.sin_cos();
    let side = Vector3::new(-sh, ch, 0.0) * turn_radius;
    let goal_h = Vector3::new(d.x, d.y, 0.0);
    if (goal_h - side).norm() < turn_radius || (goal_h + side).norm() < turn_radius {
        return Ok(ResumeCommand {
            rates: UavRates::default(),
            overload: 0.0,
            saturated: false,
            angle_to_goal: uav.velocity().angle(&d),
            distance,
        });
    }
    let horizontal = d.x.hypot(d.y);
    let goal_heading = if horizontal > 0.0 {
        d.y.atan2(d.x)
    } else {
        uav.heading
    };
    let goal_fp = d.z.atan2(horizontal);
    let e_psi = wrap_angle(goal_heading - uav.heading);
    let e_phi = goal_fp - uav.flight_path;
    let mut psi_dot = e_psi / time_constant;
    let mut phi_dot = e_phi / time_constant;
    let cp = uav.flight_path.cos();
    // Near the goal the lag law alone diverges: the bearing grows at
    // v_h sin(e)/d_h while e/τ closes it, faster whenever d_h < v_h τ, so a
    // UAV that arrives off its line turns ever harder, the goal falls into
    // its turn circle, it flies straight out and comes back: an orbit
    // (`crossing_flows_10000`: a UAV circled its goal for 60 s). The arc
    // tangent to the velocity through the goal, heading rate
    // 2 v_h sin(e)/d_h, hits the goal exactly and keeps that rate along
    // the way; it needs at most the tightest turn while the goal is
    // outside the turn circles (checked above). So the heading rate is at
    // least the arc's; far from the goal the lag law is the larger.
    if horizontal > 0.0 {
        let arc = 2.0 * uav.speed * cp * e_psi.sin() / horizontal;
        if arc.abs() > psi_dot.abs() && arc * e_psi > 0.0 {
            psi_dot = arc;
        }
    }
    let normal = uav.speed * (psi_dot * cp).hypot(phi_dot);
    let max = limit.max_normal_accel();
    let saturated = normal > max;
    if saturated {
        let k = max / normal;
        psi_dot *= k;
        phi_dot *= k;
    }
    let angle_to_goal = uav.velocity().angle(&d);
    Ok(ResumeCommand {
        rates: UavRates {
            speed_rate: 0.0,
            heading_rate: psi_dot,
            flight_path_rate: phi_dot,
        },
        overload: normal.min(max) / limit.gravity,
        saturated,
        angle_to_goal,
        distance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::gains::DEFAULT_CONVERGENCE_TOLERANCE;
    use crate::guidance::geometry::{ObstacleState, plane_decomposition};

    fn cfg() -> ManeuverConfig {
        ManeuverConfig {
            gain: 3.0,
            limit: OverloadLimit::new(5.0),
            convergence_tolerance: DEFAULT_CONVERGENCE_TOLERANCE,
        }
    }

    #[test]
    fn passed_when_opening_and_no_command() {
        let uav = UavState::new(Vector3::zeros(), 100.0, std::f64::consts::PI, 0.0);
        let obs = ObstacleState::still(Vector3::new(5_000.0, 100.0, 0.0));
        let g = plane_decomposition(&uav, &obs, 500.0).unwrap();
        for side in Side::PRIORITY {
            let s = maneuver_step(&uav, &g, side, &cfg(), 0.01).unwrap();
            assert_eq!(s.status, ManeuverStatus::Passed, "{side:?}");
            assert_eq!(s.rates(), UavRates::default());
        }
    }

    #[test]
    fn converging_then_tracking() {
        let uav = UavState::new(Vector3::zeros(), 100.0, 0.0, 0.0);
        let obs = ObstacleState::still(Vector3::new(5_000.0, 0.0, 0.0));
        let g = plane_decomposition(&uav, &obs, 500.0).unwrap();
        let s = maneuver_step(&uav, &g, Side::Left, &cfg(), 0.01).unwrap();
        assert_eq!(s.status, ManeuverStatus::Converging);
        assert!(s.rates().heading_rate > 0.0);
        // exactly on the left tangent: tracking, and PN asks for ~nothing
        let eps = g.eps1.unwrap();
        let uav = UavState::new(Vector3::zeros(), 100.0, eps, 0.0);
        let g = plane_decomposition(&uav, &obs, 500.0).unwrap();
        let s = maneuver_step(&uav, &g, Side::Left, &cfg(), 0.01).unwrap();
        assert_eq!(s.status, ManeuverStatus::Tracking);
        assert!(s.rates().heading_rate.abs() < 1e-12);
    }

    #[test]
    fn degenerate_horizontal_plane_holds_course() {
        // above the obstacle, inside its horizontal footprint, still closing
        let uav = UavState::new(Vector3::new(0.0, 0.0, 1_000.0), 100.0, 0.0, 0.0);
        let obs = ObstacleState::still(Vector3::new(100.0, 0.0, 0.0));
        let g = plane_decomposition(&uav, &obs, 500.0).unwrap();
        let s = maneuver_step(&uav, &g, Side::Left, &cfg(), 0.01).unwrap();
        assert_eq!(s.status, ManeuverStatus::Degenerate);
        assert_eq!(s.rates(), UavRates::default());
    }

    #[test]
    fn resume_does_not_orbit_a_goal_inside_the_turn_circle() {
        // 200 m/s at 2 g: turn radius 2 039 m; a goal 500 m abeam is
        // inside the left turn circle
        let uav = UavState::new(Vector3::zeros(), 200.0, 0.0, 0.0);
        let limit = OverloadLimit::new(2.0);
        let c = resume_command(&uav, &Vector3::new(0.0, 500.0, 0.0), &limit, 1.0).unwrap();
        assert_eq!(c.rates, UavRates::default());
        // far enough abeam, it turns
        let c = resume_command(&uav, &Vector3::new(0.0, 5_000.0, 0.0), &limit, 1.0).unwrap();
        assert!(c.rates.heading_rate > 0.0);
    }

    /// A UAV arriving off its line near the goal (the goal outside its
    /// turn circles, the first two within v τ = 200 m) flies the arc
    /// through it and passes within a metre in one pass, at most at its
    /// overload limit; the lag law alone missed the first by 24 m.
    #[test]
    fn resume_hits_a_near_goal_off_the_line() {
        let limit = OverloadLimit::new(3.0);
        for (bearing_deg, distance) in [
            (10.0_f64, 180.0),
            (5.0, 100.0),
            (40.0, 500.0),
            (-60.0, 900.0),
        ] {
            let b = bearing_deg.to_radians();
            let goal = Vector3::new(b.cos(), b.sin(), 0.0) * distance;
            let mut uav = UavState::new(Vector3::zeros(), 100.0, 0.0, 0.0);
            let dt = 0.001;
            let mut closest = f64::INFINITY;
            // the arc is at most 1.21 d long (e <= 60°): one pass, no orbit
            let steps = (1.5 * distance / 100.0 / dt) as usize;
            for _ in 0..steps {
                let c = resume_command(&uav, &goal, &limit, 2.0).unwrap();
                assert!(c.overload <= 3.0 + 1e-12);
                uav.heading += c.rates.heading_rate * dt;
                uav.position += uav.velocity() * dt;
                closest = closest.min((goal - uav.position).norm());
            }
            assert!(
                closest < 1.0,
                "bearing {bearing_deg}°, {distance} m: {closest} m"
            );
        }
    }

    #[test]
    fn resume_turns_toward_goal_within_limit() {
        let uav = UavState::new(Vector3::zeros(), 200.0, 0.0, 0.0);
        let limit = OverloadLimit::new(2.0);
        let goal = Vector3::new(-10_000.0, 10_000.0, 5_000.0);
        let c = resume_command(&uav, &goal, &limit, 1.0).unwrap();
        assert!(c.saturated);
        assert!(c.overload <= 2.0 + 1e-12);
        assert!(c.rates.heading_rate > 0.0 && c.rates.flight_path_rate > 0.0);
        let at_goal = resume_command(&uav, &Vector3::zeros(), &limit, 1.0).unwrap();
        assert_eq!(at_goal.rates, UavRates::default());
        assert!(resume_command(&uav, &goal, &limit, 0.0).is_err());
        assert!(resume_command(&uav, &Vector3::new(f64::NAN, 0.0, 0.0), &limit, 1.0).is_err());
    }
}
