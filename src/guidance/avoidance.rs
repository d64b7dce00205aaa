//! The collision avoidance vector (paper §2.3): its angle θ and rate θ̇ in the
//! horizontal plane (eq. 10) and the vertical plane (eq. 17 corrected, with
//! ρ̇ from eq. 18 corrected / eq. 22), for still and moving obstacles.
//!
//! The vertical plane is the paper's plane rOZ through the LOS, except inside
//! the footprint of an obstacle, where rOZ swings through the pass under or
//! over the centre and the vertical plane of the relative motion is used
//! ([`super::cone::vertical_frame`] has the rule and why). The two coincide
//! when ψ_rel = σ1, the paper's setting.
//!
//! All rates are exact time derivatives of the decomposed geometry under the
//! current relative velocity (the obstacle's velocity held constant). They
//! are written in a form without the paper's `1/cos σ` factors, which are
//! removable singularities; the unit tests show the two forms agree and that
//! both match finite differences.
//!
//! Entry point: [`avoidance_vector`]; the choice of plane and side is
//! [`super::cone::ConeCheck::smallest_change`].

use super::cone::{Plane, Side, tangent_angle};
use super::error::GuidanceError;
use super::geometry::{MIN_RELATIVE_SPEED, PlaneDecomposition, wrap_angle};

/// The avoidance vector of one side of the cone and the quantities the PN law
/// needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AvoidanceVector {
    /// Which tangent (and hence which plane).
    pub side: Side,
    /// θ, rad: the tangent's heading (horizontal) or flight-path angle
    /// (vertical).
    pub theta: f64,
    /// θ̇, rad/s (eq. 10, or eq. 17 corrected in the plane
    /// [`super::cone::vertical_frame`] picks).
    pub theta_dot: f64,
    /// η = θ − ψ_rel (wrapped) or θ − φ_rel, rad: the angle the relative
    /// velocity still has to turn. Its sign says which way.
    pub eta: f64,
    /// Length of the avoidance vector, m: `sqrt(r² − R_p²)` (horizontal) or
    /// `sqrt(ρ² − R_p²)` (vertical). The paper's R(0) in eq. (23) at t = 0.
    pub tangent_length: f64,
    /// In-plane range rate, m/s: ṙ (horizontal, eq. 19 generalised) or ρ̇
    /// (vertical, eq. 18 corrected / eq. 22). Negative while closing.
    pub range_rate: f64,
    /// The relative speed in the manoeuvre plane, m/s: the horizontal part of
    /// v_rel (horizontal) or |v_rel| (vertical).
    pub rel_speed: f64,
}

impl AvoidanceVector {
    /// The plane of this avoidance vector.
    pub fn plane(&self) -> Plane {
        self.side.plane()
    }
}

/// ṙ, the rate of the horizontal distance to the obstacle centre (eq. 19–20,
/// generalised to a moving obstacle): `ṙ = −v_rel,xy cos(σ1 − ψ_rel)`, m/s.
///
/// Errors: r = 0 (obstacle exactly above or below: σ1 undefined).
pub fn horizontal_range_rate(geom: &PlaneDecomposition) -> Result<f64, GuidanceError> {
    if geom.r <= 0.0 {
        return Err(GuidanceError::DegeneratePlane {
            plane: Plane::Vertical,
            reason: "obstacle exactly above or below the UAV (r = 0)",
        });
    }
    let v = geom.rel_velocity;
    Ok(-(geom.los.x * v.x + geom.los.y * v.y) / geom.r)
}

/// ρ̇, the rate of the 3-D distance to the obstacle centre: eq. (18) corrected
/// (`ρ̇ = (ṙ r + (z_obs − z_uav)(ż_obs − ż_uav)) / ρ`), which for a still
/// obstacle is eq. (22), `ρ̇ = −v [cos φ cos(σ1 − ψ) cos σ2 + sin φ sin σ2]`.
/// Computed as `−LOS · v_rel / ρ`; m/s.
pub fn range_rate(geom: &PlaneDecomposition) -> f64 {
    -geom.los.dot(&geom.rel_velocity) / geom.rho
}

/// σ̇1, the horizontal LOS rate, rad/s: from eq. (6) and (8),
/// `σ̇1 = (X Ẏ − Y Ẋ) / r² = v_rel,xy sin(σ1 − ψ_rel) / r`.
///
/// Errors: r = 0.
pub fn los_rate_horizontal(geom: &PlaneDecomposition) -> Result<f64, GuidanceError> {
    if geom.r <= 0.0 {
        return Err(GuidanceError::DegeneratePlane {
            plane: Plane::Horizontal,
            reason: "obstacle exactly above or below the UAV (r = 0)",
        });
    }
    let (x, y) = (geom.los.x, geom.los.y);
    let (xd, yd) = (-geom.rel_velocity.x, -geom.rel_velocity.y);
    Ok((x * yd - y * xd) / (geom.r * geom.r))
}

