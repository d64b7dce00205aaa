//! UAV-pair agreement: two UAVs avoiding each other must turn their common
//! relative velocity the same way, like TCAS coordinating its resolution
//! senses. Bodies are named by stable ids (the plugin uses entity bits);
//! the lower id decides the one tie the geometry cannot.

use super::body::{Body, Own};
use crate::guidance::cone::TIE_TOLERANCE;
use crate::guidance::{
    ConeCheck, ObstacleState, Plane, Side, UavState, collision_cone_check, plane_decomposition,
};

/// The tangent against another UAV: the smallest change, as both UAVs of
/// the pair see the same geometry turned by 180° (v_rel and the LOS change
/// sign), so both find the same horizontal side, or mirrored vertical sides
/// (A's up is B's down) — and both rotate their common relative velocity
/// the same way instead of cancelling each other. The one tie this cannot
/// settle, up against down, goes by entity order: the lower entity climbs.
/// The multi-threat search of [`super::choose_side`] is not used here: it depends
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

/// The tangent against another UAV, agreed by the pair: for the lower id
/// already avoiding it, its current side (the higher follows it;
/// re-picking here swapped the pair's sides back and forth); else the
/// mirror ([`pair_mirror`]) of the side the other announced against this
/// UAV ([`Body::intent`]) if it did; else the lower id's
/// [`reciprocal_side`] computed by both from the same inputs (the sensed
/// positions and velocities), mirrored for the higher id. Each UAV's own
/// cone check alone did not make them agree: in a near tie, or when one
/// starts a step after the other, both climbed (found by the sphere
/// scene). `own_check` (this UAV's check at R_p `rp`) decides when the
/// agreed side is not one of its options.
pub fn pair_side(
    own: &Own,
    other: &impl Body,
    rp: f64,
    horizon: f64,
    own_check: &ConeCheck,
) -> Side {
    let usable = |s: Side| own_check.option(s).is_some().then_some(s);
    let lower = own.id < other.id();
    // the lower id's side stands (the higher follows it)
    if lower && let Some(s) = own.side_against(other.id()).and_then(usable) {
        return s;
    }
    if let Some(i) = other.intent().filter(|i| i.threat == own.id)
        && let Some(s) = usable(pair_mirror(i.side))
    {
        return s;
    }
    let mine = (own.state.position, own.velocity);
    let theirs = (other.position(), other.velocity());
    let (a, b) = if lower {
        (mine, theirs)
    } else {
        (theirs, mine)
    };
    let canonical = UavState::from_velocity(a.0, a.1)
        .and_then(|s| plane_decomposition(&s, &ObstacleState::uav(b.0, b.1), rp))
        .and_then(|g| collision_cone_check(&g, horizon));
    let (lo, hi) = if lower {
        (own.id, other.id())
    } else {
        (other.id(), own.id)
    };
    canonical
        .ok()
        .map(|c| reciprocal_side(&c, lo, hi))
        .map(|s| if lower { s } else { pair_mirror(s) })
        .and_then(usable)
        .unwrap_or_else(|| reciprocal_side(own_check, own.id, other.id()))
}

