//! The well-clear cylinder as a separation volume between two UAVs: a
//! vertical cylinder of radius `horizontal` and half-height `vertical`
//! around one UAV's centre, judged between centres (the bodies' radii play
//! no part, as in DAIDALUS and in the verifier's loss of separation).
//! Separation is lost while the horizontal distance is below `horizontal`
//! and the vertical one below `vertical`.
//!
//! With `p` the body's position relative to the UAV and `w` the UAV's
//! velocity relative to the body, the body is at `r(t) = p − w t`. The
//! horizontal condition `|p_h − w_h t|² < H²` is a quadratic in t and the
//! vertical one `|p_z − w_z t| < V` linear, so the loss's entry time within
//! a horizon is found exactly ([`Cylinder::entry_time`]).
//!
//! What counts as a conflict matches the sphere's test
//! ([`super::conflict_time`]), for the bands: outside the volume, entering
//! it within the horizon; inside it, not moving away — neither the
//! horizontal distance nor the vertical one growing (a UAV inside the
//! sphere is in conflict while closing).

use nalgebra::Vector3;

/// The well-clear volume, m: a vertical cylinder between UAV centres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    /// Its radius, m (> 0).
    pub horizontal: f64,
    /// Its half-height, m (> 0).
    pub vertical: f64,
}

/// Cylinder sizes beyond this (m) are refused: a mistyped unit.
pub const MAX_CYLINDER_SIZE: f64 = 1.0e5;

