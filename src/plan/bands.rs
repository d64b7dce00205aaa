//! Manoeuvre guidance bands, DAIDALUS's kind, exactly from the collision
//! cone: for a UAV at a given state, the intervals of heading (at its
//! flight-path angle and speed), of flight-path angle (at its heading and
//! speed) and of speed (in its direction) whose straight-line motion is in
//! conflict within the horizon with some sensed body, the others being
//! conflict-free.
//!
//! A conflict is [`super::conflict_time`]'s (the escape's and the plan
//! search's test): closing, the straight relative line inside R_p =
//! `inflate` × the summed radii, contact within the horizon. Its atoms are
//! sign tests of `b = LOS·w` (w the relative velocity), `b² − c|w|²`
//! (c = ρ² − R_p²: inside the cone), `T_h|w|² − b` (closest approach
//! within the horizon) and `R_p² − ρ² + 2 T_h b − T_h²|w|²` (inside R_p at
//! the horizon). Only the second and the fourth can be an edge outside
//! R_p: where `b = 0` the cone test fails (`b² − c|w|² = −c|w|² < 0`), and
//! where the closest approach is at the horizon the position there is the
//! closest approach, inside R_p whenever the cone test holds, so the
//! verdict is the same on both sides; inside R_p (c ≤ 0) `b = 0` is an
//! edge too. Along a heading or flight-path circle,
//! `v(α) = c₀ + e₁ cos α + e₂ sin α`, each atom is a trigonometric
//! polynomial of degree 2 in α, so the conflict set's edges are among the
//! roots of four such polynomials per body: a quartic in `tan(α/2)` each,
//! whose real roots are isolated (`poly::poly_roots`: the critical points, in
//! closed form, split the line into monotone pieces, each root then found
//! by bracketed Newton steps). Along the speed line each atom is a
//! quadratic in the speed. Between two consecutive edges the verdict is
//! constant: one test at the midpoint labels the interval. No stepping:
//! the bands are exact to the roots' rounding (tested against dense
//! sampling).
//!
//! Shortcuts skip work without changing a verdict. A body is clear of a
//! whole circle or speed range, with no edges and no test, when no
//! velocity on it is slow enough to conflict
//! (`slowest_conflict_speed`: both circles lie on the sphere |v| = s,
//! the speed range below its top), when it is farther than `|w|max · T`
//! beyond R_p (out of reach within the horizon), or when the cone test's
//! polynomial is negative all round the circle (its constant term
//! outweighs its harmonics' amplitudes, `poly::trig_swing`), or when a
//! plane separates the circle or speed segment from every relative
//! velocity that reaches R_p within the horizon (`separate`: the cone's
//! apex is on the circle for a neighbour flying the UAV's velocity, so
//! the cone test has roots there though nothing is reached). Where every
//! `|w| ≥ √c / T` the horizon cannot bind (no horizon edges; the argument
//! is where the shortcut is taken), and a polynomial of one sign all
//! round has no roots to isolate.

use std::f64::consts::PI;

use nalgebra::Vector3;

use super::{Body, Cylinder, Own, PlanConfig, conflict_time};

mod cylinder_edges;
mod merge;
mod poly;
mod separate;

use merge::{Edges, merge};
use poly::{Trig, combine, product, quadratic_roots, trig_roots, trig_swing};
use separate::{Frame, Reach};

/// The conflict test the bands partition by, per body: the sphere of
/// `inflate` × the summed radii (the guidance's test), or, for another
/// UAV when `well_clear` is set, the well-clear cylinder between centres
/// ([`Cylinder::conflict`]); contact within `horizon` s either way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Volumes {
    pub inflate: f64,
    pub horizon: f64,
    pub well_clear: Option<Cylinder>,
}

impl Volumes {
    /// The guidance's spheres at `cfg`'s margin and horizon.
    pub fn spheres(cfg: &PlanConfig) -> Self {
        Volumes {
            inflate: cfg.inflate(),
            horizon: cfg.horizon,
            well_clear: None,
        }
    }

    /// The cylinder `body` is judged by, if any.
    pub fn cylinder_for(&self, body: &impl Body) -> Option<Cylinder> {
        self.well_clear.filter(|_| body.is_aircraft())
    }

