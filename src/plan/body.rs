//! The plain types the planner reasons over: a sensed body, the UAV that
//! plans, the manoeuvre it flies and the planning settings. The plugin
//! implements [`Body`] for its neighbour records; [`PlainBody`] is the
//! same data without ECS, for tests and for embedders.

use nalgebra::Vector3;

use crate::guidance::{ConeCheck, OverloadLimit, PlaneDecomposition, Side, UavState};

/// A manoeuvre as the planner knows it: against which body (by id), on
/// which tangent. A UAV announces its own as an intent ([`Body::intent`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Maneuver {
    /// The id of the body avoided.
    pub threat: u64,
    /// The tangent steered to.
    pub side: Side,
}

/// A sensed body. Ids are stable and unique within a world (the plugin
/// uses entity bits); the lower id of a pair settles the ties the
/// geometry cannot.
pub trait Body {
    /// Its id.
    fn id(&self) -> u64;
    /// Its centre, m.
    fn position(&self) -> Vector3<f64>;
    /// Its velocity, m/s (the planner treats it as constant).
    fn velocity(&self) -> Vector3<f64>;
    /// Its radius, m.
    fn radius(&self) -> f64;
    /// It is a UAV that avoids too (its side must agree with ours).
    fn is_uav(&self) -> bool;
    /// It is a UAV, avoiding or not: the well-clear volume
    /// ([`super::Cylinder`]) applies between UAVs. By default
    /// [`Body::is_uav`]; a UAV that does not avoid is an obstacle to the
    /// planner but still an aircraft to the alerter.
    fn is_aircraft(&self) -> bool {
        self.is_uav()
    }
    /// The manoeuvre it announced, if it avoids something.
    fn intent(&self) -> Option<Maneuver>;
}

/// A [`Body`] as plain data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlainBody {
    /// Its id.
    pub id: u64,
    /// Its centre, m.
    pub position: Vector3<f64>,
    /// Its velocity, m/s.
    pub velocity: Vector3<f64>,
    /// Its radius, m.
    pub radius: f64,
    /// It is another UAV.
    pub is_uav: bool,
    /// The manoeuvre it announced.
    pub intent: Option<Maneuver>,
}

impl Body for PlainBody {
    fn id(&self) -> u64 {
        self.id
    }
    fn position(&self) -> Vector3<f64> {
        self.position
    }
    fn velocity(&self) -> Vector3<f64> {
        self.velocity
    }
    fn radius(&self) -> f64 {
        self.radius
    }
    fn is_uav(&self) -> bool {
        self.is_uav
    }
    fn intent(&self) -> Option<Maneuver> {
        self.intent
    }
}

/// The UAV that plans.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Own {
    /// Its id.
    pub id: u64,
    /// Its state (position, speed, heading, flight-path angle).
    pub state: UavState,
    /// Its velocity as the others sense it, m/s: a pair computes its
    /// agreed side from the same sensed positions and velocities.
    pub velocity: Vector3<f64>,
    /// Its radius, m.
    pub radius: f64,
    /// Its maximum overload.
    pub limit: OverloadLimit,
    /// The manoeuvre under way, if any.
    pub maneuver: Option<Maneuver>,
}

impl Own {
    /// The side of the manoeuvre under way against `other`, if any.
    pub fn side_against(&self, other: u64) -> Option<Side> {
        self.maneuver.filter(|m| m.threat == other).map(|m| m.side)
    }
}

/// A small deterministic generator (xorshift) for the plan layer's unit
/// tests, so their random cases are fixed.
#[cfg(test)]
pub(crate) struct TestRng(pub u64);

#[cfg(test)]
impl TestRng {
    /// Uniform on [0, 1).
    pub(crate) fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform on [a, b).
    pub(crate) fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
    /// A direction, uniform on the sphere (drawn in the unit ball).
    pub(crate) fn unit(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            if v.norm_squared() > 1e-6 && v.norm_squared() <= 1.0 {
                break v.normalize();
            }
        }
    }
}

