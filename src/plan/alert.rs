//! Alert levels, DAIDALUS's alerter shape: three levels of increasing
//! severity — preventive, corrective, warning — each with a separation
//! volume and an alerting time. A UAV is at a level against a body when,
//! flying straight on at its current velocity against the body's constant
//! velocity, it would lose that level's separation within the level's
//! alerting time, or has lost it already.
//!
//! The separation volume of a level is a sphere of `volume_scale` × R_p
//! around the body, R_p = (both radii)(1 + margin) being the sphere the
//! guidance avoids: "would lose separation within T" is [`conflict_time`]
//! at that radius and horizon (the plan search's and the bands' conflict
//! test, so a band's label and a UAV's alert agree by construction), and
//! "has lost it" is the centres closer than that radius.
//!
//! Against another UAV a level may instead use a well-clear cylinder
//! between centres ([`AlertThreshold::well_clear`], [`Cylinder`]: DO-365's
//! horizontal and vertical thresholds; [`Alerter::with_well_clear`] gives
//! DAIDALUS's shape from one volume): "would lose separation within T" is
//! then [`Cylinder::entry_time`] within T and "has lost it" the centres
//! inside the cylinder. Obstacles keep their spheres. (DAIDALUS's
//! well-clear also counts a pair whose modified tau is under a time
//! threshold; here the volume is the cylinder alone, the verifier's loss
//! of separation, so an alert and a counted loss mean the same volume.)
//!
//! The levels are nested: a more severe level has a volume and an
//! alerting time no larger than the one before ([`Alerter::validate`]), so
//! a pair at one level is at every level below it, and the level is the
//! most severe one whose condition holds. The level is monotone in the
//! thresholds: a larger volume or a longer alerting time never lowers it
//! (unit-tested).
//!
//! Entry points: [`Alerter`] (with [`Alerter::default`], DAIDALUS's
//! DO-365 times), [`Alerter::body_alert`] (one body),
//! [`Alerter::alerts`] (every sensed body, and the overall level),
//! [`Alerter::level_config`] (the [`PlanConfig`] whose conflict test is a
//! level's, for the bands: [`super::alert_bands`]).

use nalgebra::Vector3;

use super::bands::Volumes;
use super::{Body, Cylinder, MAX_CYLINDER_SIZE, Own, PlanConfig, conflict_time};

/// An alert level, ordered by severity (`None < Preventive < Corrective <
/// Warning`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub enum AlertLevel {
    /// No alert.
    #[default]
    None,
    /// Level 1: separation may be lost later; no manoeuvre needed yet.
    Preventive,
    /// Level 2: separation is predicted to be lost; a manoeuvre is needed.
    Corrective,
    /// Level 3: separation is predicted to be lost soon; manoeuvre now.
    Warning,
}

impl AlertLevel {
    /// The three alerting levels, least severe first.
    pub const ALERTS: [AlertLevel; 3] = [
        AlertLevel::Preventive,
        AlertLevel::Corrective,
        AlertLevel::Warning,
    ];

    /// Its name in reports (`none`, `preventive`, `corrective`, `warning`).
    pub fn name(self) -> &'static str {
        match self {
            AlertLevel::None => "none",
            AlertLevel::Preventive => "preventive",
            AlertLevel::Corrective => "corrective",
            AlertLevel::Warning => "warning",
        }
    }

    /// 0 for none, 1–3 for the alerting levels.
    pub fn number(self) -> u8 {
        self as u8
    }
}

/// One level's thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlertThreshold {
    /// The separation volume's radius, a multiple of R_p (> 0).
    pub volume_scale: f64,
    /// Alerting time, s (finite, ≥ 0): the level holds when separation
    /// would be lost within it.
    pub alerting_time: f64,
    /// The level's volume against another UAV, when set: a well-clear
    /// cylinder between centres instead of the sphere (set on every
    /// level or on none).
    pub well_clear: Option<Cylinder>,
}

