//! Table 1 through the plugin (bevy_ecs world, rapier colliders, BVH
//! sensing) at dt = 0.01 s, N = 2.6 and N = 165, against the guidance
//! core's pure-maths integration of the same scenario.
//!
//! Both run the same law with the same discretisation (command held over the
//! step, trapezoidal position update), so they differ only where the plugin's
//! position update rounds differently from the integrator's (about one ulp
//! of the position, 1e-12 m, per step). The PN loop is stable and does not
//! amplify that, so the histories agree to far better than any physical
//! tolerance; the bounds below (1e-6 rad, one step, 1 mm) leave orders of
//! magnitude of margin and would still catch any real difference in the
//! law, the sensing or the actuation.

use bevy_ecs::prelude::*;
use glam::DVec3;
use nalgebra::Vector3;
use pn_avoid::guidance::{
    DEFAULT_CONVERGENCE_TOLERANCE, EncounterConfig, ManeuverConfig, ManeuverStatus, ObstacleState,
    OverloadLimit, UavState, simulate_encounter,
};
use pn_avoid::sim::*;

const DT: f64 = 0.01;
const STEPS: usize = 10_000; // 100 s: well past the tangent point (70 s)

struct History {
    heading: Vec<f64>,
    converged: Option<f64>,
    min_horizontal: f64,
    final_heading: f64,
}

fn plugin_run(gain: f64) -> History {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    let cfg = SimConfig {
        dt: DT,
        sensing_range: 50_000.0,
        horizon: f64::INFINITY,
        margin: 0.0, // the paper's R_p exactly
        ..Default::default()
    };
    install(&mut world, &mut schedule, cfg).unwrap();
    // R_p = r_obs + r_uav = 2 km
    let uav = world
        .spawn(UavBundle::new(
            Uav::default()
                .with_radius(0.0)
                .with_max_overload(5.0)
                .with_gain(GainPolicy::Fixed(gain)),
            DVec3::ZERO,
            Flight {
                speed: 244.0,
                heading: 137f64.to_radians(),
                flight_path: 35f64.to_radians(),
            },
        ))
        .id();
    let obs = DVec3::new(-10e3, 10e3, 10e3);
    world.spawn(ObstacleBundle::new(Obstacle::still(2000.0), obs));
    let mut h = History {
        heading: vec![],
        converged: None,
        min_horizontal: f64::INFINITY,
        final_heading: 0.0,
    };
    for k in 0..=STEPS {
        let f = *world.get::<Flight>(uav).unwrap();
        let m = *world.get::<Motion>(uav).unwrap();
        h.heading.push(f.heading);
        h.min_horizontal = h.min_horizontal.min((obs - m.position).truncate().length());
        h.final_heading = f.heading;
        if k == STEPS {
            break;
        }
        schedule.run(&mut world);
        let g = world.get::<Guidance>(uav).unwrap();
        if h.converged.is_none() && g.converged {
            h.converged = Some(k as f64 * DT);
        }
    }
    let log = world.resource::<SimLog>();
    let started: Vec<_> = log
        .events
        .iter()
        .filter(|e| matches!(e.kind, SimEventKind::ManeuverStarted { .. }))
        .collect();
    assert_eq!(started.len(), 1, "one manoeuvre: {:?}", log.events);
    assert!(
        log.events
            .iter()
            .any(|e| matches!(e.kind, SimEventKind::ManeuverEnded { .. }))
    );
    h
}

fn core_run(gain: f64) -> History {
    let cfg = EncounterConfig {
        maneuver: ManeuverConfig {
            gain,
            limit: OverloadLimit::new(5.0),
            convergence_tolerance: DEFAULT_CONVERGENCE_TOLERANCE,
        },
        dt: DT,
        duration: STEPS as f64 * DT,
        horizon: f64::INFINITY,
    };
    let uav = UavState::new(
        Vector3::zeros(),
        244.0,
        137f64.to_radians(),
        35f64.to_radians(),
    );
    let obs = ObstacleState::still(Vector3::new(-10e3, 10e3, 10e3));
    let r = simulate_encounter(uav, obs, 2000.0, &cfg).unwrap();
    let converged = r
        .samples
        .iter()
        .find(|s| {
            matches!(
                s.status,
                Some(ManeuverStatus::Tracking | ManeuverStatus::Clear)
            )
        })
        .map(|s| s.t);
    History {
        heading: r.samples.iter().map(|s| s.uav.heading).collect(),
        converged,
        min_horizontal: r.summary.min_horizontal_distance.0,
        final_heading: r.summary.final_uav.heading,
    }
}

fn compare(gain: f64) {
    let p = plugin_run(gain);
    let c = core_run(gain);
    assert_eq!(p.heading.len(), c.heading.len());
    let worst = p
        .heading
        .iter()
        .zip(&c.heading)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "N = {gain}: max |Δψ| = {worst:e} rad; converged {:?} vs {:?}; min r {} vs {}; final ψ {} vs {}",
        p.converged,
        c.converged,
        p.min_horizontal,
        c.min_horizontal,
        p.final_heading.to_degrees(),
        c.final_heading.to_degrees()
    );
    assert!(worst < 1e-6, "heading histories differ by {worst} rad");
    let (pc, cc) = (p.converged.unwrap(), c.converged.unwrap());
    assert!((pc - cc).abs() <= DT + 1e-9, "convergence {pc} vs {cc}");
    assert!((p.min_horizontal - c.min_horizontal).abs() < 1e-3);
    assert!(
        p.min_horizontal >= 2000.0 - 1e-3,
        "penetrates: {}",
        p.min_horizontal
    );
    assert!((p.final_heading - c.final_heading).abs() < 1e-6);
}

#[test]
fn table1_through_the_plugin_n_2_6() {
    compare(2.6);
}

#[test]
fn table1_through_the_plugin_n_165() {
    compare(165.0);
}
