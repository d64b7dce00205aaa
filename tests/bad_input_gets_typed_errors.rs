//! Bad input to the guidance core: non-finite numbers, zero or negative
//! speeds and radii, N at or below the law's lower bound, a UAV already
//! inside R_p, a zero relative velocity. Each gets a typed error — never a
//! panic, never a NaN in an `Ok` result.

use nalgebra::Vector3;
use pn_avoid::guidance::{
    DEFAULT_CONVERGENCE_TOLERANCE, EncounterConfig, GuidanceError, ManeuverConfig, ManeuverStatus,
    ObstacleState, OverloadLimit, Side, UavState, avoidance_vector, collision_cone_check,
    completion_time_eq23, completion_time_exact, gain_bounds, maneuver_step, plane_decomposition,
    pn_command, simulate_encounter,
};

fn uav() -> UavState {
    UavState::new(Vector3::zeros(), 100.0, 0.0, 0.0)
}

fn obstacle() -> ObstacleState {
    ObstacleState::still(Vector3::new(5_000.0, 100.0, 50.0))
}

fn cfg(gain: f64) -> EncounterConfig {
    EncounterConfig {
        maneuver: ManeuverConfig {
            gain,
            limit: OverloadLimit::new(5.0),
            convergence_tolerance: DEFAULT_CONVERGENCE_TOLERANCE,
        },
        dt: 0.01,
        duration: 80.0,
        horizon: f64::INFINITY,
    }
}

#[test]
fn non_finite_numbers() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let cases = [
            UavState {
                speed: bad,
                ..uav()
            },
            UavState {
                heading: bad,
                ..uav()
            },
            UavState {
                flight_path: bad,
                ..uav()
            },
            UavState {
                position: Vector3::new(0.0, bad, 0.0),
                ..uav()
            },
        ];
        for u in cases {
            let e = plane_decomposition(&u, &obstacle(), 500.0).unwrap_err();
            assert!(
                matches!(
                    e,
                    GuidanceError::NonFinite { .. } | GuidanceError::NonPositive { .. }
                ),
                "{e}"
            );
            assert!(simulate_encounter(u, obstacle(), 500.0, &cfg(3.0)).is_err());
        }
        let o = ObstacleState::moving(Vector3::new(5e3, 0.0, 0.0), Vector3::new(bad, 0.0, 0.0));
        assert!(matches!(
            plane_decomposition(&uav(), &o, 500.0),
            Err(GuidanceError::NonFinite { .. })
        ));
        assert!(plane_decomposition(&uav(), &obstacle(), bad).is_err());
        assert!(simulate_encounter(uav(), obstacle(), 500.0, &cfg(bad)).is_err());
        assert!(completion_time_eq23(3.0, bad, 1e3, 10.0, 1e-3).is_err());
        assert!(completion_time_exact(3.0, 0.1, bad, 10.0, 10.0, 1e-3).is_err());
    }
}

#[test]
fn zero_or_negative_speed_radius_dt() {
    for bad in [0.0, -1.0] {
        assert!(matches!(
            plane_decomposition(
                &UavState {
                    speed: bad,
                    ..uav()
                },
                &obstacle(),
                500.0
            ),
            Err(GuidanceError::NonPositive { .. })
        ));
        assert!(matches!(
            plane_decomposition(&uav(), &obstacle(), bad),
            Err(GuidanceError::NonPositive { .. })
        ));
        let mut c = cfg(3.0);
        c.dt = bad;
        assert!(simulate_encounter(uav(), obstacle(), 500.0, &c).is_err());
        let mut c = cfg(3.0);
        c.maneuver.limit.max_overload = bad;
        assert!(simulate_encounter(uav(), obstacle(), 500.0, &c).is_err());
        assert!(completion_time_eq23(3.0, 0.1, 1e3, bad, 1e-3).is_err());
    }
}

#[test]
fn gain_at_or_below_the_law_bound() {
    let g = plane_decomposition(&uav(), &obstacle(), 500.0).unwrap();
    let av = avoidance_vector(&g, Side::Left).unwrap();
    for n in [2.0, 1.0, 0.0, -5.0] {
        assert!(matches!(
            pn_command(&uav(), &g, &av, n, &OverloadLimit::new(5.0), 0.01),
            Err(GuidanceError::GainTooLow { lower, .. }) if lower == 2.0
        ));
        assert!(matches!(
            simulate_encounter(uav(), obstacle(), 500.0, &cfg(n)),
            Err(GuidanceError::GainTooLow { .. })
        ));
    }
    // just above the bound is accepted
    assert!(pn_command(&uav(), &g, &av, 2.0 + 1e-9, &OverloadLimit::new(5.0), 0.01).is_ok());
}

