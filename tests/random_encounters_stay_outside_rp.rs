//! Property tests: random still and moving-obstacle encounters inside the
//! collision cone, in whichever plane the law chooses (both occur, see
//! `generator_covers_both_planes_and_both_obstacle_kinds`), with N drawn
//! inside [N_min, N_max]. The integrated pure-maths trajectory never enters
//! R_p beyond a numerical tolerance, and the overload never exceeds the
//! limit — not even the demanded one (no saturation is needed), because the
//! demand is largest at the start, where N_max is computed.

use nalgebra::Vector3;
use pn_avoid::guidance::{
    DEFAULT_CONVERGENCE_TOLERANCE, EncounterConfig, ManeuverConfig, ObstacleState, OverloadLimit,
    Plane, UavState, avoidance_vector, collision_cone_check, gain_bounds, plane_decomposition,
    simulate_encounter,
};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use std::f64::consts::PI;

const DT: f64 = 0.01;
const MAX_OVERLOAD: f64 = 5.0;

/// One random encounter, constructed to be inside the 3-D cone.
#[derive(Debug, Clone)]
struct Encounter {
    uav: UavState,
    obstacle: ObstacleState,
    rp: f64,
    /// Fraction of [N_min, N_max] at which N is drawn.
    gain_frac: f64,
}

fn encounter() -> impl Strategy<Value = Encounter> {
    (
        50.0..300.0f64,                      // UAV speed
        -PI..PI,                             // heading
        -0.35..0.35f64,                      // flight-path angle (±20°)
        prop_oneof![Just(0.0), 0.1..0.5f64], // obstacle speed / UAV speed (still or moving)
        (-PI..PI, -0.5..0.5f64),             // obstacle velocity direction
        2_000.0..10_000.0f64,                // distance ρ
        0.03..0.25f64,                       // R_p / ρ
        0.0..0.9f64,                         // offset of the LOS from v_rel, fraction of ε2
        -PI..PI,                             // direction of that offset around v_rel
        0.01..1.0f64,                        // gain fraction
    )
        .prop_map(
            |(v, psi, phi, wk, (wa, we), rho, rp_frac, off, off_dir, gain_frac)| {
                let uav = UavState::new(Vector3::zeros(), v, psi, phi);
                let w = pn_avoid::guidance::geometry::velocity_from_angles(wk * v, wa, we);
                let vrel = uav.velocity() - w;
                let u = vrel.normalize();
                // two unit vectors perpendicular to u: "horizontal" and "vertical"
                let e_h = Vector3::z().cross(&u).normalize();
                let e_v = u.cross(&e_h);
                let rp = rp_frac * rho;
                let angle = off * (rp / rho).asin();
                let dir =
                    u * angle.cos() + (e_h * off_dir.cos() + e_v * off_dir.sin()) * angle.sin();
                Encounter {
                    uav,
                    obstacle: ObstacleState::moving(dir * rho, w),
                    rp,
                    gain_frac,
                }
            },
        )
}

/// What one encounter gives.
struct Outcome {
    plane: Plane,
    moving: bool,
    gain: f64,
    penetration: f64,
    peak_overload: f64,
    saturated: bool,
    story: String,
}

