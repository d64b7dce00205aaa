//! A scene's `sweep` section: the ranges a Monte Carlo sweep draws its
//! single encounters from, as written (degrees) and validated (SI,
//! radians). The sweep itself ([`crate::sweep`]) draws and runs them; the
//! scene only reads and checks the section, so it does not depend on the
//! sweep.

use serde::{Deserialize, Serialize};

use crate::sim::limits::{MAX_SPEED, MIN_UAV_SPEED};

/// How each run's N is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub enum SweepGain {
    /// `N = N_min + f (N_max − N_min)` at the manoeuvre's start, f uniform
    /// in the range: [0, 1] stays inside the bounds, below 0 or above 1
    /// leaves them (N never below the law's 2).
    Fraction(f64, f64),
    /// A fixed N, uniform in the range (each > 2).
    Fixed(f64, f64),
}

/// The ranges a sweep draws from (uniformly), as written in a scene's
/// `sweep` section.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// UAV speed, m/s.
    pub speed_mps: (f64, f64),
    /// UAV heading, degrees.
    pub heading_deg: (f64, f64),
    /// UAV flight-path angle, degrees (within ±90).
    pub flight_path_deg: (f64, f64),
    /// Initial distance UAV–obstacle centre, m.
    pub distance_m: (f64, f64),
    /// Obstacle radius, m.
    pub obstacle_radius_m: (f64, f64),
    /// Obstacle speed, m/s (default still).
    #[serde(default)]
    pub obstacle_speed_mps: Option<(f64, f64)>,
    /// Elevation of the obstacle's velocity, degrees (default ±30).
    #[serde(default)]
    pub obstacle_elevation_deg: Option<(f64, f64)>,
    /// Fraction of runs with a still obstacle when obstacles move (default 0.5).
    #[serde(default)]
    pub still_fraction: Option<f64>,
    /// Angle between line of sight and relative velocity, as a fraction of
    /// the cone's half-angle (default 0–0.9: always on a collision course).
    #[serde(default)]
    pub aim_offset: Option<(f64, f64)>,
    /// The gain (default `Fraction(0, 1)`: inside the bounds).
    #[serde(default)]
    pub gain: Option<SweepGain>,
    /// UAV radius, m (default 0).
    #[serde(default)]
    pub uav_radius_m: Option<f64>,
}

/// Why a sweep section is invalid: the field and what is wrong.
pub type SpecError = (&'static str, String);

/// A validated sweep, SI and radians.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub(crate) speed: (f64, f64),
    pub(crate) heading: (f64, f64),
    pub(crate) flight_path: (f64, f64),
    pub(crate) distance: (f64, f64),
    pub(crate) obstacle_radius: (f64, f64),
    pub(crate) obstacle_speed: (f64, f64),
    pub(crate) obstacle_elevation: (f64, f64),
    pub(crate) still_fraction: f64,
    pub(crate) aim_offset: (f64, f64),
    pub(crate) gain: SweepGain,
    pub(crate) uav_radius: f64,
    /// The UAV's maximum overload, g (the scene's guidance default).
    pub max_overload: f64,
}

fn range(field: &'static str, r: (f64, f64), min: f64, max: f64) -> Result<(f64, f64), SpecError> {
    if !(r.0.is_finite() && r.1.is_finite()) || r.0 > r.1 || r.0 < min || r.1 > max {
        return Err((
            field,
            format!("must be a finite range lo <= hi within [{min}, {max}], got {r:?}"),
        ));
    }
    Ok(r)
}

impl SweepSpec {
    /// Validates the ranges.
    pub fn validate(&self) -> Result<Sweep, SpecError> {
        let deg = |r: (f64, f64)| (r.0.to_radians(), r.1.to_radians());
        let speed = range("speed_mps", self.speed_mps, MIN_UAV_SPEED, MAX_SPEED)?;
        let heading = deg(range("heading_deg", self.heading_deg, -1e6, 1e6)?);
        let flight_path = deg(range("flight_path_deg", self.flight_path_deg, -90.0, 90.0)?);
        let distance = range("distance_m", self.distance_m, f64::MIN_POSITIVE, 1e8)?;
        let obstacle_radius = range(
            "obstacle_radius_m",
            self.obstacle_radius_m,
            f64::MIN_POSITIVE,
            1e8,
        )?;
        let uav_radius = self.uav_radius_m.unwrap_or(0.0);
        if !(uav_radius.is_finite() && uav_radius >= 0.0) {
            return Err(("uav_radius_m", format!("must be >= 0, got {uav_radius}")));
        }
        if obstacle_radius.1 + uav_radius >= distance.0 {
            return Err((
                "distance_m",
                format!(
                    "the nearest start ({} m) must be outside the largest R_p ({} m)",
                    distance.0,
                    obstacle_radius.1 + uav_radius
                ),
            ));
        }
        let obstacle_speed = range(
            "obstacle_speed_mps",
            self.obstacle_speed_mps.unwrap_or((0.0, 0.0)),
            0.0,
            MAX_SPEED,
        )?;
        let obstacle_elevation = deg(range(
            "obstacle_elevation_deg",
            self.obstacle_elevation_deg.unwrap_or((-30.0, 30.0)),
            -90.0,
            90.0,
        )?);
        let still_fraction = self.still_fraction.unwrap_or(0.5);
        if !(0.0..=1.0).contains(&still_fraction) {
            return Err((
                "still_fraction",
                format!("must be in [0, 1], got {still_fraction}"),
            ));
        }
        let aim_offset = range(
            "aim_offset",
            self.aim_offset.unwrap_or((0.0, 0.9)),
            0.0,
            10.0,
        )?;
        let gain = self.gain.unwrap_or(SweepGain::Fraction(0.0, 1.0));
        match gain {
            SweepGain::Fraction(lo, hi) => {
                range("gain", (lo, hi), -1e3, 1e3)?;
            }
            SweepGain::Fixed(lo, hi) => {
                let r = (lo, hi);
                range("gain", r, crate::guidance::GAIN_LOWER_BOUND, 1e6)?;
                if r.0 <= crate::guidance::GAIN_LOWER_BOUND {
                    return Err(("gain", format!("fixed N must be > 2, got {r:?}")));
                }
            }
        }
        Ok(Sweep {
            speed,
            heading,
            flight_path,
            distance,
            obstacle_radius,
            obstacle_speed,
            obstacle_elevation,
            still_fraction,
            aim_offset,
            gain,
            uav_radius,
            max_overload: crate::sim::limits::DEFAULT_MAX_OVERLOAD_G,
        })
    }
}
