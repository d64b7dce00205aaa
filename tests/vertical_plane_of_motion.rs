//! Inside the footprint (r <= R_p) of a body that does not manoeuvre (an
//! obstacle) the vertical manoeuvre works in the vertical plane of the
//! relative motion (`guidance::geometry::MotionPlane`); elsewhere, and
//! against other UAVs, in the paper's plane rOZ through the line of sight
//! (`guidance::cone::vertical_frame`). These tests pin down why that is
//! right:
//!
//! * in the paper's own setting (the relative velocity in the LOS's
//!   vertical plane, ψ_rel = σ1) the two planes give the paper's σ2 ± ε2
//!   and eq. (17) corrected;
//! * out of that plane the tangent in the plane of motion is an exact 3-D
//!   tangent (the relative velocity turned onto it grazes R_p), and the
//!   paper's σ2 ± ε2, which the guidance keeps outside the footprint, passes
//!   farther out: a straight line on it always clears, so the step in θ
//!   where the frame changes lands on the clear side;
//! * on a line that grazes R_p and passes under the centre (r → 0, where σ1
//!   turns by up to 180° and σ2 folds at 90°) the guidance's η and θ̇ stay
//!   0 inside the footprint, while the paper's θ = σ2 − ε2 leaves the line
//!   by more than the convergence tolerance: it would command on a line that
//!   is already a tangent (the long sweep's saturated steps and slow
//!   convergences were all such passes; `monte_carlo_sweeps` runs them);
//! * straight through under the centre θ follows its own rate step by step
//!   inside the footprint.

use nalgebra::Vector3;
use pn_avoid::guidance::avoidance::{avoidance_vector_rate_vertical, paper_vertical_rate};
use pn_avoid::guidance::cone::{VerticalFrame, tangent_angle, vertical_frame, vertical_tangent_in};
use pn_avoid::guidance::geometry::{velocity_from_angles, wrap_angle};
use pn_avoid::guidance::{ObstacleState, Side, UavState, plane_decomposition};

fn miss_distance(los: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    los.cross(v).norm() / v.norm()
}

