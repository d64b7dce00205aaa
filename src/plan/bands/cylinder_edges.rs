//! The band edges of a body judged by the well-clear cylinder
//! ([`Cylinder::conflict`]) instead of the sphere.
//!
//! With `r(t) = p − w t` (the body relative to the UAV), outside the
//! volume the verdict is `max(t₁, t₃, 0) < min(t₂, t₄, T)`, where (t₁, t₂)
//! is the horizontal interval (`A t² − 2 b t + c < 0`, A = |w_h|²,
//! b = p_h·w_h, c = |p_h|² − H²), (t₃, t₄) the vertical one
//! (`|p_z − w_z t| < V`) and T the horizon. Each end moves continuously
//! with the band's variable while its interval exists, so the verdict can
//! only change where a lower end meets an upper end:
//! - t₁ = t₂, the horizontal tangency: `b² − A c = 0`;
//! - t₁ = T: `A T² − 2 b T + c = 0` (the horizontal boundary at the
//!   horizon);
//! - t₁ = t₄ or t₂ = t₃, the horizontal boundary at a vertical one,
//!   t = k / w_z with k = p_z ∓ V: `|p_h w_z − w_h k|² − H² w_z² = 0`;
//! - t₃ = T: `k − T w_z = 0`;
//! - the ends against 0 (`c = 0`, `|p_z| = V`) do not depend on the
//!   variable, and t₃ = t₄ never happens; an interval that appears or
//!   vanishes (A or w_z through 0) does so at ±∞, after crossing T or 0,
//!   so neither is an edge outside the volume (the sampling test passes
//!   without `w_z = 0` there and fails without any one of the others).
//!
//! Inside the volume the verdict is `b ≥ 0 ∧ p_z w_z ≥ 0`: edges `b = 0`
//! and `w_z = 0`. Along a heading or flight-path circle every component of
//! w is linear in (1, cos α, sin α), so each edge function is a
//! trigonometric polynomial of degree 2 (roots as for the sphere); along
//! the speed line it is linear in σ, so each is a quadratic. Between
//! consecutive edges one test at the midpoint labels the interval, as for
//! the sphere.

use nalgebra::Vector3;

use super::Edges;
use super::poly::{Roots, Trig, product, quadratic_roots, trig_roots};
use crate::plan::Cylinder;

/// Coefficient arrays, combined linearly.
pub(super) trait Coeffs: Copy {
    fn zero() -> Self;
    fn add_scaled(self, k: f64, other: Self) -> Self;
}

impl<const N: usize> Coeffs for [f64; N] {
    fn zero() -> Self {
        [0.0; N]
    }
    fn add_scaled(mut self, k: f64, other: Self) -> Self {
        for i in 0..N {
            self[i] += k * other[i];
        }
        self
    }
}

/// A band's variable: the scalars linear in it, their products, and the
/// real roots of a product.
pub(super) trait Basis {
    type Lin: Coeffs;
    type Quad: Coeffs;
    fn lin_one() -> Self::Lin;
    fn mul(a: Self::Lin, b: Self::Lin) -> Self::Quad;
    fn lift(a: Self::Lin) -> Self::Quad;
    fn roots(q: &Self::Quad) -> Roots;
}

/// An angle on a circle of velocities: (1, cos α, sin α).
pub(super) enum OnCircle {}

impl Basis for OnCircle {
    type Lin = [f64; 3];
    type Quad = Trig;
    fn lin_one() -> Self::Lin {
        [1.0, 0.0, 0.0]
    }
    fn mul(a: Self::Lin, b: Self::Lin) -> Self::Quad {
        product(a, b)
    }
    fn lift(a: Self::Lin) -> Self::Quad {
        [a[0], a[1], a[2], 0.0, 0.0]
    }
    fn roots(q: &Self::Quad) -> Roots {
        trig_roots(q)
    }
}

/// The speed σ along a direction: (1, σ).
pub(super) enum OnLine {}

impl Basis for OnLine {
    type Lin = [f64; 2];
    type Quad = [f64; 3];
    fn lin_one() -> Self::Lin {
        [1.0, 0.0]
    }
    fn mul(a: Self::Lin, b: Self::Lin) -> Self::Quad {
        [a[0] * b[0], a[0] * b[1] + a[1] * b[0], a[1] * b[1]]
    }
    fn lift(a: Self::Lin) -> Self::Quad {
        [a[0], a[1], 0.0]
    }
    fn roots(q: &Self::Quad) -> Roots {
        quadratic_roots(q)
    }
}

fn sum<C: Coeffs>(terms: &[(f64, C)]) -> C {
    terms
        .iter()
        .fold(C::zero(), |acc, &(k, x)| acc.add_scaled(k, x))
}

/// Every candidate edge (module docs) of a body at `p` relative to the
/// UAV, the relative velocity's components `w` in the variable's basis,
/// into `out`.
pub(super) fn edges<K: Basis>(
    p: &Vector3<f64>,
    w: &[K::Lin; 3],
    cyl: &Cylinder,
    horizon: f64,
    out: &mut Edges,
) {
    let (h, t) = (cyl.horizontal, horizon);
    let [wx, wy, wz] = *w;
    let b = sum(&[(p.x, wx), (p.y, wy)]);
    let a = sum(&[(1.0, K::mul(wx, wx)), (1.0, K::mul(wy, wy))]);
    let c = p.x * p.x + p.y * p.y - h * h;
    let one = K::lin_one();
    let mut push = |q: K::Quad| out.extend(K::roots(&q).as_slice());
    push(sum(&[(1.0, K::mul(b, b)), (-c, a)]));
    push(sum(&[
        (t * t, a),
        (-2.0 * t, K::lift(b)),
        (c, K::lift(one)),
    ]));
    for k in [p.z - cyl.vertical, p.z + cyl.vertical] {
        let gx = sum(&[(p.x, wz), (-k, wx)]);
        let gy = sum(&[(p.y, wz), (-k, wy)]);
        push(sum(&[
            (1.0, K::mul(gx, gx)),
            (1.0, K::mul(gy, gy)),
            (-h * h, K::mul(wz, wz)),
        ]));
        push(K::lift(sum(&[(k, one), (-t, wz)])));
    }
    if cyl.contains(p) {
        push(K::lift(b));
        push(K::lift(wz));
    }
}
