//! Each body's [`Motion`] copied into bevy's `Transform` after every step
//! (feature `transform`), for rendering users, as bevy_rapier and avian
//! sync their bodies.
//!
//! - **Axes.** The scene is Z-up (x east, y north, z up; heading ψ from +X
//!   toward +Y); bevy is Y-up. The sync maps a scene point `(x, y, z)` to
//!   bevy's `(x, z, −y)` ([`to_y_up`]): a rotation of −90° about X, so
//!   both frames stay right-handed and a UAV heading north (+y) flies
//!   along bevy's −Z, its forward.
//! - **What is written.** Only entities that carry a `Transform` (add one,
//!   or let a mesh bundle require it): `translation` is the body's centre,
//!   and a UAV's `rotation` turns its forward (−Z) along its velocity with
//!   its up toward bevy's +Y (wings level). An obstacle's rotation and
//!   every `scale` are left as they are. `Motion` stays the state: a
//!   `Transform` changed by a user is overwritten at the next step, not
//!   read back.
//! - **Precision.** `Transform` is `f32`: about 6 mm of resolution at
//!   100 km from the origin, 0.5 m at 10 000 km. The simulation itself
//!   stays `f64`; a renderer far from the origin should move its own
//!   origin.
//! - **When.** In [`super::SimSystems::Record`], after the step's state is
//!   final: a renderer in the same frame sees every body where the
//!   verifier does.

use bevy_ecs::prelude::*;
use bevy_transform::components::Transform;
use glam::{DVec3, Vec3};

use super::{Motion, Uav};

/// A scene vector (Z-up, `f64`) in bevy's Y-up frame, `f32`:
/// `(x, y, z) → (x, z, −y)`.
pub fn to_y_up(v: DVec3) -> Vec3 {
    Vec3::new(v.x as f32, v.z as f32, -v.y as f32)
}

/// A bevy Y-up vector back in the scene's Z-up frame: `(x, y, z) → (x, −z, y)`.
pub fn from_y_up(v: Vec3) -> DVec3 {
    DVec3::new(f64::from(v.x), -f64::from(v.z), f64::from(v.y))
}

/// Writes every changed body's [`Motion`] into its `Transform`.
pub(crate) fn sync_transforms(mut q: Query<(&Motion, &mut Transform, Has<Uav>), Changed<Motion>>) {
    for (motion, mut t, is_uav) in &mut q {
        t.translation = to_y_up(motion.position);
        let forward = to_y_up(motion.velocity);
        if is_uav && forward.length_squared() > 0.0 {
            t.look_to(forward, Vec3::Y);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_axis_swap_is_a_proper_rotation_and_inverts() {
        let (x, y, z) = (to_y_up(DVec3::X), to_y_up(DVec3::Y), to_y_up(DVec3::Z));
        // right-handed: x × y = z in both frames
        assert_eq!(x.cross(y), z);
        assert_eq!(z, Vec3::Y, "scene up is bevy up");
        assert_eq!(y, Vec3::NEG_Z, "north is bevy's forward");
        let p = DVec3::new(1.5, -2.25, 8.0);
        assert_eq!(from_y_up(to_y_up(p)), p);
    }
}