#[test]
fn in_the_los_plane_it_is_the_papers_law() {
    let mut checked = 0;
    for (speed, fp, dist, elev, rp) in [
        (244.0, 35f64, 17_320.0, 35.26f64, 2_000.0),
        (120.0, -20.0, 8_000.0, -10.0, 900.0),
        (300.0, 10.0, 5_000.0, 25.0, 1_500.0),
        (80.0, 0.0, 3_000.0, 5.0, 400.0),
    ] {
        for heading in [0.0f64, 137.0, -100.0] {
            let (h, e) = (heading.to_radians(), elev.to_radians());
            let los = Vector3::new(e.cos() * h.cos(), e.cos() * h.sin(), e.sin()) * dist;
            let uav = UavState::new(Vector3::zeros(), speed, h, fp.to_radians());
            let obs = ObstacleState::still(los);
            let g = plane_decomposition(&uav, &obs, rp).unwrap();
            for side in [Side::Up, Side::Down] {
                let theta = tangent_angle(&g, side).unwrap();
                let paper = g.sigma2 + side.sign() * g.eps2;
                assert!(
                    (theta - paper).abs() < 1e-12,
                    "θ {theta} vs σ2 ± ε2 {paper}"
                );
                let exact = vertical_tangent_in(&g, g.rel_heading, side).unwrap();
                assert!((exact - paper).abs() < 1e-12, "plane of motion {exact}");
                let rate = avoidance_vector_rate_vertical(&g, side).unwrap();
                let eq17 = paper_vertical_rate(&g, side).unwrap();
                assert!(
                    (rate - eq17).abs() <= 1e-9 * eq17.abs() + 1e-15,
                    "θ̇ {rate:e} vs eq. (17) {eq17:e}"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 24);
}

#[test]
fn out_of_the_los_plane_the_exact_tangent_grazes_and_the_papers_clears() {
    let rp = 1_000.0;
    let los = Vector3::new(6_000.0, 0.0, 500.0);
    let mut checked = 0;
    // the UAV's heading off the LOS's azimuth by up to 8°: the plane of
    // motion cuts the sphere (offset 6 km · sin 8° = 835 m < R_p)
    for off_deg in [-8.0f64, -3.0, 1.0, 5.0, 8.0] {
        let uav = UavState::new(Vector3::zeros(), 200.0, off_deg.to_radians(), 0.05);
        let g = plane_decomposition(&uav, &ObstacleState::still(los), rp).unwrap();
        // r = 6 km > R_p: outside the footprint the guidance keeps rOZ
        assert_eq!(vertical_frame(&g), VerticalFrame::LineOfSight);
        for side in [Side::Up, Side::Down] {
            let exact = vertical_tangent_in(&g, g.rel_heading, side).unwrap();
            let miss = miss_distance(&los, &velocity_from_angles(200.0, g.rel_heading, exact));
            assert!(
                (miss - rp).abs() < 1e-6 * rp,
                "{off_deg}° {side:?}: miss {miss} m"
            );
            // the paper's tangent in rOZ, the guidance's θ here, is farther
            // out: a straight line on it clears R_p
            let paper = tangent_angle(&g, side).unwrap();
            assert_eq!(paper, g.sigma2 + side.sign() * g.eps2);
            let miss_paper =
                miss_distance(&los, &velocity_from_angles(200.0, g.rel_heading, paper));
            assert!(miss_paper >= miss - 1e-6, "{miss_paper} < {miss}");
            if off_deg.abs() >= 3.0 {
                assert!(miss_paper > rp + 1.0, "{off_deg}°: {miss_paper} m");
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 10);
    // a plane of motion that misses the sphere offers no exact tangent: the
    // straight line misses already
    let uav = UavState::new(Vector3::zeros(), 200.0, 12f64.to_radians(), 0.0);
    let g = plane_decomposition(&uav, &ObstacleState::still(los), rp).unwrap();
    assert!(vertical_tangent_in(&g, g.rel_heading, Side::Up).is_none());
    assert!(miss_distance(&los, &g.rel_velocity) > rp);
}

#[test]
fn the_frame_changes_at_the_footprint_and_only_there() {
    let rp = 1_000.0;
    // the centre 2 km ahead and 600 m up, the UAV 0°..40° off its azimuth:
    // r = 2 km, outside; then the same 400 m to the side of the centre's
    // vertical, inside the footprint
    for off_deg in [0.0f64, 10.0, 40.0] {
        let uav = UavState::new(Vector3::zeros(), 150.0, off_deg.to_radians(), 0.1);
        let outside = ObstacleState::still(Vector3::new(2_000.0, 0.0, 600.0));
        let g = plane_decomposition(&uav, &outside, rp).unwrap();
        assert_eq!(vertical_frame(&g), VerticalFrame::LineOfSight);
        let inside = ObstacleState::still(Vector3::new(0.0, 400.0, 1_500.0));
        let g = plane_decomposition(&uav, &inside, rp).unwrap();
        assert!(g.r <= rp);
        assert_eq!(vertical_frame(&g), VerticalFrame::RelativeMotion);
        for side in [Side::Up, Side::Down] {
            let theta = tangent_angle(&g, side).unwrap();
            assert_eq!(
                Some(theta),
                vertical_tangent_in(&g, g.rel_heading, side),
                "{off_deg}° {side:?}"
            );
            let miss = miss_distance(&g.los, &velocity_from_angles(150.0, g.rel_heading, theta));
            assert!(
                (miss - rp).abs() < 1e-6 * rp,
                "{off_deg}° {side:?}: {miss} m"
            );
        }
    }
    // against another UAV (it turns: its velocity is not held) rOZ stays
    let uav = UavState::new(Vector3::zeros(), 150.0, 0.3, 0.1);
    let other = ObstacleState::uav(
        Vector3::new(0.0, 400.0, 1_500.0),
        Vector3::new(30.0, 0.0, 0.0),
    );
    let g = plane_decomposition(&uav, &other, rp).unwrap();
    assert!(g.r <= rp && g.threat_manoeuvres);
    assert_eq!(vertical_frame(&g), VerticalFrame::LineOfSight);
    assert_eq!(
        tangent_angle(&g, Side::Up),
        Some(g.sigma2 + g.eps2),
        "a UAV threat gets the paper's tangent"
    );
    // a relative velocity straight up has no plane of motion: rOZ
    let uav = UavState::new(Vector3::zeros(), 150.0, 0.0, std::f64::consts::FRAC_PI_2);
    let g = plane_decomposition(
        &uav,
        &ObstacleState::still(Vector3::new(0.0, 400.0, 1_500.0)),
        rp,
    )
    .unwrap();
    assert_eq!(vertical_frame(&g), VerticalFrame::LineOfSight);
}

#[test]
fn on_a_grazing_line_under_the_centre_nothing_moves() {
    // climbing at 15° on a straight line that grazes R_p from below, in a
    // plane 2 m to the side of the centre: the UAV passes under the centre
    // before the tangent point, where σ1 turns by ~180°
    let rp = 1_077.0;
    let v = velocity_from_angles(281.0, 0.0, 15f64.to_radians());
    let up = Vector3::new(-(15f64.to_radians().sin()), 0.0, 15f64.to_radians().cos());
    let lateral: f64 = 2.0 / rp;
    let normal = (up * (1.0 - lateral * lateral).sqrt() + Vector3::y() * lateral).normalize();
    let centre = v.normalize() * 10_000.0 + normal * rp;
    let dt = 0.01;
    let (mut crossed, mut paper_eta_max, mut steps) = (false, 0.0f64, 0);
    let mut ahead_prev: Option<bool> = None;
    for k in 0..10_000 {
        let uav = UavState::from_velocity(v * (k as f64 * dt), v).unwrap();
        let g = plane_decomposition(&uav, &ObstacleState::still(centre), rp).unwrap();
        let av = pn_avoid::guidance::avoidance_vector(&g, Side::Down).unwrap();
        if av.tangent_length <= av.rel_speed * dt {
            break; // the law's own end: the tangent point within a step
        }
        if vertical_frame(&g) != VerticalFrame::RelativeMotion {
            // outside the footprint: the paper's θ, whose line clears
            assert!(g.r > rp, "step {k}: r {} in rOZ", g.r);
            assert!(
                av.eta <= 1e-9,
                "step {k}: paper's η {:e} above the line",
                av.eta
            );
            continue;
        }
        // inside it the guidance's θ is the line itself: η = 0, θ̇ = 0
        assert!(av.eta.abs() < 1e-9, "step {k}: η {:e}", av.eta);
        assert!(av.theta_dot.abs() < 1e-9, "step {k}: θ̇ {:e}", av.theta_dot);
        let paper_eta = g.sigma2 - g.eps2 - g.rel_flight_path;
        paper_eta_max = paper_eta_max.max(paper_eta.abs());
        // the centre horizontally ahead or behind
        let ahead = g.los.x * v.x + g.los.y * v.y > 0.0;
        crossed |= ahead_prev.is_some_and(|a| a != ahead);
        ahead_prev = Some(ahead);
        steps += 1;
    }
    assert!(crossed, "the track never passed under the centre");
    // the paper's θ = σ2 − ε2 leaves the line by more than the convergence
    // tolerance (0.1°) on the way: it would command on a line that grazes
    assert!(
        paper_eta_max > 0.1f64.to_radians(),
        "paper's |η| at most {:e} rad over {steps} steps",
        paper_eta_max
    );
}

#[test]
fn theta_is_continuous_through_the_pass_under_the_centre() {
    // climbing at 15° straight under the centre of an obstacle, 1 100 m
    // below it: there σ1 turns by 180° in one step and σ2 folds at 90°
    let rp = 1_077.0;
    let centre = Vector3::new(10_000.0, 0.0, 1_100.0 + 10_000.0 * 15f64.to_radians().tan());
    let v = velocity_from_angles(281.0, 0.0, 15f64.to_radians());
    let dt = 0.01;
    let at = |t: f64| {
        let uav = UavState::from_velocity(v * t, v).unwrap();
        plane_decomposition(&uav, &ObstacleState::still(centre), rp).unwrap()
    };
    let rate = |t: f64| avoidance_vector_rate_vertical(&at(t), Side::Down).unwrap();
    let mut crossed = false;
    let mut inside_steps = 0;
    for k in 0..4_000 {
        let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
        let (g0, g1) = (at(t0), at(t1));
        if vertical_frame(&g0) != VerticalFrame::RelativeMotion
            || vertical_frame(&g1) != VerticalFrame::RelativeMotion
        {
            continue; // rOZ: continuous while r > R_p, not checked here
        }
        inside_steps += 1;
        // up to 20 steps before the tangent point: θ's derivatives grow as
        // 1/L there, and any quadrature of the rate loses accuracy
        let tangent = (g1.rho * g1.rho - rp * rp).sqrt();
        if tangent < 20.0 * v.norm() * dt {
            break;
        }
        let change =
            tangent_angle(&g1, Side::Down).unwrap() - tangent_angle(&g0, Side::Down).unwrap();
        // Simpson's rule on the rate: error O(dt⁵ θ⁽⁵⁾); a fold would miss
        // by the jump itself
        let predicted = (rate(t0) + 4.0 * rate(0.5 * (t0 + t1)) + rate(t1)) * dt / 6.0;
        assert!(
            (change - predicted).abs() <= 1e-5 * predicted.abs() + 1e-12,
            "step {k}: θ changed {change:e} rad, the rate predicts {predicted:e}"
        );
        crossed |= wrap_angle(g1.sigma1 - g0.sigma1).abs() > 3.0;
    }
    assert!(crossed, "the track never passed under the centre");
    assert!(
        inside_steps > 100,
        "{inside_steps} steps inside the footprint"
    );
}
