//! The one place that converts between the physics side (glam `DVec3`, what
//! rapier and the ECS components use) and the guidance side (nalgebra
//! `Vector3<f64>`).

use glam::DVec3;
use nalgebra::Vector3;

/// glam → nalgebra.
#[inline]
pub fn to_na(v: DVec3) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// nalgebra → glam.
#[inline]
pub fn to_glam(v: &Vector3<f64>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

/// The guidance core's view of a scene's bodies before they fly (for
/// `report::check_scene`, which checks a scene without simulating it):
/// the conversions stay here.
impl super::UavBundle {
    /// Its state, as the guidance core takes it.
    pub fn guidance_state(&self) -> crate::guidance::UavState {
        crate::guidance::UavState::new(
            to_na(self.motion.position),
            self.flight.speed,
            self.flight.heading,
            self.flight.flight_path,
        )
    }

    /// It as another UAV sees it: a body on its constant velocity.
    pub fn as_seen(&self) -> crate::guidance::ObstacleState {
        crate::guidance::ObstacleState::uav(
            to_na(self.motion.position),
            to_na(self.flight.velocity()),
        )
    }
}

impl super::ObstacleBundle {
    /// It as a UAV sees it at the start: its constant velocity, or still
    /// for a waypoint path (whose velocity changes at each waypoint).
    pub fn as_seen(&self) -> crate::guidance::ObstacleState {
        let v = match self.obstacle.path {
            super::ObstaclePath::Constant(v) => to_na(v),
            super::ObstaclePath::Waypoints { .. } => Vector3::zeros(),
        };
        crate::guidance::ObstacleState::moving(to_na(self.motion.position), v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact() {
        let v = DVec3::new(1.5, -2.25, 1e300);
        assert_eq!(to_glam(&to_na(v)), v);
    }
}
