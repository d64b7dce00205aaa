//! Bodies cleared of a whole band kind by one plane, before any polynomial
//! is built: most sensed bodies touch the collision cone of a heading or
//! flight-path circle only near its apex (a neighbour of the same flow,
//! whose velocity is on the circle), where the relative speed is far too
//! small to reach R_p within the horizon, so the cone test's polynomial has
//! roots but the body has no conflict anywhere on the circle.
//!
//! For a body at LOS `l` (ρ = |l| > R_p), every relative velocity `w` in
//! conflict within the horizon `T` (closing, straight-line miss inside
//! R_p, contact within `T`: [`super::super::conflict_time`]) puts the body
//! inside R_p at some `t ∈ (0, T]`, so it lies in
//! `C = {w : |l − w t| < R_p, 0 < t ≤ T} = ⋃_{k ≥ 1/T} B(k l, k R_p)`
//! (k = 1/t): the collision cone (apex 0, axis l, half-angle
//! asin(R_p/ρ)) from its ball at `k = 1/T` on. For a unit `n` with
//! `n·l + R_p ≤ 0` (at least the half-angle beyond a right angle from the
//! axis) `n·w` over `C` is largest on that first ball:
//! `sup_C n·w = (n·l + R_p)/T`; for any other `n` it is unbounded. When
//! every velocity of a band kind has `n·w` above that, none is in `C`:
//! the body is clear of the whole kind. A heading or flight-path circle
//! `w(α) = a + r (n₁ cos α + n₂ sin α)` has `min n·w = n·a − r |(n·n₁,
//! n·n₂)|`; a speed segment `w(σ) = σ d − u` its smaller end's. Which `n`
//! separates is searched over a few candidates (a miss only means the
//! exact edges are computed, never a wrong verdict): the normal of the
//! circle's plane (a body above or below that the vertical relative
//! speed cannot reach in time, or aside in a flight-path circle's
//! plane), planes tangent to the circle at its point nearest the cone's
//! apex, tilted toward that normal, and `−l`.

use nalgebra::Vector3;

/// Relative margin on every comparison, far above the rounding of the
/// few products each side is made of.
const MARGIN: f64 = 1e-9;

/// The tilts β (from the in-plane normal toward the plane's normal) of
/// the tangent planes tried, as (cos β, sin β), most often separating
/// first: β = ±5π/14, ±3π/14, ±π/14.
const TILTS: [(f64, f64); 6] = {
    const A: f64 = 0.433_883_739_117_558_1; // cos(5π/14) = sin(π/7)
    const B: f64 = 0.900_968_867_902_419_1; // sin(5π/14) = cos(π/7)
    const C: f64 = 0.781_831_482_468_029_8; // cos(3π/14)
    const D: f64 = 0.623_489_801_858_733_5; // sin(3π/14)
    const E: f64 = 0.974_927_912_181_823_6; // cos(π/14)
    const F: f64 = 0.222_520_933_956_314_4; // sin(π/14)
    [(A, B), (A, -B), (C, D), (C, -D), (E, F), (E, -F)]
};

/// A band circle's plane: its radius, two orthonormal in-plane axes and
/// their normal.
pub(super) struct Frame {
    pub radius: f64,
    pub n1: Vector3<f64>,
    pub n2: Vector3<f64>,
    pub normal: Vector3<f64>,
}

impl Frame {
    /// The frame of `c0 + e1 cos α + e2 sin α` (e1 ⊥ e2, |e1| = |e2| > 0).
    pub fn of(e1: &Vector3<f64>, e2: &Vector3<f64>) -> Self {
        let radius = e1.norm();
        let (n1, n2) = (e1 / radius, e2 / radius);
        Frame {
            radius,
            n1,
            n2,
            normal: n1.cross(&n2),
        }
    }
}

