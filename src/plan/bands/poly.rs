//! Degree-2 trigonometric polynomials (what each band edge is along a
//! heading or flight-path circle) and the real roots of polynomials of
//! degree at most four, without allocating: the bands' edges, found
//! exactly (see the parent module's docs).

/// A trigonometric polynomial of degree 2: the coefficients of 1, cos α,
/// sin α, cos 2α, sin 2α.
pub(super) type Trig = [f64; 5];

/// `p0 + p1 cos α + p2 sin α` times `q0 + q1 cos α + q2 sin α`.
pub(super) fn product(p: [f64; 3], q: [f64; 3]) -> Trig {
    // cos² = (1 + cos 2α)/2, sin² = (1 − cos 2α)/2, sin cos = sin 2α / 2
    [
        p[0] * q[0] + 0.5 * (p[1] * q[1] + p[2] * q[2]),
        p[0] * q[1] + p[1] * q[0],
        p[0] * q[2] + p[2] * q[0],
        0.5 * (p[1] * q[1] - p[2] * q[2]),
        0.5 * (p[1] * q[2] + p[2] * q[1]),
    ]
}

pub(super) fn combine(terms: &[(f64, Trig)]) -> Trig {
    let mut out = [0.0; 5];
    for (k, t) in terms {
        for i in 0..5 {
            out[i] += k * t[i];
        }
    }
    out
}

/// An upper bound on `|t(α) − t[0]|` over every α: each harmonic's
/// amplitude. Where `|t[0]|` exceeds it, `t` keeps `t[0]`'s sign.
pub(super) fn trig_swing(t: &Trig) -> f64 {
    (t[1] * t[1] + t[2] * t[2]).sqrt() + (t[3] * t[3] + t[4] * t[4]).sqrt()
}

fn trig_at(t: &Trig, a: f64) -> f64 {
    let (s, c) = a.sin_cos();
    t[0] + t[1] * c + t[2] * s + t[3] * (2.0 * c * c - 1.0) + t[4] * 2.0 * s * c
}

fn trig_slope(t: &Trig, a: f64) -> f64 {
    let (s, c) = a.sin_cos();
    -t[1] * s + t[2] * c - 2.0 * t[3] * (2.0 * s * c) + 2.0 * t[4] * (2.0 * c * c - 1.0)
}

/// The real roots of `q[0] + q[1] x + q[2] x²`.
pub(super) fn quadratic_roots(q: &[f64; 3]) -> Roots {
    let mut r = Roots::default();
    let (c, b, a) = (q[0], q[1], q[2]);
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 {
        return r;
    }
    if a.abs() <= 1e-12 * scale {
        if b != 0.0 {
            r.push(-c / b);
        }
        return r;
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return r;
    }
    // without cancellation
    let k = -0.5 * (b + b.signum() * disc.sqrt());
    if k != 0.0 {
        r.push(c / k);
    }
    r.push(k / a);
    r
}

/// The roots in (−π, π) of a degree-2 trigonometric polynomial: with
/// t = tan(α/2) it is a quartic in t over (1 + t²)²; its real roots
/// ([`poly_roots`]) give α = 2 atan t, polished by Newton's method on the
/// trigonometric polynomial itself near ±π.
pub(super) fn trig_roots(p: &Trig) -> Roots {
    // of one sign everywhere (with room for the bound's rounding): none
    if p[0].abs() > trig_swing(p) * (1.0 + 1e-9) {
        return Roots::default();
    }
    let [k0, k1, k2, k3, k4] = *p;
    // coefficients of t⁰ … t⁴
    let q = [
        k0 + k1 + k3,
        2.0 * k2 + 4.0 * k4,
        2.0 * k0 - 6.0 * k3,
        2.0 * k2 - 4.0 * k4,
        k0 - k1 + k3,
    ];
    let scale = q.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return Roots::default();
    }
    let q = q.map(|x| x / scale);
    let ts = poly_roots(&q);
    let mut out = Roots::default();
    for &t in ts.as_slice().iter().filter(|t| t.is_finite()) {
        let mut a = 2.0 * t.atan();
        // t is exact to its rounding; α = 2 atan t loses it only where t
        // is large (α near ±π)
        let polish = if t.abs() > 100.0 { 3 } else { 0 };
        for _ in 0..polish {
            let d = trig_slope(p, a);
            if d == 0.0 {
                break;
            }
            let next = a - trig_at(p, a) / d;
            if !next.is_finite() || (next - a).abs() > 1e-3 {
                break;
            }
            a = next;
        }
        out.push(a);
    }
    out
}