    /// `own` flying `velocity` is in conflict with `body`.
    pub fn conflict(&self, own: &Own, velocity: &Vector3<f64>, body: &impl Body) -> bool {
        match self.cylinder_for(body) {
            Some(c) => c.conflict(
                &(body.position() - own.state.position),
                &(velocity - body.velocity()),
                self.horizon,
            ),
            None => conflict_time(own, velocity, body, self.inflate, self.horizon).is_some(),
        }
    }
}

/// An interval of a band's variable (rad for angles, m/s for speed) and
/// whether flying any value inside it is conflict-free.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// No sensed body is in conflict within the horizon.
    pub free: bool,
}

/// The three band kinds of one UAV, each covering its whole range in
/// order: heading on [−π, π), flight-path angle on [−π/2, π/2], speed on
/// the given range (all three empty: none computed).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Bands {
    /// Heading ψ at the current flight-path angle and speed, rad.
    pub heading: Vec<Band>,
    /// Flight-path angle φ at the current heading and speed, rad.
    pub flight_path: Vec<Band>,
    /// Speed along the current direction, m/s.
    pub speed: Vec<Band>,
}

/// Every band kind of `own` against `bodies`, speeds on
/// `[min_speed, max_speed]`.
pub fn bands<B: Body>(
    own: &Own,
    bodies: &[B],
    cfg: &PlanConfig,
    min_speed: f64,
    max_speed: f64,
) -> Bands {
    // what the three kinds read of each body, once
    let vol = Volumes::spheres(cfg);
    let seen = seen_all(own, bodies, &vol);
    let h = std::f64::consts::FRAC_PI_2;
    Bands {
        heading: circle_bands(own, bodies, &seen, &vol, &heading_circle(own), -PI, PI),
        flight_path: circle_bands(own, bodies, &seen, &vol, &flight_path_circle(own), -h, h),
        speed: speed_bands_seen(own, bodies, &seen, &vol, min_speed, max_speed),
    }
}

/// The heading bands (rad, on [−π, π)).
pub fn heading_bands<B: Body>(own: &Own, bodies: &[B], cfg: &PlanConfig) -> Vec<Band> {
    heading_bands_in(own, bodies, &Volumes::spheres(cfg))
}

/// The flight-path angle bands (rad, on [−π/2, π/2]).
pub fn flight_path_bands<B: Body>(own: &Own, bodies: &[B], cfg: &PlanConfig) -> Vec<Band> {
    flight_path_bands_in(own, bodies, &Volumes::spheres(cfg))
}

/// The speed bands (m/s, on `[min_speed, max_speed]`) along the current
/// direction of flight.
pub fn speed_bands<B: Body>(
    own: &Own,
    bodies: &[B],
    cfg: &PlanConfig,
    min_speed: f64,
    max_speed: f64,
) -> Vec<Band> {
    speed_bands_in(own, bodies, &Volumes::spheres(cfg), min_speed, max_speed)
}

/// [`heading_bands`] under `vol`'s volumes.
pub(super) fn heading_bands_in<B: Body>(own: &Own, bodies: &[B], vol: &Volumes) -> Vec<Band> {
    let seen = seen_all(own, bodies, vol);
    circle_bands(own, bodies, &seen, vol, &heading_circle(own), -PI, PI)
}

/// [`flight_path_bands`] under `vol`'s volumes.
pub(super) fn flight_path_bands_in<B: Body>(own: &Own, bodies: &[B], vol: &Volumes) -> Vec<Band> {
    let seen = seen_all(own, bodies, vol);
    let h = std::f64::consts::FRAC_PI_2;
    circle_bands(own, bodies, &seen, vol, &flight_path_circle(own), -h, h)
}

/// The heading circle: the velocities at the current flight-path angle
/// and speed.
fn heading_circle(own: &Own) -> Circle {
    let (s, phi) = (own.state.speed, own.state.flight_path);
    Circle {
        c0: Vector3::new(0.0, 0.0, s * phi.sin()),
        e1: Vector3::new(s * phi.cos(), 0.0, 0.0),
        e2: Vector3::new(0.0, s * phi.cos(), 0.0),
    }
}

/// The flight-path circle: the velocities at the current heading and
/// speed.
fn flight_path_circle(own: &Own) -> Circle {
    let (s, psi) = (own.state.speed, own.state.heading);
    Circle {
        c0: Vector3::zeros(),
        e1: Vector3::new(s * psi.cos(), s * psi.sin(), 0.0),
        e2: Vector3::new(0.0, 0.0, s),
    }
}

