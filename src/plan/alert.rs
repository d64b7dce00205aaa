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

use super::{Body, Own, PlanConfig, conflict_time};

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
            },
            corrective: AlertThreshold {
                volume_scale: 1.0,
                alerting_time: 55.0,
            },
            warning: AlertThreshold {
                volume_scale: 1.0,
                alerting_time: 25.0,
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
}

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
        for k in 1..3 {
            let (a, b) = (levels[k - 1].1, levels[k].1);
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

    /// The plan configuration whose conflict test is `level`'s condition
    /// for a velocity: radius `volume_scale` × R_p, horizon the alerting
    /// time (the other fields of `cfg` kept). `None` for
    /// [`AlertLevel::None`].
    pub fn level_config(&self, level: AlertLevel, cfg: &PlanConfig) -> Option<PlanConfig> {
        let t = match level {
            AlertLevel::None => return None,
            AlertLevel::Preventive => self.preventive,
            AlertLevel::Corrective => self.corrective,
            AlertLevel::Warning => self.warning,
        };
        Some(PlanConfig {
            margin: cfg.inflate() * t.volume_scale - 1.0,
            horizon: t.alerting_time,
            ..*cfg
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
        let d2 = (body.position() - own.state.position).norm_squared();
        let holds = |t: &AlertThreshold| -> Option<f64> {
            let r = rp * t.volume_scale;
            if d2 < r * r {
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
    use crate::guidance::{OverloadLimit, UavState};
    use crate::plan::PlainBody;

    fn own(speed: f64) -> Own {
        let state = UavState {
            position: Vector3::zeros(),
            speed,
            heading: 0.0,
            flight_path: 0.0,
        };
        Own {
            id: 0,
            velocity: state.velocity(),
            state,
            radius: 5.0,
            limit: OverloadLimit::new(5.0),
            maneuver: None,
        }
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
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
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
            let base = Alerter::default();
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
    }
}