/// The real roots of the cubic `d[0] + d[1] x + d[2] x² + d[3] x³`
/// (`d[3]` not small against the others), in closed form (Cardano's and
/// Viète's), each polished by two Newton steps.
fn cubic_roots(d: &[f64; 5]) -> Roots {
    let (a, b, c) = (d[2] / d[3], d[1] / d[3], d[0] / d[3]);
    let p = b - a * a / 3.0;
    let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
    let disc = 0.25 * q * q + p * p * p / 27.0;
    let mut r = Roots::default();
    let shift = -a / 3.0;
    if disc > 0.0 {
        let u = (-0.5 * q - q.signum() * disc.sqrt()).cbrt();
        let t = if u != 0.0 { u - p / (3.0 * u) } else { 0.0 };
        r.push(t + shift);
    } else {
        let m = (-p / 3.0).sqrt();
        let cos3 = if m > 0.0 {
            (-0.5 * q / (m * m * m)).clamp(-1.0, 1.0)
        } else {
            0.0
        };
        let theta = cos3.acos() / 3.0;
        for k in 0..3 {
            r.push(2.0 * m * (theta - std::f64::consts::TAU * k as f64 / 3.0).cos() + shift);
        }
    }
    let at = |x: f64| ((x + a) * x + b) * x + c;
    let slope = |x: f64| (3.0 * x + 2.0 * a) * x + b;
    for x in &mut r.v[..r.n] {
        for _ in 0..2 {
            let df = slope(*x);
            if df != 0.0 {
                *x -= at(*x) / df;
            }
        }
    }
    r
}

/// `tan((atan lo + atan hi)/2)`: the bracket's midpoint in angle.
fn angle_mid(lo: f64, hi: f64) -> f64 {
    let (a, b) = (1.0 / (1.0 + lo * lo).sqrt(), 1.0 / (1.0 + hi * hi).sqrt());
    (lo * a + hi * b) / (a + b)
}

/// At most four real roots, without allocating.
#[derive(Clone, Copy, Default)]
pub(super) struct Roots {
    v: [f64; 4],
    n: usize,
}

impl Roots {
    fn push(&mut self, x: f64) {
        if self.n < 4 {
            self.v[self.n] = x;
            self.n += 1;
        }
    }
    pub(super) fn as_slice(&self) -> &[f64] {
        &self.v[..self.n]
    }
}

