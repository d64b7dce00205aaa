//! Collision estimation (paper §2.2): the two planar cone tests, eqs (1)–(2),
//! the exact 3-D cone test on the relative velocity, the look-ahead horizon,
//! and the angle change each of the four tangent options needs.
//!
//! Entry point: [`collision_cone_check`].

use std::f64::consts::FRAC_PI_2;

use super::error::GuidanceError;
use super::geometry::{PlaneDecomposition, wrap_angle};

/// Two angles closer than this (rad) count as a tie when choosing the tangent
/// option with the smallest needed change.
pub const TIE_TOLERANCE: f64 = 1e-9;

pub use super::plane::Plane;

/// Which tangent of the obstacle cone the velocity is steered onto.
///
/// The side also fixes the plane: `Left`/`Right` are horizontal, `Up`/`Down`
/// vertical. "Left" is counter-clockwise seen from above (towards larger ψ).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Side {
    /// Horizontal tangent θ = σ1 + ε1.
    Left,
    /// Horizontal tangent θ = σ1 − ε1.
    Right,
    /// Vertical tangent θ = σ2 + ε2.
    Up,
    /// Vertical tangent θ = σ2 − ε2 (the one of the paper's eq. 14).
    Down,
}

impl Side {
    /// All four options in tie-break priority order: when two needed changes
    /// are equal within [`TIE_TOLERANCE`], the earlier one wins. Right comes
    /// first so that two UAVs meeting exactly head-on both turn right (as in
    /// the rules of the air) and separate instead of mirroring into each
    /// other; the horizontal plane comes before the vertical one.
    pub const PRIORITY: [Side; 4] = [Side::Right, Side::Left, Side::Up, Side::Down];

    /// The plane this side belongs to.
    pub fn plane(self) -> Plane {
        match self {
            Side::Left | Side::Right => Plane::Horizontal,
            Side::Up | Side::Down => Plane::Vertical,
        }
    }

    /// +1 for Left/Up (θ = σ + ε), −1 for Right/Down (θ = σ − ε).
    pub fn sign(self) -> f64 {
        match self {
            Side::Left | Side::Up => 1.0,
            Side::Right | Side::Down => -1.0,
        }
    }

    /// Lower-case name, as used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
            Side::Up => "up",
            Side::Down => "down",
        }
    }
}

impl Plane {
    /// Lower-case name, as used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Plane::Horizontal => "horizontal",
            Plane::Vertical => "vertical",
        }
    }
}

/// One tangent option of the cone and the change of the relative velocity's
/// angle it needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentOption {
    /// Which tangent.
    pub side: Side,
    /// Its angle θ: a heading (horizontal) or a flight-path angle (vertical),
    /// rad.
    pub target: f64,
    /// The signed change `θ − ψ_rel` (wrapped to (−π, π]) or `θ − φ_rel`, rad.
    /// Its magnitude is η0 if this option is chosen.
    pub change: f64,
}

/// Result of [`collision_cone_check`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConeCheck {
    /// Eq. (1) on the relative velocity: σ1 − ε1 < ψ_rel < σ1 + ε1 (true when
    /// the UAV is inside the obstacle's horizontal footprint, r <= R_p, and
    /// the relative velocity has a horizontal part or is zero).
    pub horizontal_in_cone: bool,
    /// Eq. (2) on the relative velocity: σ2 − ε2 < φ_rel < σ2 + ε2.
    pub vertical_in_cone: bool,
    /// The paper's prediction: eqs (1) and (2) both hold. Necessary for a
    /// collision but not sufficient (NOTES.md).
    pub planar_predicts_collision: bool,
    /// The range is decreasing: `los · v_rel > 0`.
    pub closing: bool,
    /// Angle between the relative velocity and the LOS, rad (π/2 when the
    /// relative velocity is zero).
    pub los_angle: f64,
    /// The exact 3-D test: closing and `angle(v_rel, LOS) < asin(R_p/ρ)`.
    pub in_cone_3d: bool,
    /// Time to closest approach on straight lines, s (`None` when not closing
    /// or when the relative velocity is zero).
    pub time_to_closest_approach: Option<f64>,
    /// Distance at the straight-line closest approach, m (ρ when not closing).
    pub miss_distance: f64,
    /// Time until the straight-line relative motion first touches R_p, s
    /// (`None` when it never does).
    pub time_to_contact: Option<f64>,
    /// The straight-line relative motion touches R_p within the look-ahead
    /// horizon (`time_to_contact <= horizon`; already inside counts).
    /// Why contact and not the closest approach: a slow overtake or a
    /// convergent lane closes at 1 m/s, its closest approach lies minutes
    /// ahead, and a horizon on it hid the pair until it was inside R_p.
    pub within_horizon: bool,
    /// The verdict the guidance acts on: `in_cone_3d && within_horizon`.
    pub collision_predicted: bool,
    /// The four tangent options in [`Side::PRIORITY`] order; `None` where the
    /// plane is degenerate (horizontal when r <= R_p or the relative velocity
    /// has no horizontal part; every option when the relative velocity is
    /// zero) or the tangent is unreachable (a vertical tangent beyond ±90°).
    pub options: [Option<TangentOption>; 4],
}

