//! Every analytic rate of the guidance core (eq. 10, eq. 17 corrected,
//! eq. 18 corrected / 22, and the LOS rates) against a central finite
//! difference of the angle or distance it differentiates, along straight
//! and turning trajectories, for still and moving obstacles; and the
//! implemented (singularity-free) forms against the paper's literal ones.
//!
//! Tolerance: a plain central difference with step h = 1e-4 ρ/v_rel has a
//! truncation error h² f'''/6 of about 1e-6 of the rate (the angles vary on
//! the scale of the tangent length and R_p, not ρ), so it is extrapolated
//! once (Richardson), leaving O(h⁴) ≈ 1e-11 plus rounding ulp(f)/h ≈ 1e-9 of
//! the rate. 1e-6 relative (the target) is far above both.

use nalgebra::Vector3;
use pn_avoid::guidance::avoidance::{
    avoidance_vector_rate_horizontal, avoidance_vector_rate_vertical, horizontal_range_rate,
    los_rate_horizontal, los_rate_vertical, paper_vertical_rate, range_rate,
    vertical_tangent_rate_in,
};
use pn_avoid::guidance::cone::{VerticalFrame, tangent_angle, vertical_frame, vertical_tangent_in};
use pn_avoid::guidance::geometry::wrap_angle;
use pn_avoid::guidance::{ObstacleState, PlaneDecomposition, Side, UavState, plane_decomposition};
use proptest::prelude::*;

const REL_TOL: f64 = 1e-6;

/// A trajectory: UAV position and velocity, obstacle position and velocity,
/// as functions of time.
trait Traj {
    fn at(&self, t: f64) -> (UavState, ObstacleState);
    /// The trajectory's own time scale, s (a turn's 1/|ω|): the finite
    /// difference step must resolve it as well as the encounter's.
    fn time_scale(&self) -> f64 {
        f64::INFINITY
    }
}

/// Constant velocities.
struct Straight {
    p: Vector3<f64>,
    v: Vector3<f64>,
    q: Vector3<f64>,
    w: Vector3<f64>,
}

impl Traj for Straight {
    fn at(&self, t: f64) -> (UavState, ObstacleState) {
        (
            UavState::from_velocity(self.p + self.v * t, self.v).unwrap(),
            ObstacleState::moving(self.q + self.w * t, self.w),
        )
    }
}

/// The UAV on a climbing helix (constant turn rate ω, horizontal speed s,
/// climb rate c), obstacle on a straight line.
struct Helix {
    s: f64,
    omega: f64,
    c: f64,
    psi0: f64,
    q: Vector3<f64>,
    w: Vector3<f64>,
}

impl Traj for Helix {
    fn time_scale(&self) -> f64 {
        1.0 / self.omega.abs()
    }

    fn at(&self, t: f64) -> (UavState, ObstacleState) {
        let rad = self.s / self.omega;
        let a = self.psi0 + self.omega * t;
        let p = Vector3::new(
            rad * (a.sin() - self.psi0.sin()),
            -rad * (a.cos() - self.psi0.cos()),
            self.c * t,
        );
        let v = Vector3::new(self.s * a.cos(), self.s * a.sin(), self.c);
        (
            UavState::from_velocity(p, v).unwrap(),
            ObstacleState::moving(self.q + self.w * t, self.w),
        )
    }
}

fn geom_at(tr: &dyn Traj, t: f64, rp: f64) -> PlaneDecomposition {
    let (u, o) = tr.at(t);
    plane_decomposition(&u, &o, rp).unwrap()
}

/// Central difference with one Richardson extrapolation:
/// `(4 D(h/2) − D(h)) / 3`, truncation error O(h⁴); and what it can
/// resolve: 64 ε max|f| / h, the rounding of the differenced values (a
/// rate that is nearly zero is compared with that, not with itself: CI
/// found θ̇ = −2.7e-8 rad/s off by 1.4e-13, its rounding).
fn central(
    tr: &dyn Traj,
    rp: f64,
    h: f64,
    f: &dyn Fn(&PlaneDecomposition) -> f64,
    wrap: bool,
) -> (f64, f64) {
    let mut fmax = 0.0f64;
    let mut d = |h: f64| {
        let (a, b) = (f(&geom_at(tr, h, rp)), f(&geom_at(tr, -h, rp)));
        fmax = fmax.max(a.abs()).max(b.abs());
        let d = a - b;
        (if wrap { wrap_angle(d) } else { d }) / (2.0 * h)
    };
    let (half, full) = (d(0.5 * h), d(h));
    ((4.0 * half - full) / 3.0, 64.0 * f64::EPSILON * fmax / h)
}

