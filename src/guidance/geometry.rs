//! Plane decomposition (paper §2.1): UAV and obstacle states, velocity ⇄
//! (speed, heading ψ, flight-path angle φ), and the line-of-sight angles
//! σ1, σ2 and cone half-angles ε1, ε2 of the horizontal plane XOY and the
//! vertical plane rOZ; and the obstacle in the vertical plane of the
//! relative motion ([`MotionPlane`]), where the vertical manoeuvre works
//! inside an obstacle's footprint ([`super::cone::vertical_frame`]).
//!
//! Frame (paper, Fig. 1): right-handed, Z up; heading ψ measured in the XY
//! plane from +X toward +Y; flight-path angle φ above the XY plane. All
//! lengths in m, speeds in m/s, angles in rad.

use nalgebra::Vector3;

use super::error::{GuidanceError, finite, finite_vec, positive};

/// Below this relative speed (m/s) the relative velocity is treated as zero:
/// its direction is undefined.
pub const MIN_RELATIVE_SPEED: f64 = 1e-9;

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::PI;
    // fast path: the common case needs no division
    if a > -PI && a <= PI {
        return a;
    }
    if a > PI && a <= 3.0 * PI {
        return a - 2.0 * PI;
    }
    if a > -3.0 * PI && a <= -PI {
        return a + 2.0 * PI;
    }
    let two_pi = std::f64::consts::TAU;
    let mut w = a.rem_euclid(two_pi); // [0, 2π)
    if w > std::f64::consts::PI {
        w -= two_pi;
    }
    w
}

/// A UAV's kinematic state: position (m), speed (m/s), heading ψ (rad, from
/// +X toward +Y) and flight-path angle φ (rad, above the XY plane).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UavState {
    /// Position, m.
    pub position: Vector3<f64>,
    /// Speed |v|, m/s (> 0).
    pub speed: f64,
    /// Heading ψ, rad.
    pub heading: f64,
    /// Flight-path angle φ, rad, in [−π/2, π/2].
    pub flight_path: f64,
}

impl UavState {
    /// A UAV state from its parts (not validated; see [`UavState::validate`]).
    pub fn new(position: Vector3<f64>, speed: f64, heading: f64, flight_path: f64) -> Self {
        Self {
            position,
            speed,
            heading,
            flight_path,
        }
    }

    /// A UAV state from a position and a velocity vector (see
    /// [`angles_from_velocity`]).
    pub fn from_velocity(
        position: Vector3<f64>,
        velocity: Vector3<f64>,
    ) -> Result<Self, GuidanceError> {
        finite_vec("UAV position", &position)?;
        let (speed, heading, flight_path) = angles_from_velocity(&velocity)?;
        Ok(Self::new(position, speed, heading, flight_path))
    }

    /// Velocity vector, m/s: `v (cos φ cos ψ, cos φ sin ψ, sin φ)` (paper Fig. 3,
    /// `v_xy = v cos φ`).
    pub fn velocity(&self) -> Vector3<f64> {
        velocity_from_angles(self.speed, self.heading, self.flight_path)
    }

    /// Checks that every field is finite, the speed is > 0 and |φ| <= π/2.
    pub fn validate(&self) -> Result<(), GuidanceError> {
        finite_vec("UAV position", &self.position)?;
        positive("UAV speed", self.speed)?;
        finite("UAV heading", self.heading)?;
        finite("UAV flight-path angle", self.flight_path)?;
        if self.flight_path.abs() > std::f64::consts::FRAC_PI_2 {
            return Err(GuidanceError::AngleOutOfRange {
                what: "UAV flight-path angle",
                value: self.flight_path,
                domain: "[-pi/2, pi/2]",
            });
        }
        Ok(())
    }
}

/// An obstacle's kinematic state: centre position (m) and constant velocity
/// (m/s; zero for a still obstacle), and whether the body manoeuvres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleState {
    /// Centre position, m.
    pub position: Vector3<f64>,
    /// Velocity, m/s.
    pub velocity: Vector3<f64>,
    /// The body is another UAV, which turns (to avoid, or toward its goal):
    /// its velocity is not held. The vertical tangent then stays the paper's
    /// (see [`super::cone::vertical_frame`]).
    pub manoeuvres: bool,
}

impl ObstacleState {
    /// A still obstacle at `position`.
    pub fn still(position: Vector3<f64>) -> Self {
        Self::moving(position, Vector3::zeros())
    }

