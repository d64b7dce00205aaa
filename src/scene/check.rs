//! The checks of single values and single bodies of a scene file, each
//! refusal a [`SceneError::Invalid`] naming the file, the entity and the
//! field: shared by the scene's validation (`validate.rs`) and by its timed
//! events, whose bodies are checked as listed ones are.

use glam::DVec3;

use super::{GainSpec, MAX_NAME_BYTES, MAX_WAYPOINTS, ObstacleSpec, SceneError, UavSpec};
use crate::sim::limits::{
    MAX_COORDINATE, MAX_OVERLOAD_G, MAX_SPEED, MAX_SPEED_RATE, MIN_UAV_SPEED,
};
use crate::sim::{Flight, GainPolicy, Obstacle, ObstacleBundle, Uav, UavBundle};

/// What a listed UAV takes when it leaves a field out: the scene's
/// guidance defaults.
pub(super) struct UavDefaults {
    /// The guidance section's gain, if any.
    pub gain: Option<GainSpec>,
    /// Maximum overload, g.
    pub overload: f64,
    /// The guidance section's largest deliberate speed rate, m/s², if any.
    pub speed_rate: Option<f64>,
    /// The time step, s (a sensor's latency is whole steps of it).
    pub dt: f64,
}

/// The checks, for the file `path`.
#[derive(Clone, Copy)]
pub(super) struct Check<'a> {
    pub path: &'a str,
}

