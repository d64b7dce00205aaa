//! Guidance bands labelled with alert levels, and recovery bands: what
//! DAIDALUS draws around its ownship. Each interval of heading,
//! flight-path angle or speed is labelled with the alert level
//! ([`super::Alerter`]) flying it would reach against the sensed bodies;
//! when every value of a kind reaches at least the corrective level, its
//! recovery bands are the values whose loss of corrective separation comes
//! latest.
//!
//! A level's condition for a velocity is the conflict test of its
//! [`super::Alerter::level_config`] (what [`super::bands`] computes
//! exactly) — against UAVs under a well-clear volume the level's cylinder
//! ([`super::Cylinder::conflict`], whose edges `bands` finds as exactly) —
//! raised to the level of any body whose volume the UAV is already inside
//! (that level holds whatever the velocity). The three
//! partitions are exact, so the labels are: between two consecutive edges
//! of any of them the label is constant, found at the midpoint.
//!
//! Recovery: with `T_c` the corrective alerting time, the largest horizon
//! `T* ≤ T_c` (to `T_c`·2⁻²⁰, by bisection on the bands' exact test) at
//! which the corrective volume's bands of the kind have a conflict-free
//! interval; those intervals are the recovery bands: flying them, no body
//! comes within the corrective volume for `T*` s, and no value of the kind
//! does better by more than the bisection's resolution. Values that move
//! away from a body the UAV is inside are conflict-free at every horizon
//! (the test asks for closing), so recovery also means regaining
//! separation.

use super::bands::{Volumes, flight_path_bands_in, heading_bands_in, speed_bands_in};
use super::{AlertLevel, Alerter, Band, Body, Own, PlanConfig};

/// An interval of a band kind's variable (rad, or m/s) and the alert level
/// flying it reaches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelBand {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// The level.
    pub level: AlertLevel,
}

/// One band kind's labelled intervals (covering its range in order) and,
/// when every value reaches at least the corrective level, its recovery
/// bands.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LevelBands {
    /// The labelled intervals.
    pub bands: Vec<LevelBand>,
    /// The recovery bands and the time `T*` (s) they keep the corrective
    /// volume clear for; `None` when some value is below corrective.
    /// Empty bands with `T*` 0: nothing keeps it clear even briefly.
    pub recovery: Option<(f64, Vec<Band>)>,
}

/// The three kinds, labelled: heading (at the current flight-path angle
/// and speed, rad on [−π, π)), flight-path angle (at the current heading
/// and speed, rad on [−π/2, π/2]) and speed (along the current direction,
/// m/s on the given range).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AlertBands {
    /// Heading.
    pub heading: LevelBands,
    /// Flight-path angle.
    pub flight_path: LevelBands,
    /// Speed.
    pub speed: LevelBands,
}

/// Bisection steps of the recovery horizon.
const RECOVERY_STEPS: u32 = 20;

/// The labelled bands of `own` against `bodies` with `alerter`'s levels,
/// speeds on `[min_speed, max_speed]`.
pub fn alert_bands<B: Body>(
    own: &Own,
    bodies: &[B],
    cfg: &PlanConfig,
    alerter: &Alerter,
    min_speed: f64,
    max_speed: f64,
) -> AlertBands {
    // the level every velocity reaches: the volumes the UAV is inside
    let mut floor = AlertLevel::None;
    for b in bodies {
        let rp = (b.radius() + own.radius) * cfg.inflate();
        let los = b.position() - own.state.position;
        for (level, t) in alerter.levels() {
            if t.inside(b, &los, rp) {
                floor = floor.max(level);
            }
        }
    }
    let volumes = |l: AlertLevel| alerter.level_volumes(l, cfg).expect("an alerting level");
    let kind = |f: &dyn Fn(&Volumes) -> Vec<Band>| -> LevelBands {
        let parts: Vec<(AlertLevel, Vec<Band>)> = AlertLevel::ALERTS
            .iter()
            .map(|&l| (l, f(&volumes(l))))
            .collect();
        let bands = label(&parts, floor);
        let recovery = bands
            .iter()
            .all(|b| b.level >= AlertLevel::Corrective)
            .then(|| recovery(&volumes(AlertLevel::Corrective), f));
        LevelBands { bands, recovery }
    };
    AlertBands {
        heading: kind(&|v| heading_bands_in(own, bodies, v)),
        flight_path: kind(&|v| flight_path_bands_in(own, bodies, v)),
        speed: kind(&|v| speed_bands_in(own, bodies, v, min_speed, max_speed)),
    }
}