/// σ̇2, the vertical LOS rate, rad/s: the time derivative of eq. (11),
/// `σ̇2 = (r ż − z ṙ) / ρ²` with `ż = −v_rel,z` (eq. 13, 21 generalised).
///
/// Errors: r = 0.
pub fn los_rate_vertical(geom: &PlaneDecomposition) -> Result<f64, GuidanceError> {
    let r_dot = horizontal_range_rate(geom)?;
    let z_dot = -geom.rel_velocity.z;
    Ok((geom.r * z_dot - geom.los.z * r_dot) / (geom.rho * geom.rho))
}

/// θ̇ of the horizontal avoidance vector θ = σ1 ± ε1, rad/s: eq. (10),
/// `θ̇ = −( v_rel sin ψ_rel / (R_T cos σ1) + (Ṙ_T/R_T)(tan σ1 ± tan γ) )`
/// with R_T = r, γ = ε1 and v_rel the horizontal relative speed.
///
/// Evaluated as `σ̇1 ± γ̇`, `γ̇ = −ṙ R_p / (r sqrt(r² − R_p²))`, which equals
/// eq. (10) identically but has no singularity at σ1 = ±90°, and also equals
/// `v_rel sin(θ − ψ_rel) / sqrt(r² − R_p²)` (NOTES.md). The paper's eq. (10)
/// is the left side (+); the right side flips the sign of the γ term.
///
/// Errors: `side` not horizontal, or r <= R_p.
pub fn avoidance_vector_rate_horizontal(
    geom: &PlaneDecomposition,
    side: Side,
) -> Result<f64, GuidanceError> {
    if side.plane() != Plane::Horizontal {
        return Err(GuidanceError::DegeneratePlane {
            plane: Plane::Horizontal,
            reason: "a vertical side was given for the horizontal rate",
        });
    }
    let Some(_) = geom.eps1 else {
        return Err(GuidanceError::DegeneratePlane {
            plane: Plane::Horizontal,
            reason: "UAV inside the obstacle's horizontal footprint (r <= R_p)",
        });
    };
    let rp = geom.expanded_radius;
    let tangent = ((geom.r - rp) * (geom.r + rp)).sqrt();
    let sigma_dot = los_rate_horizontal(geom)?;
    let r_dot = horizontal_range_rate(geom)?;
    let gamma_dot = -r_dot * rp / (geom.r * tangent);
    Ok(sigma_dot + side.sign() * gamma_dot)
}

/// θ̇ of the paper's vertical avoidance vector θ = σ2 ± ε2 (the tangent in
/// the plane rOZ through the LOS), rad/s: eq. (17) with the correction of
/// NOTES.md (`tan γ` → `tan ε2`),
/// `θ̇ = −( v_rel sin φ_rel / (ρ cos σ2) + (ρ̇/ρ)(tan σ2 ∓ tan ε2) )`,
/// ρ̇ from eq. (18) corrected. For a moving obstacle v, φ, ψ are those of the
/// relative velocity. The paper's eq. (14)/(17) is the lower side (θ = σ2 − ε2).
/// Evaluated as `σ̇2 ± ε̇2`, `ε̇2 = −ρ̇ R_p / (ρ sqrt(ρ² − R_p²))`, free of the
/// `1/cos σ2` factor.
///
/// The guidance steers on it wherever [`super::cone::vertical_frame`] keeps
/// rOZ ([`avoidance_vector_rate_vertical`]).
///
/// Errors: `side` not vertical, or r = 0.
pub fn paper_vertical_rate(geom: &PlaneDecomposition, side: Side) -> Result<f64, GuidanceError> {
    if side.plane() != Plane::Vertical {
        return Err(GuidanceError::DegeneratePlane {
            plane: Plane::Vertical,
            reason: "a horizontal side was given for the vertical rate",
        });
    }
    let rp = geom.expanded_radius;
    let tangent = ((geom.rho - rp) * (geom.rho + rp)).sqrt();
    let sigma_dot = los_rate_vertical(geom)?;
    let eps_dot = -range_rate(geom) * rp / (geom.rho * tangent);
    Ok(sigma_dot + side.sign() * eps_dot)
}

