//! UAV-pair agreement: two UAVs avoiding each other must turn their common
//! relative velocity the same way, like TCAS coordinating its resolution
//! senses. Bodies are named by stable ids (the plugin uses entity bits);
//! the lower id decides the one tie the geometry cannot.

use crate::guidance::cone::TIE_TOLERANCE;
use crate::guidance::{ConeCheck, Plane, Side};

/// The tangent against another UAV: the smallest change, as both UAVs of
/// the pair see the same geometry turned by 180° (v_rel and the LOS change
/// sign), so both find the same horizontal side, or mirrored vertical sides
/// (A's up is B's down) — and both rotate their common relative velocity
/// the same way instead of cancelling each other. The one tie this cannot
/// settle, up against down, goes by entity order: the lower entity climbs.
/// The multi-threat search of [`choose_side`] is not used here: it depends
/// on what else each UAV sees, and a pair that chooses differently cancels
/// (found by the 1 000-UAV test: two crossing UAVs turning right and left
/// into each other).
pub fn reciprocal_side(check: &ConeCheck, me: u64, other: u64) -> Side {
    let Some(best) = check.smallest_change() else {
        return Side::Right;
    };
    if best.side.plane() == Plane::Vertical
        && let (Some(up), Some(down)) = (check.option(Side::Up), check.option(Side::Down))
        && (up.change.abs() - down.change.abs()).abs() <= TIE_TOLERANCE
    {
        return if me < other { Side::Up } else { Side::Down };
    }
    best.side
}

/// The side the other UAV of a pair takes for `side` so that both turn
/// their common relative velocity the same way: the same horizontal side
/// (each rotating its own relative velocity clockwise rotates the pair's
/// both ways the same), the opposite vertical side (one climbs, one
/// descends).
pub fn pair_mirror(side: Side) -> Side {
    match side {
        Side::Up => Side::Down,
        Side::Down => Side::Up,
        s => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::{ObstacleState, UavState, collision_cone_check, plane_decomposition};
    use nalgebra::Vector3;

    fn check(a: (Vector3<f64>, Vector3<f64>), b: (Vector3<f64>, Vector3<f64>)) -> ConeCheck {
        let s = UavState::from_velocity(a.0, a.1).unwrap();
        let g = plane_decomposition(&s, &ObstacleState::moving(b.0, b.1), 20.0).unwrap();
        collision_cone_check(&g, f64::INFINITY).unwrap()
    }

    #[test]
    fn mirror_keeps_horizontal_sides_and_swaps_vertical_ones() {
        assert_eq!(pair_mirror(Side::Left), Side::Left);
        assert_eq!(pair_mirror(Side::Right), Side::Right);
        assert_eq!(pair_mirror(Side::Up), Side::Down);
        assert_eq!(pair_mirror(Side::Down), Side::Up);
    }

    /// A symmetric head-on pair sees the same geometry turned by 180°: both
    /// find the same horizontal side (the tie rule: right), so both rotate
    /// their common relative velocity the same way.
    #[test]
    fn a_head_on_pair_agrees_on_its_side() {
        let (pa, va) = (
            Vector3::new(-3000.0, 0.0, 0.0),
            Vector3::new(100.0, 0.0, 0.0),
        );
        let (pb, vb) = (
            Vector3::new(3000.0, 0.0, 0.0),
            Vector3::new(-100.0, 0.0, 0.0),
        );
        let a = reciprocal_side(&check((pa, va), (pb, vb)), 1, 2);
        let b = reciprocal_side(&check((pb, vb), (pa, va)), 2, 1);
        assert_eq!(a.plane(), Plane::Horizontal);
        assert_eq!(a, b);
    }

    /// Up and down changes that tie (here set on a real check): the lower
    /// id climbs, the higher descends, so the pair separates vertically.
    #[test]
    fn a_vertical_tie_goes_by_id() {
        use crate::guidance::TangentOption;
        let (pa, va) = (
            Vector3::new(-3000.0, 0.0, 0.0),
            Vector3::new(100.0, 0.0, 0.0),
        );
        let (pb, vb) = (
            Vector3::new(3000.0, 0.0, 0.0),
            Vector3::new(-100.0, 0.0, 0.0),
        );
        let mut c = check((pa, va), (pb, vb));
        let opt = |side, change| {
            Some(TangentOption {
                side,
                target: change,
                change,
            })
        };
        c.options = [None, None, opt(Side::Up, 0.1), opt(Side::Down, -0.1)];
        assert_eq!(reciprocal_side(&c, 1, 2), Side::Up);
        assert_eq!(reciprocal_side(&c, 2, 1), Side::Down);
        // no tie: the smaller change wins whatever the ids
        c.options = [None, None, opt(Side::Up, 0.2), opt(Side::Down, -0.1)];
        assert_eq!(reciprocal_side(&c, 1, 2), Side::Down);
        assert_eq!(reciprocal_side(&c, 2, 1), Side::Down);
    }
}
