//! The one error type of the guidance layer.

use thiserror::Error;

use super::plane::Plane;

/// Why a guidance computation has no meaningful answer.
///
/// Every public function of [`crate::guidance`] that takes user data returns
/// this instead of panicking or producing a NaN.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GuidanceError {
    /// An input was NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An input that must be strictly positive (a speed, a radius, a time
    /// step, a gain, gravity) was zero or negative.
    #[error("{what} must be > 0, got {value}")]
    NonPositive {
        /// Which input.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The navigation gain is at or below the law's lower bound (N > 2, see
    /// NOTES.md: with the exact tangent geometry θ̇ grows without bound at the
    /// tangent point unless N > 2).
    #[error("navigation gain N = {gain} must exceed the lower bound {lower}")]
    GainTooLow {
        /// The gain given.
        gain: f64,
        /// The bound it must exceed.
        lower: f64,
    },
    /// The UAV is already at or inside the expanded radius R_p of the
    /// obstacle: the collision cone and the avoidance vector are undefined.
    #[error("UAV is inside the expanded radius: distance {distance_m} m <= R_p {radius_m} m")]
    InsideExpandedRadius {
        /// Distance between the UAV and the obstacle centre, m.
        distance_m: f64,
        /// Expanded radius R_p, m.
        radius_m: f64,
    },
    /// The relative velocity is zero (below [`super::MIN_RELATIVE_SPEED`]), so
    /// its direction, the PN command and every completion time are undefined.
    #[error("relative velocity is zero: its direction is undefined")]
    ZeroRelativeVelocity,
    /// The requested plane cannot be used in this geometry (the horizontal
    /// plane when the UAV is inside the obstacle's horizontal footprint,
    /// r <= R_p, or has no horizontal relative velocity; the vertical plane
    /// when the obstacle is exactly above or below, r = 0).
    #[error("the {plane:?} plane is degenerate here: {reason}")]
    DegeneratePlane {
        /// The plane asked for.
        plane: Plane,
        /// Why it cannot be used.
        reason: &'static str,
    },
    /// The completion-time threshold ε is not in (0, sin η0): either the
    /// manoeuvre is already complete or ε is meaningless.
    #[error("completion threshold ε = {epsilon} must lie in (0, sin η0 = {sin_eta0})")]
    EpsilonOutOfRange {
        /// The ε given.
        epsilon: f64,
        /// sin η0 of the encounter.
        sin_eta0: f64,
    },
    /// An angle was outside its domain (for example a flight-path angle with
    /// |φ| > 90°, or η0 outside (0°, 90°)).
    #[error("{what} = {value} rad is outside its domain {domain}")]
    AngleOutOfRange {
        /// Which angle.
        what: &'static str,
        /// The offending value, rad.
        value: f64,
        /// The allowed range, in words.
        domain: &'static str,
    },
    /// No gain satisfies the request (for example a time budget that no
    /// finite N can meet).
    #[error("no gain satisfies the request: {reason}")]
    Infeasible {
        /// Why.
        reason: &'static str,
    },
}

/// `Ok(x)` if `x` is finite, else [`GuidanceError::NonFinite`].
pub(crate) fn finite(what: &'static str, value: f64) -> Result<f64, GuidanceError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(GuidanceError::NonFinite { what, value })
    }
}

/// `Ok(x)` if `x` is finite and strictly positive.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64, GuidanceError> {
    finite(what, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(GuidanceError::NonPositive { what, value })
    }
}

/// `Ok(())` if every component of `v` is finite.
pub(crate) fn finite_vec(
    what: &'static str,
    v: &nalgebra::Vector3<f64>,
) -> Result<(), GuidanceError> {
    for &c in v.iter() {
        finite(what, c)?;
    }
    Ok(())
}