impl AlertThreshold {
    /// The well-clear cylinder this level judges `body` by: the level's,
    /// against another UAV ([`Body::is_aircraft`]); `None` for a sphere.
    pub fn cylinder_for(&self, body: &impl Body) -> Option<Cylinder> {
        self.well_clear.filter(|_| body.is_aircraft())
    }

    /// `body`, at `los` from the UAV, is inside this level's volume
    /// (`rp`: the guidance's R_p for the pair): separation is lost.
    pub(super) fn inside(&self, body: &impl Body, los: &Vector3<f64>, rp: f64) -> bool {
        match self.cylinder_for(body) {
            Some(c) => c.contains(los),
            None => {
                let r = rp * self.volume_scale;
                los.norm_squared() < r * r
            }
        }
    }
}

/// The three levels' thresholds. The default is DAIDALUS's DO-365 alerter
/// carried over to spheres: alerting times of 55 s (preventive and
/// corrective) and 25 s (warning); the corrective and warning volumes are
/// R_p (the sphere the guidance avoids), the preventive one 1.5 R_p (as
/// DO-365's preventive volume is 700 ft against the corrective 450 ft
/// vertically).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Alerter {
    /// Level 1.
    pub preventive: AlertThreshold,
    /// Level 2.
    pub corrective: AlertThreshold,
    /// Level 3.
    pub warning: AlertThreshold,
}

impl Default for Alerter {
    fn default() -> Self {
        Alerter {
            preventive: AlertThreshold {
                volume_scale: 1.5,
                alerting_time: 55.0,
                well_clear: None,
            },
            corrective: AlertThreshold {
                volume_scale: 1.0,
                alerting_time: 55.0,
                well_clear: None,
            },
            warning: AlertThreshold {
                volume_scale: 1.0,
                alerting_time: 25.0,
                well_clear: None,
            },
        }
    }
}

/// A body's alert.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyAlert {
    /// Its index among the bodies given.
    pub index: usize,
    /// The level (never `None` in [`Alerter::alerts`]'s list).
    pub level: AlertLevel,
    /// Time until that level's separation is lost, s (0: lost already).
    pub time_to_loss: f64,
}

/// An [`Alerter`] that cannot be used: the field (`preventive.volume_scale`,
/// `warning.alerting_time`, …) and why.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AlerterError {
    /// A value out of its range.
    #[error("alerter: {field} = {value} must be {expected}")]
    OutOfRange {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// Its range.
        expected: &'static str,
    },
    /// A more severe level with a larger threshold than the level before.
    #[error(
        "alerter: {field} = {value} must not exceed {before} = {before_value}: \
         a more severe level's volume and alerting time are no larger"
    )]
    OutOfOrder {
        /// The more severe level's field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The less severe level's field.
        before: &'static str,
        /// Its value.
        before_value: f64,
    },
    /// A well-clear volume on some levels but not all.
    #[error(
        "alerter: {field} is not set while {other} is: the well-clear volume is every \
         level's or none's"
    )]
    WellClearOnSome {
        /// A level without it.
        field: &'static str,
        /// A level with it.
        other: &'static str,
    },
}

/// DO-365's preventive vertical threshold over the corrective one (700 ft
/// against 450 ft; the horizontal ones are equal).
pub const PREVENTIVE_VERTICAL_RATIO: f64 = 700.0 / 450.0;

/// Alerting times beyond this (s, about 11.6 days) are refused: a
/// mistyped unit, not a look-ahead.
pub const MAX_ALERTING_TIME: f64 = 1.0e6;

impl Alerter {
    /// The levels' thresholds, least severe first, with their names.
    pub fn levels(&self) -> [(AlertLevel, AlertThreshold); 3] {
        [
            (AlertLevel::Preventive, self.preventive),
            (AlertLevel::Corrective, self.corrective),
            (AlertLevel::Warning, self.warning),
        ]
    }