impl ConeCheck {
    /// The option with the smallest needed |change| (paper §2.3: "compare the
    /// size of the angle changes"), ties within [`TIE_TOLERANCE`] broken by
    /// [`Side::PRIORITY`]. `None` when no option is available.
    pub fn smallest_change(&self) -> Option<TangentOption> {
        let min = self
            .options
            .iter()
            .flatten()
            .map(|o| o.change.abs())
            .fold(f64::INFINITY, f64::min);
        self.options
            .iter()
            .flatten()
            .find(|o| o.change.abs() <= min + TIE_TOLERANCE)
            .copied()
    }

    /// The option for a given side, if available.
    pub fn option(&self, side: Side) -> Option<TangentOption> {
        self.options
            .iter()
            .flatten()
            .find(|o| o.side == side)
            .copied()
    }
}

/// Eq. (1): `σ1 − ε1 < ψ < σ1 + ε1`, with the angle difference wrapped.
pub fn horizontal_cone_test(sigma1: f64, eps1: f64, heading: f64) -> bool {
    wrap_angle(heading - sigma1).abs() < eps1
}

/// Eq. (2): `σ2 − ε2 < φ < σ2 + ε2`.
pub fn vertical_cone_test(sigma2: f64, eps2: f64, flight_path: f64) -> bool {
    (flight_path - sigma2).abs() < eps2
}

/// The tangent angle θ of `side` in the decomposed geometry, rad:
/// horizontal σ1 ± ε1 (eq. 1's bounds, as a heading); vertical, in the
/// plane [`vertical_frame`] picks: the paper's σ2 ± ε2 (the tangent in the
/// plane rOZ through the LOS), or σ2' ± α, the tangent inside the vertical
/// plane of the relative motion ([`vertical_tangent_in`] at ψ_rel). `None`
/// for a horizontal side when r <= R_p.
pub fn tangent_angle(geom: &PlaneDecomposition, side: Side) -> Option<f64> {
    match side.plane() {
        Plane::Horizontal => geom.eps1.map(|e| wrap_angle(geom.sigma1 + side.sign() * e)),
        Plane::Vertical => match vertical_frame(geom) {
            VerticalFrame::LineOfSight => Some(geom.sigma2 + side.sign() * geom.eps2),
            VerticalFrame::RelativeMotion => vertical_tangent_in(geom, geom.rel_heading, side),
        },
    }
}

/// The vertical plane the vertical tangent and its rate are taken in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VerticalFrame {
    /// The paper's plane rOZ through the LOS (σ2 ± ε2, eq. 17).
    LineOfSight,
    /// The vertical plane that contains v_rel
    /// ([`super::geometry::MotionPlane`]).
    RelativeMotion,
}

/// Which vertical plane the vertical manoeuvre works in: the plane of the
/// relative motion while the UAV is inside the sphere's footprint
/// (r <= R_p, where the horizontal cone does not exist) of a body that does
/// not manoeuvre; the paper's rOZ otherwise.
///
/// Why the switch: rOZ is spanned by Z and the LOS's horizontal part, of
/// length r. As a vertical pass goes under or over the centre (r → 0) that
/// plane swings (σ1 turns by up to 180° within a step, σ2 folds at ±90°),
/// and θ = σ2 ± ε2 leaves a line that is already a tangent: every saturated
/// step and every unfinished manoeuvre of the 100 000-encounter sweep was
/// such a pass, at r of 0.1–30 m. The plane of the relative motion is
/// continuous there and cuts the sphere in a circle (radius √(R_p² − y²),
/// y <= r <= R_p), so its tangent is exact. Outside the footprint the
/// paper's tangent is kept on purpose: off the LOS's plane it passes
/// farther out than the exact one, and in dense traffic that margin is what
/// keeps UAV pairs apart (BENCHMARKS.md, "The long sweep's exceptions"). At
/// r = R_p the
/// two tangents differ by the off-plane margin; θ steps by it, the rate
/// law (PN on θ̇) does not, and on the clear side the manoeuvre holds.
///
/// Against another UAV rOZ is kept inside the footprint too: the exact
/// tangent is exact only while the threat's velocity is held, and a UAV
/// turns; the switch for UAV pairs as well cost the dense sphere scenes
/// collisions (BENCHMARKS.md, "The exact vertical tangent inside an
/// obstacle's footprint"). A relative velocity with no horizontal part has
/// no plane of motion: rOZ then.
pub fn vertical_frame(geom: &PlaneDecomposition) -> VerticalFrame {
    let inside_footprint = geom.eps1.is_none();
    let has_heading = geom.rel_horizontal_speed >= super::geometry::MIN_RELATIVE_SPEED;
    // |across| <= r <= R_p inside the footprint, so the plane of motion cuts
    // the sphere but for the edge |across| = r = R_p: checked, since the
    // tangent there would be undefined
    if !geom.threat_manoeuvres
        && inside_footprint
        && has_heading
        && geom.motion_plane().section_radius.is_some()
    {
        VerticalFrame::RelativeMotion
    } else {
        VerticalFrame::LineOfSight
    }
}