fn close(fd: f64, an: f64, what: &str) -> Result<(), TestCaseError> {
    close_within(fd, an, 1e-13, what)
}

fn close_within(fd: f64, an: f64, floor: f64, what: &str) -> Result<(), TestCaseError> {
    let err = (fd - an).abs();
    prop_assert!(
        err <= REL_TOL * an.abs() + floor,
        "{what}: finite difference {fd:e} vs analytic {an:e} (rel {:e}, floor {floor:e})",
        err / an.abs()
    );
    Ok(())
}

/// [`close_within`] a finite difference and what it can resolve.
fn close_fd((fd, floor): (f64, f64), an: f64, what: &str) -> Result<(), TestCaseError> {
    close_within(fd, an, floor.max(1e-13), what)
}

fn check_all(tr: &dyn Traj, rp: f64) -> Result<(), TestCaseError> {
    let g = geom_at(tr, 0.0, rp);
    // 1e-4 of the encounter's time scale ρ/v_rel, and 1e-2 of a turn's:
    // with the first alone a turning UAV's fifth derivative left 4e-11 rad/s
    // of truncation in a θ̇ of 5e-6 rad/s (found by CI)
    let h = (1e-4 * g.rho / g.rel_speed).min(1e-2 * tr.time_scale());
    for side in [Side::Left, Side::Right] {
        let an = avoidance_vector_rate_horizontal(&g, side).unwrap();
        let fd = central(tr, rp, h, &|g| tangent_angle(g, side).unwrap(), true);
        close_fd(fd, an, &format!("eq (10) θ̇ {side:?}"))?;
    }
    for side in [Side::Up, Side::Down] {
        // the paper's tangent σ2 ± ε2 in the plane rOZ through the LOS
        let an = paper_vertical_rate(&g, side).unwrap();
        let paper = |g: &PlaneDecomposition| g.sigma2 + side.sign() * g.eps2;
        let fd = central(tr, rp, h, &paper, false);
        close_fd(fd, an, &format!("eq (17 corr.) θ̇ {side:?}"))?;
        // the tangent in a fixed vertical plane: the one through the LOS at
        // t = 0 (the LOS then drifts across it: the section's radius moves)
        // and the plane of the relative motion (the guidance's θ̇ inside the
        // footprint, r <= R_p), where it cuts the sphere with room for the
        // difference steps
        for (heading, what) in [(g.sigma1, "LOS plane"), (g.rel_heading, "plane of motion")] {
            let across = -g.los.x * heading.sin() + g.los.y * heading.cos();
            if across.abs() >= 0.9 * rp {
                continue;
            }
            let an = vertical_tangent_rate_in(&g, heading, side).unwrap();
            let fd = central(
                tr,
                rp,
                h,
                &|g| vertical_tangent_in(g, heading, side).unwrap(),
                false,
            );
            close_fd(fd, an, &format!("{what} θ̇ {side:?}"))?;
        }
        // the guidance's rate is the one of the frame it picks
        let own = match vertical_frame(&g) {
            VerticalFrame::LineOfSight => paper_vertical_rate(&g, side),
            VerticalFrame::RelativeMotion => vertical_tangent_rate_in(&g, g.rel_heading, side),
        };
        prop_assert_eq!(avoidance_vector_rate_vertical(&g, side).ok(), own.ok());
    }
    close_fd(
        central(tr, rp, h, &|g| g.rho, false),
        range_rate(&g),
        "eq (18 corr.) ρ̇",
    )?;
    close_fd(
        central(tr, rp, h, &|g| g.r, false),
        horizontal_range_rate(&g).unwrap(),
        "eq (19) ṙ",
    )?;
    close_fd(
        central(tr, rp, h, &|g| g.sigma1, true),
        los_rate_horizontal(&g).unwrap(),
        "σ̇1",
    )?;
    close_fd(
        central(tr, rp, h, &|g| g.sigma2, false),
        los_rate_vertical(&g).unwrap(),
        "σ̇2",
    )?;

    // The paper's literal forms, where their 1/cos σ factors are harmless.
    let (v, psi, phi) = (g.rel_speed, g.rel_heading, g.rel_flight_path);
    let vh = g.rel_horizontal_speed;
    let (s1, s2) = (g.sigma1, g.sigma2);
    let rho_dot_22 = -v * (phi.cos() * (s1 - psi).cos() * s2.cos() + phi.sin() * s2.sin());
    close(rho_dot_22, range_rate(&g), "eq (22) literal")?;
    if s1.cos().abs() > 0.05 {
        let r_dot = horizontal_range_rate(&g).unwrap();
        let gamma = g.eps1.unwrap();
        let eq10 = -(vh * psi.sin() / (g.r * s1.cos()) + r_dot / g.r * (s1.tan() + gamma.tan()));
        close(
            eq10,
            avoidance_vector_rate_horizontal(&g, Side::Left).unwrap(),
            "eq (10) literal",
        )?;
        let tangent = (g.r * g.r - rp * rp).sqrt();
        let notes = vh * (tangent_angle(&g, Side::Left).unwrap() - psi).sin() / tangent;
        close(notes, eq10, "eq (10) = v sin(θ − ψ)/√(R_T² − R_p²)")?;
    }
    if s2.cos().abs() > 0.05 {
        let rho_dot = range_rate(&g);
        let eq17 =
            -(v * phi.sin() / (g.rho * s2.cos()) + rho_dot / g.rho * (s2.tan() - g.eps2.tan()));
        close(
            eq17,
            paper_vertical_rate(&g, Side::Down).unwrap(),
            "eq (17) corrected, literal",
        )?;
    }
    Ok(())
}