fn run(e: &Encounter) -> Option<Outcome> {
    let limit = OverloadLimit::new(MAX_OVERLOAD);
    let g = plane_decomposition(&e.uav, &e.obstacle, e.rp).ok()?;
    let c = collision_cone_check(&g, f64::INFINITY).unwrap();
    assert!(c.collision_predicted, "generator makes in-cone encounters");
    let opt = c.smallest_change()?;
    let av = avoidance_vector(&g, opt.side).ok()?;
    let b = gain_bounds(&e.uav, &g, &av, &limit, DEFAULT_CONVERGENCE_TOLERANCE.sin()).ok()?;
    let n_max = b.n_max?;
    if n_max <= b.n_min.n_min * 1.01 {
        return None; // no admissible gain: outside the law's envelope
    }
    let gain = b.n_min.n_min + e.gain_frac * (n_max - b.n_min.n_min);
    let duration = c.time_to_closest_approach.unwrap() * 1.3 + 2.0;
    let cfg = EncounterConfig {
        maneuver: ManeuverConfig {
            gain,
            limit,
            convergence_tolerance: DEFAULT_CONVERGENCE_TOLERANCE,
        },
        dt: DT,
        duration,
        horizon: f64::INFINITY,
    };
    let r = simulate_encounter(e.uav, e.obstacle, e.rp, &cfg).unwrap();
    let s = r.summary;
    let first_sat = r.samples.iter().find(|x| x.saturated);
    let story = format!(
        "side {:?}, N = {gain:.3} in [{:.3}, {n_max:.3}], initial demand {:.4} g, first saturation {:?}, t_ca {:.2} s, end {:?}, min dist {:.3} at {:.2}",
        opt.side,
        b.n_min.n_min,
        r.samples[0].demanded_overload,
        first_sat.map(|x| (x.t, x.demanded_overload, x.status, x.eta, x.distance)),
        c.time_to_closest_approach.unwrap(),
        s.maneuver.and_then(|m| m.end),
        s.min_distance.0,
        s.min_distance.1,
    );
    Some(Outcome {
        story,
        plane: opt.side.plane(),
        moving: e.obstacle.velocity != Vector3::zeros(),
        gain,
        penetration: e.rp - s.min_distance.0,
        peak_overload: s.peak_overload.0,
        saturated: s.ever_saturated,
    })
}

/// Allowed penetration of R_p, m. The law converges onto the tangent from
/// inside with sin η ∝ L^(N−1), so the continuous pass is exactly tangent.
/// The discrete one (zero-order hold over dt = 0.01 s, trapezoidal
/// position) deviates by O(v dt · η_step) where η_step is the heading change
/// over a step near the tangent point, and is handed back one step before
/// it: a millimetre on kilometre-sized spheres. We allow 1e-6 R_p + 1 mm.
fn tolerance(rp: f64) -> f64 {
    1e-6 * rp + 1e-3
}

proptest! {
    // 256 cases by default; more with PROPTEST_CASES=N
    #![proptest_config(ProptestConfig::default())]

    #[test]
    fn pn_with_gain_inside_bounds_never_enters_rp(e in encounter()) {
        // inside these ranges every encounter has an admissible gain
        // (N_min < N_max): none is discarded
        let Some(o) = run(&e) else {
            return Err(TestCaseError::fail(format!("no admissible gain: {e:?}")));
        };
        prop_assert!(
            o.penetration <= tolerance(e.rp),
            "penetrates R_p = {} by {} m (plane {:?}, moving {}, N = {})",
            e.rp, o.penetration, o.plane, o.moving, o.gain
        );
        prop_assert!(o.peak_overload <= MAX_OVERLOAD * (1.0 + 1e-12), "overload {}", o.peak_overload);
        prop_assert!(!o.saturated, "N <= N_max needed saturation (peak demand beyond the start): {}", o.story);
    }
}

#[test]
fn generator_covers_both_planes_and_both_obstacle_kinds() {
    let mut runner = TestRunner::new(Config::default()); // deterministic seed
    let strat = encounter();
    let mut counts = std::collections::BTreeMap::new();
    let mut skipped = 0;
    let mut worst = f64::NEG_INFINITY;
    let mut ratios = Vec::new();
    for _ in 0..300 {
        let e = strat.new_tree(&mut runner).unwrap().current();
        match run(&e) {
            Some(o) => {
                *counts.entry((o.plane, o.moving)).or_insert(0) += 1;
                worst = worst.max(o.penetration);
                ratios.push(-o.penetration / e.rp);
            }
            None => skipped += 1,
        }
    }
    println!("plane/moving counts: {counts:?}, no admissible gain: {skipped}");
    assert_eq!(
        skipped, 0,
        "encounters without an admissible gain, discarded"
    );
    println!(
        "worst penetration {worst:.3e} m (negative: clearance), median clearance/R_p {:.3e}",
        {
            ratios.sort_by(f64::total_cmp);
            ratios[ratios.len() / 2]
        }
    );
    for key in [
        (Plane::Horizontal, false),
        (Plane::Horizontal, true),
        (Plane::Vertical, false),
        (Plane::Vertical, true),
    ] {
        assert!(
            counts.get(&key).copied().unwrap_or(0) >= 20,
            "{key:?}: {counts:?}"
        );
    }
}
