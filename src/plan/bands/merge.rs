//! Every body's candidate edges in one buffer, and their merge into
//! bands: each body's conflict intervals between its edges (labelled by
//! one test at each midpoint), their union and its complement (the
//! parent module's docs say why that is exact).

use nalgebra::Vector3;

use super::{Band, Body, Own, Volumes};

/// Every body's candidate edges, in one buffer: body `i`'s are
/// `all[ends[i - 1]..ends[i]]`.
pub(super) struct Edges {
    all: Vec<f64>,
    ends: Vec<usize>,
    /// body `i` is in conflict nowhere on the range (no edges, no test)
    clear: Vec<bool>,
}

impl Edges {
    pub(super) fn with_capacity(bodies: usize) -> Self {
        Edges {
            all: Vec::with_capacity(bodies * 13),
            ends: Vec::with_capacity(bodies),
            clear: Vec::with_capacity(bodies),
        }
    }
    pub(super) fn push(&mut self, x: f64) {
        self.all.push(x);
    }
    pub(super) fn extend(&mut self, xs: &[f64]) {
        self.all.extend_from_slice(xs);
    }
    pub(super) fn end_body(&mut self) {
        self.ends.push(self.all.len());
        self.clear.push(false);
    }
    pub(super) fn end_clear_body(&mut self) {
        self.ends.push(self.all.len());
        self.clear.push(true);
    }
    fn of(&self, i: usize) -> &[f64] {
        let start = if i == 0 { 0 } else { self.ends[i - 1] };
        &self.all[start..self.ends[i]]
    }
}

/// The bands on [lo, hi]: each body's conflict intervals between its edges
/// (labelled by a test at each midpoint), their union, and its complement.
pub(super) fn merge<B: Body>(
    own: &Own,
    bodies: &[B],
    vol: &Volumes,
    velocity: &dyn Fn(f64) -> Vector3<f64>,
    lo: f64,
    hi: f64,
    edges: &Edges,
) -> Vec<Band> {
    let mut conflicts: Vec<(f64, f64)> = Vec::new();
    let mut cuts: Vec<f64> = Vec::new();
    for (i, body) in bodies.iter().enumerate() {
        if edges.clear[i] {
            continue;
        }
        let e = edges.of(i);
        cuts.clear();
        cuts.push(lo);
        cuts.extend(e.iter().copied().filter(|x| *x > lo && *x < hi));
        cuts.push(hi);
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        for w in cuts.windows(2) {
            // (an unbounded speed range: a finite point of its last piece)
            let mid = if w[1].is_finite() {
                0.5 * (w[0] + w[1])
            } else {
                2.0 * w[0].abs() + 1.0
            };
            if vol.conflict(own, &velocity(mid), body) {
                match conflicts.last_mut() {
                    Some(last) if last.1 == w[0] => last.1 = w[1],
                    _ => conflicts.push((w[0], w[1])),
                }
            }
        }
    }
    conflicts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<Band> = Vec::new();
    let mut at = lo;
    for (a, b) in conflicts {
        if a > at {
            out.push(Band {
                lo: at,
                hi: a,
                free: true,
            });
            at = a;
        }
        if b > at {
            match out.last_mut() {
                Some(last) if !last.free && last.hi >= a => last.hi = b,
                _ => out.push(Band {
                    lo: at,
                    hi: b,
                    free: false,
                }),
            }
            at = b;
        }
    }
    if at < hi || out.is_empty() {
        out.push(Band {
            lo: at,
            hi,
            free: true,
        });
    }
    out
}