/// θ̇ of the vertical avoidance vector, rad/s, in the plane
/// [`super::cone::vertical_frame`] picks: in rOZ the paper's eq. (17)
/// corrected ([`paper_vertical_rate`]); in the vertical plane of the relative
/// motion the same law there ([`vertical_tangent_rate_in`] at ψ_rel:
/// `σ̇2' ± α̇`, `α̇ = −ρ̇' R' / (ρ' √(ρ'² − R'²))`), equal to the paper's when
/// ψ_rel = σ1.
///
/// Errors: `side` not vertical.
pub fn avoidance_vector_rate_vertical(
    geom: &PlaneDecomposition,
    side: Side,
) -> Result<f64, GuidanceError> {
    match super::cone::vertical_frame(geom) {
        super::cone::VerticalFrame::LineOfSight => paper_vertical_rate(geom, side),
        super::cone::VerticalFrame::RelativeMotion => {
            vertical_tangent_rate_in(geom, geom.rel_heading, side)
        }
    }
}

/// The rate (rad/s) of [`super::cone::vertical_tangent_in`] in the fixed
/// vertical plane of heading `heading`, as the pair moves with its relative
/// velocity: with (a, y, z) the LOS along, across and up the plane,
/// `σ̇2' = (a ż − z ȧ)/ρ'²`, and α = atan2(R', L) with `R' = √(R_p² − y²)`
/// and `L = √(ρ² − R_p²)`, `α̇ = (L Ṙ' − R' L̇)/ρ'²` (`L² + R'² = ρ'²`),
/// `Ṙ' = −y ẏ/R'`, `L̇ = ρ ρ̇ / L`. In the plane of the relative motion
/// ẏ = 0 and this is eq. (17)'s form.
///
/// Errors: `side` not vertical, or the plane misses the sphere.
pub fn vertical_tangent_rate_in(
    geom: &PlaneDecomposition,
    heading: f64,
    side: Side,
) -> Result<f64, GuidanceError> {
    if side.plane() != Plane::Vertical {
        return Err(GuidanceError::DegeneratePlane {
            plane: Plane::Vertical,
            reason: "a horizontal side was given for the vertical rate",
        });
    }
    let m = super::geometry::motion_plane(&geom.los, geom.expanded_radius, heading);
    let Some(section) = m.section_radius else {
        return Err(GuidanceError::DegeneratePlane {
            plane: Plane::Vertical,
            reason: "the vertical plane of the relative motion misses R_p",
        });
    };
    let v = geom.rel_velocity;
    let (sh, ch) = heading.sin_cos();
    // d(los)/dt = −v_rel
    let along_dot = -(v.x * ch + v.y * sh);
    let across_dot = -(-v.x * sh + v.y * ch);
    let z_dot = -v.z;
    let rho2 = m.rho * m.rho;
    let sigma_dot = (m.along * z_dot - geom.los.z * along_dot) / rho2;
    let rp = geom.expanded_radius;
    let tangent = ((geom.rho - rp) * (geom.rho + rp)).sqrt();
    let section_dot = -m.across * across_dot / section;
    let tangent_dot = -geom.los.dot(&v) / tangent;
    let alpha_dot = (tangent * section_dot - section * tangent_dot) / rho2;
    Ok(sigma_dot + side.sign() * alpha_dot)
}

/// The avoidance vector of `side` (paper §2.3): θ, θ̇, η, the tangent length
/// and the in-plane range rate, for a still or moving obstacle.
///
/// Errors: zero relative velocity; a horizontal side when r <= R_p or the
/// relative velocity has no horizontal part; a vertical side when r = 0.
pub fn avoidance_vector(
    geom: &PlaneDecomposition,
    side: Side,
) -> Result<AvoidanceVector, GuidanceError> {
    if geom.relative_velocity_is_zero() {
        return Err(GuidanceError::ZeroRelativeVelocity);
    }
    let rp = geom.expanded_radius;
    match side.plane() {
        Plane::Horizontal => {
            if geom.rel_horizontal_speed < MIN_RELATIVE_SPEED {
                return Err(GuidanceError::DegeneratePlane {
                    plane: Plane::Horizontal,
                    reason: "relative velocity has no horizontal component",
                });
            }
            let theta_dot = avoidance_vector_rate_horizontal(geom, side)?;
            let theta = tangent_angle(geom, side).expect("eps1 checked by the rate");
            Ok(AvoidanceVector {
                side,
                theta,
                theta_dot,
                eta: wrap_angle(theta - geom.rel_heading),
                tangent_length: ((geom.r - rp) * (geom.r + rp)).sqrt(),
                range_rate: horizontal_range_rate(geom)?,
                rel_speed: geom.rel_horizontal_speed,
            })
        }
        Plane::Vertical => {
            let theta_dot = avoidance_vector_rate_vertical(geom, side)?;
            let theta = tangent_angle(geom, side)
                .expect("vertical tangent defined in the frame the rate used");
            Ok(AvoidanceVector {
                side,
                theta,
                theta_dot,
                eta: theta - geom.rel_flight_path,
                tangent_length: ((geom.rho - rp) * (geom.rho + rp)).sqrt(),
                range_rate: range_rate(geom),
                rel_speed: geom.rel_speed,
            })
        }
    }
}
