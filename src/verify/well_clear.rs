//! Loss of separation against a well-clear volume: a vertical cylinder
//! around each UAV's centre, `horizontal` in radius and `vertical` in
//! half-height (detect-and-avoid's well-clear, e.g. 4 000 ft and 450 ft),
//! judged between UAV centres (the bodies' radii play no part, as in
//! DAIDALUS). Two UAVs have lost separation while their horizontal
//! distance is below `horizontal` and their vertical distance below
//! `vertical`.
//!
//! Between two samples both bodies move straight, so the relative position
//! is `r(s) = r0 + s d`, s ∈ [0, 1]: the horizontal condition is a quadratic
//! in s and the vertical one linear, and the loss's entry and exit are
//! found exactly, not at the samples.

use glam::{DVec2, DVec3};

/// The well-clear volume, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WellClear {
    /// Horizontal separation below which (with the vertical one) two UAVs
    /// are not well clear, m.
    pub horizontal: f64,
    /// Vertical separation below which (with the horizontal one), m.
    pub vertical: f64,
}

/// One loss of separation: from its start to its end, continuous.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossOfSeparation {
    /// The UAV with the lower id.
    pub uav: u64,
    /// The other UAV.
    pub other: u64,
    /// When it began, s (the first sample's time when the two started
    /// inside each other's volume).
    pub start: f64,
    /// When it ended, s (the last sample's time if it had not ended).
    pub end: f64,
    /// Least horizontal distance between the centres during it, m.
    pub min_horizontal: f64,
    /// Least vertical distance between the centres during it, m.
    pub min_vertical: f64,
}

/// The part of [0, 1] during which `r(s) = r0 + s d` is inside the volume
/// (open bounds), with the least horizontal and vertical distances there;
/// `None` when it stays outside.
pub(super) fn inside(w: &WellClear, r0: DVec3, d: DVec3) -> Option<(f64, f64, f64, f64)> {
    let (h0, dh) = (DVec2::new(r0.x, r0.y), DVec2::new(d.x, d.y));
    // horizontal: |h0 + s dh|² < H²
    let (a, b, c) = (
        dh.length_squared(),
        2.0 * h0.dot(dh),
        h0.length_squared() - w.horizontal * w.horizontal,
    );
    let (mut lo, mut hi) = if a <= f64::EPSILON * c.abs().max(1.0) {
        if c < 0.0 {
            (0.0, 1.0)
        } else {
            return None;
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc <= 0.0 {
            return None;
        }
        let q = disc.sqrt();
        ((-b - q) / (2.0 * a), (-b + q) / (2.0 * a))
    };
    // vertical: |z0 + s dz| < V
    let (z0, dz) = (r0.z, d.z);
    if dz == 0.0 {
        if z0.abs() >= w.vertical {
            return None;
        }
    } else {
        let (s1, s2) = ((-w.vertical - z0) / dz, (w.vertical - z0) / dz);
        lo = lo.max(s1.min(s2));
        hi = hi.min(s1.max(s2));
    }
    lo = lo.max(0.0);
    hi = hi.min(1.0);
    if lo > hi || (lo == hi && d != DVec3::ZERO) {
        return None;
    }
    let s_h = if a > 0.0 {
        (-b / (2.0 * a)).clamp(lo, hi)
    } else {
        lo
    };
    let min_h = (h0 + dh * s_h).length();
    let (za, zb) = (z0 + dz * lo, z0 + dz * hi);
    let min_v = if za.signum() != zb.signum() {
        0.0
    } else {
        za.abs().min(zb.abs())
    };
    Some((lo, hi, min_h, min_v))
}

#[cfg(test)]
mod tests {
    use super::*;

    const W: WellClear = WellClear {
        horizontal: 1000.0,
        vertical: 100.0,
    };

    /// The same by dense sampling.
    fn sampled(r0: DVec3, d: DVec3) -> Option<(f64, f64)> {
        let n = 200_000;
        let inside = |s: f64| {
            let r = r0 + d * s;
            DVec2::new(r.x, r.y).length() < W.horizontal && r.z.abs() < W.vertical
        };
        let hits: Vec<f64> = (0..=n)
            .map(|k| k as f64 / n as f64)
            .filter(|&s| inside(s))
            .collect();
        Some((*hits.first()?, *hits.last()?))
    }

    #[test]
    fn entry_and_exit_are_those_of_dense_sampling() {
        let cases = [
            // head-on, level: in for the middle of the interval
            (DVec3::new(-3000.0, 0.0, 0.0), DVec3::new(6000.0, 0.0, 0.0)),
            // offset, climbing through the slab
            (
                DVec3::new(-2000.0, 400.0, -300.0),
                DVec3::new(4000.0, 0.0, 600.0),
            ),
            // horizontally inside throughout, vertically passing
            (DVec3::new(10.0, 0.0, -500.0), DVec3::new(0.0, 0.0, 1000.0)),
            // a miss: horizontally too far
            (
                DVec3::new(-3000.0, 1200.0, 0.0),
                DVec3::new(6000.0, 0.0, 0.0),
            ),
            // a miss: above the slab
            (
                DVec3::new(-3000.0, 0.0, 150.0),
                DVec3::new(6000.0, 0.0, 0.0),
            ),
            // inside and still
            (DVec3::new(5.0, 5.0, 5.0), DVec3::ZERO),
        ];
        for (r0, d) in cases {
            let got = inside(&W, r0, d);
            match (got, sampled(r0, d)) {
                (None, None) => {}
                (Some((lo, hi, min_h, min_v)), Some((a, b))) => {
                    assert!((lo - a).abs() < 1e-5 && (hi - b).abs() < 1e-5, "{r0} {d}");
                    // the minima over the interval, by sampling too
                    let (mut mh, mut mv) = (f64::INFINITY, f64::INFINITY);
                    for k in 0..=10_000 {
                        let r = r0 + d * (lo + (hi - lo) * k as f64 / 10_000.0);
                        mh = mh.min(DVec2::new(r.x, r.y).length());
                        mv = mv.min(r.z.abs());
                    }
                    assert!((min_h - mh).abs() < 1.0 && (min_v - mv).abs() < 1.0);
                    assert!(min_h <= mh + 1e-9 && min_v <= mv + 1e-9);
                }
                (g, s) => panic!("{r0} {d}: exact {g:?}, sampled {s:?}"),
            }
        }
    }
}