#[test]
fn table1_rates_along_the_paper_trajectory() {
    let v = pn_avoid::guidance::geometry::velocity_from_angles(
        244.0,
        137f64.to_radians(),
        35f64.to_radians(),
    );
    for t0 in [0.0, 10.0, 30.0, 50.0] {
        let tr = Straight {
            p: v * t0,
            v,
            q: Vector3::new(-10e3, 10e3, 10e3),
            w: Vector3::zeros(),
        };
        check_all(&tr, 2000.0).unwrap();
    }
    // and while turning at the PN rate of N = 165 at t = 0 (about 5 g)
    let tr = Helix {
        s: v.xy().norm(),
        omega: 0.245,
        c: v.z,
        psi0: 137f64.to_radians(),
        q: Vector3::new(-10e3, 10e3, 10e3),
        w: Vector3::zeros(),
    };
    check_all(&tr, 2000.0).unwrap();
}

fn vec3(r: std::ops::Range<f64>) -> impl Strategy<Value = Vector3<f64>> {
    (r.clone(), r.clone(), r).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn rates_match_finite_differences_straight(
        v in vec3(-300.0..300.0),
        q in vec3(-20_000.0..20_000.0),
        w in vec3(-100.0..100.0),
        rp_frac in 0.05..0.7f64,
    ) {
        let r = q.xy().norm();
        prop_assume!(r > 1_000.0 && (v - w).norm() > 10.0 && v.norm() > 1.0);
        let tr = Straight { p: Vector3::zeros(), v, q, w };
        check_all(&tr, rp_frac * r)?;
    }

    #[test]
    fn rates_match_finite_differences_turning(
        s in 50.0..300.0f64,
        omega in prop_oneof![-0.3..-0.01f64, 0.01..0.3f64],
        c in -50.0..50.0f64,
        psi0 in -3.1..3.1f64,
        q in vec3(-20_000.0..20_000.0),
        w in vec3(-100.0..100.0),
        rp_frac in 0.05..0.7f64,
    ) {
        let r = q.xy().norm();
        prop_assume!(r > 1_000.0);
        let tr = Helix { s, omega, c, psi0, q, w };
        let g = geom_at(&tr, 0.0, rp_frac * r);
        prop_assume!(g.rel_speed > 10.0);
        check_all(&tr, rp_frac * r)?;
    }
}