/// The merged labels of the levels' partitions (each covering the same
/// range), at least `floor`.
fn label(parts: &[(AlertLevel, Vec<Band>)], floor: AlertLevel) -> Vec<LevelBand> {
    let mut cuts: Vec<f64> = parts
        .iter()
        .flat_map(|(_, p)| p.iter().flat_map(|b| [b.lo, b.hi]))
        .collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let mut out: Vec<LevelBand> = Vec::new();
    for w in cuts.windows(2) {
        let mid = if w[1].is_finite() {
            0.5 * (w[0] + w[1])
        } else {
            2.0 * w[0].abs() + 1.0
        };
        let mut level = floor;
        for (l, p) in parts {
            let inside = p
                .iter()
                .find(|b| b.lo <= mid && mid <= b.hi)
                .is_some_and(|b| !b.free);
            if inside {
                level = level.max(*l);
            }
        }
        match out.last_mut() {
            Some(last) if last.level == level => last.hi = w[1],
            _ => out.push(LevelBand {
                lo: w[0],
                hi: w[1],
                level,
            }),
        }
    }
    out
}

/// The recovery bands of one kind under the corrective volumes `c`.
fn recovery(c: &Volumes, f: &dyn Fn(&Volumes) -> Vec<Band>) -> (f64, Vec<Band>) {
    let at = |h: f64| {
        f(&Volumes { horizon: h, ..*c })
            .into_iter()
            .filter(|b| b.free)
            .collect::<Vec<_>>()
    };
    let (mut lo, mut hi) = (0.0, c.horizon);
    let mut best: Option<(f64, Vec<Band>)> = None;
    for _ in 0..RECOVERY_STEPS {
        let mid = 0.5 * (lo + hi);
        let free = at(mid);
        if free.is_empty() {
            hi = mid;
        } else {
            lo = mid;
            best = Some((mid, free));
        }
    }
    best.unwrap_or((0.0, Vec::new()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::UavState;
    use crate::plan::PlainBody;
    use nalgebra::Vector3;

    const CFG: PlanConfig = PlanConfig {
        margin: 0.0,
        horizon: 60.0,
        convergence_tolerance: 0.001,
    };

    fn own(speed: f64, heading: f64) -> Own {
        Own::for_test_angles(speed, heading, 0.0)
    }

    fn body(p: [f64; 3], v: [f64; 3], r: f64) -> PlainBody {
        PlainBody {
            id: 1,
            position: Vector3::from(p),
            velocity: Vector3::from(v),
            radius: r,
            is_uav: false,
            intent: None,
        }
    }

    /// The level of `own` flying `v`, from the alerter directly.
    fn level_of(a: &Alerter, own: &Own, bodies: &[PlainBody], v: &Vector3<f64>) -> AlertLevel {
        bodies
            .iter()
            .filter_map(|b| a.body_alert(own, v, b, &CFG).map(|x| x.0))
            .max()
            .unwrap_or(AlertLevel::None)
    }

    #[test]
    fn labels_agree_with_the_alerter_on_sampled_headings() {
        let seen = check_labels(&Alerter::default(), false, 0x2545_f491_4f6c_dd1d, true);
        // every level occurs
        assert!(seen.iter().all(|&n| n > 1_000), "{seen:?}");
    }

    /// The same with every other body a UAV under well-clear cylinders
    /// (DO-365's shape, 600 m by 60 m), on all three kinds.
    #[test]
    fn labels_agree_with_the_alerter_under_well_clear_cylinders() {
        let a = Alerter::default().with_well_clear(crate::plan::Cylinder {
            horizontal: 600.0,
            vertical: 60.0,
        });
        let seen = check_labels(&a, true, 0x9e37_79b9_7f4a_7c15, false);
        assert!(seen.iter().all(|&n| n > 1_000), "{seen:?}");
    }

    /// Random scenes: every heading (and, unless `headings_only`,
    /// flight-path angle and speed) sampled away from a label's edge has
    /// the level the alerter gives that velocity; returns how many samples
    /// had each level.
    fn check_labels(a: &Alerter, uavs: bool, seed: u64, headings_only: bool) -> [usize; 4] {
        // 0.05° steps and 0.01 m/s
        let mut rng = crate::plan::body::TestRng(seed);
        let mut rnd = move || rng.next();
        let mut seen = [0usize; 4];
        let step = 0.05f64.to_radians();
        for _ in 0..150 {
            let o = own(40.0 + 60.0 * rnd(), rnd() * 6.0 - 3.0);
            let o = Own {
                state: UavState {
                    flight_path: if uavs { rnd() * 0.2 - 0.1 } else { 0.0 },
                    ..o.state
                },
                ..o
            };
            let bodies: Vec<PlainBody> = (0..1 + (rnd() * 6.0) as usize)
                .map(|i| {
                    let z = if uavs { 300.0 } else { 100.0 };
                    PlainBody {
                        is_uav: uavs && i % 2 == 0,
                        ..body(
                            [
                                rnd() * 6_000.0 - 3_000.0,
                                rnd() * 6_000.0 - 3_000.0,
                                rnd() * z - z / 2.0,
                            ],
                            [
                                rnd() * 60.0 - 30.0,
                                rnd() * 60.0 - 30.0,
                                if uavs { rnd() * 6.0 - 3.0 } else { 0.0 },
                            ],
                            50.0 + 150.0 * rnd(),
                        )
                    }
                })
                .collect();
            let (smin, smax) = (20.0, 120.0);
            let ab = alert_bands(&o, &bodies, &CFG, a, smin, smax);
            let mut check = |bands: &[LevelBand], x: f64, edge: f64, s: UavState| {
                let Some(b) = bands.iter().find(|b| b.lo <= x && x < b.hi) else {
                    panic!("{x} outside every band");
                };
                if x - b.lo < edge || b.hi - x < edge {
                    return;
                }
                let want = level_of(a, &o, &bodies, &s.velocity());
                assert_eq!(b.level, want, "at {x}: {bands:?}");
                seen[want.number() as usize] += 1;
            };
            // (kind, its labels, first sample, step, samples, the state there)
            type At = fn(UavState, f64) -> UavState;
            let kinds: [(&[LevelBand], f64, f64, usize, At); 3] = [
                (
                    &ab.heading.bands,
                    -std::f64::consts::PI,
                    step,
                    7200,
                    |s, x| UavState { heading: x, ..s },
                ),
                (
                    &ab.flight_path.bands,
                    -std::f64::consts::FRAC_PI_2,
                    step,
                    3600,
                    |s, x| UavState {
                        flight_path: x,
                        ..s
                    },
                ),
                (&ab.speed.bands, smin, 0.01, 10_000, |s, x| UavState {
                    speed: x,
                    ..s
                }),
            ];
            let n = if headings_only { 1 } else { 3 };
            for &(bands, start, dx, samples, at) in &kinds[..n] {
                for k in 0..samples {
                    let x = start + (k as f64 + 0.5) * dx;
                    check(bands, x, dx, at(o.state, x));
                }
            }
        }
        seen
    }

    #[test]
    fn recovery_bands_keep_the_volume_clear_longest() {
        // a UAV inside a closed ring of still obstacles: every heading
        // reaches the corrective level; the recovery bands are the
        // headings whose first contact with the corrective volume comes
        // latest, toward the one farther, larger obstacle
        let a = Alerter::default();
        let o = own(50.0, 0.0);
        let mut bodies = Vec::new();
        let dir = |k: usize| k as f64 * std::f64::consts::TAU / 12.0 + 0.1;
        for k in 0..12 {
            let (d, r) = if k == 4 {
                (1_900.0, 600.0)
            } else {
                (1_000.0, 290.0)
            };
            bodies.push(body([d * dir(k).cos(), d * dir(k).sin(), 0.0], [0.0; 3], r));
        }
        let ab = alert_bands(&o, &bodies, &CFG, &a, 20.0, 80.0);
        assert!(
            ab.heading
                .bands
                .iter()
                .all(|b| b.level >= AlertLevel::Corrective),
            "{:?}",
            ab.heading.bands
        );
        let (t, rec) = ab.heading.recovery.clone().expect("recovery bands");
        assert!(!rec.is_empty());
        // later than any near obstacle's head-on contact, (1 000 − 295)/50 s
        assert!(t > 14.1 && t < 55.0, "{t}");
        // between the near obstacles beside the far one
        for b in &rec {
            assert!(b.lo > dir(3) && b.hi < dir(5), "{rec:?}");
        }
        // brute force: the first contact of every heading, 0.05° apart,
        // comes no later than T* (to the bisection's resolution), and the
        // best sampled one within the sampling's
        let c = a.level_config(AlertLevel::Corrective, &CFG).unwrap();
        let first = |psi: f64| {
            let v = UavState {
                heading: psi,
                ..o.state
            }
            .velocity();
            bodies
                .iter()
                .filter_map(|b| crate::plan::conflict_time(&o, &v, b, c.inflate(), 1e9))
                .fold(f64::INFINITY, f64::min)
        };
        let best = (0..7200)
            .map(|k| first(-std::f64::consts::PI + k as f64 * 0.05f64.to_radians()))
            .fold(0.0, f64::max);
        assert!(
            best <= t + 55.0 / f64::from(1u32 << RECOVERY_STEPS) + 1e-9,
            "{best} > {t}"
        );
        assert!(best > t - 0.2, "{best} < {t}");
        for b in &rec {
            assert!(first(0.5 * (b.lo + b.hi)) >= t * (1.0 - 1e-9));
        }
    }

    #[test]
    fn inside_a_volume_every_value_has_its_level() {
        use std::f64::consts::FRAC_PI_2;
        let a = Alerter::default();
        let o = own(50.0, 0.0);
        // 60 m from a body whose R_p is 50 m: inside the preventive volume
        let bodies = [body([0.0, 60.0, 0.0], [0.0; 3], 45.0)];
        let ab = alert_bands(&o, &bodies, &CFG, &a, 20.0, 80.0);
        for k in [&ab.heading, &ab.flight_path, &ab.speed] {
            assert!(k.bands.iter().all(|b| b.level >= AlertLevel::Preventive));
        }
        // heading toward it reaches the warning level
        let toward = ab
            .heading
            .bands
            .iter()
            .find(|b| b.lo <= FRAC_PI_2 && FRAC_PI_2 < b.hi)
            .unwrap();
        assert_eq!(toward.level, AlertLevel::Warning);
    }
}