    /// A moving obstacle (it does not manoeuvre).
    pub fn moving(position: Vector3<f64>, velocity: Vector3<f64>) -> Self {
        Self {
            position,
            velocity,
            manoeuvres: false,
        }
    }

    /// Another UAV as a threat: its current velocity, and it manoeuvres.
    pub fn uav(position: Vector3<f64>, velocity: Vector3<f64>) -> Self {
        Self {
            position,
            velocity,
            manoeuvres: true,
        }
    }
}

/// Velocity vector from speed, heading ψ and flight-path angle φ (paper
/// Fig. 3): `v (cos φ cos ψ, cos φ sin ψ, sin φ)`, m/s.
pub fn velocity_from_angles(speed: f64, heading: f64, flight_path: f64) -> Vector3<f64> {
    let (sp, cp) = flight_path.sin_cos();
    let (sh, ch) = heading.sin_cos();
    Vector3::new(speed * cp * ch, speed * cp * sh, speed * sp)
}

/// Speed (m/s), heading ψ ∈ (−π, π] and flight-path angle φ ∈ [−π/2, π/2]
/// (rad) of a velocity vector (inverse of [`velocity_from_angles`]).
///
/// For a vertical velocity the heading is undefined and reported as 0.
/// Errors: a non-finite component, or a zero vector.
pub fn angles_from_velocity(v: &Vector3<f64>) -> Result<(f64, f64, f64), GuidanceError> {
    finite_vec("velocity", v)?;
    let speed = v.norm();
    if speed < MIN_RELATIVE_SPEED {
        return Err(GuidanceError::NonPositive {
            what: "speed of the velocity vector",
            value: speed,
        });
    }
    let horizontal = v.x.hypot(v.y);
    let heading = if horizontal > 0.0 {
        v.y.atan2(v.x)
    } else {
        0.0
    };
    let flight_path = v.z.atan2(horizontal);
    Ok((speed, heading, flight_path))
}

/// Expanded radius `R_p = r_obs + r_uav` (paper §2.2), m: the UAV becomes a
/// point and the obstacle a sphere of radius R_p.
pub fn expanded_radius(obstacle_radius: f64, uav_radius: f64) -> Result<f64, GuidanceError> {
    positive("obstacle radius", obstacle_radius)?;
    finite("UAV radius", uav_radius)?;
    if uav_radius < 0.0 {
        return Err(GuidanceError::NonPositive {
            what: "UAV radius",
            value: uav_radius,
        });
    }
    Ok(obstacle_radius + uav_radius)
}

/// The paper's plane decomposition of one UAV–obstacle pair (§2.1, Figs. 1–2),
/// plus the relative velocity the cone check and the PN law work on.
///
/// `los = obstacle − uav` (the paper's X, Y, z_orz), `rel_velocity =
/// v_uav − v_obs` (so that `d(los)/dt = −rel_velocity`, eq. 8 / 13).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneDecomposition {
    /// Line-of-sight vector from the UAV to the obstacle centre, m.
    pub los: Vector3<f64>,
    /// ρ: 3-D distance to the obstacle centre, m.
    pub rho: f64,
    /// r: horizontal component of ρ, m (eq. 16).
    pub r: f64,
    /// σ1: horizontal LOS angle, rad, (−π, π] (0 when r = 0).
    pub sigma1: f64,
    /// σ2: vertical LOS angle, rad, [−π/2, π/2] (eq. 11).
    pub sigma2: f64,
    /// ε1 = asin(R_p / r): horizontal cone half-angle, rad; `None` when the
    /// UAV is inside the obstacle's horizontal footprint (r <= R_p).
    pub eps1: Option<f64>,
    /// ε2 = asin(R_p / ρ): vertical (and 3-D) cone half-angle, rad (eq. 12).
    pub eps2: f64,
    /// Expanded radius R_p, m.
    pub expanded_radius: f64,
    /// Relative velocity v_uav − v_obs, m/s.
    pub rel_velocity: Vector3<f64>,
    /// |v_rel|, m/s.
    pub rel_speed: f64,
    /// Horizontal component of |v_rel|, m/s.
    pub rel_horizontal_speed: f64,
    /// ψ_rel: heading of the relative velocity, rad (0 when it is vertical
    /// or zero).
    pub rel_heading: f64,
    /// φ_rel: flight-path angle of the relative velocity, rad (0 when it is
    /// zero).
    pub rel_flight_path: f64,
    /// The threat manoeuvres ([`ObstacleState::manoeuvres`]).
    pub threat_manoeuvres: bool,
}

