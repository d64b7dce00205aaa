//! The proportional-navigation command (paper §2.3, eqs 3–5 and 24–26):
//! the rate command on the relative velocity's direction, its conversion into
//! UAV speed, heading and flight-path rates, the normal overload, and
//! saturation at the UAV's maximum overload.
//!
//! Entry point: [`pn_command`].

use nalgebra::Vector3;

use super::avoidance::AvoidanceVector;
use super::cone::Plane;
use super::error::{GuidanceError, finite, positive};
use super::geometry::{PlaneDecomposition, UavState};

/// Standard gravity, m/s² (the default of [`OverloadLimit`]).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// The law's lower bound on the navigation gain: N must exceed it. The paper
/// first cites N > 1, but with the exact tangent geometry θ̇ grows without
/// bound at the tangent point unless N > 2, which the paper also states later
/// (NOTES.md).
pub const GAIN_LOWER_BOUND: f64 = 2.0;

/// The UAV's maximum normal overload and the gravity it is measured in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OverloadLimit {
    /// Maximum normal overload n = a_normal / g, dimensionless (> 0).
    pub max_overload: f64,
    /// Gravity g, m/s² (> 0); [`STANDARD_GRAVITY`] by default.
    pub gravity: f64,
}

impl OverloadLimit {
    /// A limit of `max_overload` g at standard gravity.
    pub fn new(max_overload: f64) -> Self {
        Self {
            max_overload,
            gravity: STANDARD_GRAVITY,
        }
    }

    /// The same limit with another gravity, m/s².
    pub fn with_gravity(self, gravity: f64) -> Self {
        Self { gravity, ..self }
    }

    /// Checks both fields are finite and > 0.
    pub fn validate(&self) -> Result<(), GuidanceError> {
        positive("maximum overload", self.max_overload)?;
        positive("gravity", self.gravity)?;
        Ok(())
    }

    /// The largest normal acceleration allowed, m/s².
    pub fn max_normal_accel(&self) -> f64 {
        self.max_overload * self.gravity
    }
}

/// Rates of the UAV's speed, heading and flight-path angle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UavRates {
    /// v̇, m/s².
    pub speed_rate: f64,
    /// ψ̇, rad/s.
    pub heading_rate: f64,
    /// φ̇, rad/s.
    pub flight_path_rate: f64,
}

impl UavRates {
    /// Heading and flight-path angle after holding these rates for `dt` s:
    /// `ψ + ψ̇ dt` wrapped to (−π, π], `φ + φ̇ dt` clamped to [−π/2, π/2].
    /// (The speed update, `v + v̇ dt`, is left to the caller, which knows the
    /// speed limits.) The one discretisation both the guidance core's
    /// integrator and the plugin use.
    pub fn advance_angles(&self, heading: f64, flight_path: f64, dt: f64) -> (f64, f64) {
        use std::f64::consts::FRAC_PI_2;
        (
            super::geometry::wrap_angle(heading + self.heading_rate * dt),
            (flight_path + self.flight_path_rate * dt).clamp(-FRAC_PI_2, FRAC_PI_2),
        )
    }
}

/// Checks that a navigation gain is finite and above [`GAIN_LOWER_BOUND`].
pub fn validate_gain(gain: f64) -> Result<f64, GuidanceError> {
    finite("navigation gain N", gain)?;
    if gain <= GAIN_LOWER_BOUND {
        return Err(GuidanceError::GainTooLow {
            gain,
            lower: GAIN_LOWER_BOUND,
        });
    }
    Ok(gain)
}