/// [`speed_bands`] under `vol`'s volumes.
pub(super) fn speed_bands_in<B: Body>(
    own: &Own,
    bodies: &[B],
    vol: &Volumes,
    min_speed: f64,
    max_speed: f64,
) -> Vec<Band> {
    let seen = seen_all(own, bodies, vol);
    speed_bands_seen(own, bodies, &seen, vol, min_speed, max_speed)
}

fn speed_bands_seen<B: Body>(
    own: &Own,
    bodies: &[B],
    seen: &[Option<Seen>],
    vol: &Volumes,
    min_speed: f64,
    max_speed: f64,
) -> Vec<Band> {
    let d = own.state.velocity().normalize();
    let velocity = |s: f64| d * s;
    let mut edges = Edges::with_capacity(bodies.len());
    for (body, seen) in bodies.iter().zip(seen) {
        let Some(seen) = seen else {
            let cyl = vol
                .cylinder_for(body)
                .expect("a body without `Seen` has a cylinder");
            let p = body.position() - own.state.position;
            let u = body.velocity();
            // w = σ d − u, each component linear in σ
            let w = [0, 1, 2].map(|i| [-u[i], d[i]]);
            cylinder_edges::edges::<cylinder_edges::OnLine>(&p, &w, &cyl, vol.horizon, &mut edges);
            edges.end_body();
            continue;
        };
        let (l, u, c, h) = (seen.l, seen.u, seen.c, vol.horizon);
        if seen.slowest > max_speed
            || seen
                .reach
                .as_ref()
                .is_some_and(|r| r.misses_segment(&u, &d, min_speed, max_speed))
        {
            edges.end_clear_body();
            continue;
        }
        // w = σ d − u: b and |w|² as polynomials in σ (low to high)
        let b = [-l.dot(&u), l.dot(&d)];
        let w2 = [u.norm_squared(), -2.0 * d.dot(&u), 1.0];
        let b2 = [b[0] * b[0], 2.0 * b[0] * b[1], b[1] * b[1]];
        edges.extend(
            quadratic_roots(&[b2[0] - c * w2[0], b2[1] - c * w2[1], b2[2] - c * w2[2]]).as_slice(),
        );
        edges.extend(
            quadratic_roots(&[
                -c + 2.0 * h * b[0] - h * h * w2[0],
                2.0 * h * b[1] - h * h * w2[1],
                -h * h * w2[2],
            ])
            .as_slice(),
        );
        if c <= 0.0 {
            edges.extend(quadratic_roots(&[b[0], b[1], 0.0]).as_slice());
        }
        edges.end_body();
    }
    merge(own, bodies, vol, &velocity, min_speed, max_speed, &edges)
}

/// `v(α) = c0 + e1 cos α + e2 sin α`.
struct Circle {
    c0: Vector3<f64>,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
}

/// What every band kind reads of a body judged by its sphere, found once
/// for all three: LOS, velocity, `c = ρ² − R_p²`, the least speed of a
/// velocity in conflict ([`slowest_conflict_speed`]) and the velocities
/// reaching R_p within the horizon (`None` inside R_p).
struct Seen {
    l: Vector3<f64>,
    u: Vector3<f64>,
    c: f64,
    slowest: f64,
    reach: Option<Reach>,
}

impl Seen {
    fn of(own: &Own, body: &impl Body, vol: &Volumes) -> Self {
        let l = body.position() - own.state.position;
        let u = body.velocity();
        let r = (body.radius() + own.radius) * vol.inflate;
        let c = l.norm_squared() - r * r;
        Seen {
            l,
            u,
            c,
            slowest: slowest_conflict_speed(&l, &u, c, vol.horizon),
            reach: Reach::new(&l, c, vol.horizon),
        }
    }
}

/// Each body's [`Seen`]; `None` for one judged by a well-clear cylinder.
fn seen_all<B: Body>(own: &Own, bodies: &[B], vol: &Volumes) -> Vec<Option<Seen>> {
    bodies
        .iter()
        .map(|b| vol.cylinder_for(b).is_none().then(|| Seen::of(own, b, vol)))
        .collect()
}