/// The elevation (rad) of `side`'s tangent to the sphere in the vertical
/// plane of heading `heading`: σ2' ± α of [`super::geometry::motion_plane`];
/// `None` when that plane misses the sphere or `side` is horizontal.
pub fn vertical_tangent_in(geom: &PlaneDecomposition, heading: f64, side: Side) -> Option<f64> {
    if side.plane() != Plane::Vertical {
        return None;
    }
    let m = super::geometry::motion_plane(&geom.los, geom.expanded_radius, heading);
    m.half_angle.map(|a| m.sigma + side.sign() * a)
}

/// Collision check of paper §2.2 for a still or moving obstacle (relative
/// velocity), with a look-ahead `horizon` (s, > 0, may be `f64::INFINITY`) on
/// the time to contact with R_p.
///
/// Reports both the paper's planar tests (eqs 1–2, applied to ψ_rel and φ_rel)
/// and the exact 3-D test `angle(v_rel, LOS) < asin(R_p/ρ)` (NOTES.md); the
/// guidance acts on the exact one. A zero relative velocity is not an error
/// here: the pair never closes, so no collision is predicted and no option is
/// offered.
pub fn collision_cone_check(
    geom: &PlaneDecomposition,
    horizon: f64,
) -> Result<ConeCheck, GuidanceError> {
    if horizon.is_nan() {
        return Err(GuidanceError::NonFinite {
            what: "look-ahead horizon",
            value: horizon,
        });
    }
    if horizon <= 0.0 {
        return Err(GuidanceError::NonPositive {
            what: "look-ahead horizon",
            value: horizon,
        });
    }
    let zero_rel = geom.relative_velocity_is_zero();
    let has_horizontal = geom.rel_horizontal_speed >= super::geometry::MIN_RELATIVE_SPEED;

    let horizontal_in_cone = match geom.eps1 {
        Some(e1) => has_horizontal && horizontal_cone_test(geom.sigma1, e1, geom.rel_heading),
        None => true,
    };
    let vertical_in_cone =
        !zero_rel && vertical_cone_test(geom.sigma2, geom.eps2, geom.rel_flight_path);

    let v = geom.rel_velocity;
    let b = geom.los.dot(&v);
    let closing = !zero_rel && b > 0.0;
    let los_angle = if zero_rel {
        std::f64::consts::FRAC_PI_2
    } else {
        geom.los.cross(&v).norm().atan2(b)
    };
    let in_cone_3d = closing && los_angle < geom.eps2;
    let v2 = geom.rel_speed * geom.rel_speed;
    let (time_to_closest_approach, miss_distance) = if closing {
        let t = b / v2;
        (Some(t), (geom.los - v * t).norm())
    } else {
        (None, geom.rho)
    };
    let time_to_contact = if closing {
        let rp = geom.expanded_radius;
        let c = geom.rho * geom.rho - rp * rp;
        (b * b - v2 * c >= 0.0).then(|| contact_time(c, b, v2))
    } else {
        None
    };
    let within_horizon = time_to_contact.is_some_and(|t| t <= horizon);

    let mut options = [None; 4];
    if !zero_rel {
        for (slot, side) in options.iter_mut().zip(Side::PRIORITY) {
            let current = match side.plane() {
                Plane::Horizontal if !has_horizontal => continue,
                Plane::Horizontal => geom.rel_heading,
                Plane::Vertical => geom.rel_flight_path,
            };
            // an elevation beyond ±90° is not a flight-path angle: that
            // vertical tangent is unreachable (a UAV climbing vertically at
            // an obstacle straight above can only pitch down, away from it)
            let reachable = |t: f64| side.plane() == Plane::Horizontal || t.abs() <= FRAC_PI_2;
            if let Some(target) = tangent_angle(geom, side).filter(|&t| reachable(t)) {
                let change = match side.plane() {
                    Plane::Horizontal => wrap_angle(target - current),
                    Plane::Vertical => target - current,
                };
                *slot = Some(TangentOption {
                    side,
                    target,
                    change,
                });
            }
        }
    }

    Ok(ConeCheck {
        horizontal_in_cone,
        vertical_in_cone,
        planar_predicts_collision: horizontal_in_cone && vertical_in_cone,
        closing,
        los_angle,
        in_cone_3d,
        time_to_closest_approach,
        miss_distance,
        time_to_contact,
        within_horizon,
        collision_predicted: in_cone_3d && within_horizon,
        options,
    })
}