/// Unit vector along which the relative velocity turns in `plane` (its
/// direction rotated by +90° in that plane): `(−sin ψ_rel, cos ψ_rel, 0)`
/// (horizontal) or `(−sin φ_rel cos ψ_rel, −sin φ_rel sin ψ_rel, cos φ_rel)`
/// (vertical).
pub fn relative_turn_direction(geom: &PlaneDecomposition, plane: Plane) -> Vector3<f64> {
    let (sh, ch) = geom.rel_heading.sin_cos();
    match plane {
        Plane::Horizontal => Vector3::new(-sh, ch, 0.0),
        Plane::Vertical => {
            let (sp, cp) = geom.rel_flight_path.sin_cos();
            Vector3::new(-sp * ch, -sp * sh, cp)
        }
    }
}

/// Eqs. (24)–(26), generalised to 3-D: the UAV's speed, heading and
/// flight-path rates produced by an acceleration `accel` (m/s²), and its
/// normal acceleration (m/s²).
///
/// `v̇ = a·û`, `φ̇ = a·ê_φ / v`, `ψ̇ = a·ê_ψ / (v cos φ)`, with û the velocity
/// direction and ê_φ, ê_ψ the directions of increasing φ and ψ. For a
/// horizontal command `a (−sin ψ_rel, cos ψ_rel, 0)` in level flight this is
/// exactly NOTES.md's `v̇ = −a sin(ψ_rel − ψ)`, `ψ̇ = a cos(ψ_rel − ψ) / v`,
/// and the normal acceleration is eq. (26), `|a cos(ψ_rel − ψ)|`. At
/// |φ| = 90° the heading is undefined; the part of `accel` along ê_ψ is then
/// not expressible as a heading rate and ψ̇ is reported as 0.
pub fn uav_rates_from_acceleration(uav: &UavState, accel: &Vector3<f64>) -> (UavRates, f64) {
    let (sp, cp) = uav.flight_path.sin_cos();
    let (sh, ch) = uav.heading.sin_cos();
    let u = Vector3::new(cp * ch, cp * sh, sp);
    let e_phi = Vector3::new(-sp * ch, -sp * sh, cp);
    let e_psi = Vector3::new(-sh, ch, 0.0);
    let v = uav.speed;
    let tangential = accel.dot(&u);
    let horizontal_speed = v * cp;
    let heading_rate = if horizontal_speed > 1e-9 * v {
        accel.dot(&e_psi) / horizontal_speed
    } else {
        0.0
    };
    let rates = UavRates {
        speed_rate: tangential,
        heading_rate,
        flight_path_rate: accel.dot(&e_phi) / v,
    };
    let normal = (accel - u * tangential).norm();
    (rates, normal)
}

/// A PN command: what the law asks of the relative velocity and of the UAV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PnCommand {
    /// The gain N used.
    pub gain: f64,
    /// Commanded turn rate of the relative velocity, ψ̇_rel or φ̇_rel (eq. 4,
    /// `N θ̇`, after the no-overshoot guard and saturation), rad/s.
    pub rel_turn_rate: f64,
    /// Commanded acceleration of the relative velocity (eq. 3/5,
    /// `a = v_rel ψ̇_rel`), m/s², signed along [`relative_turn_direction`].
    pub rel_accel: f64,
    /// The UAV's acceleration vector, m/s² (the obstacle is not accelerating,
    /// so this is also the relative velocity's).
    pub accel: Vector3<f64>,
    /// UAV rates (eqs. 24–25).
    pub rates: UavRates,
    /// Normal overload n = a_uav / g actually commanded (eq. 26), g.
    pub overload: f64,
    /// Normal overload the law asked for before saturation, g.
    pub demanded_overload: f64,
    /// The demand exceeded the maximum overload and was scaled down to it.
    pub saturated: bool,
    /// `N θ̇ dt` would have turned the relative velocity past the avoidance
    /// vector within one step, so the rate was reduced to land on it
    /// (see [`pn_command`]).
    pub overshoot_limited: bool,
}