#[test]
fn uav_already_inside_rp() {
    for rp in [5_002.0, 6_000.0] {
        let e = plane_decomposition(&uav(), &obstacle(), rp).unwrap_err();
        assert!(
            matches!(e, GuidanceError::InsideExpandedRadius { .. }),
            "{e}"
        );
        assert!(simulate_encounter(uav(), obstacle(), rp, &cfg(3.0)).is_err());
    }
    // exactly on the sphere counts as inside: the cone is undefined there
    let on = ObstacleState::still(Vector3::new(500.0, 0.0, 0.0));
    assert!(plane_decomposition(&uav(), &on, 500.0).is_err());
}

#[test]
fn zero_relative_velocity() {
    // an obstacle flying in formation with the UAV
    let o = ObstacleState::moving(Vector3::new(5_000.0, 0.0, 0.0), uav().velocity());
    let g = plane_decomposition(&uav(), &o, 500.0).unwrap();
    assert!(g.relative_velocity_is_zero());
    // the cone check answers (not closing, nothing to do), without NaN
    let c = collision_cone_check(&g, f64::INFINITY).unwrap();
    assert!(!c.collision_predicted && !c.closing);
    assert!(c.los_angle.is_finite() && c.miss_distance.is_finite());
    assert_eq!(c.time_to_closest_approach, None);
    assert_eq!(c.smallest_change(), None);
    // everything that needs the direction of v_rel is a typed error
    for side in Side::PRIORITY {
        assert_eq!(
            avoidance_vector(&g, side),
            Err(GuidanceError::ZeroRelativeVelocity)
        );
    }
    // a latched manoeuvre simply ends: the pair no longer closes
    let m = maneuver_step(&uav(), &g, Side::Left, &cfg(3.0).maneuver, 0.01).unwrap();
    assert_eq!(m.status, ManeuverStatus::Passed);
    // the integrator never manoeuvres and produces finite samples
    let run = simulate_encounter(uav(), o, 500.0, &cfg(3.0)).unwrap();
    assert_eq!(run.summary.maneuvers, 0);
    assert!(
        run.samples
            .iter()
            .all(|s| s.distance.is_finite() && s.overload == 0.0)
    );
}

#[test]
fn completion_time_domain() {
    // ε >= sin η0: already complete
    assert!(matches!(
        completion_time_eq23(3.0, 0.01, 1e3, 10.0, 0.5),
        Err(GuidanceError::EpsilonOutOfRange { .. })
    ));
    // η0 outside (0, π/2)
    assert!(matches!(
        completion_time_eq23(3.0, 2.0, 1e3, 10.0, 1e-3),
        Err(GuidanceError::AngleOutOfRange { .. })
    ));
    // eq. (23) itself needs N > 1
    assert!(matches!(
        completion_time_eq23(1.0, 0.1, 1e3, 10.0, 1e-3),
        Err(GuidanceError::GainTooLow { .. })
    ));
}

#[test]
fn ok_results_never_contain_nan() {
    // degenerate but legal geometries: obstacle exactly ahead, exactly
    // above, UAV climbing vertically
    let cases = [
        (uav(), ObstacleState::still(Vector3::new(5_000.0, 0.0, 0.0))),
        (uav(), ObstacleState::still(Vector3::new(0.0, 0.0, 5_000.0))),
        (
            UavState::new(Vector3::zeros(), 100.0, 0.0, std::f64::consts::FRAC_PI_2),
            ObstacleState::still(Vector3::new(0.0, 0.0, 5_000.0)),
        ),
        (
            UavState::new(Vector3::zeros(), 100.0, 1.0, -std::f64::consts::FRAC_PI_2),
            ObstacleState::still(Vector3::new(10.0, 0.0, -5_000.0)),
        ),
    ];
    for (u, o) in cases {
        let g = plane_decomposition(&u, &o, 500.0).unwrap();
        let c = collision_cone_check(&g, f64::INFINITY).unwrap();
        for opt in c.options.iter().flatten() {
            assert!(opt.target.is_finite() && opt.change.is_finite());
            if let Ok(av) = avoidance_vector(&g, opt.side) {
                assert!(av.theta.is_finite() && av.theta_dot.is_finite() && av.eta.is_finite());
                if let Ok(cmd) = pn_command(&u, &g, &av, 3.0, &OverloadLimit::new(5.0), 0.01) {
                    assert!(cmd.accel.iter().all(|x| x.is_finite()));
                    assert!(cmd.rates.heading_rate.is_finite() && cmd.overload.is_finite());
                }
                if let Ok(b) = gain_bounds(&u, &g, &av, &OverloadLimit::new(5.0), 1e-3) {
                    assert!(b.t_max.is_finite() && b.n_min.n_min.is_finite());
                    assert!(b.n_max.is_none_or(f64::is_finite));
                }
            }
        }
        if let Ok(run) = simulate_encounter(u, o, 500.0, &cfg(3.0)) {
            for s in &run.samples {
                assert!(s.uav.position.iter().all(|x| x.is_finite()), "{s:?}");
                assert!(s.overload.is_finite() && s.eta.is_none_or(f64::is_finite));
            }
        }
    }
}
