//! The alert levels of a run ([`crate::sim::Alert`], written each step
//! when the scene sets an alerter), kept per UAV and body: when each level
//! was first reached and how long the pair spent at it.

use std::collections::HashMap;

use bevy_ecs::prelude::*;
use serde::Serialize;

use super::tidy_time;
use crate::plan::{AlertLevel, Alerter};
use crate::sim::Alert;

/// One value per alerting level.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PerLevel<T> {
    /// Level 1.
    pub preventive: T,
    /// Level 2.
    pub corrective: T,
    /// Level 3.
    pub warning: T,
}

impl<T> PerLevel<T> {
    /// The value of an alerting level (`None` has none).
    pub fn get_mut(&mut self, level: AlertLevel) -> Option<&mut T> {
        match level {
            AlertLevel::None => None,
            AlertLevel::Preventive => Some(&mut self.preventive),
            AlertLevel::Corrective => Some(&mut self.corrective),
            AlertLevel::Warning => Some(&mut self.warning),
        }
    }
}

/// A UAV's alerts against one body over the run, in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlertSummary {
    /// The UAV (whose view this is).
    pub uav: String,
    /// The body.
    pub other: String,
    /// The most severe level reached.
    pub max_level: &'static str,
    /// When each level was first reached, s (`null`: never).
    pub first_s: PerLevel<Option<f64>>,
    /// Time spent at each level (exactly that level), s.
    pub time_s: PerLevel<f64>,
}

/// An alerter as applied (dimensionless volumes, seconds).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AlerterSettings {
    /// Each level's volume, a multiple of R_p.
    pub volume_scale: PerLevel<f64>,
    /// Each level's alerting time, s.
    pub alerting_time_s: PerLevel<f64>,
    /// Each level's well-clear cylinder against UAVs, m (`null`: spheres
    /// against UAVs too).
    pub well_clear_m: Option<PerLevel<CylinderM>>,
}

/// A well-clear cylinder as reported, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CylinderM {
    /// Its radius, m.
    pub horizontal_m: f64,
    /// Its half-height, m.
    pub vertical_m: f64,
}

impl CylinderM {
    fn of(c: crate::plan::Cylinder) -> Self {
        CylinderM {
            horizontal_m: c.horizontal,
            vertical_m: c.vertical,
        }
    }
}

impl AlerterSettings {
    /// The settings of `a`.
    pub fn of(a: &Alerter) -> Self {
        AlerterSettings {
            volume_scale: PerLevel {
                preventive: a.preventive.volume_scale,
                corrective: a.corrective.volume_scale,
                warning: a.warning.volume_scale,
            },
            alerting_time_s: PerLevel {
                preventive: a.preventive.alerting_time,
                corrective: a.corrective.alerting_time,
                warning: a.warning.alerting_time,
            },
            // (every level has one or none: Alerter::validate)
            well_clear_m: match [a.preventive, a.corrective, a.warning].map(|t| t.well_clear) {
                [Some(p), Some(c), Some(w)] => Some(PerLevel {
                    preventive: CylinderM::of(p),
                    corrective: CylinderM::of(c),
                    warning: CylinderM::of(w),
                }),
                _ => None,
            },
        }
    }
}

/// One pair's record: first times and steps at each level.
#[derive(Default)]
struct Pair {
    first: PerLevel<Option<f64>>,
    steps: PerLevel<u64>,
    max: AlertLevel,
}

/// The run's alert record, filled step by step.
#[derive(Default)]
pub(super) struct AlertLog {
    pairs: HashMap<(Entity, Entity), usize>,
    list: Vec<((Entity, Entity), Pair)>,
}

impl AlertLog {
    /// The alerts of the step that started at `t` (s), of `uavs`.
    pub fn observe(&mut self, world: &World, uavs: &[(String, Entity)], t: f64) {
        for (_, e) in uavs {
            let Some(a) = world.get::<Alert>(*e) else {
                continue;
            };
            for b in &a.against {
                let key = (*e, b.entity);
                let k = *self.pairs.entry(key).or_insert_with(|| {
                    self.list.push((key, Pair::default()));
                    self.list.len() - 1
                });
                let p = &mut self.list[k].1;
                p.max = p.max.max(b.level);
                if let Some(f) = p.first.get_mut(b.level) {
                    f.get_or_insert(tidy_time(t));
                }
                if let Some(s) = p.steps.get_mut(b.level) {
                    *s += 1;
                }
            }
        }
    }

    /// The pairs in the order their first alert came, named; time per
    /// level from steps of `dt` s.
    pub fn summaries(&self, name: impl Fn(&Entity) -> String, dt: f64) -> Vec<AlertSummary> {
        self.list
            .iter()
            .map(|((u, o), p)| {
                AlertSummary {
                    uav: name(u),
                    other: name(o),
                    max_level: p.max.name(),
                    // a lower level is reached first, or with the higher
                    first_s: PerLevel {
                        preventive: [p.first.preventive, p.first.corrective, p.first.warning]
                            .into_iter()
                            .flatten()
                            .reduce(f64::min),
                        corrective: [p.first.corrective, p.first.warning]
                            .into_iter()
                            .flatten()
                            .reduce(f64::min),
                        warning: p.first.warning,
                    },
                    time_s: PerLevel {
                        preventive: tidy_time(p.steps.preventive as f64 * dt),
                        corrective: tidy_time(p.steps.corrective as f64 * dt),
                        warning: tidy_time(p.steps.warning as f64 * dt),
                    },
                }
            })
            .collect()
    }
}