#[cfg(test)]
impl Own {
    /// A 5 m UAV with a 3 g limit at `p` flying `v`, no manoeuvre under
    /// way (the plan layer's unit tests).
    pub(crate) fn for_test(id: u64, p: Vector3<f64>, v: Vector3<f64>) -> Self {
        Own {
            id,
            state: UavState::from_velocity(p, v).unwrap(),
            velocity: v,
            radius: 5.0,
            limit: OverloadLimit::new(3.0),
            maneuver: None,
        }
    }

    /// The same UAV at the origin flying `speed` at `heading` and
    /// `flight_path` (rad), id 0.
    pub(crate) fn for_test_angles(speed: f64, heading: f64, flight_path: f64) -> Self {
        let state = UavState::new(Vector3::zeros(), speed, heading, flight_path);
        Own {
            velocity: state.velocity(),
            state,
            ..Self::for_test(0, Vector3::zeros(), Vector3::x())
        }
    }
}

/// The settings of a decision (validated with the plugin's configuration:
/// `margin` ≥ 0, `horizon` > 0, `convergence_tolerance` in (0, π/2)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanConfig {
    /// R_p = (both radii)(1 + margin).
    pub margin: f64,
    /// Look-ahead of the cone checks, s.
    pub horizon: f64,
    /// |η| at which a manoeuvre counts as converged, rad: its sine is
    /// eq. (23)'s ε in the gain bounds that decide reachability.
    pub convergence_tolerance: f64,
}

impl PlanConfig {
    /// The factor on the summed radii.
    pub fn inflate(&self) -> f64 {
        1.0 + self.margin
    }

    /// Checks the ranges above (the plugin's configuration passes them by
    /// construction; this is for callers of the pure layer).
    pub fn validate(&self) -> Result<(), PlanConfigError> {
        let bad = |field: &'static str, value: f64, range: &'static str| {
            Err(PlanConfigError {
                field,
                value,
                range,
            })
        };
        if !(self.margin.is_finite() && self.margin >= 0.0) {
            return bad("margin", self.margin, "finite and >= 0");
        }
        if self.horizon.is_nan() || self.horizon <= 0.0 {
            return bad("horizon", self.horizon, "> 0 (infinite allowed)");
        }
        let t = self.convergence_tolerance;
        if t.is_nan() || t <= 0.0 || t >= std::f64::consts::FRAC_PI_2 {
            return bad("convergence_tolerance", t, "in (0, pi/2) rad");
        }
        Ok(())
    }
}

/// A [`PlanConfig`] field out of its range.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("plan config: {field} = {value} must be {range}")]
pub struct PlanConfigError {
    /// The field.
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// The range it must lie in.
    pub range: &'static str,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plan_config_out_of_range_is_named() {
        let ok = PlanConfig {
            margin: 0.005,
            horizon: 6.0,
            convergence_tolerance: 0.001,
        };
        assert_eq!(ok.validate(), Ok(()));
        assert!(
            PlanConfig {
                horizon: f64::INFINITY,
                ..ok
            }
            .validate()
            .is_ok()
        );
        for (cfg, field) in [
            (PlanConfig { margin: -0.1, ..ok }, "margin"),
            (
                PlanConfig {
                    margin: f64::NAN,
                    ..ok
                },
                "margin",
            ),
            (PlanConfig { horizon: 0.0, ..ok }, "horizon"),
            (
                PlanConfig {
                    horizon: f64::NAN,
                    ..ok
                },
                "horizon",
            ),
            (
                PlanConfig {
                    convergence_tolerance: 0.0,
                    ..ok
                },
                "convergence_tolerance",
            ),
            (
                PlanConfig {
                    convergence_tolerance: 2.0,
                    ..ok
                },
                "convergence_tolerance",
            ),
        ] {
            let e = cfg.validate().unwrap_err();
            assert_eq!(e.field, field);
            assert!(e.to_string().contains(field), "{e}");
        }
    }
}

/// One evaluated threat: a sensed body the cone check predicts a collision
/// with, within the horizon.
#[derive(Debug, Clone, Copy)]
pub struct Threat {
    /// Its index in the evaluated bodies.
    pub index: usize,
    /// The R_p its check used, m.
    pub rp: f64,
    /// Its time to closest approach, s.
    pub t_ca: f64,
    /// The geometry of the encounter.
    pub geom: PlaneDecomposition,
    /// The cone check, with the tangent options.
    pub check: ConeCheck,
}