/// The real roots of the polynomial `q[0] + q[1] x + … + q[n] xⁿ`
/// (n ≤ 4, trailing near-zero coefficients dropped), by isolation: the
/// roots of the derivative split the line, within Cauchy's bound, into
/// monotone pieces, and each piece whose ends differ in sign holds one
/// root, found by bracketed Newton steps.
fn poly_roots(q: &[f64; 5]) -> Roots {
    let mut roots = Roots::default();
    let scale = q.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let n = match (0..5).rev().find(|&d| q[d].abs() > 1e-13 * scale) {
        Some(n) if n > 0 => n,
        _ => return roots,
    };
    if n <= 2 {
        return quadratic_roots(&[q[0], q[1], q[2]]);
    }
    // the dropped coefficients are zeroed, so a fixed Horner pass of
    // degree 4 evaluates the degree-n polynomial
    let mut q = *q;
    q[n + 1..].fill(0.0);
    let bound = 1.0 + q[..n].iter().fold(0.0f64, |m, x| m.max((x / q[n]).abs()));
    let d = [q[1], 2.0 * q[2], 3.0 * q[3], 4.0 * q[4], 0.0];
    let mut cuts = [0.0; 6];
    let mut m = 0;
    cuts[m] = -bound;
    m += 1;
    // the critical points in closed form where the quartic is well
    // scaled (they only split the line; the roots are then polished; with
    // n = 4 nothing was dropped, so `scale` is still its largest term)
    let mut crit = if n == 4 && q[4].abs() >= 1e-3 * scale {
        cubic_roots(&d)
    } else {
        poly_roots(&d)
    };
    let crit = &mut crit.v[..crit.n];
    crit.sort_by(f64::total_cmp);
    for &x in crit.iter().filter(|x| x.abs() < bound) {
        cuts[m] = x;
        m += 1;
    }
    cuts[m] = bound;
    m += 1;
    let at = |x: f64| (((q[4] * x + q[3]) * x + q[2]) * x + q[1]) * x + q[0];
    let slope = |x: f64| ((d[3] * x + d[2]) * x + d[1]) * x + d[0];
    // the value at each cut, zero where it is within the rounding of
    // coefficients of `scale` (ε · scale · Σ|x|ⁱ, with room): a critical
    // point there is a double root, which Newton's steps would reach only
    // linearly, and only to √ε anyway
    let mut f_at = [0.0; 6];
    for (f, &x) in f_at.iter_mut().zip(&cuts[..m]) {
        let v = at(x);
        let ax = x.abs();
        let size = scale * ((((ax + 1.0) * ax + 1.0) * ax + 1.0) * ax + 1.0);
        *f = if v.abs() <= 16.0 * f64::EPSILON * size {
            0.0
        } else {
            v
        };
    }
    for (i, w) in cuts[..m].windows(2).enumerate() {
        let (mut lo, mut hi) = (w[0], w[1]);
        let (flo, fhi) = (f_at[i], f_at[i + 1]);
        if flo == 0.0 {
            roots.push(lo);
            continue;
        }
        if fhi == 0.0 {
            // the next piece's, or the last cut's
            if i + 2 == m {
                roots.push(hi);
            }
            continue;
        }
        if flo.signum() == fhi.signum() {
            continue;
        }
        let rising = fhi > flo;
        // the variable is t = tan(α/2): split brackets at their angle's
        // midpoint (a piece out to the bound spans nearly half a turn,
        // where plain Newton steps from the middle creep in by a quarter
        // each); Newton's step only while it halves the last one
        let mut x = angle_mid(lo, hi);
        let mut newton_step = f64::INFINITY;
        for _ in 0..100 {
            let f = at(x);
            if f == 0.0 {
                break;
            }
            if (f > 0.0) == rising {
                hi = x;
            } else {
                lo = x;
            }
            let df = slope(x);
            let newton = if df != 0.0 { x - f / df } else { f64::NAN };
            // bisect when Newton's step did not halve its last one
            let next = if newton >= lo && newton <= hi && (newton - x).abs() <= 0.5 * newton_step {
                newton_step = (newton - x).abs();
                newton
            } else {
                newton_step = f64::INFINITY;
                angle_mid(lo, hi)
            };
            let step = (next - x).abs();
            let done = step <= 1e-15 * (1.0 + x.abs()) || hi - lo <= 1e-15 * (1.0 + x.abs());
            x = next;
            if done {
                break;
            }
        }
        roots.push(x);
    }
    roots
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::body::TestRng as Rng;

    /// A double root at a critical point is one root at that point, also
    /// when rounding leaves a residue of ε there (the case of a UAV whose
    /// velocity is on its threat's tangent, in a level scene: even
    /// polynomials along the flight-path circle touching zero at α = 0),
    /// and simple roots beside it keep full precision: 2 000 quartics
    /// k (x − a)² (x − b)(x − c), residues up to 4 ε at a.
    #[test]
    fn a_double_root_is_found_once_at_its_critical_point() {
        let mut rng = Rng(0x3243_f6a8_885a_308d);
        for case in 0..2000 {
            let k = rng.range(0.2, 5.0) * if case % 2 == 0 { 1.0 } else { -1.0 };
            let a = if case % 3 == 0 {
                0.0
            } else {
                rng.range(-2.0, 2.0)
            };
            let b = a + rng.range(0.5, 3.0);
            let c = a - rng.range(0.5, 3.0);
            // k (x² − 2ax + a²)(x² − (b + c)x + bc), low to high
            let (p, r) = ([a * a, -2.0 * a, 1.0], [b * c, -(b + c), 1.0]);
            let mut q = [0.0; 5];
            for i in 0..3 {
                for j in 0..3 {
                    q[i + j] += k * p[i] * r[j];
                }
            }
            let scale = q.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            q[0] += rng.range(-4.0, 4.0) * f64::EPSILON * scale;
            let mut got = poly_roots(&q).as_slice().to_vec();
            got.sort_by(f64::total_cmp);
            assert_eq!(got.len(), 3, "case {case}: {q:?} gave {got:?}");
            let near = |x: f64, tol: f64| got.iter().any(|g| (g - x).abs() <= tol);
            assert!(
                near(a, 1e-6) && near(b, 1e-9) && near(c, 1e-9),
                "case {case}: {got:?} against {a}, {b}, {c}"
            );
        }
    }

    /// The closed-form cubic finds the roots the isolation finds: 20 000
    /// random cubics with known roots (three real, or one real and a
    /// complex pair), to 1e-9 of the roots' scale.
    #[test]
    fn closed_form_cubic_roots_match_isolation() {
        let mut rng = Rng(0x51ed_2701_9e3b_4a6c);
        for case in 0..20_000 {
            let k = rng.range(0.1, 10.0);
            let x: Vec<f64> = (0..3).map(|_| rng.range(-5.0, 5.0)).collect();
            let d = if case % 2 == 0 {
                // k (t − x0)(t − x1)(t − x2)
                let (a, b, c) = (x[0], x[1], x[2]);
                [
                    -k * a * b * c,
                    k * (a * b + b * c + a * c),
                    -k * (a + b + c),
                    k,
                    0.0,
                ]
            } else {
                // k (t − x0)((t − x1)² + x2² + 0.01)
                let (a, m, w) = (x[0], x[1], x[2] * x[2] + 0.01);
                let (q0, q1) = (m * m + w, -2.0 * m);
                [-k * a * q0, k * (q0 - a * q1), k * (q1 - a), k, 0.0]
            };
            let mut want: Vec<f64> = poly_roots(&d).as_slice().to_vec();
            let mut got: Vec<f64> = cubic_roots(&d).as_slice().to_vec();
            want.sort_by(f64::total_cmp);
            got.sort_by(f64::total_cmp);
            assert_eq!(want.len(), got.len(), "case {case}: {want:?} {got:?}");
            for (w, g) in want.iter().zip(&got) {
                assert!((w - g).abs() < 1e-9 * 5.0, "case {case}: {want:?} {got:?}");
            }
        }
    }
}
