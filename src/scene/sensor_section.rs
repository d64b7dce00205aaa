//! A scene's `sensor` section (scene-wide or a UAV's own) in SI, checked:
//! read by both the scene's validation and the per-UAV checks.

/// The `sensor` section in SI, checked: the field as written and why, on
/// error.
pub(super) fn sensor(
    spec: &super::SensorSpec,
    dt: f64,
) -> Result<crate::sim::sensor::SensorModel, (&'static str, String)> {
    use crate::sim::sensor::{MAX_LATENCY_STEPS, MAX_SENSOR_NOISE, SensorModel};
    let d = SensorModel::default();
    // noise, bias and latency alike: at most the model's noise limit
    let non_negative = |field: &'static str, v: Option<f64>, default: f64| match v {
        None => Ok(default),
        Some(v) if v.is_finite() && (0.0..=MAX_SENSOR_NOISE).contains(&v) => Ok(v),
        Some(v) => Err((
            field,
            format!("must be finite, >= 0 and at most {MAX_SENSOR_NOISE:e}, got {v}"),
        )),
    };
    let latency = non_negative("latency_s", spec.latency_s, 0.0)?;
    let steps = (latency / dt).round();
    if (steps * dt - latency).abs() > 1e-9 * latency.max(dt) {
        return Err((
            "latency_s",
            format!("must be a whole number of steps of {dt} s, got {latency}"),
        ));
    }
    if steps > f64::from(MAX_LATENCY_STEPS) {
        return Err((
            "latency_s",
            format!(
                "at most {MAX_LATENCY_STEPS} steps ({} s), got {latency}",
                f64::from(MAX_LATENCY_STEPS) * dt
            ),
        ));
    }
    let range = match spec.range_m {
        None => d.range,
        Some(r) if r > 0.0 && !r.is_nan() => r,
        Some(r) => return Err(("range_m", format!("must be > 0, got {r}"))),
    };
    let p = spec.detection_probability.unwrap_or(1.0);
    if !(p > 0.0 && p <= 1.0) {
        return Err((
            "detection_probability",
            format!("must be in (0, 1], got {p}"),
        ));
    }
    Ok(SensorModel {
        position_sigma: non_negative("position_sigma_m", spec.position_sigma_m, 0.0)?,
        velocity_sigma: non_negative("velocity_sigma_mps", spec.velocity_sigma_mps, 0.0)?,
        position_bias: non_negative("position_bias_m", spec.position_bias_m, 0.0)?,
        velocity_bias: non_negative("velocity_bias_mps", spec.velocity_bias_mps, 0.0)?,
        latency_steps: steps as u32,
        compensate_latency: spec.compensate_latency.unwrap_or(false),
        range,
        detection_probability: p,
        seed: spec.seed.unwrap_or(0),
    })
}