impl Check<'_> {
    pub fn bad(&self, entity: &str, field: &'static str, message: String) -> SceneError {
        SceneError::Invalid {
            path: self.path.to_string(),
            entity: entity.to_string(),
            field,
            message,
        }
    }

    pub fn positive(&self, entity: &str, field: &'static str, v: f64) -> Result<f64, SceneError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.bad(
                entity,
                field,
                format!("must be a finite number > 0, got {v:?}"),
            ))
        }
    }

    /// A finite number > 0 and at most `max` (the physical ranges of
    /// `sim::limits`: finite values that overflow in flight are refused).
    pub fn bounded(
        &self,
        entity: &str,
        field: &'static str,
        v: f64,
        max: f64,
    ) -> Result<f64, SceneError> {
        if v.is_finite() && v > 0.0 && v <= max {
            Ok(v)
        } else {
            Err(self.bad(
                entity,
                field,
                format!("must be a finite number in (0, {max}], got {v:?}"),
            ))
        }
    }

    /// A UAV's speed: in [MIN_UAV_SPEED, MAX_SPEED] (its turn rates divide
    /// by it).
    pub fn uav_speed(&self, entity: &str, v: f64) -> Result<f64, SceneError> {
        if v.is_finite() && (MIN_UAV_SPEED..=MAX_SPEED).contains(&v) {
            Ok(v)
        } else {
            Err(self.bad(
                entity,
                "speed_mps",
                format!("must be a finite number in [{MIN_UAV_SPEED}, {MAX_SPEED}], got {v:?}"),
            ))
        }
    }

    pub fn finite3(
        &self,
        entity: &str,
        field: &'static str,
        v: (f64, f64, f64),
    ) -> Result<DVec3, SceneError> {
        let d = DVec3::new(v.0, v.1, v.2);
        if d.is_finite() && d.abs().max_element() <= MAX_COORDINATE {
            Ok(d)
        } else {
            Err(self.bad(
                entity,
                field,
                format!("must be finite, each coordinate within {MAX_COORDINATE} m, got {v:?}"),
            ))
        }
    }

    /// The gain policy of `spec`, else the scene's default, else
    /// `FromBounds(0.5)`.
    pub fn gain_of(
        &self,
        entity: &str,
        spec: Option<GainSpec>,
        defaults: &UavDefaults,
    ) -> Result<GainPolicy, SceneError> {
        match spec.or(defaults.gain).unwrap_or(GainSpec::FromBounds(0.5)) {
            GainSpec::Fixed(n) if n.is_finite() && n > crate::guidance::GAIN_LOWER_BOUND => {
                Ok(GainPolicy::Fixed(n))
            }
            GainSpec::Fixed(n) => Err(self.bad(
                entity,
                "gain",
                format!(
                    "N = {n} must be a finite number > {}",
                    crate::guidance::GAIN_LOWER_BOUND
                ),
            )),
            GainSpec::FromBounds(x) if (0.0..=1.0).contains(&x) => {
                Ok(GainPolicy::FromBounds { fraction: x })
            }
            GainSpec::FromBounds(x) => {
                Err(self.bad(entity, "gain", format!("fraction {x} must be in [0, 1]")))
            }
        }
    }

    /// Names become file names (encoded, `report::plots::file_stem`) and
    /// CSV fields (quoted): any text but control characters, short enough
    /// that an encoded name fits a file name.
    pub fn name_ok(&self, name: &str) -> Result<(), SceneError> {
        if name.is_empty() || name.len() > MAX_NAME_BYTES || name.chars().any(char::is_control) {
            Err(self.bad(
                name,
                "name",
                format!(
                    "must be 1 to {MAX_NAME_BYTES} bytes without control characters, got {name:?}"
                ),
            ))
        } else {
            Ok(())
        }
    }

    /// An obstacle as listed (its name checked apart).
    pub fn obstacle(&self, o: &ObstacleSpec) -> Result<ObstacleBundle, SceneError> {
        let p = self.finite3(&o.name, "position_m", o.position_m)?;
        let r = self.bounded(&o.name, "radius_m", o.radius_m, MAX_COORDINATE)?;
        let obstacle = match &o.waypoints_m {
            None => {
                if o.waypoint_speed_mps.is_some() || o.cyclic.is_some() {
                    return Err(self.bad(
                        &o.name,
                        "waypoints_m",
                        "`waypoint_speed_mps` and `cyclic` need `waypoints_m`".into(),
                    ));
                }
                let v = self.finite3(
                    &o.name,
                    "velocity_mps",
                    o.velocity_mps.unwrap_or((0.0, 0.0, 0.0)),
                )?;
                if v.length() > MAX_SPEED {
                    return Err(self.bad(
                        &o.name,
                        "velocity_mps",
                        format!("speed {} m/s exceeds {MAX_SPEED} m/s", v.length()),
                    ));
                }
                Obstacle::moving(r, v)
            }
            Some(points) => {
                if o.velocity_mps.is_some() {
                    return Err(self.bad(
                        &o.name,
                        "velocity_mps",
                        "give either `velocity_mps` or `waypoints_m`, not both".into(),
                    ));
                }
                if points.is_empty() || points.len() > MAX_WAYPOINTS {
                    return Err(self.bad(
                        &o.name,
                        "waypoints_m",
                        format!("needs 1 to {MAX_WAYPOINTS} waypoints, got {}", points.len()),
                    ));
                }
                let points = points
                    .iter()
                    .map(|w| self.finite3(&o.name, "waypoints_m", *w))
                    .collect::<Result<Vec<_>, _>>()?;
                let speed = match o.waypoint_speed_mps {
                    Some(v) => self.bounded(&o.name, "waypoint_speed_mps", v, MAX_SPEED)?,
                    None => {
                        return Err(self.bad(
                            &o.name,
                            "waypoint_speed_mps",
                            "required with `waypoints_m`".into(),
                        ));
                    }
                };
                if o.cyclic.unwrap_or(false) {
                    Obstacle::patrol(r, points, speed)
                } else {
                    Obstacle::route(r, points, speed)
                }
            }
        };
        Ok(ObstacleBundle::new(obstacle, p))
    }

    /// A UAV as listed (its name checked apart).
    pub fn uav(&self, u: &UavSpec, defaults: &UavDefaults) -> Result<UavBundle, SceneError> {
        let p = self.finite3(&u.name, "position_m", u.position_m)?;
        let speed = self.uav_speed(&u.name, u.speed_mps)?;
        if !u.heading_deg.is_finite() {
            return Err(self.bad(
                &u.name,
                "heading_deg",
                format!("must be finite, got {}", u.heading_deg),
            ));
        }
        if !(u.flight_path_deg.is_finite() && u.flight_path_deg.abs() <= 90.0) {
            return Err(self.bad(
                &u.name,
                "flight_path_deg",
                format!("must be in [-90, 90], got {}", u.flight_path_deg),
            ));
        }
        if !(u.radius_m.is_finite() && (0.0..=MAX_COORDINATE).contains(&u.radius_m)) {
            return Err(self.bad(
                &u.name,
                "radius_m",
                format!("must be in [0, {MAX_COORDINATE}] m, got {}", u.radius_m),
            ));
        }
        let overload = match u.max_overload_g {
            Some(v) => self.bounded(&u.name, "max_overload_g", v, MAX_OVERLOAD_G)?,
            None => defaults.overload,
        };
        let mut uav = Uav::default()
            .with_radius(u.radius_m)
            .with_max_overload(overload)
            .with_gain(self.gain_of(&u.name, u.gain, defaults)?);
        if let Some(goal) = u.goal_m {
            uav = uav.with_goal(self.finite3(&u.name, "goal_m", goal)?);
        }
        if !u.avoids {
            uav = uav.without_avoidance();
        }
        let rate = u
            .max_speed_rate_mps2
            .map(|v| self.bounded(&u.name, "max_speed_rate_mps2", v, MAX_SPEED_RATE))
            .transpose()?
            .or(defaults.speed_rate);
        if let Some(rate) = rate {
            uav = uav.with_speed_control(speed, rate);
        }
        if let Some(s) = &u.sensor {
            let model = super::sensor_section::sensor(s, defaults.dt)
                .map_err(|(field, m)| self.bad(&u.name, field, format!("sensor: {m}")))?;
            uav = uav.with_sensor(model);
        }
        let flight = Flight {
            speed,
            heading: u.heading_deg.to_radians(),
            flight_path: u.flight_path_deg.to_radians(),
        };
        Ok(UavBundle::new(uav, p, flight))
    }
}