/// The least speed |v| of any velocity that can be in conflict with a
/// body at LOS `l` moving at `u`, `c = ρ² − R_p²`, within `horizon`
/// (`f64::NEG_INFINITY` when already inside R_p): contact at a time t ∈ (0, T] puts
/// v − u in the ball of centre l/t and radius R_p/t, so every velocity
/// in conflict lies in the union of the balls B(u + l k, R_p k), k ≥ 1/T
/// — a cone from u along l, truncated by its ball at k = 1/T — and no
/// slower velocity can be. `f(k) = |u + l k| − R_p k` is convex in k; its
/// stationary point solves `A c k² + 2 B c k + B² − R_p² C = 0` (A = |l|²,
/// B = u·l, C = |u|², c = A − R_p² > 0), of which the root with
/// `A k + B ≥ 0` is `k* = (R_p √((AC − B²)/c) − B) / A`; the minimum
/// over k ≥ 1/T is at `max(k*, 1/T)`. A UAV flying at speed s has no
/// conflict with the body on a heading or flight-path circle when this
/// exceeds s (both circles lie on the sphere |v| = s), nor at any speed
/// of its speed band's range below it.
fn slowest_conflict_speed(l: &Vector3<f64>, u: &Vector3<f64>, c: f64, horizon: f64) -> f64 {
    if c <= 0.0 {
        return f64::NEG_INFINITY;
    }
    let a = l.norm_squared();
    let r = (a - c).sqrt();
    let b = u.dot(l);
    let cross2 = (a * u.norm_squared() - b * b).max(0.0);
    let k = ((r * (cross2 / c).sqrt() - b) / a).max(1.0 / horizon);
    (u + l * k).norm() - r * k
}