/// The verdict of [`collision_cone_check`] (`collision_predicted`: closing,
/// `angle(v_rel, LOS) < asin(R_p/ρ)` and contact with R_p within
/// `horizon`) from the LOS vector (obstacle − UAV, m) and the relative
/// velocity (UAV − obstacle, m/s) alone, without trigonometry: closing is
/// `LOS·v > 0`, the cone test is `|LOS × v|² / |v|² < R_p²` (the
/// straight-line miss distance is ρ sin(angle)), the horizon test is
/// [`contact_within`]. A cheap filter for many candidates; the unit tests
/// show it agrees with the full check.
pub fn collision_predicted(
    los: &nalgebra::Vector3<f64>,
    rel_velocity: &nalgebra::Vector3<f64>,
    expanded_radius: f64,
    horizon: f64,
) -> bool {
    let b = los.dot(rel_velocity);
    let v2 = rel_velocity.norm_squared();
    let min = super::geometry::MIN_RELATIVE_SPEED;
    if b <= 0.0 || v2 < min * min {
        return false;
    }
    let r2 = expanded_radius * expanded_radius;
    los.cross(rel_velocity).norm_squared() < r2 * v2
        && contact_within(los.norm_squared(), b, v2, r2, horizon)
}

/// The first time the straight-line relative motion touches R_p, s, from
/// `c = ρ² − R_p²`, `b = LOS·v` and `v2 = |v|²` of a closing pair that
/// does touch it: the smaller root of `|LOS − v t| = R_p`, written without
/// the cancellation of `b − √disc` (a time <= 0 when already inside).
#[inline]
pub fn contact_time(c: f64, b: f64, v2: f64) -> f64 {
    c / (b + (b * b - v2 * c).max(0.0).sqrt())
}

/// For a closing pair (`b = LOS·v > 0`) whose straight-line miss is inside
/// R_p (`r2 = R_p²`): the first contact with R_p comes within `horizon`.
/// Either the closest approach does (`b <= H |v|²`, contact comes before
/// it), or the closest approach lies beyond and the position at `H` is
/// already inside: `|LOS − v H|² = ρ² − 2bH + H²|v|² < R_p²`. Inside R_p
/// now, contact is past: one of the two then holds.
#[inline]
pub fn contact_within(rho2: f64, b: f64, v2: f64, r2: f64, horizon: f64) -> bool {
    b <= horizon * v2 || rho2 - 2.0 * b * horizon + horizon * horizon * v2 < r2
}