impl PlaneDecomposition {
    /// True when the relative velocity is zero (below [`MIN_RELATIVE_SPEED`]).
    pub fn relative_velocity_is_zero(&self) -> bool {
        self.rel_speed < MIN_RELATIVE_SPEED
    }
}

/// The obstacle seen in a vertical plane of the relative motion: the plane
/// through the UAV that contains Z and the horizontal direction of heading
/// `heading` (for the vertical manoeuvre, ψ_rel: the plane its turns keep
/// v_rel in). The guidance uses it inside the footprint of a body that does
/// not manoeuvre ([`super::cone::vertical_frame`]).
///
/// Why not the paper's plane rOZ (through the LOS) there: the paper's vertical
/// tangent θ = σ2 ± ε2 is the tangent in rOZ, exact only while v_rel lies in
/// rOZ (ψ_rel = σ1). Otherwise v_rel is compared with a tangent of a plane
/// it does not move in, and near the pass that plane swings: when the UAV
/// passes under or over the centre (r → 0) σ1 turns by up to 180° within a
/// step and σ2, folded into [−90°, 90°], jumps; the long sweep found every
/// saturated step and every slow convergence of the vertical law there. In
/// the plane of motion the problem is exactly planar, as it is in the
/// horizontal plane: the sphere cuts the plane in a circle of radius
/// `R' = √(R_p² − y²)` (y the LOS's offset across the plane), and a
/// direction in the plane misses the sphere exactly when it misses that
/// circle. Where ψ_rel = σ1 (y = 0) every quantity equals the paper's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionPlane {
    /// LOS component along the plane's horizontal axis, m (signed: negative
    /// once the centre is behind).
    pub along: f64,
    /// LOS component across the plane (horizontal, to the left), m.
    pub across: f64,
    /// σ2' = atan2(z, along): the LOS's elevation in the plane, rad,
    /// (−π, π] (continuous through the zenith, where σ2 folds).
    pub sigma: f64,
    /// ρ' = √(along² + z²): the in-plane distance to the section's centre, m.
    pub rho: f64,
    /// R' = √(R_p² − across²): radius of the sphere's section, m; `None`
    /// when the plane misses the sphere (every direction in it is clear).
    pub section_radius: Option<f64>,
    /// α = asin(R'/ρ') = atan2(R', L), L = √(ρ² − R_p²) the tangent length:
    /// the section's half-angle, rad; `None` with `section_radius`.
    pub half_angle: Option<f64>,
}

/// The LOS `los` (m) of a sphere of radius `expanded_radius` (m, < |los|) in
/// the vertical plane of heading `heading` (rad); see [`MotionPlane`].
pub fn motion_plane(los: &Vector3<f64>, expanded_radius: f64, heading: f64) -> MotionPlane {
    let (sh, ch) = heading.sin_cos();
    let along = los.x * ch + los.y * sh;
    let across = -los.x * sh + los.y * ch;
    let rho = along.hypot(los.z);
    let rp = expanded_radius;
    let section_radius = (across.abs() < rp).then(|| ((rp - across) * (rp + across)).sqrt());
    let rho3 = los.norm();
    let tangent = ((rho3 - rp) * (rho3 + rp)).max(0.0).sqrt();
    MotionPlane {
        along,
        across,
        sigma: los.z.atan2(along),
        rho,
        section_radius,
        half_angle: section_radius.map(|rs| rs.atan2(tangent)),
    }
}

impl PlaneDecomposition {
    /// The obstacle in the vertical plane of the relative motion (heading
    /// ψ_rel): the plane of the vertical manoeuvre.
    pub fn motion_plane(&self) -> MotionPlane {
        motion_plane(&self.los, self.expanded_radius, self.rel_heading)
    }
}