    /// DAIDALUS's DO-365 shape against UAVs with `volume` the corrective
    /// and warning levels' well-clear cylinder: the preventive level's is
    /// as wide and [`PREVENTIVE_VERTICAL_RATIO`] times as tall; the
    /// alerting times and the spheres (for obstacles) are `self`'s.
    pub fn with_well_clear(self, volume: Cylinder) -> Self {
        let tall = Cylinder {
            vertical: volume.vertical * PREVENTIVE_VERTICAL_RATIO,
            ..volume
        };
        let mut a = self;
        a.preventive.well_clear = Some(tall);
        a.corrective.well_clear = Some(volume);
        a.warning.well_clear = Some(volume);
        a
    }

    /// Checks every threshold's range and that the levels are nested.
    pub fn validate(&self) -> Result<(), AlerterError> {
        const SCALE: [&str; 3] = [
            "preventive.volume_scale",
            "corrective.volume_scale",
            "warning.volume_scale",
        ];
        const TIME: [&str; 3] = [
            "preventive.alerting_time",
            "corrective.alerting_time",
            "warning.alerting_time",
        ];
        let levels = self.levels();
        for (k, (_, t)) in levels.iter().enumerate() {
            if !(t.volume_scale.is_finite() && t.volume_scale > 0.0 && t.volume_scale <= 100.0) {
                return Err(AlerterError::OutOfRange {
                    field: SCALE[k],
                    value: t.volume_scale,
                    expected: "in (0, 100]",
                });
            }
            if !(t.alerting_time.is_finite()
                && (0.0..=MAX_ALERTING_TIME).contains(&t.alerting_time))
            {
                return Err(AlerterError::OutOfRange {
                    field: TIME[k],
                    value: t.alerting_time,
                    expected: "in [0, 1e6] s",
                });
            }
        }
        const WELL_CLEAR: [[&str; 2]; 3] = [
            [
                "preventive.well_clear.horizontal",
                "preventive.well_clear.vertical",
            ],
            [
                "corrective.well_clear.horizontal",
                "corrective.well_clear.vertical",
            ],
            [
                "warning.well_clear.horizontal",
                "warning.well_clear.vertical",
            ],
        ];
        const LEVEL_WELL_CLEAR: [&str; 3] = [
            "preventive.well_clear",
            "corrective.well_clear",
            "warning.well_clear",
        ];
        let with = levels.iter().position(|(_, t)| t.well_clear.is_some());
        for (k, (_, t)) in levels.iter().enumerate() {
            match (t.well_clear, with) {
                (None, Some(j)) => {
                    return Err(AlerterError::WellClearOnSome {
                        field: LEVEL_WELL_CLEAR[k],
                        other: LEVEL_WELL_CLEAR[j],
                    });
                }
                (Some(c), _) => {
                    for (i, x) in [c.horizontal, c.vertical].into_iter().enumerate() {
                        if !(x.is_finite() && x > 0.0 && x <= MAX_CYLINDER_SIZE) {
                            return Err(AlerterError::OutOfRange {
                                field: WELL_CLEAR[k][i],
                                value: x,
                                expected: "in (0, 1e5] m",
                            });
                        }
                    }
                }
                (None, None) => {}
            }
        }
        for k in 1..3 {
            let (a, b) = (levels[k - 1].1, levels[k].1);
            if let (Some(ca), Some(cb)) = (a.well_clear, b.well_clear) {
                let pairs = [(cb.horizontal, ca.horizontal), (cb.vertical, ca.vertical)];
                for (i, (x, before)) in pairs.into_iter().enumerate() {
                    if x > before {
                        return Err(AlerterError::OutOfOrder {
                            field: WELL_CLEAR[k][i],
                            value: x,
                            before: WELL_CLEAR[k - 1][i],
                            before_value: before,
                        });
                    }
                }
            }
            if b.volume_scale > a.volume_scale {
                return Err(AlerterError::OutOfOrder {
                    field: SCALE[k],
                    value: b.volume_scale,
                    before: SCALE[k - 1],
                    before_value: a.volume_scale,
                });
            }
            if b.alerting_time > a.alerting_time {
                return Err(AlerterError::OutOfOrder {
                    field: TIME[k],
                    value: b.alerting_time,
                    before: TIME[k - 1],
                    before_value: a.alerting_time,
                });
            }
        }
        Ok(())
    }