/// A pair avoiding each other on sides that cancel (one chose before it
/// saw the other's intent): the higher id takes the mirror of the lower's
/// announced side. `body` is the threat of the manoeuvre under way and
/// `check` its cone check now; `Some` is the side to switch to. Without
/// this the two circled each other for minutes (found by the sphere
/// scene).
pub fn cancelling_pair_fix(own: &Own, body: &impl Body, check: &ConeCheck) -> Option<Side> {
    let m = own.maneuver?;
    let i = body.intent().filter(|i| i.threat == own.id)?;
    if !body.is_uav() || own.id <= body.id() {
        return None;
    }
    let want = pair_mirror(i.side);
    (m.side != want && check.option(want).is_some()).then_some(want)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::{ObstacleState, UavState, collision_cone_check, plane_decomposition};
    use crate::plan::{Maneuver, PlainBody};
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

    fn uav(id: u64, p: Vector3<f64>, v: Vector3<f64>) -> (Own, PlainBody) {
        let own = Own::for_test(id, p, v);
        let body = PlainBody {
            id,
            position: p,
            velocity: v,
            radius: 5.0,
            is_uav: true,
            intent: None,
        };
        (own, body)
    }

    fn check_against(own: &Own, other: &PlainBody) -> ConeCheck {
        let obstacle = ObstacleState::uav(other.position, other.velocity);
        let g = plane_decomposition(&own.state, &obstacle, 10.0).unwrap();
        collision_cone_check(&g, 1000.0).unwrap()
    }

    /// Two UAVs converging off-axis each compute the pair's side from the
    /// same sensed data: the same horizontal side, or mirrored vertical
    /// ones, so their relative velocity turns one way.
    #[test]
    fn a_pair_agrees_without_intents() {
        let (a, ab) = uav(
            4,
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(80.0, 10.0, 2.0),
        );
        let (b, bb) = uav(
            9,
            Vector3::new(4000.0, 300.0, 0.0),
            Vector3::new(-60.0, -25.0, 1.0),
        );
        let sa = pair_side(&a, &bb, 10.0, 1000.0, &check_against(&a, &bb));
        let sb = pair_side(&b, &ab, 10.0, 1000.0, &check_against(&b, &ab));
        assert_eq!(sb, pair_mirror(sa), "{sa:?} against {sb:?}");
    }

    /// An announced intent against this UAV is followed (mirrored), and
    /// the lower id's manoeuvre under way stands.
    #[test]
    fn intents_and_the_lower_ids_manoeuvre_decide() {
        let (mut a, _) = uav(
            4,
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(100.0, 0.0, 0.0),
        );
        let (_, mut bb) = uav(
            9,
            Vector3::new(5000.0, 0.0, 0.0),
            Vector3::new(-100.0, 0.0, 0.0),
        );
        let check = check_against(&a, &bb);
        bb.intent = Some(Maneuver {
            threat: 4,
            side: Side::Up,
        });
        assert_eq!(pair_side(&a, &bb, 10.0, 1000.0, &check), Side::Down);
        // the lower id already turning left keeps left, whatever the intent
        a.maneuver = Some(Maneuver {
            threat: 9,
            side: Side::Left,
        });
        assert_eq!(pair_side(&a, &bb, 10.0, 1000.0, &check), Side::Left);
    }

    /// Cancelling sides are fixed by the higher id only.
    #[test]
    fn the_higher_id_fixes_cancelling_sides() {
        let (_, mut lower) = uav(
            4,
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(100.0, 0.0, 0.0),
        );
        let (mut higher, _) = uav(
            9,
            Vector3::new(5000.0, 0.0, 0.0),
            Vector3::new(-100.0, 0.0, 0.0),
        );
        let check = check_against(&higher, &lower);
        lower.intent = Some(Maneuver {
            threat: 9,
            side: Side::Up,
        });
        higher.maneuver = Some(Maneuver {
            threat: 4,
            side: Side::Up,
        });
        assert_eq!(
            cancelling_pair_fix(&higher, &lower, &check),
            Some(Side::Down)
        );
        higher.maneuver = Some(Maneuver {
            threat: 4,
            side: Side::Down,
        });
        assert_eq!(cancelling_pair_fix(&higher, &lower, &check), None);
        // the lower id never switches
        let (mut low_own, _) = uav(4, lower.position, lower.velocity);
        let (_, mut high_body) = uav(9, higher.state.position, higher.velocity);
        high_body.intent = Some(Maneuver {
            threat: 4,
            side: Side::Up,
        });
        low_own.maneuver = Some(Maneuver {
            threat: 9,
            side: Side::Up,
        });
        let check = check_against(&low_own, &high_body);
        assert_eq!(cancelling_pair_fix(&low_own, &high_body, &check), None);
    }
}