impl Cylinder {
    /// `p` (relative position of the body, m) is inside the volume.
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        p.x * p.x + p.y * p.y < self.horizontal * self.horizontal && p.z.abs() < self.vertical
    }

    /// The time (s, in [0, `horizon`)) at which a body at `p` relative to
    /// the UAV, the UAV moving at `w` relative to it, enters the volume;
    /// 0 when inside already; `None` when it stays outside up to the
    /// horizon.
    pub fn entry_time(&self, p: &Vector3<f64>, w: &Vector3<f64>, horizon: f64) -> Option<f64> {
        if self.contains(p) {
            return Some(0.0);
        }
        self.entry_from_outside(p, w, horizon)
    }

    /// [`Self::entry_time`] for `p` outside the volume.
    fn entry_from_outside(&self, p: &Vector3<f64>, w: &Vector3<f64>, horizon: f64) -> Option<f64> {
        let (h, v) = (self.horizontal, self.vertical);
        // horizontal: A t² − 2 b t + c < 0
        let a = w.x * w.x + w.y * w.y;
        let b = p.x * w.x + p.y * w.y;
        let c = p.x * p.x + p.y * p.y - h * h;
        let (mut lo, mut hi) = if a == 0.0 {
            if c < 0.0 {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                return None;
            }
        } else {
            let disc = b * b - a * c;
            if disc <= 0.0 {
                return None;
            }
            // without cancellation: t1 t2 = c / a
            let k = b + b.signum() * disc.sqrt();
            let (t1, t2) = if k == 0.0 {
                let s = (-c / a).sqrt();
                (-s, s)
            } else {
                let (x, y) = (k / a, c / k);
                (x.min(y), x.max(y))
            };
            (t1, t2)
        };
        // vertical
        if w.z == 0.0 {
            if p.z.abs() >= v {
                return None;
            }
        } else {
            let (s1, s2) = ((p.z - v) / w.z, (p.z + v) / w.z);
            lo = lo.max(s1.min(s2));
            hi = hi.min(s1.max(s2));
        }
        let lo = lo.max(0.0);
        (lo < hi.min(horizon)).then_some(lo)
    }

    /// The bands' conflict test (module docs): outside, entering within
    /// `horizon`; inside, moving away neither horizontally nor vertically.
    pub fn conflict(&self, p: &Vector3<f64>, w: &Vector3<f64>, horizon: f64) -> bool {
        if self.contains(p) {
            p.x * w.x + p.y * w.y >= 0.0 && p.z * w.z >= 0.0
        } else {
            self.entry_from_outside(p, w, horizon).is_some()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const C: Cylinder = Cylinder {
        horizontal: 1000.0,
        vertical: 100.0,
    };

    /// The entry time by dense sampling of [0, horizon].
    fn sampled(p: Vector3<f64>, w: Vector3<f64>, horizon: f64, n: usize) -> Option<f64> {
        (0..=n)
            .map(|k| horizon * k as f64 / n as f64)
            .find(|&t| C.contains(&(p - w * t)))
    }

    #[test]
    fn entry_times_match_sampling() {
        let mut rng = crate::plan::body::TestRng(0x2545_f491_4f6c_dd1d_u64);
        let mut rnd = move || rng.next();
        let (horizon, n) = (60.0, 60_000);
        let step = horizon / n as f64;
        let mut entered = 0;
        for _ in 0..3_000 {
            let p = Vector3::new(
                rnd() * 8_000.0 - 4_000.0,
                rnd() * 8_000.0 - 4_000.0,
                rnd() * 800.0 - 400.0,
            );
            let w = Vector3::new(
                rnd() * 200.0 - 100.0,
                rnd() * 200.0 - 100.0,
                if rnd() < 0.2 {
                    0.0
                } else {
                    rnd() * 20.0 - 10.0
                },
            );
            let exact = C.entry_time(&p, &w, horizon);
            let seen = sampled(p, w, horizon, n);
            match (exact, seen) {
                (Some(t), Some(s)) => {
                    assert!(
                        t <= s + 1e-9 && s - t <= step + 1e-9,
                        "{p:?} {w:?}: {t} {s}"
                    );
                    entered += 1;
                }
                (None, None) => {}
                // a pass through the volume between two samples: inside
                // just after the entry
                (Some(t), None) => assert!(
                    C.contains(&(p - w * (t + 1e-6))),
                    "{p:?} {w:?}: enters at {t}, never inside"
                ),
                (None, Some(s)) => panic!("{p:?} {w:?}: sampled inside at {s}, no entry"),
            }
        }
        assert!(entered > 100, "{entered}");
    }

    #[test]
    fn inside_entry_is_now_and_conflict_is_not_moving_away() {
        let p = Vector3::new(500.0, 0.0, 50.0);
        assert_eq!(
            C.entry_time(&p, &Vector3::new(-10.0, 0.0, 0.0), 10.0),
            Some(0.0)
        );
        // closing horizontally, level: conflict
        assert!(C.conflict(&p, &Vector3::new(10.0, 0.0, 0.0), 10.0));
        // opening horizontally: no conflict
        assert!(!C.conflict(&p, &Vector3::new(-10.0, 0.0, 0.0), 10.0));
        // closing horizontally but climbing away (the body is above)
        assert!(!C.conflict(&p, &Vector3::new(10.0, 0.0, -1.0), 10.0));
        // held still relative to it: stays inside
        assert!(C.conflict(&p, &Vector3::zeros(), 10.0));
    }

    #[test]
    fn a_level_pass_enters_at_the_closed_form_time() {
        // 5 km ahead, 50 m below the ceiling, closing at 100 m/s
        let p = Vector3::new(5_000.0, 0.0, 50.0);
        let w = Vector3::new(100.0, 0.0, 0.0);
        assert!((C.entry_time(&p, &w, 60.0).unwrap() - 40.0).abs() < 1e-12);
        assert_eq!(C.entry_time(&p, &w, 40.0), None);
        // 150 m above: never
        assert_eq!(
            C.entry_time(&(p + Vector3::new(0.0, 0.0, 100.0)), &w, 600.0),
            None
        );
        // the body 300 m above, the UAV climbing toward it at 5 m/s: the
        // vertical entry ((300 − 100)/5 = 40 s) and the horizontal one
        // ((5 000 − 1 000)/100 = 40 s) coincide; at 4 m/s the vertical
        // one (50 s) decides
        let above = Vector3::new(5_000.0, 0.0, 300.0);
        let t = C
            .entry_time(&above, &Vector3::new(100.0, 0.0, 5.0), 60.0)
            .unwrap();
        assert!((t - 40.0).abs() < 1e-12, "{t}");
        assert_eq!(
            C.entry_time(&above, &Vector3::new(100.0, 0.0, -5.0), 600.0),
            None
        );
        let late = C
            .entry_time(&above, &Vector3::new(100.0, 0.0, 4.0), 60.0)
            .unwrap();
        assert!((late - 50.0).abs() < 1e-12, "{late}");
    }
}