/// The PN command of eqs. (3)–(5) and its conversion into UAV rates (eqs.
/// 24–26 with the signs of NOTES.md), held for a step of `dt` seconds.
///
/// 1. `ω = N θ̇` (eq. 4) is the commanded rate of ψ_rel (horizontal) or φ_rel
///    (vertical).
/// 2. No-overshoot guard (discrete time only): if `(ω − θ̇) dt` would carry
///    the relative velocity past the avoidance vector (|·| > |η| in η's
///    direction), ω becomes `θ̇ + η/dt`, landing on it. In continuous time this
///    never binds while the law is regular; it binds only in the last
///    `(N − 1) v_rel dt` metres before the tangent point, where the discrete
///    loop `η ← η (1 − (N−1) v_rel dt / L)` would otherwise go unstable.
/// 3. `a = v_rel ω` (eq. 3/5), along the relative velocity's +90° direction in
///    the manoeuvre plane; the obstacle keeps its velocity, so the UAV's
///    acceleration is that same vector.
/// 4. Its normal part is the overload (eq. 26, `n = a_uav / g`); above
///    `limit.max_overload` the whole acceleration is scaled down to the limit
///    and `saturated` is set.
///
/// Errors: a gain at or below [`GAIN_LOWER_BOUND`], an invalid limit, a
/// non-positive `dt`, a zero relative velocity, or an invalid UAV state.
pub fn pn_command(
    uav: &UavState,
    geom: &PlaneDecomposition,
    av: &AvoidanceVector,
    gain: f64,
    limit: &OverloadLimit,
    dt: f64,
) -> Result<PnCommand, GuidanceError> {
    uav.validate()?;
    validate_gain(gain)?;
    limit.validate()?;
    positive("time step dt", dt)?;
    if geom.relative_velocity_is_zero() {
        return Err(GuidanceError::ZeroRelativeVelocity);
    }
    let mut omega = gain * av.theta_dot;
    let mut overshoot_limited = false;
    let closing_on_theta = (omega - av.theta_dot) * av.eta > 0.0;
    if closing_on_theta && ((omega - av.theta_dot) * dt).abs() > av.eta.abs() {
        omega = av.theta_dot + av.eta / dt;
        overshoot_limited = true;
    }
    let dir = relative_turn_direction(geom, av.plane());
    let demanded = dir * (av.rel_speed * omega);
    let (_, demanded_normal) = uav_rates_from_acceleration(uav, &demanded);
    let max_normal = limit.max_normal_accel();
    let (scale, saturated) = if demanded_normal > max_normal {
        (max_normal / demanded_normal, true)
    } else {
        (1.0, false)
    };
    let accel = demanded * scale;
    let (rates, normal) = uav_rates_from_acceleration(uav, &accel);
    Ok(PnCommand {
        gain,
        rel_turn_rate: omega * scale,
        rel_accel: av.rel_speed * omega * scale,
        accel,
        rates,
        overload: normal / limit.gravity,
        demanded_overload: demanded_normal / limit.gravity,
        saturated,
        overshoot_limited,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::avoidance::avoidance_vector;
    use crate::guidance::cone::Side;
    use crate::guidance::geometry::{ObstacleState, plane_decomposition, wrap_angle};
    use approx::assert_relative_eq;

    /// NOTES.md's signed form of eqs. (24)–(25) in level flight.
    #[test]
    fn level_flight_rates_match_eq_24_25_signs() {
        for &(psi, psi_rel, a) in &[(0.3, 0.8, 2.0), (-1.0, 2.5, -3.0), (2.0, 2.0, 1.5)] {
            let uav = UavState::new(Vector3::zeros(), 50.0, psi, 0.0);
            let accel = Vector3::new(-f64::sin(psi_rel), f64::cos(psi_rel), 0.0) * a;
            let (rates, normal) = uav_rates_from_acceleration(&uav, &accel);
            assert_relative_eq!(
                rates.speed_rate,
                -a * f64::sin(psi_rel - psi),
                epsilon = 1e-12
            );
            assert_relative_eq!(
                rates.heading_rate,
                a * f64::cos(psi_rel - psi) / 50.0,
                epsilon = 1e-12
            );
            assert_relative_eq!(normal, (a * f64::cos(psi_rel - psi)).abs(), epsilon = 1e-12);
            assert_eq!(rates.flight_path_rate, 0.0);
        }
    }

    #[test]
    fn rates_reproduce_the_acceleration() {
        // Finite-difference check: integrating the rates for a tiny dt gives
        // the velocity change accel·dt.
        let uav = UavState::new(Vector3::zeros(), 120.0, 0.7, 0.4);
        let accel = Vector3::new(3.0, -2.0, 5.0);
        let (r, _) = uav_rates_from_acceleration(&uav, &accel);
        let h = 1e-6;
        let v1 = UavState::new(
            Vector3::zeros(),
            uav.speed + r.speed_rate * h,
            uav.heading + r.heading_rate * h,
            uav.flight_path + r.flight_path_rate * h,
        )
        .velocity();
        let dv = (v1 - uav.velocity()) / h;
        assert_relative_eq!(dv, accel, max_relative = 1e-5);
    }

    fn table1() -> (UavState, PlaneDecomposition) {
        let uav = UavState::new(
            Vector3::zeros(),
            244.0,
            137f64.to_radians(),
            35f64.to_radians(),
        );
        let obs = ObstacleState::still(Vector3::new(-10e3, 10e3, 10e3));
        (uav, plane_decomposition(&uav, &obs, 2000.0).unwrap())
    }

    #[test]
    fn saturation_caps_the_overload_and_is_reported() {
        let (uav, g) = table1();
        let av = avoidance_vector(&g, Side::Left).unwrap();
        let limit = OverloadLimit::new(5.0);
        let c = pn_command(&uav, &g, &av, 400.0, &limit, 0.01).unwrap();
        assert!(c.saturated && c.demanded_overload > 5.0);
        assert_relative_eq!(c.overload, 5.0, max_relative = 1e-12);
        let c = pn_command(&uav, &g, &av, 3.0, &limit, 0.01).unwrap();
        assert!(!c.saturated && c.overload < 5.0);
        assert_relative_eq!(c.overload, c.demanded_overload);
        // still obstacle: a pure turn, no speed or flight-path change
        assert_relative_eq!(c.rates.speed_rate, 0.0, epsilon = 1e-12);
        assert_relative_eq!(c.rates.flight_path_rate, 0.0, epsilon = 1e-12);
        assert!(c.rates.heading_rate > 0.0, "left turn increases ψ");
    }

    #[test]
    fn overshoot_guard_lands_on_the_avoidance_vector() {
        let (uav, g) = table1();
        let av = avoidance_vector(&g, Side::Left).unwrap();
        // a huge dt: N θ̇ dt would overshoot η
        let c = pn_command(&uav, &g, &av, 100.0, &OverloadLimit::new(1e9), 50.0).unwrap();
        assert!(c.overshoot_limited);
        let turned = c.rel_turn_rate * 50.0;
        assert_relative_eq!(
            wrap_angle(turned - av.theta_dot * 50.0),
            av.eta,
            epsilon = 1e-12
        );
    }

    #[test]
    fn bad_gain_limit_dt_are_errors() {
        let (uav, g) = table1();
        let av = avoidance_vector(&g, Side::Left).unwrap();
        let l = OverloadLimit::new(5.0);
        for n in [2.0, 1.5, -1.0, f64::NAN, f64::INFINITY] {
            assert!(pn_command(&uav, &g, &av, n, &l, 0.01).is_err(), "N = {n}");
        }
        assert!(pn_command(&uav, &g, &av, 3.0, &l, 0.0).is_err());
        assert!(pn_command(&uav, &g, &av, 3.0, &OverloadLimit::new(0.0), 0.01).is_err());
        assert!(pn_command(&uav, &g, &av, 3.0, &l.with_gravity(f64::NAN), 0.01).is_err());
    }
}
