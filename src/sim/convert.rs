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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact() {
        let v = DVec3::new(1.5, -2.25, 1e300);
        assert_eq!(to_glam(&to_na(v)), v);
    }
}