/// Decomposes a UAV–obstacle pair into the horizontal plane XOY and the
/// vertical plane rOZ (paper §2.1): ρ, r, σ1, σ2, ε1, ε2 and the relative
/// velocity. Still obstacles are the case `obstacle.velocity = 0`.
///
/// Errors: non-finite input, a non-positive speed or radius, or the UAV at or
/// inside R_p (ρ <= R_p), where the cone is undefined.
pub fn plane_decomposition(
    uav: &UavState,
    obstacle: &ObstacleState,
    expanded_radius: f64,
) -> Result<PlaneDecomposition, GuidanceError> {
    uav.validate()?;
    finite_vec("obstacle position", &obstacle.position)?;
    finite_vec("obstacle velocity", &obstacle.velocity)?;
    positive("expanded radius R_p", expanded_radius)?;

    let los = obstacle.position - uav.position;
    let rho = los.norm();
    if rho <= expanded_radius {
        return Err(GuidanceError::InsideExpandedRadius {
            distance_m: rho,
            radius_m: expanded_radius,
        });
    }
    let r = los.x.hypot(los.y);
    let sigma1 = if r > 0.0 { los.y.atan2(los.x) } else { 0.0 };
    let sigma2 = los.z.atan2(r);
    // asin(R_p/d) written as atan2(R_p, √((d − R_p)(d + R_p))): the same
    // angle, but well conditioned near the tangent point where R_p/d → 1.
    let half_angle =
        |d: f64| expanded_radius.atan2(((d - expanded_radius) * (d + expanded_radius)).sqrt());
    let eps1 = (r > expanded_radius).then(|| half_angle(r));
    let eps2 = half_angle(rho);

    let rel_velocity = uav.velocity() - obstacle.velocity;
    let rel_speed = rel_velocity.norm();
    let rel_horizontal_speed = rel_velocity.x.hypot(rel_velocity.y);
    let rel_heading = if rel_horizontal_speed > 0.0 {
        rel_velocity.y.atan2(rel_velocity.x)
    } else {
        0.0
    };
    let rel_flight_path = if rel_speed > 0.0 {
        rel_velocity.z.atan2(rel_horizontal_speed)
    } else {
        0.0
    };

    Ok(PlaneDecomposition {
        los,
        rho,
        r,
        sigma1,
        sigma2,
        eps1,
        eps2,
        expanded_radius,
        rel_velocity,
        rel_speed,
        rel_horizontal_speed,
        rel_heading,
        rel_flight_path,
        threat_manoeuvres: obstacle.manoeuvres,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn velocity_round_trip() {
        for &(s, h, f) in &[(244.0, 2.39, 0.61), (10.0, -3.0, -1.2), (1.0, 0.0, 0.0)] {
            let v = velocity_from_angles(s, h, f);
            let (s2, h2, f2) = angles_from_velocity(&v).unwrap();
            assert_relative_eq!(s, s2, max_relative = 1e-14);
            assert_relative_eq!(h, h2, epsilon = 1e-14);
            assert_relative_eq!(f, f2, epsilon = 1e-14);
        }
    }

    #[test]
    fn vertical_velocity_has_zero_heading_and_no_nan() {
        let (s, h, f) = angles_from_velocity(&Vector3::new(0.0, 0.0, -5.0)).unwrap();
        assert_eq!((s, h), (5.0, 0.0));
        assert_relative_eq!(f, -std::f64::consts::FRAC_PI_2);
    }

    #[test]
    fn zero_and_nan_velocity_are_errors() {
        assert!(angles_from_velocity(&Vector3::zeros()).is_err());
        assert!(angles_from_velocity(&Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
    }

    #[test]
    fn wrap_angle_range() {
        use std::f64::consts::PI;
        assert_relative_eq!(wrap_angle(3.0 * PI), PI);
        assert_relative_eq!(wrap_angle(-PI), PI);
        assert_relative_eq!(wrap_angle(-0.5), -0.5);
        assert_relative_eq!(wrap_angle(7.0), 7.0 - 2.0 * PI, epsilon = 1e-15);
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let obs = ObstacleState::still(Vector3::new(100.0, 0.0, 0.0));
        let ok = UavState::new(Vector3::zeros(), 10.0, 0.0, 0.0);
        let cases = [
            UavState { speed: 0.0, ..ok },
            UavState { speed: -1.0, ..ok },
            UavState {
                heading: f64::NAN,
                ..ok
            },
            UavState {
                flight_path: 2.0,
                ..ok
            },
            UavState {
                position: Vector3::new(f64::INFINITY, 0.0, 0.0),
                ..ok
            },
        ];
        for uav in cases {
            assert!(plane_decomposition(&uav, &obs, 1.0).is_err(), "{uav:?}");
        }
        assert!(matches!(
            plane_decomposition(&ok, &obs, 0.0),
            Err(GuidanceError::NonPositive { .. })
        ));
        assert!(matches!(
            plane_decomposition(&ok, &obs, 100.0),
            Err(GuidanceError::InsideExpandedRadius { .. })
        ));
        assert!(expanded_radius(-1.0, 1.0).is_err());
        assert!(expanded_radius(1.0, -1.0).is_err());
        assert_eq!(expanded_radius(1.5, 0.5), Ok(2.0));
    }
}