#[cfg(test)]
thread_local! {
    /// Tests: no body is cleared by separation (`Reach::new` gives none),
    /// to compare the bands with and without.
    pub(super) static OFF: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// The set `C` of the module docs for one body.
pub(super) struct Reach {
    l_hat: Vector3<f64>,
    rho: f64,
    rp: f64,
    horizon: f64,
}

impl Reach {
    /// For a body at LOS `l` with `c = ρ² − R_p² > 0` (outside R_p) and
    /// the horizon; `None` inside R_p.
    pub fn new(l: &Vector3<f64>, c: f64, horizon: f64) -> Option<Self> {
        #[cfg(test)]
        if OFF.get() {
            return None;
        }
        let rho = l.norm();
        (c > 0.0 && rho > 0.0 && horizon > 0.0).then(|| Reach {
            l_hat: l / rho,
            rho,
            rp: (rho * rho - c).max(0.0).sqrt(),
            horizon,
        })
    }

    /// `n` (unit) separates: `C` is bounded along it and `low`, the least
    /// `n·w` of the kind's velocities, exceeds its supremum there.
    fn separates(&self, n: &Vector3<f64>, low: f64, scale: f64) -> bool {
        self.separates_at(n.dot(&self.l_hat), low, scale)
    }

    /// [`Reach::separates`] from `n·l̂` and `low`.
    fn separates_at(&self, n_l: f64, low: f64, scale: f64) -> bool {
        let nl = n_l * self.rho;
        nl + self.rp * (1.0 + MARGIN) <= 0.0 && low > (nl + self.rp) / self.horizon + MARGIN * scale
    }

    /// No velocity `a + r (n₁ cos α + n₂ sin α)` of the circle is in `C`
    /// (a proof; `false` proves nothing).
    pub fn misses_circle(&self, a: &Vector3<f64>, f: &Frame) -> bool {
        let r = f.radius;
        let scale = a.norm() + r + self.rho / self.horizon;
        let nu = &f.normal;
        let (nu_a, nu_l) = (nu.dot(a), nu.dot(&self.l_hat));
        // the circle's own plane, moved to the side away from the cone
        // (n·w = ±ν·a all round)
        let side = if nu_l > 0.0 { -1.0 } else { 1.0 };
        if self.separates_at(side * nu_l, side * nu_a, scale) {
            return true;
        }
        // tangent to the circle where it comes nearest the apex, tilted:
        // from there the circle curves away along the in-plane normal m.
        // For n = m cos β + ν sin β (unit: m ⊥ ν, m in the plane), the
        // in-plane part of n is m cos β, so min n·w = cos β (m·a − r) +
        // sin β ν·a
        let d = nu * nu_a - a;
        let dn = d.norm();
        if dn > 0.0 {
            let m = -d / dn;
            let (m_a, m_l) = (m.dot(a), m.dot(&self.l_hat));
            for (c, s) in TILTS {
                if self.separates_at(c * m_l + s * nu_l, c * (m_a - r) + s * nu_a, scale) {
                    return true;
                }
            }
            // turned from m toward −l instead (n ∝ m − l̂ tan θ): where l
            // runs along the circle's tangent there, the circle falls
            // behind its tangent by r(1 − cos θ) while the first ball's
            // far side moves by ρ sin θ / T, best near θ = ρ/(rT)
            let low = |n: &Vector3<f64>| {
                let (x, y) = (n.dot(&f.n1), n.dot(&f.n2));
                n.dot(a) - r * (x * x + y * y).sqrt()
            };
            let tan = self.rho / (r * self.horizon);
            for k in [1.0, 0.5, 2.0] {
                let n = m - self.l_hat * (tan * k);
                let nn = n.norm();
                if nn > 0.0 {
                    let n = n / nn;
                    if self.separates(&n, low(&n), scale) {
                        return true;
                    }
                }
            }
        }
        let n = -self.l_hat;
        let (x, y) = (n.dot(&f.n1), n.dot(&f.n2));
        self.separates(&n, n.dot(a) - r * (x * x + y * y).sqrt(), scale)
    }

    /// No velocity `σ d − u`, σ ∈ [lo, hi] (`hi` may be infinite, `d`
    /// unit), is in `C` (a proof; `false` proves nothing).
    pub fn misses_segment(&self, u: &Vector3<f64>, d: &Vector3<f64>, lo: f64, hi: f64) -> bool {
        let top = if hi.is_finite() { hi.abs() } else { 0.0 };
        // |u|₁ ≥ |u|: a scale for the margin without a square root
        let scale = u.x.abs() + u.y.abs() + u.z.abs() + lo.abs().max(top) + self.rho / self.horizon;
        let low = |n: &Vector3<f64>| {
            let nd = n.dot(d);
            -n.dot(u) + if nd >= 0.0 { lo * nd } else { hi * nd }
        };
        let across = |v: Vector3<f64>| {
            let p = v - d * v.dot(d);
            let pn = p.norm();
            (pn > 0.0).then(|| p / pn)
        };
        // −l first (a neighbour abeam), then across the line, where n·w
        // is the same all along it: away from l, and toward the first
        // ball's far side
        let n = -self.l_hat;
        self.separates(&n, low(&n), scale)
            || across(n).is_some_and(|n| self.separates(&n, low(&n), scale))
            || across(-u - self.l_hat * (self.rho / self.horizon))
                .is_some_and(|n| self.separates(&n, low(&n), scale))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::plan::body::TestRng as Rng;

    /// `w` puts the body inside R_p within the horizon (is in the set
    /// `C`): its closest approach over (0, T], exactly.
    fn reaches(l: &Vector3<f64>, rp: f64, w: &Vector3<f64>, horizon: f64) -> bool {
        // the closest approach within (0, T], exactly
        let t = (l.dot(w) / w.norm_squared().max(1e-300)).clamp(0.0, horizon);
        t > 0.0 && (l - w * t).norm() < rp
    }

    /// Whatever is cleared reaches `C` nowhere: random bodies, many of
    /// them neighbours of one flow (velocity on or near the circle), and
    /// circles and segments sampled at 20 000 points; the proof must
    /// also fire often, and near a same-flow neighbour beside the UAV.
    #[test]
    fn the_tilts_are_their_angles() {
        for (k, (c, s)) in [5.0, 3.0, 1.0].iter().flat_map(|k| [*k, -*k]).zip(TILTS) {
            let b = k * std::f64::consts::PI / 14.0;
            assert!(
                (b.cos() - c).abs() < 1e-15 && (b.sin() - s).abs() < 1e-15,
                "{k}"
            );
        }
    }

    #[test]
    fn cleared_circles_and_segments_reach_nothing() {
        let mut rng = Rng(0x243f_6a88_85a3_08d3);
        let (mut circles, mut segments) = (0, 0);
        for case in 0..3000 {
            let horizon = rng.range(2.0, 60.0);
            let l = rng.unit() * rng.range(30.0, 1500.0);
            let rp = rng.range(2.0, 25.0);
            let c = l.norm_squared() - rp * rp;
            let Some(reach) = Reach::new(&l, c, horizon) else {
                continue;
            };
            let (e1, e2) = {
                let n = rng.unit();
                let x = n.cross(&rng.unit()).normalize();
                let s = rng.range(10.0, 120.0);
                (x * s, n.cross(&x) * s)
            };
            let f = Frame::of(&e1, &e2);
            // the body's velocity on the circle, near it, or anywhere
            let centre = rng.unit() * rng.range(0.0, 60.0);
            let on = centre + e1 * 0.3f64.cos() + e2 * 0.3f64.sin();
            let u = match case % 3 {
                0 => on,
                1 => on + rng.unit() * rng.range(0.0, 5.0),
                _ => rng.unit() * rng.range(0.0, 120.0),
            };
            let a = centre - u;
            if reach.misses_circle(&a, &f) {
                circles += 1;
                for i in 0..20_000 {
                    let t = std::f64::consts::TAU * f64::from(i) / 20_000.0;
                    let w = a + e1 * t.cos() + e2 * t.sin();
                    assert!(!reaches(&l, rp, &w, horizon), "case {case}: circle at {t}");
                }
            }
            let d = rng.unit();
            let (lo, hi) = (rng.range(0.0, 40.0), rng.range(40.0, 150.0));
            if reach.misses_segment(&u, &d, lo, hi) {
                segments += 1;
                for i in 0..=20_000 {
                    let s = lo + (hi - lo) * f64::from(i) / 20_000.0;
                    assert!(
                        !reaches(&l, rp, &(d * s - u), horizon),
                        "case {case}: speed {s}"
                    );
                }
            }
        }
        assert!(
            circles > 600 && segments > 600,
            "{circles} circles, {segments} segments cleared"
        );
        // a neighbour of the same flow 300 m abeam, 2 m above: its cone's
        // apex is on the heading circle, which it still clears
        let l = Vector3::new(0.0, 300.0, 2.0);
        let reach = Reach::new(&l, l.norm_squared() - 100.0, 6.0).unwrap();
        let (e1, e2) = (Vector3::x() * 100.0, Vector3::y() * 100.0);
        let u = Vector3::x() * 100.0;
        assert!(reach.misses_circle(&(Vector3::zeros() - u), &Frame::of(&e1, &e2)));
        assert!(reach.misses_segment(&u, &Vector3::x(), 10.0, 150.0));
    }
}