    /// A level's thresholds (`None` for [`AlertLevel::None`]).
    pub fn threshold(&self, level: AlertLevel) -> Option<AlertThreshold> {
        match level {
            AlertLevel::None => None,
            AlertLevel::Preventive => Some(self.preventive),
            AlertLevel::Corrective => Some(self.corrective),
            AlertLevel::Warning => Some(self.warning),
        }
    }

    /// The plan configuration whose conflict test is `level`'s condition
    /// for a velocity against a sphere: radius `volume_scale` × R_p,
    /// horizon the alerting time (the other fields of `cfg` kept). `None`
    /// for [`AlertLevel::None`]. (Against UAVs under a well-clear volume
    /// the condition is the cylinder's: [`Alerter::body_alert`].)
    pub fn level_config(&self, level: AlertLevel, cfg: &PlanConfig) -> Option<PlanConfig> {
        let t = self.threshold(level)?;
        Some(PlanConfig {
            margin: cfg.inflate() * t.volume_scale - 1.0,
            horizon: t.alerting_time,
            ..*cfg
        })
    }

    /// The bands' volumes whose conflict test is `level`'s condition: the
    /// spheres of [`Alerter::level_config`] and the level's cylinder.
    pub(super) fn level_volumes(&self, level: AlertLevel, cfg: &PlanConfig) -> Option<Volumes> {
        let c = self.level_config(level, cfg)?;
        Some(Volumes {
            well_clear: self.threshold(level)?.well_clear,
            ..Volumes::spheres(&c)
        })
    }

    /// The level `own` flying `velocity` is at against `body`, with the
    /// time until that level's separation is lost (`None` below
    /// preventive).
    pub fn body_alert(
        &self,
        own: &Own,
        velocity: &Vector3<f64>,
        body: &impl Body,
        cfg: &PlanConfig,
    ) -> Option<(AlertLevel, f64)> {
        let rp = (body.radius() + own.radius) * cfg.inflate();
        let los = body.position() - own.state.position;
        let rel = velocity - body.velocity();
        let holds = |t: &AlertThreshold| -> Option<f64> {
            if let Some(c) = t.cylinder_for(body) {
                // (0 inside the cylinder)
                return c.entry_time(&los, &rel, t.alerting_time);
            }
            if t.inside(body, &los, rp) {
                return Some(0.0);
            }
            conflict_time(
                own,
                velocity,
                body,
                cfg.inflate() * t.volume_scale,
                t.alerting_time,
            )
            .map(|s| s.max(0.0))
        };
        // the levels are nested: most pairs fail the first, widest test
        let first = holds(&self.preventive)?;
        if let Some(s) = holds(&self.corrective) {
            if let Some(w) = holds(&self.warning) {
                return Some((AlertLevel::Warning, w));
            }
            return Some((AlertLevel::Corrective, s));
        }
        Some((AlertLevel::Preventive, first))
    }