/// True when [`collision_predicted`] is certainly false for the whole next
/// `tau` seconds, whatever the two bodies do within a bound on their
/// relative acceleration: a certificate that lets a caller skip the test
/// for that long (time-to-threat scheduling).
///
/// `los` (obstacle − UAV, m) and `rel_velocity` (UAV − obstacle, m/s) are
/// the current state, `rel_accel` (m/s²) bounds |dv_rel/dt| over the window
/// (for a fixed-step trapezoidal integration: each step changes v_rel by at
/// most `rel_accel · dt`). With ρ = |LOS|, s = |v_rel|, A = `rel_accel`,
/// over any t ≤ τ the state stays within
/// `|LOS(t) − (LOS − v_rel t)| ≤ A t²/2` and `|v_rel(t) − v_rel| ≤ A t`,
/// so that `E = A τ (ρ + 1.5 τ s + A τ²/2)` bounds the change of both
/// `LOS × v_rel` and `LOS · v_rel` (b), and `D = ρ − τ s − A τ²/2` bounds
/// |LOS(t)| from below. The certificate holds when D > R_p and one of:
///
/// * the straight-line miss stays at R_p or more: `|LOS × v| − E ≥ R_p (s + A τ)`;
/// * the bodies keep separating: `b + E ≤ 0`;
/// * contact stays beyond the horizon: the closest approach does,
///   `b − τ s² − E > T_h (s + A τ)²`, and the straight-line position at
///   T_h stays outside R_p: `√(ρ² − 2b(τ + T_h) + s²(τ + T_h)²) − A τ (τ/2 + T_h) ≥ R_p`
///   (the root is the distance at t + T_h of the state's straight line,
///   decreasing in t while t + T_h is before its closest approach, which
///   the first half makes so; the rest bounds the drift of position and
///   velocity, `A t²/2 + A t T_h`);
/// * they are too far apart to touch R_p within the horizon:
///   `D ≥ R_p + T_h (s + A τ)`.
///
/// Every bound is monotone in τ, so the certificate for τ covers every
/// shorter time. R_p and the horizon are enlarged by 1e-6 (relative) for
/// rounding. The unit tests integrate random bounded-acceleration motions
/// and check no certified pair is ever predicted a threat;
/// `tests/threat_schedule.rs` checks the plugin's scenes end the same with
/// and without the schedule.
pub fn collision_impossible_within(
    los: &nalgebra::Vector3<f64>,
    rel_velocity: &nalgebra::Vector3<f64>,
    expanded_radius: f64,
    horizon: f64,
    rel_accel: f64,
    tau: f64,
) -> bool {
    ThreatFreeWindow::new(los, rel_velocity, expanded_radius, horizon, rel_accel).holds(tau)
}

/// [`collision_predicted`] and, when it is false, the [`ThreatFreeWindow`]
/// of the same state (`None`: a collision is predicted), from one set of
/// products (LOS·v, |v|², |LOS × v|²): the same answer and, bit for bit,
/// the same window as the two computed apart, for a third fewer
/// operations. Units as there.
pub fn predicted_or_window(
    los: &nalgebra::Vector3<f64>,
    rel_velocity: &nalgebra::Vector3<f64>,
    expanded_radius: f64,
    horizon: f64,
    rel_accel: f64,
) -> Option<ThreatFreeWindow> {
    let b = los.dot(rel_velocity);
    let v2 = rel_velocity.norm_squared();
    let cross2 = los.cross(rel_velocity).norm_squared();
    let min = super::geometry::MIN_RELATIVE_SPEED;
    let r2 = expanded_radius * expanded_radius;
    let rho2 = los.norm_squared();
    if b > 0.0 && v2 >= min * min && cross2 < r2 * v2 && contact_within(rho2, b, v2, r2, horizon) {
        return None;
    }
    Some(ThreatFreeWindow::from_products(
        rho2.sqrt(),
        v2.sqrt(),
        cross2.sqrt(),
        b,
        expanded_radius,
        horizon,
        rel_accel,
    ))
}

/// [`collision_impossible_within`] for one state and several windows: the
/// norms are taken once, each window costs a few multiplications.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThreatFreeWindow {
    rp: f64,
    horizon: f64,
    accel: f64,
    rho: f64,
    speed: f64,
    cross: f64,
    dot: f64,
}

impl ThreatFreeWindow {
    /// The state: LOS (m), relative velocity (m/s), R_p (m), horizon (s),
    /// bound on the relative acceleration (m/s²).
    pub fn new(
        los: &nalgebra::Vector3<f64>,
        rel_velocity: &nalgebra::Vector3<f64>,
        expanded_radius: f64,
        horizon: f64,
        rel_accel: f64,
    ) -> Self {
        Self::from_products(
            los.norm(),
            rel_velocity.norm(),
            los.cross(rel_velocity).norm(),
            los.dot(rel_velocity),
            expanded_radius,
            horizon,
            rel_accel,
        )
    }

    /// From |LOS|, |v_rel|, |LOS × v_rel| and LOS · v_rel; R_p and the
    /// horizon get their rounding margins here.
    fn from_products(
        rho: f64,
        speed: f64,
        cross: f64,
        dot: f64,
        expanded_radius: f64,
        horizon: f64,
        rel_accel: f64,
    ) -> Self {
        Self {
            rp: expanded_radius * (1.0 + 1e-6) + 1e-9,
            horizon: horizon * (1.0 + 1e-6),
            accel: rel_accel,
            rho,
            speed,
            cross,
            dot,
        }
    }

