//! A sensor model's parameters and their limits ([`SensorModel`]); what a
//! UAV sees through it is `sensor`'s (kept apart so the components, which
//! hold a UAV's own model, need not depend on the sensing machinery).

use super::SimError;

/// A sensor model: noise, bias, latency, range and missed detections.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorModel {
    /// σ of the white noise on each axis of a sensed position, m.
    pub position_sigma: f64,
    /// σ of the white noise on each axis of a sensed velocity, m/s.
    pub velocity_sigma: f64,
    /// σ of each UAV's constant position bias, per axis, m.
    pub position_bias: f64,
    /// σ of each UAV's constant velocity bias, per axis, m/s.
    pub velocity_bias: f64,
    /// How old what a UAV sees is, in steps.
    pub latency_steps: u32,
    /// Dead-reckon what is seen late over the latency.
    pub compensate_latency: bool,
    /// Detection range, m (bodies beyond it are not seen; infinite: the
    /// sensing range alone).
    pub range: f64,
    /// The probability that a body within range is seen at a step.
    pub detection_probability: f64,
    /// The streams' seed.
    pub seed: u64,
}

/// The largest noise sigma or bias a model may have, m or m/s: one limit
/// for the API ([`SensorModel::validate`]) and a scene's `sensor` section.
pub const MAX_SENSOR_NOISE: f64 = 1e6;

/// Latency beyond this many steps is refused (the history holds one copy
/// of the sensing table per step of latency).
pub const MAX_LATENCY_STEPS: u32 = 1_000;

impl Default for SensorModel {
    /// The perfect sensor.
    fn default() -> Self {
        SensorModel {
            position_sigma: 0.0,
            velocity_sigma: 0.0,
            position_bias: 0.0,
            velocity_bias: 0.0,
            latency_steps: 0,
            compensate_latency: false,
            range: f64::INFINITY,
            detection_probability: 1.0,
            seed: 0,
        }
    }
}

impl SensorModel {
    /// Sees every body as it is.
    pub fn is_perfect(&self) -> bool {
        self.position_sigma == 0.0
            && self.velocity_sigma == 0.0
            && self.position_bias == 0.0
            && self.velocity_bias == 0.0
            && self.latency_steps == 0
            && self.range == f64::INFINITY
            && self.detection_probability == 1.0
    }

    /// The model with its noise and biases times `level` (latency, range
    /// and detection kept): the sweep's noise levels.
    pub fn scaled(&self, level: f64) -> Self {
        SensorModel {
            position_sigma: self.position_sigma * level,
            velocity_sigma: self.velocity_sigma * level,
            position_bias: self.position_bias * level,
            velocity_bias: self.velocity_bias * level,
            ..*self
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |what, value: f64, expected| {
            Err(SimError::Invalid {
                what,
                value,
                expected,
            })
        };
        for (what, v) in [
            ("sensor.position_sigma", self.position_sigma),
            ("sensor.velocity_sigma", self.velocity_sigma),
            ("sensor.position_bias", self.position_bias),
            ("sensor.velocity_bias", self.velocity_bias),
        ] {
            if !(v.is_finite() && (0.0..=MAX_SENSOR_NOISE).contains(&v)) {
                return bad(what, v, "finite, >= 0 and at most 1e6");
            }
        }
        if self.latency_steps > MAX_LATENCY_STEPS {
            return bad(
                "sensor.latency_steps",
                f64::from(self.latency_steps),
                "at most 1000 steps",
            );
        }
        if self.range.is_nan() || self.range <= 0.0 {
            return bad("sensor.range", self.range, "> 0 m (may be infinite)");
        }
        let p = self.detection_probability;
        if !(p > 0.0 && p <= 1.0) {
            return bad("sensor.detection_probability", p, "in (0, 1]");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_models_are_named() {
        assert!(SensorModel::default().is_perfect());
        assert_eq!(SensorModel::default().validate(), Ok(()));
        let named = |m: SensorModel| match m.validate() {
            Err(SimError::Invalid { what, .. }) => what,
            _ => "",
        };
        let d = SensorModel::default();
        assert_eq!(
            named(SensorModel {
                position_sigma: -1.0,
                ..d
            }),
            "sensor.position_sigma"
        );
        assert_eq!(
            named(SensorModel {
                velocity_bias: f64::NAN,
                ..d
            }),
            "sensor.velocity_bias"
        );
        assert_eq!(
            named(SensorModel {
                detection_probability: 0.0,
                ..d
            }),
            "sensor.detection_probability"
        );
        assert_eq!(named(SensorModel { range: 0.0, ..d }), "sensor.range");
        // the scene's limit is the API's: 1e6 passes, just above fails
        let at = |v: f64| SensorModel {
            velocity_sigma: v,
            ..d
        };
        assert_eq!(at(MAX_SENSOR_NOISE).validate(), Ok(()));
        assert_eq!(named(at(MAX_SENSOR_NOISE * 1.01)), "sensor.velocity_sigma");
        assert_eq!(
            named(SensorModel {
                latency_steps: 5_000,
                ..d
            }),
            "sensor.latency_steps"
        );
        let noisy = SensorModel {
            position_sigma: 2.0,
            ..d
        };
        assert!(!noisy.is_perfect() && noisy.scaled(0.0).is_perfect());
    }
}
