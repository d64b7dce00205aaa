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

use std::f64::consts::{FRAC_PI_2, PI};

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
    Bands {
        heading: circle_bands(own, bodies, &seen, &vol, &heading_circle(own)),
        flight_path: circle_bands(own, bodies, &seen, &vol, &flight_path_circle(own)),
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
    circle_bands(own, bodies, &seen, vol, &heading_circle(own))
}

/// [`flight_path_bands`] under `vol`'s volumes.
pub(super) fn flight_path_bands_in<B: Body>(own: &Own, bodies: &[B], vol: &Volumes) -> Vec<Band> {
    let seen = seen_all(own, bodies, vol);
    circle_bands(own, bodies, &seen, vol, &flight_path_circle(own))
}

/// The heading circle: the velocities at the current flight-path angle
/// and speed.
fn heading_circle(own: &Own) -> Circle {
    let (s, phi) = (own.state.speed, own.state.flight_path);
    Circle {
        c0: Vector3::new(0.0, 0.0, s * phi.sin()),
        e1: Vector3::new(s * phi.cos(), 0.0, 0.0),
        e2: Vector3::new(0.0, s * phi.cos(), 0.0),
        range: (-PI, PI),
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
        range: (-FRAC_PI_2, FRAC_PI_2),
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

/// `v(α) = c0 + e1 cos α + e2 sin α`, its bands on `range` (rad).
struct Circle {
    c0: Vector3<f64>,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
    range: (f64, f64),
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
) -> Vec<Band> {
    let (lo, hi) = circle.range;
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
            edges.push(PI);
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
        edges.push(PI);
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
mod tests;