    /// The certificate for the next `tau` seconds.
    pub fn holds(&self, tau: f64) -> bool {
        let (a, t, s, rp, h) = (self.accel, tau, self.speed, self.rp, self.horizon);
        let d = self.rho - t * s - 0.5 * a * t * t;
        // (NaN: no certificate)
        if d.is_nan() || d <= rp {
            return false;
        }
        let e = a * t * (self.rho + 1.5 * t * s + 0.5 * a * t * t);
        let s_max = s + a * t;
        let b = self.dot;
        if self.cross - e >= rp * s_max || b + e <= 0.0 || d >= rp + h * s_max {
            return true;
        }
        if b - t * s * s - e > h * s_max * s_max {
            let u = t + h;
            let at_horizon = (self.rho * self.rho - 2.0 * b * u + s * s * u * u).max(0.0);
            return at_horizon.sqrt() - a * t * (0.5 * t + h) >= rp;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::geometry::{ObstacleState, UavState, plane_decomposition};
    use nalgebra::Vector3;

    fn geom(
        uav_vel: Vector3<f64>,
        obs: Vector3<f64>,
        obs_vel: Vector3<f64>,
        rp: f64,
    ) -> PlaneDecomposition {
        let uav = UavState::from_velocity(Vector3::zeros(), uav_vel).unwrap();
        plane_decomposition(&uav, &ObstacleState::moving(obs, obs_vel), rp).unwrap()
    }

    #[test]
    fn straight_at_obstacle_is_a_collision_with_exact_contact_time() {
        let g = geom(
            Vector3::new(10.0, 0.0, 0.0),
            Vector3::new(100.0, 0.0, 0.0),
            Vector3::zeros(),
            5.0,
        );
        let c = collision_cone_check(&g, f64::INFINITY).unwrap();
        assert!(c.collision_predicted && c.planar_predicts_collision);
        assert_eq!(c.time_to_contact, Some(9.5));
        assert_eq!(c.time_to_closest_approach, Some(10.0));
        assert_eq!(c.miss_distance, 0.0);
        // exact head-on tie: right wins by the documented priority
        assert_eq!(c.smallest_change().unwrap().side, Side::Right);
    }

    #[test]
    fn horizon_limits_prediction() {
        let g = geom(
            Vector3::new(10.0, 0.0, 0.0),
            Vector3::new(100.0, 0.0, 0.0),
            Vector3::zeros(),
            5.0,
        );
        let c = collision_cone_check(&g, 9.0).unwrap();
        assert!(c.in_cone_3d && !c.within_horizon && !c.collision_predicted);
        assert!(collision_cone_check(&g, 0.0).is_err());
        assert!(collision_cone_check(&g, f64::NAN).is_err());
    }

    /// The horizon bounds the time to contact, not the closest approach: a
    /// slow overtake whose closest approach is far ahead is still a threat
    /// once contact is near.
    #[test]
    fn the_horizon_bounds_the_time_to_contact() {
        // LOS 20 m, closing at 1 m/s, R_p 10: contact at 10 s, closest at 20 s
        let g = geom(
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(20.0, 0.0, 0.0),
            Vector3::zeros(),
            10.0,
        );
        let c = collision_cone_check(&g, f64::INFINITY).unwrap();
        assert_eq!(c.time_to_contact, Some(10.0));
        assert_eq!(c.time_to_closest_approach, Some(20.0));
        for (horizon, predicted) in [(12.0, true), (9.0, false), (25.0, true)] {
            let c = collision_cone_check(&g, horizon).unwrap();
            assert_eq!(c.within_horizon, predicted, "horizon {horizon}");
            assert_eq!(c.collision_predicted, predicted, "horizon {horizon}");
            assert_eq!(
                collision_predicted(&g.los, &g.rel_velocity, 10.0, horizon),
                predicted,
                "cheap test, horizon {horizon}"
            );
        }
    }

    #[test]
    fn moving_obstacle_uses_relative_velocity() {
        // Obstacle flies alongside at the UAV's velocity: never closes.
        let g = geom(
            Vector3::new(10.0, 0.0, 0.0),
            Vector3::new(100.0, 0.0, 0.0),
            Vector3::new(10.0, 0.0, 0.0),
            5.0,
        );
        let c = collision_cone_check(&g, f64::INFINITY).unwrap();
        assert!(!c.closing && !c.collision_predicted);
        assert!(c.options.iter().all(Option::is_none));
        assert!(c.los_angle.is_finite() && c.miss_distance.is_finite());
        // Obstacle crossing so that it meets the UAV at (100, 0, 0) at t = 10 s.
        let g = geom(
            Vector3::new(10.0, 0.0, 0.0),
            Vector3::new(100.0, -100.0, 0.0),
            Vector3::new(0.0, 10.0, 0.0),
            5.0,
        );
        let c = collision_cone_check(&g, f64::INFINITY).unwrap();
        assert!(c.collision_predicted);
        approx::assert_relative_eq!(
            c.time_to_closest_approach.unwrap(),
            10.0,
            max_relative = 1e-14
        );
    }

    #[test]
    fn fast_predicate_agrees_with_the_full_check() {
        use crate::guidance::geometry::velocity_from_angles;
        let mut rng = 0x1234_5678_u64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut agree, mut predicted) = (0, 0);
        for _ in 0..20_000 {
            let v = velocity_from_angles(10.0 + 200.0 * next(), 6.3 * next(), 1.5 * next() - 0.75);
            // obstacles mostly ahead, so that many cases are predicted
            let dir = v.normalize() + Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 0.4;
            let obs = dir * (500.0 + 5_000.0 * next());
            let w = Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 100.0;
            let rp = 20.0 + 500.0 * next();
            let horizon = 5.0 + 60.0 * next();
            let uav = UavState::from_velocity(Vector3::zeros(), v).unwrap();
            let Ok(g) = plane_decomposition(&uav, &ObstacleState::moving(obs, w), rp) else {
                continue;
            };
            let full = collision_cone_check(&g, horizon)
                .unwrap()
                .collision_predicted;
            let fast = collision_predicted(&g.los, &g.rel_velocity, rp, horizon);
            agree += usize::from(full == fast);
            predicted += usize::from(full);
            assert_eq!(full, fast, "{g:?} horizon {horizon}");
        }
        assert!(
            predicted > 1_000,
            "too few predicted cases: {predicted} of {agree}"
        );
    }

    #[test]
    fn planar_tests_are_necessary_not_sufficient() {
        // Velocity inside both planar cones but outside the 3-D cone: aim at a
        // corner of the box around the sphere.
        let rp = 1000.0;
        let obs = Vector3::new(10_000.0, 0.0, 0.0);
        let d: f64 = 0.09; // rad, just under eps1 = eps2 = asin(0.1) = 0.1002
        let v = Vector3::new(d.cos() * d.cos(), d.cos() * d.sin(), d.sin()) * 100.0;
        let g = geom(v, obs, Vector3::zeros(), rp);
        let c = collision_cone_check(&g, f64::INFINITY).unwrap();
        assert!(c.planar_predicts_collision);
        assert!(!c.in_cone_3d, "angle {} vs eps2 {}", c.los_angle, g.eps2);
        assert!(c.miss_distance > rp);
    }

    /// A seeded xorshift generator of uniform numbers in [−1, 1).
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    /// Random encounters under random accelerations bounded by A: a pair
    /// certified for τ is never predicted a threat within τ (trapezoidal
    /// steps, as the plugin integrates).
    #[test]
    fn certificate_is_never_wrong_under_bounded_acceleration() {
        let mut rnd = uniform(0x9e37_79b9_7f4a_7c15);
        let (dt, horizon, rp, a) = (0.05, 6.0, 20.0, 60.0);
        let (mut certified, mut checked) = (0, 0);
        for _ in 0..20_000 {
            let mut los = Vector3::new(rnd(), rnd(), rnd() * 0.3) * 700.0;
            let mut v = Vector3::new(rnd(), rnd(), rnd() * 0.3) * 150.0;
            let steps = 1 + (rnd().abs() * 16.0) as usize;
            if !collision_impossible_within(&los, &v, rp, horizon, a, steps as f64 * dt) {
                continue;
            }
            certified += 1;
            // a random acceleration (kept for a few steps), at the bound
            let mut acc = Vector3::new(rnd(), rnd(), rnd()).normalize() * a;
            for k in 0..steps {
                if k % 3 == 0 {
                    acc = Vector3::new(rnd(), rnd(), rnd()).normalize() * a;
                }
                let v1 = v + acc * dt;
                los -= (v + v1) * 0.5 * dt;
                v = v1;
                checked += 1;
                assert!(
                    !collision_predicted(&los, &v, rp, horizon),
                    "certified pair predicted after {} steps",
                    k + 1
                );
            }
        }
        // the test must exercise the certificate
        assert!(
            certified > 2_000 && checked > 10_000,
            "{certified} {checked}"
        );
    }

    /// Slow, close encounters (overtakes, convergent lanes): the cheap test
    /// agrees with the full check where only the contact half of the
    /// horizon test decides, and certificates stay right under bounded
    /// acceleration there.
    #[test]
    fn slow_encounters_agree_and_stay_certified() {
        let mut rnd = uniform(0x5851_f42d_4c95_7f2d);
        let (dt, horizon, rp, a) = (0.05, 6.0, 10.0, 37.0);
        let (mut contact_only, mut certified) = (0, 0);
        for _ in 0..50_000 {
            let los = Vector3::new(rnd(), rnd(), rnd() * 0.3) * 30.0;
            let mut v = Vector3::new(rnd(), rnd(), rnd() * 0.3) * 4.0;
            if v.norm() < 1e-3 {
                continue;
            }
            let uav = UavState::from_velocity(Vector3::zeros(), v + Vector3::new(30.0, 0.0, 0.0));
            let Ok(uav) = uav else { continue };
            let obs = ObstacleState::moving(los, Vector3::new(30.0, 0.0, 0.0));
            let Ok(g) = plane_decomposition(&uav, &obs, rp) else {
                continue;
            };
            let full = collision_cone_check(&g, horizon).unwrap();
            let fast = collision_predicted(&g.los, &g.rel_velocity, rp, horizon);
            assert_eq!(full.collision_predicted, fast, "{g:?}");
            let t_ca = full.time_to_closest_approach.unwrap_or(0.0);
            contact_only += usize::from(fast && t_ca > horizon);
            let steps = 1 + (rnd().abs() * 16.0) as usize;
            let mut los = g.los;
            if fast || !collision_impossible_within(&los, &v, rp, horizon, a, steps as f64 * dt) {
                continue;
            }
            certified += 1;
            for k in 0..steps {
                let acc = Vector3::new(rnd(), rnd(), rnd()).normalize() * a;
                let v1 = v + acc * dt;
                los -= (v + v1) * 0.5 * dt;
                v = v1;
                assert!(
                    !collision_predicted(&los, &v, rp, horizon),
                    "certified slow pair predicted after {} steps",
                    k + 1
                );
            }
        }
        assert!(
            contact_only > 500 && certified > 1_000,
            "{contact_only} {certified}"
        );
    }

    /// The fused test gives the same answer as `collision_predicted` and,
    /// bit for bit, the window `ThreatFreeWindow::new` builds, on random
    /// states (closing, receding, beyond the horizon, inside R_p, at rest).
    #[test]
    fn predicted_or_window_is_the_two_computed_apart() {
        let mut rnd = uniform(0x2545_f491_4f6c_dd1d);
        let (horizon, rp, a) = (6.0, 20.0, 37.0);
        let mut predicted = 0;
        for i in 0..50_000 {
            let los = Vector3::new(rnd(), rnd(), rnd() * 0.3) * 700.0;
            let v = match i % 5 {
                0 if i % 50 == 0 => Vector3::zeros(),
                0 => los * -0.1,
                // aimed at it, give or take
                1 => los.normalize() * 150.0 + Vector3::new(rnd(), rnd(), rnd()) * 2.0,
                _ => Vector3::new(rnd(), rnd(), rnd() * 0.3) * 150.0,
            };
            let fused = predicted_or_window(&los, &v, rp, horizon, a);
            assert_eq!(
                fused.is_none(),
                collision_predicted(&los, &v, rp, horizon),
                "{los:?} {v:?}"
            );
            if let Some(w) = fused {
                assert_eq!(w, ThreatFreeWindow::new(&los, &v, rp, horizon, a));
            } else {
                predicted += 1;
            }
        }
        // both answers must be exercised
        assert!(predicted > 2_000 && predicted < 45_000, "{predicted}");
    }

    /// Some certificates exist for the typical cases: far crossing traffic,
    /// a parallel neighbour, a receding one.
    #[test]
    fn certificate_covers_common_cases() {
        let z = Vector3::zeros();
        let cert = |los: Vector3<f64>, v: Vector3<f64>, tau: f64| {
            collision_impossible_within(&los, &v, 20.0, 6.0, 60.0, tau)
        };
        // crossing 400 m abeam at 141 m/s, missing by far
        assert!(cert(
            Vector3::new(300.0, 300.0, 0.0),
            Vector3::new(141.0, -20.0, 0.0),
            0.25
        ));
        // same flow, 150 m ahead, 2 m/s relative
        assert!(cert(
            Vector3::new(150.0, 0.0, 0.0),
            Vector3::new(2.0, 0.0, 0.0),
            0.2
        ));
        // receding
        assert!(cert(
            Vector3::new(200.0, 0.0, 0.0),
            Vector3::new(-100.0, 0.0, 0.0),
            0.5
        ));
        // head-on at 200 m: never certified
        assert!(!cert(
            Vector3::new(200.0, 0.0, 0.0),
            Vector3::new(100.0, 0.0, 0.0),
            0.05
        ));
        // inside R_p: never
        assert!(!cert(Vector3::new(10.0, 0.0, 0.0), z, 0.05));
    }
}