    /// Every body `own` (flying its current velocity) is alerted against,
    /// in the bodies' order, into `out` (cleared first); returns the
    /// overall level, the most severe.
    pub fn alerts<B: Body>(
        &self,
        own: &Own,
        bodies: &[B],
        cfg: &PlanConfig,
        out: &mut Vec<BodyAlert>,
    ) -> AlertLevel {
        out.clear();
        let v = own.state.velocity();
        let mut overall = AlertLevel::None;
        for (index, body) in bodies.iter().enumerate() {
            if let Some((level, time_to_loss)) = self.body_alert(own, &v, body, cfg) {
                overall = overall.max(level);
                out.push(BodyAlert {
                    index,
                    level,
                    time_to_loss,
                });
            }
        }
        overall
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::plan::PlainBody;

    fn own(speed: f64) -> Own {
        Own::for_test_angles(speed, 0.0, 0.0)
    }

    fn body(x: f64, y: f64, vx: f64) -> PlainBody {
        PlainBody {
            id: 1,
            position: Vector3::new(x, y, 0.0),
            velocity: Vector3::new(vx, 0.0, 0.0),
            radius: 45.0,
            is_uav: false,
            intent: None,
        }
    }

    const CFG: PlanConfig = PlanConfig {
        margin: 0.0,
        horizon: 60.0,
        convergence_tolerance: 0.001,
    };

    #[test]
    fn a_head_on_body_raises_the_levels_in_turn() {
        // R_p = 50 m; closing at 100 m/s: the preventive volume (75 m) is
        // entered at (d − 75)/100 s, the corrective one at (d − 50)/100
        let a = Alerter::default();
        let o = own(100.0);
        let v = o.state.velocity();
        let level = |d: f64| a.body_alert(&o, &v, &body(d, 0.0, 0.0), &CFG);
        assert_eq!(level(5_600.0), None);
        let (l, t) = level(5_560.0).unwrap();
        assert_eq!(l, AlertLevel::Preventive);
        assert!((t - 54.85).abs() < 1e-9, "{t}");
        let (l, t) = level(5_540.0).unwrap();
        assert_eq!(l, AlertLevel::Corrective);
        assert!((t - 54.9).abs() < 1e-9, "{t}");
        let (l, t) = level(2_500.0).unwrap();
        assert_eq!(l, AlertLevel::Warning);
        assert!((t - 24.5).abs() < 1e-9, "{t}");
        // inside R_p: lost, whatever the velocity
        assert_eq!(level(40.0), Some((AlertLevel::Warning, 0.0)));
        let away = a.body_alert(&o, &-v, &body(40.0, 0.0, 0.0), &CFG);
        assert_eq!(away, Some((AlertLevel::Warning, 0.0)));
        // passing 60 m abeam: inside the preventive volume's cone only
        let (l, _) = a
            .body_alert(&o, &v, &body(1_000.0, 60.0, 0.0), &CFG)
            .unwrap();
        assert_eq!(l, AlertLevel::Preventive);
    }

    #[test]
    fn levels_are_monotone_in_the_thresholds() {
        // random encounters; every threshold grown in turn (keeping the
        // levels nested) never lowers the level
        let mut rng = crate::plan::body::TestRng(0x9e37_79b9_7f4a_7c15_u64);
        let mut rnd = move || rng.next();
        let mut raised = 0;
        for _ in 0..20_000 {
            // bodies mostly coming toward the UAV, so that many are near
            // a threshold
            let position = Vector3::new(
                rnd() * 8_000.0 - 4_000.0,
                rnd() * 8_000.0 - 4_000.0,
                rnd() * 400.0 - 200.0,
            );
            let b = PlainBody {
                id: 1,
                position,
                velocity: -position.normalize() * 60.0 * rnd()
                    + Vector3::new(rnd() * 40.0 - 20.0, rnd() * 40.0 - 20.0, 0.0),
                radius: 20.0 + 80.0 * rnd(),
                is_uav: false,
                intent: None,
            };
            let o = own(50.0 + 100.0 * rnd());
            let v = o.state.velocity();
            // every other encounter a UAV under well-clear cylinders
            let cylinders = rnd() < 0.5;
            let b = PlainBody {
                is_uav: cylinders,
                ..b
            };
            let base = if cylinders {
                Alerter::default().with_well_clear(Cylinder {
                    horizontal: 200.0 + 1_500.0 * rnd(),
                    vertical: 30.0 + 150.0 * rnd(),
                })
            } else {
                Alerter::default()
            };
            let l0 = base.body_alert(&o, &v, &b, &CFG).map(|x| x.0);
            let grow = 1.0 + rnd();
            let mut bigger = [base; 6];
            bigger[0].preventive.volume_scale *= grow;
            bigger[1].preventive.alerting_time *= grow;
            bigger[2].corrective.volume_scale = bigger[2].preventive.volume_scale;
            bigger[3].corrective.alerting_time *= grow;
            bigger[3].preventive.alerting_time *= grow;
            bigger[4].warning.alerting_time = bigger[4].corrective.alerting_time;
            bigger[5].warning.volume_scale *= grow;
            bigger[5].corrective.volume_scale *= grow;
            bigger[5].preventive.volume_scale *= grow;
            if cylinders {
                // the cylinders' sizes instead of the spheres'
                let g = |c: Option<Cylinder>, h: f64, v: f64| {
                    c.map(|c| Cylinder {
                        horizontal: c.horizontal * h,
                        vertical: c.vertical * v,
                    })
                };
                bigger[0].preventive.well_clear = g(base.preventive.well_clear, grow, 1.0);
                bigger[2].preventive.well_clear = g(base.preventive.well_clear, 1.0, grow);
                bigger[5].preventive.well_clear = g(base.preventive.well_clear, grow, grow);
                bigger[5].corrective.well_clear = g(base.corrective.well_clear, grow, grow);
                bigger[5].warning.well_clear = g(base.warning.well_clear, grow, grow);
            }
            for a in bigger {
                assert_eq!(a.validate(), Ok(()));
                let l = a.body_alert(&o, &v, &b, &CFG).map(|x| x.0);
                assert!(l >= l0, "{a:?}: {l:?} < {l0:?} for {b:?}");
                raised += usize::from(l > l0);
            }
        }
        // not vacuous: a raise needs an encounter between a threshold and
        // its grown value (about 600 of the 120 000 checks)
        assert!(raised > 100, "{raised}");
    }

    #[test]
    fn the_overall_level_is_the_most_severe() {
        let a = Alerter::default();
        let o = own(100.0);
        let bodies = [
            body(5_560.0, 0.0, 0.0),
            body(9_000.0, 0.0, 0.0),
            body(2_500.0, 0.0, 0.0),
        ];
        let mut out = Vec::new();
        assert_eq!(a.alerts(&o, &bodies, &CFG, &mut out), AlertLevel::Warning);
        let got: Vec<_> = out.iter().map(|b| (b.index, b.level)).collect();
        assert_eq!(got, [(0, AlertLevel::Preventive), (2, AlertLevel::Warning)]);
    }

    #[test]
    fn a_level_is_its_plan_config_s_conflict() {
        // the corrective level's condition outside the volume is
        // conflict_time under level_config: what the bands label with
        let a = Alerter::default();
        let o = own(100.0);
        let c = a.level_config(AlertLevel::Corrective, &CFG).unwrap();
        assert!((c.inflate() - 1.0).abs() < 1e-12 && c.horizon == 55.0);
        let p = a.level_config(AlertLevel::Preventive, &CFG).unwrap();
        assert!((p.inflate() - 1.5).abs() < 1e-12);
        assert_eq!(a.level_config(AlertLevel::None, &CFG), None);
        for d in [2_000.0, 5_540.0, 5_560.0] {
            let b = body(d, 0.0, 0.0);
            let v = o.state.velocity();
            let level = a.body_alert(&o, &v, &b, &CFG).map(|x| x.0);
            let corrective = conflict_time(&o, &v, &b, c.inflate(), c.horizon).is_some();
            assert_eq!(corrective, level >= Some(AlertLevel::Corrective), "{d}");
        }
    }

    #[test]
    fn bad_thresholds_are_named() {
        let ok = Alerter::default();
        assert_eq!(ok.validate(), Ok(()));
        let field = |a: Alerter| match a.validate() {
            Err(AlerterError::OutOfRange { field, .. }) => ("range", field),
            Err(AlerterError::OutOfOrder { field, .. }) => ("order", field),
            Err(AlerterError::WellClearOnSome { field, .. }) => ("some", field),
            Ok(()) => ("ok", ""),
        };
        let mut a = ok;
        a.warning.alerting_time = -1.0;
        assert_eq!(field(a), ("range", "warning.alerting_time"));
        let mut a = ok;
        a.preventive.volume_scale = f64::NAN;
        assert_eq!(field(a), ("range", "preventive.volume_scale"));
        let mut a = ok;
        a.corrective.alerting_time = f64::INFINITY;
        assert_eq!(field(a), ("range", "corrective.alerting_time"));
        let mut a = ok;
        a.warning.alerting_time = 60.0;
        assert_eq!(field(a), ("order", "warning.alerting_time"));
        let mut a = ok;
        a.corrective.volume_scale = 2.0;
        assert_eq!(field(a), ("order", "corrective.volume_scale"));
        // the well-clear cylinders
        let wc = ok.with_well_clear(WC);
        assert_eq!(wc.validate(), Ok(()));
        let mut a = wc;
        a.corrective.well_clear = None;
        assert_eq!(field(a), ("some", "corrective.well_clear"));
        let mut a = ok;
        a.warning.well_clear = Some(WC);
        assert_eq!(field(a), ("some", "preventive.well_clear"));
        for (v, _) in [(0.0, 0), (-1.0, 0), (f64::NAN, 0), (1.0e5 + 1.0, 0)] {
            let mut a = wc;
            a.warning.well_clear = Some(Cylinder {
                horizontal: v,
                ..WC
            });
            assert_eq!(field(a), ("range", "warning.well_clear.horizontal"), "{v}");
            let mut a = wc;
            a.preventive.well_clear = Some(Cylinder { vertical: v, ..WC });
            assert_eq!(field(a), ("range", "preventive.well_clear.vertical"), "{v}");
        }
        let mut a = wc;
        a.warning.well_clear = Some(Cylinder {
            horizontal: WC.horizontal + 1.0,
            ..WC
        });
        assert_eq!(field(a), ("order", "warning.well_clear.horizontal"));
        let mut a = wc;
        a.corrective.well_clear = Some(Cylinder {
            vertical: WC.vertical * 1.6,
            ..WC
        });
        assert_eq!(field(a), ("order", "corrective.well_clear.vertical"));
    }

    /// DO-365's well-clear, 4 000 ft by 450 ft.
    const WC: Cylinder = Cylinder {
        horizontal: 1219.2,
        vertical: 137.16,
    };

    fn uav(p: [f64; 3], v: [f64; 3]) -> PlainBody {
        PlainBody {
            id: 2,
            position: Vector3::from(p),
            velocity: Vector3::from(v),
            radius: 5.0,
            is_uav: true,
            intent: None,
        }
    }

    #[test]
    fn a_uav_is_alerted_against_by_the_well_clear_cylinders() {
        // closing at 100 m/s with the other UAV 100 m above: the
        // cylinders are entered (horizontally) at (d − 1 219.2)/100 s
        let a = Alerter::default().with_well_clear(WC);
        let o = own(100.0);
        let v = o.state.velocity();
        let at = |d: f64, dz: f64| a.body_alert(&o, &v, &uav([d, 0.0, dz], [0.0; 3]), &CFG);
        let (l, t) = at(6_000.0, 100.0).unwrap();
        assert_eq!(l, AlertLevel::Corrective);
        assert!((t - 47.808).abs() < 1e-9, "{t}");
        assert_eq!(at(6_800.0, 100.0), None);
        let (l, t) = at(3_500.0, 100.0).unwrap();
        assert_eq!(l, AlertLevel::Warning);
        assert!((t - 22.808).abs() < 1e-9, "{t}");
        // 180 m above: only the preventive cylinder (213.4 m tall) holds
        let (l, t) = at(3_500.0, 180.0).unwrap();
        assert_eq!(l, AlertLevel::Preventive);
        assert!((t - 22.808).abs() < 1e-9, "{t}");
        // 250 m above: none, although the spheres would alert far sooner
        // (R_p is 10 m here, so they do not: the cylinder is what counts)
        assert_eq!(at(3_500.0, 250.0), None);
        // inside the cylinder: lost, whatever the velocity
        assert_eq!(at(1_000.0, 100.0), Some((AlertLevel::Warning, 0.0)));
        let away = a.body_alert(&o, &-v, &uav([1_000.0, 0.0, 100.0], [0.0; 3]), &CFG);
        assert_eq!(away, Some((AlertLevel::Warning, 0.0)));
        // an obstacle keeps its sphere: the head-on case of the spheres
        let (l, t) = a
            .body_alert(&o, &v, &body(5_560.0, 0.0, 0.0), &CFG)
            .unwrap();
        assert_eq!(l, AlertLevel::Preventive);
        assert!((t - 54.85).abs() < 1e-9, "{t}");
    }
}