fn circle_bands<B: Body>(
    own: &Own,
    bodies: &[B],
    seen: &[Option<Seen>],
    vol: &Volumes,
    circle: &Circle,
    lo: f64,
    hi: f64,
) -> Vec<Band> {
    let velocity = |a: f64| circle.c0 + circle.e1 * a.cos() + circle.e2 * a.sin();
    // the circle's plane: centre offset from the body's velocity split
    // into in-plane and normal parts, for the bounds on |w| below (e1, e2
    // are orthogonal and of one length, the circle's radius)
    let frame = Frame::of(&circle.e1, &circle.e2);
    let (radius, n1, n2) = (frame.radius, frame.n1, frame.n2);
    // every velocity on the circle has this speed (c0 ⊥ e1, e2)
    let speed = (circle.c0.norm_squared() + radius * radius).sqrt();
    let mut edges = Edges::with_capacity(bodies.len());
    for (body, seen) in bodies.iter().zip(seen) {
        let Some(seen) = seen else {
            let cyl = vol
                .cylinder_for(body)
                .expect("a body without `Seen` has a cylinder");
            // t = tan(α/2) misses α = π
            edges.push(std::f64::consts::PI);
            let p = body.position() - own.state.position;
            let a = circle.c0 - body.velocity();
            // w(α) = a + e1 cos α + e2 sin α, per component
            let w = [0, 1, 2].map(|i| [a[i], circle.e1[i], circle.e2[i]]);
            cylinder_edges::edges::<cylinder_edges::OnCircle>(
                &p,
                &w,
                &cyl,
                vol.horizon,
                &mut edges,
            );
            edges.end_body();
            continue;
        };
        let (l, u, c, h) = (seen.l, seen.u, seen.c, vol.horizon);
        if seen.slowest > speed {
            edges.end_clear_body();
            continue;
        }
        let a = circle.c0 - u;
        // |w| on the circle lies between these (a = in-plane + normal)
        let in_plane = (a.dot(&n1).powi(2) + a.dot(&n2).powi(2)).sqrt();
        let normal2 = (a.norm_squared() - in_plane * in_plane).max(0.0);
        let w_min2 = (radius - in_plane).powi(2) + normal2;
        let w_max = ((radius + in_plane).powi(2) + normal2).sqrt();
        // out of reach: contact needs ρ − R_p ≤ |w| T for some velocity
        if c > 0.0 && l.norm() - (l.norm_squared() - c).sqrt() > w_max * h {
            edges.end_clear_body();
            continue;
        }
        // a plane between the circle and every velocity reaching R_p in
        // time (the cone's apex may be on the circle: `separate`)
        if seen
            .reach
            .as_ref()
            .is_some_and(|r| r.misses_circle(&a, &frame))
        {
            edges.end_clear_body();
            continue;
        }
        // b(α) and |w(α)|² as trigonometric polynomials
        let lin_b = [l.dot(&a), l.dot(&circle.e1), l.dot(&circle.e2)];
        let lin_w = [a, circle.e1, circle.e2];
        let mut w2 = [0.0; 5];
        for i in 0..3 {
            for j in 0..3 {
                let mut p = [0.0; 3];
                let mut q = [0.0; 3];
                p[i] = 1.0;
                q[j] = lin_w[i].dot(&lin_w[j]);
                let t = product(p, q);
                for k in 0..5 {
                    w2[k] += t[k];
                }
            }
        }
        let b: Trig = [lin_b[0], lin_b[1], lin_b[2], 0.0, 0.0];
        let b2 = product(lin_b, lin_b);
        // inside the cone, and inside R_p at the horizon (module docs);
        // nowhere inside the cone (a conflict needs it): clear
        let cone = combine(&[(1.0, b2), (-c, w2)]);
        if cone[0] + trig_swing(&cone) < 0.0 {
            edges.end_clear_body();
            continue;
        }
        // t = tan(α/2) misses α = π
        edges.push(std::f64::consts::PI);
        edges.extend(trig_roots(&cone).as_slice());
        // the horizon cannot bind where every |w| ≥ √c / T: a velocity in
        // the cone has b ≥ √(c |w|²), so its contact time c / (b + √(b² −
        // c|w|²)) ≤ c / b ≤ √c / |w| ≤ T
        if c <= 0.0 || w_min2 * h * h < c {
            edges.extend(
                trig_roots(&combine(&[
                    (2.0 * h, b),
                    (-h * h, w2),
                    (-c, [1.0, 0.0, 0.0, 0.0, 0.0]),
                ]))
                .as_slice(),
            );
        }
        if c <= 0.0 {
            edges.extend(trig_roots(&b).as_slice());
        }
        edges.end_body();
    }
    merge(own, bodies, vol, &velocity, lo, hi, &edges)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::plan::PlainBody;
    use std::f64::consts::PI;

    const CFG: PlanConfig = PlanConfig {
        margin: 0.0,
        horizon: 60.0,
        convergence_tolerance: 1e-3,
    };

    fn own(speed: f64, heading: f64, flight_path: f64) -> Own {
        Own::for_test_angles(speed, heading, flight_path)
    }

    fn body(id: u64, p: [f64; 3], v: [f64; 3], r: f64) -> PlainBody {
        PlainBody {
            id,
            position: Vector3::from(p),
            velocity: Vector3::from(v),
            radius: r,
            is_uav: false,
            intent: None,
        }
    }

    use crate::plan::body::TestRng as Rng;

    fn free_at(bands: &[Band], x: f64) -> Option<bool> {
        bands
            .iter()
            .find(|b| b.lo <= x && x <= b.hi)
            .map(|b| b.free)
    }

    fn near_edge(bands: &[Band], x: f64, tol: f64) -> bool {
        bands
            .iter()
            .any(|b| (b.lo - x).abs() <= tol || (b.hi - x).abs() <= tol)
    }

    #[test]
    fn a_head_on_obstacle_blocks_a_symmetric_heading_band() {
        let o = own(50.0, 0.0, 0.0);
        let b = [body(1, [1000.0, 0.0, 0.0], [0.0, 0.0, 0.0], 95.0)];
        let h = heading_bands(&o, &b, &CFG);
        // conflict where the heading is within asin(R_p/ρ) of the LOS
        let half = (100.0f64 / 1000.0).asin();
        let blocked: Vec<&Band> = h.iter().filter(|x| !x.free).collect();
        assert_eq!(blocked.len(), 1, "{h:?}");
        assert!(
            (blocked[0].lo + half).abs() < 1e-9 && (blocked[0].hi - half).abs() < 1e-9,
            "{h:?}"
        );
        assert_eq!(h.first().unwrap().lo, -std::f64::consts::PI);
        assert_eq!(h.last().unwrap().hi, std::f64::consts::PI);
    }

    #[test]
    fn every_speed_toward_a_still_obstacle_is_a_conflict() {
        let o = own(50.0, 0.0, 0.0);
        let b = [body(1, [1000.0, 0.0, 0.0], [0.0, 0.0, 0.0], 95.0)];
        let cfg = PlanConfig {
            horizon: 1e9,
            ..CFG
        };
        let s = speed_bands(&o, &b, &cfg, 0.001, f64::INFINITY);
        assert_eq!(
            s,
            vec![Band {
                lo: 0.001,
                hi: f64::INFINITY,
                free: false
            }]
        );
        // within 60 s only speeds that reach R_p in time: ρ − R_p = 900 m
        let s = speed_bands(&o, &b, &CFG, 0.001, 100.0);
        assert_eq!(s.len(), 2, "{s:?}");
        assert!(
            s[0].free && !s[1].free && (s[0].hi - 15.0).abs() < 1e-9,
            "{s:?}"
        );
    }

    /// No velocity slower than `slowest_conflict_speed` is in conflict,
    /// and the bound is attained: 2 000 random bodies (some receding,
    /// some closing, horizons 2–60 s), 400 velocities each drawn from the
    /// cone's balls and around the body's velocity, and a velocity just
    /// inside the minimising ball in conflict at the bound's speed.
    #[test]
    fn no_velocity_slower_than_the_bound_is_in_conflict() {
        let mut rng = Rng(0x6a09_e667_f3bc_c909);
        let unit = |rng: &mut Rng| rng.unit();
        let (mut in_conflict, mut attained) = (0, 0);
        for case in 0..2000 {
            let o = own(50.0, 0.0, 0.0);
            let horizon = rng.range(2.0, 60.0);
            let l = unit(&mut rng) * rng.range(30.0, 3000.0);
            let u = unit(&mut rng) * rng.range(0.0, 120.0);
            let b = body(1, l.into(), u.into(), rng.range(5.0, 25.0));
            let r = b.radius + o.radius;
            let c = l.norm_squared() - r * r;
            let slowest = slowest_conflict_speed(&l, &u, c, horizon);
            assert!(
                slowest.is_finite() && slowest >= 0.0,
                "case {case}: {slowest}"
            );
            for i in 0..400 {
                let v = if i % 2 == 0 {
                    let k = 1.0 / horizon + rng.range(0.0, 0.5);
                    u + l * k + unit(&mut rng) * (r * k * rng.next())
                } else {
                    u + unit(&mut rng) * rng.range(0.0, 250.0)
                };
                if conflict_time(&o, &v, &b, 1.0, horizon).is_some() {
                    in_conflict += 1;
                    assert!(
                        v.norm() >= slowest * (1.0 - 1e-12) - 1e-9,
                        "case {case}: |v| {} below {slowest}",
                        v.norm()
                    );
                }
            }
            // the minimising ball's nearest point to the origin, moved a
            // hair toward the ball's centre
            let k = ((r
                * ((l.norm_squared() * u.norm_squared() - u.dot(&l).powi(2)).max(0.0) / c).sqrt()
                - u.dot(&l))
                / l.norm_squared())
            .max(1.0 / horizon);
            let m = u + l * k;
            if m.norm() > r * k {
                let v = m * (1.0 - (r * k * (1.0 - 1e-6)) / m.norm());
                if conflict_time(&o, &v, &b, 1.0, horizon).is_some() {
                    attained += 1;
                    assert!(
                        (v.norm() - slowest).abs() <= 1e-5 * (1.0 + slowest),
                        "case {case}: {} against {slowest}",
                        v.norm()
                    );
                }
            }
        }
        assert!(
            in_conflict > 50_000 && attained > 1_500,
            "{in_conflict} in conflict, {attained} attained"
        );
    }

    /// Every sampled velocity's verdict (conflict with some body or not)
    /// is its band's, away from the band edges by the sampling step: 300
    /// random states against 1–20 moving bodies within 2.5 km, horizon
    /// 60 s, heading and flight-path angle at 0.05° steps, speed at
    /// 0.01 m/s.
    #[test]
    fn bands_agree_with_dense_sampling() {
        let (checked, blocked) =
            check_against_sampling(0x9e37_79b9_7f4a_7c15, 300, 60.0, 2500.0, None);
        // the cases must exercise both verdicts
        assert!(
            checked > 1_000_000 && blocked > 10_000,
            "{checked} checked, {blocked} blocked"
        );
    }

    /// The same with the shortcuts taken: a 20 s horizon and bodies out
    /// to 6 km, where many are beyond reach of any velocity on the circle
    /// (no edges computed), and a 600 s horizon, where near bodies cannot
    /// be bound by it (no horizon edges computed).
    #[test]
    fn bands_agree_with_dense_sampling_where_shortcuts_apply() {
        for (seed, horizon) in [
            (0x2545_f491_4f6c_dd1d, 20.0),
            (0x1405_7b7e_f767_814f, 600.0),
        ] {
            let (checked, blocked) = check_against_sampling(seed, 150, horizon, 6000.0, None);
            assert!(
                checked > 500_000 && blocked > 5_000,
                "horizon {horizon}: {checked} checked, {blocked} blocked"
            );
        }
        // where the shortcuts apply, for the bodies drawn as above: out of
        // reach needs ρ − R_p > (|v| + |u|) T at the least, and no
        // horizon bound needs ||v| − |u|| ≥ √c / T
        let mut rng = Rng(0x2545_f491_4f6c_dd1d);
        let (mut far, mut unbound) = (0, 0);
        for _ in 0..1000 {
            let (d, s, u, r) = (
                rng.range(150.0, 6000.0),
                rng.range(20.0, 80.0),
                rng.range(0.0, 60.0),
                rng.range(10.0, 125.0),
            );
            far += usize::from(d - r > (s + u) * 20.0);
            unbound += usize::from((s - u).abs() >= (d * d - r * r).sqrt() / 600.0);
        }
        assert!(far > 100 && unbound > 100, "{far} far, {unbound} unbound");
    }

    /// The same with every other body a UAV judged by a well-clear
    /// cylinder (its own edges, `cylinder_edges`): a wide flat one, some
    /// bodies starting inside it, and a tall narrow one, at the 60 s and
    /// the 20 s horizons.
    #[test]
    fn cylinder_bands_agree_with_dense_sampling() {
        for (seed, horizon, h, v) in [
            (0x3c6e_f372_fe94_f82b, 60.0, 600.0, 80.0),
            (0xa54f_f53a_5f1d_36f1, 20.0, 200.0, 400.0),
        ] {
            let cyl = Cylinder {
                horizontal: h,
                vertical: v,
            };
            let (checked, blocked) = check_against_sampling(seed, 150, horizon, 3000.0, Some(cyl));
            assert!(
                checked > 500_000 && blocked > 5_000,
                "{cyl:?}: {checked} checked, {blocked} blocked"
            );
        }
    }

    /// Clearing bodies by separation (`separate`) changes no band: 400
    /// random UAVs in flows (neighbours flying the UAV's velocity or
    /// near it, a crossing flow, slow obstacles, within 600 m and a few
    /// metres of its altitude, some bodies within a metre of R_p), horizons
    /// 6 and 20 s, bands with and without it equal, most with some
    /// conflict; and it clears over a third of the heading circles.
    #[test]
    fn separation_changes_no_band() {
        let mut rng = Rng(0xb7e1_5162_8aed_2a6b);
        let (mut bodies_seen, mut cleared, mut blocked) = (0usize, 0usize, 0usize);
        for case in 0..400 {
            let horizon = if case % 2 == 0 { 6.0 } else { 20.0 };
            let cfg = PlanConfig { horizon, ..CFG };
            let o = own(
                rng.range(60.0, 100.0),
                rng.range(-PI, PI),
                rng.range(-0.05, 0.05),
            );
            let v = o.state.velocity();
            let across = Vector3::new(-v.y, v.x, 0.0);
            let bodies: Vec<PlainBody> = (0..40)
                .map(|i| {
                    let d = rng.range(20.0, 600.0);
                    let az = rng.range(-PI, PI);
                    let p = [d * az.cos(), d * az.sin(), rng.range(-5.0, 5.0)];
                    let u = match i % 4 {
                        0 => v,
                        1 => v + Vector3::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), 0.0),
                        2 => across,
                        _ => Vector3::new(rng.range(-20.0, 20.0), rng.range(-20.0, 20.0), 0.0),
                    };
                    body(i + 1, p, u.into(), rng.range(2.0, 10.0))
                })
                .collect();
            let on = bands(&o, &bodies, &cfg, 20.0, 120.0);
            separate::OFF.set(true);
            let off = bands(&o, &bodies, &cfg, 20.0, 120.0);
            separate::OFF.set(false);
            assert_eq!(on, off, "case {case}");
            blocked += usize::from(on.heading.iter().any(|b| !b.free));
            for b in &bodies {
                let seen = Seen::of(&o, b, &Volumes::spheres(&cfg));
                let a = -seen.u + Vector3::new(0.0, 0.0, v.z);
                let r = v.xy().norm();
                let f = separate::Frame::of(&Vector3::x(), &Vector3::y());
                let f = separate::Frame { radius: r, ..f };
                bodies_seen += 1;
                cleared += usize::from(seen.reach.is_some_and(|x| x.misses_circle(&a, &f)));
            }
        }
        assert!(
            cleared * 3 > bodies_seen && blocked > 200,
            "{cleared} of {bodies_seen} heading circles cleared, {blocked} cases blocked"
        );
    }

    /// `cases` random states against 1–20 moving bodies within
    /// `max_distance` of the UAV (every other one a UAV judged by
    /// `well_clear`, when set): every sampled verdict away from the band
    /// edges is its band's; returns the samples checked and blocked.
    fn check_against_sampling(
        seed: u64,
        cases: usize,
        horizon: f64,
        max_distance: f64,
        well_clear: Option<Cylinder>,
    ) -> (usize, usize) {
        let cfg = PlanConfig { horizon, ..CFG };
        let vol = Volumes {
            well_clear,
            ..Volumes::spheres(&cfg)
        };
        let mut rng = Rng(seed);
        let mut checked = 0usize;
        let mut blocked = 0usize;
        for case in 0..cases {
            let o = own(
                rng.range(20.0, 80.0),
                rng.range(-3.1, 3.1),
                rng.range(-0.5, 0.5),
            );
            let n = 1 + (rng.next() * 20.0) as usize;
            let bodies: Vec<PlainBody> = (0..n)
                .map(|i| {
                    let d = rng.range(150.0, max_distance);
                    let (az, el) = (rng.range(-PI, PI), rng.range(-0.6, 0.6));
                    let p = [
                        d * el.cos() * az.cos(),
                        d * el.cos() * az.sin(),
                        d * el.sin(),
                    ];
                    let s = rng.range(0.0, 60.0);
                    let (vaz, vel) = (rng.range(-PI, PI), rng.range(-0.4, 0.4));
                    let v = [
                        s * vel.cos() * vaz.cos(),
                        s * vel.cos() * vaz.sin(),
                        s * vel.sin(),
                    ];
                    PlainBody {
                        is_uav: well_clear.is_some() && i % 2 == 0,
                        ..body(i as u64 + 1, p, v, rng.range(5.0, 120.0))
                    }
                })
                .collect();
            let (smin, smax) = (10.0, 100.0);
            let all = Bands {
                heading: heading_bands_in(&o, &bodies, &vol),
                flight_path: flight_path_bands_in(&o, &bodies, &vol),
                speed: speed_bands_in(&o, &bodies, &vol, smin, smax),
            };
            if well_clear.is_none() {
                assert_eq!(all, bands(&o, &bodies, &cfg, smin, smax));
            }
            let conflict = |v: Vector3<f64>| {
                bodies.iter().any(|b| {
                    if vol.cylinder_for(b).is_some() {
                        vol.conflict(&o, &v, b)
                    } else {
                        conflict_time(&o, &v, b, cfg.inflate(), cfg.horizon).is_some()
                    }
                })
            };
            let (s, psi, phi) = (o.state.speed, o.state.heading, o.state.flight_path);
            let step = 0.05f64.to_radians();
            let mut a = -std::f64::consts::PI;
            while a < std::f64::consts::PI {
                let v = crate::guidance::geometry::velocity_from_angles(s, a, phi);
                let c = conflict(v);
                if !near_edge(&all.heading, a, step) {
                    assert_eq!(
                        free_at(&all.heading, a),
                        Some(!c),
                        "case {case}: heading {a}"
                    );
                    checked += 1;
                    blocked += usize::from(c);
                }
                a += step;
            }
            let mut a = -std::f64::consts::FRAC_PI_2;
            while a <= std::f64::consts::FRAC_PI_2 {
                let v = crate::guidance::geometry::velocity_from_angles(s, psi, a);
                if !near_edge(&all.flight_path, a, step) {
                    assert_eq!(
                        free_at(&all.flight_path, a),
                        Some(!conflict(v)),
                        "case {case}: φ {a}"
                    );
                    checked += 1;
                }
                a += step;
            }
            let d = o.state.velocity().normalize();
            let mut sp = smin;
            while sp <= smax {
                if !near_edge(&all.speed, sp, 0.01) {
                    assert_eq!(
                        free_at(&all.speed, sp),
                        Some(!conflict(d * sp)),
                        "case {case}: speed {sp}"
                    );
                    checked += 1;
                }
                sp += 0.01;
            }
        }
        (checked, blocked)
    }
}
