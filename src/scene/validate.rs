//! A parsed [`SceneFile`] checked field by field and turned into a
//! [`Scene`]: SI units and radians, generators expanded, every bound of
//! the loader (bodies, steps, names, physical ranges) enforced, each
//! refusal a [`SceneError`] naming the file, the entity and the field.

use super::{
    AntipodalSpec, EscapeSpec, GainSpec, GeneratorSpec, MAX_BODIES, MAX_STEPS, Scene, SceneError,
    SceneFile,
};
use crate::scene::generators::{
    Antipodal, CrossingFlows, Fleet, Generated, Grid, Layout, ObstacleBox, Occupancy,
};
use crate::sim::SimConfig;
use crate::sim::limits::{
    MAX_COORDINATE, MAX_DT, MAX_GRAVITY, MAX_OVERLOAD_G, MAX_SPEED, MAX_SPEED_RATE,
};
use crate::verify::VerifyConfig;

use super::check::{Check, UavDefaults};

pub(super) fn validate(path: &str, f: SceneFile) -> Result<Scene, SceneError> {
    let c = Check { path };
    let bad = |entity: &str, field: &'static str, message: String| c.bad(entity, field, message);
    let Settings {
        config,
        dt,
        duration,
        steps,
        defaults,
    } = settings(c, &f)?;

    let mut names = std::collections::HashSet::new();
    let generated: usize = f
        .generators
        .iter()
        .map(GeneratorSpec::bodies)
        .fold(0usize, |a, b| a.saturating_add(b));
    let total = f
        .uavs
        .len()
        .saturating_add(f.obstacles.len())
        .saturating_add(generated);
    if total > MAX_BODIES {
        return Err(bad(
            "scene",
            "uavs/obstacles/generators",
            format!("{total} bodies exceeds the limit of {MAX_BODIES}"),
        ));
    }
    let mut obstacles = Vec::with_capacity(f.obstacles.len());
    for o in &f.obstacles {
        c.name_ok(&o.name)?;
        if !names.insert(o.name.clone()) {
            return Err(bad(&o.name, "name", "duplicate name".into()));
        }
        obstacles.push((o.name.clone(), c.obstacle(o)?));
    }
    let mut uavs = Vec::with_capacity(f.uavs.len());
    for u in &f.uavs {
        c.name_ok(&u.name)?;
        if !names.insert(u.name.clone()) {
            return Err(bad(&u.name, "name", "duplicate name".into()));
        }
        uavs.push((u.name.clone(), c.uav(u, &defaults)?));
    }
    // generators, in order; `Obstacles` keeps clear of everything before it
    let mut occupied = Occupancy::new(200.0);
    for (_, o) in &obstacles {
        occupied.insert(o.motion.position, o.obstacle.radius);
    }
    for (_, u) in &uavs {
        occupied.insert(u.motion.position, u.uav.radius);
    }
    for (k, spec) in f.generators.iter().enumerate() {
        let mut made = generate(c, k, spec, &defaults, &mut occupied)?;
        if let Some(rate) = defaults.speed_rate {
            for b in &mut made.uavs {
                b.uav = std::mem::take(&mut b.uav).with_speed_control(b.flight.speed, rate);
            }
        }
        obstacles.extend(
            made.obstacles
                .into_iter()
                .enumerate()
                .map(|(i, b)| (format!("gen{k}-obs{i}"), b)),
        );
        uavs.extend(
            made.uavs
                .into_iter()
                .enumerate()
                .map(|(i, b)| (format!("gen{k}-uav{i}"), b)),
        );
    }
    // no UAV may start inside an obstacle's expanded radius
    let mut obstacle_grid = Occupancy::new(200.0);
    for (_, o) in &obstacles {
        obstacle_grid.insert(o.motion.position, o.obstacle.radius);
    }
    for (name, u) in &uavs {
        let p = u.motion.position;
        if let Some((q, r, i)) = obstacle_grid.touching(p, u.uav.radius) {
            let d = (q - p).length();
            let rp = r + u.uav.radius;
            return Err(bad(
                name,
                "position_m",
                format!(
                    "starts inside obstacle `{}`'s expanded radius ({d:.3} m < {rp:.3} m)",
                    obstacles[i].0
                ),
            ));
        }
    }
    let sweep = f
        .sweep
        .as_ref()
        .map(|s| s.validate())
        .transpose()
        .map_err(|(field, message)| bad("sweep", field, message))?
        .map(|mut s| {
            s.max_overload = defaults.overload;
            s
        });
    let verify = verify_section(c, f.verify.as_ref())?;
    let spawned = f
        .events
        .iter()
        .filter(|e| {
            matches!(
                e.action,
                super::events::ActionSpec::SpawnUav(_)
                    | super::events::ActionSpec::SpawnObstacle(_)
            )
        })
        .count();
    if uavs.len() + obstacles.len() + spawned > MAX_BODIES {
        return Err(bad(
            "scene",
            "events",
            format!(
                "{} bodies with the spawned ones exceeds the limit of {MAX_BODIES}",
                uavs.len() + obstacles.len() + spawned
            ),
        ));
    }
    let alive = super::events::Names {
        uavs: uavs.iter().map(|(n, _)| n.clone()).collect(),
        obstacles: obstacles.iter().map(|(n, _)| n.clone()).collect(),
        used: uavs
            .iter()
            .map(|(n, _)| n.clone())
            .chain(obstacles.iter().map(|(n, _)| n.clone()))
            .collect(),
    };
    let events =
        super::events::validate(c, &f.events, &defaults, dt, steps as u64, duration, alive)?;
    Ok(Scene {
        name: f.name,
        config,
        verify,
        steps: steps as u64,
        until_goals: f.until_goals,
        uavs,
        obstacles,
        sweep,
        events,
    })
}

/// Generator `k` of the file: its bodies, placed clear of those in
/// `occupied` (which it registers).
fn generate(
    c: Check,
    k: usize,
    spec: &GeneratorSpec,
    defaults: &UavDefaults,
    occupied: &mut Occupancy,
) -> Result<Generated, SceneError> {
    let bad = |entity: &str, field: &'static str, message: String| c.bad(entity, field, message);
    let bounded =
        |entity: &str, field: &'static str, v: f64, max: f64| c.bounded(entity, field, v, max);
    let uav_speed = |entity: &str, v: f64| c.uav_speed(entity, v);
    let finite3 =
        |entity: &str, field: &'static str, v: (f64, f64, f64)| c.finite3(entity, field, v);
    let gain_of = |entity: &str, spec: Option<GainSpec>| c.gain_of(entity, spec, defaults);
    let default_overload = defaults.overload;
    let who = format!("generators[{k}]");
    let fleet = |speed: f64, radius: Option<f64>| -> Result<Fleet, SceneError> {
        Ok(Fleet {
            speed: uav_speed(&who, speed)?,
            uav_radius: match radius {
                Some(r) => bounded(&who, "uav_radius_m", r, MAX_COORDINATE)?,
                None => Fleet::default().uav_radius,
            },
            max_overload: default_overload,
            gain: gain_of(&who, None)?,
        })
    };
    let jitter_of = |j: Option<f64>| match j {
        None => Ok(0.0),
        Some(j) if (0.0..=0.25).contains(&j) => Ok(j),
        Some(j) => Err(bad(
            &who,
            "jitter",
            format!("must be in [0, 0.25], got {j}"),
        )),
    };
    let made = match spec {
        GeneratorSpec::CrossingFlows {
            uavs: n,
            obstacles: m,
            seed,
            block_m,
            speed_mps,
        } => CrossingFlows {
            uavs: *n,
            obstacles: *m,
            seed: *seed,
            block: bounded(&who, "block_m", *block_m, MAX_COORDINATE)?,
            speed: uav_speed(&who, *speed_mps)?,
            max_overload: default_overload,
            gain: gain_of(&who, None)?,
            ..CrossingFlows::default()
        }
        .generate(),
        GeneratorSpec::Ring(a) | GeneratorSpec::Sphere(a) => {
            let AntipodalSpec {
                uavs: n,
                radius_m,
                speed_mps,
                seed,
                centre_m,
                jitter,
                uav_radius_m,
            } = a;
            let g = Antipodal {
                layout: if matches!(spec, GeneratorSpec::Ring(_)) {
                    Layout::Ring
                } else {
                    Layout::Sphere
                },
                uavs: *n,
                radius: bounded(&who, "radius_m", *radius_m, MAX_COORDINATE)?,
                centre: finite3(&who, "centre_m", centre_m.unwrap_or_default())?,
                seed: *seed,
                jitter: jitter_of(*jitter)?,
                fleet: fleet(*speed_mps, *uav_radius_m)?,
            };
            let gap = g.spacing() * (1.0 - 2.0 * g.jitter);
            if *n > 1 && gap <= 2.0 * g.fleet.uav_radius {
                return Err(bad(
                    &who,
                    "radius_m",
                    format!(
                        "{n} UAVs of radius {} m do not fit: spacing {gap:.3} m",
                        g.fleet.uav_radius
                    ),
                ));
            }
            g.generate()
        }
        GeneratorSpec::Grid {
            counts,
            spacing_m,
            centre_m,
            heading_deg,
            distance_m,
            speed_mps,
            seed,
            jitter,
            uav_radius_m,
        } => {
            if !heading_deg.is_finite() {
                return Err(bad(
                    &who,
                    "heading_deg",
                    format!("must be finite, got {heading_deg}"),
                ));
            }
            let g = Grid {
                counts: [counts.0, counts.1, counts.2],
                spacing: bounded(&who, "spacing_m", *spacing_m, MAX_COORDINATE)?,
                centre: finite3(&who, "centre_m", *centre_m)?,
                heading: heading_deg.to_radians(),
                distance: bounded(&who, "distance_m", *distance_m, MAX_COORDINATE)?,
                seed: *seed,
                jitter: jitter_of(*jitter)?,
                fleet: fleet(*speed_mps, *uav_radius_m)?,
            };
            let gap = g.spacing * (1.0 - 2.0 * g.jitter);
            if g.len() > 1 && gap <= 2.0 * g.fleet.uav_radius {
                return Err(bad(
                    &who,
                    "spacing_m",
                    format!(
                        "UAVs of radius {} m do not fit: spacing {gap:.3} m",
                        g.fleet.uav_radius
                    ),
                ));
            }
            g.generate()
        }
        GeneratorSpec::Obstacles {
            count,
            seed,
            min_m,
            max_m,
            radius_m,
            speed_mps,
            horizontal,
        } => {
            let min = finite3(&who, "min_m", *min_m)?;
            let max = finite3(&who, "max_m", *max_m)?;
            if !min.cmplt(max).all() {
                return Err(bad(
                    &who,
                    "max_m",
                    format!("must exceed min_m on every axis, got {min_m:?} .. {max_m:?}"),
                ));
            }
            let r0 = bounded(&who, "radius_m", radius_m.0, MAX_COORDINATE)?;
            let r1 = bounded(&who, "radius_m", radius_m.1, MAX_COORDINATE)?;
            let s_ok = |s: f64| s.is_finite() && (0.0..=MAX_SPEED).contains(&s);
            if r0 > r1 {
                return Err(bad(
                    &who,
                    "radius_m",
                    format!("range {radius_m:?} is reversed"),
                ));
            }
            if !(s_ok(speed_mps.0) && s_ok(speed_mps.1) && speed_mps.0 <= speed_mps.1) {
                return Err(bad(
                    &who,
                    "speed_mps",
                    format!("must be a range of speeds in [0, {MAX_SPEED}] m/s, got {speed_mps:?}"),
                ));
            }
            let made = ObstacleBox {
                count: *count,
                min,
                max,
                radius: (r0, r1),
                speed: *speed_mps,
                horizontal: horizontal.unwrap_or(false),
                seed: *seed,
            }
            .generate(occupied);
            if made.obstacles.len() < *count {
                return Err(bad(
                    &who,
                    "count",
                    format!(
                        "placed only {} of {count} obstacles clear of each other and of \
                         the bodies before them in {} draws: the box is too small for \
                         this many obstacles of these radii",
                        made.obstacles.len(),
                        100usize.saturating_mul(*count)
                    ),
                ));
            }
            made
        }
    };
    // ObstacleBox already registered its own obstacles
    if !matches!(spec, GeneratorSpec::Obstacles { .. }) {
        for o in &made.obstacles {
            occupied.insert(o.motion.position, o.obstacle.radius);
        }
        for u in &made.uavs {
            occupied.insert(u.motion.position, u.uav.radius);
        }
    }
    Ok(made)
}

/// The `verify` section, defaults filled in and bounds checked.
fn verify_section(c: Check, spec: Option<&super::VerifySpec>) -> Result<VerifyConfig, SceneError> {
    let bad = |entity: &str, field: &'static str, message: String| c.bad(entity, field, message);
    let vs = spec.cloned().unwrap_or_default();
    let vd = VerifyConfig::default();
    let verify = VerifyConfig {
        radius: vs.radius_m.unwrap_or(vd.radius),
        collision_tolerance: vs.collision_tolerance_m.unwrap_or(vd.collision_tolerance),
        tangent_band: vs.tangent_band.unwrap_or(vd.tangent_band),
        well_clear: vs.well_clear.as_ref().map(|w| crate::verify::WellClear {
            horizontal: w.horizontal_m,
            vertical: w.vertical_m,
        }),
    };
    if let Err(crate::verify::VerifyConfigError::OutOfRange {
        field,
        value,
        expected,
    }) = verify.validate()
    {
        let field = match field {
            "radius" => "radius_m",
            "collision_tolerance" => "collision_tolerance_m",
            "well_clear.horizontal" => "well_clear.horizontal_m",
            "well_clear.vertical" => "well_clear.vertical_m",
            _ => "tangent_band",
        };
        return Err(bad(
            "verify",
            field,
            format!("must be {expected}, got {value}"),
        ));
    }
    Ok(verify)
}

/// The scene-wide settings and the guidance section.
struct Settings {
    config: SimConfig,
    dt: f64,
    duration: f64,
    steps: f64,
    defaults: UavDefaults,
}

/// The scene-wide fields and the guidance section, checked: the
/// simulation settings, the step count and the UAVs' defaults.
fn settings(c: Check, f: &SceneFile) -> Result<Settings, SceneError> {
    let bad = |entity: &str, field: &'static str, message: String| c.bad(entity, field, message);
    let positive = |entity: &str, field: &'static str, v: f64| c.positive(entity, field, v);
    let bounded =
        |entity: &str, field: &'static str, v: f64, max: f64| c.bounded(entity, field, v, max);
    let dt = bounded("scene", "dt_s", f.dt_s, MAX_DT)?;
    let duration = positive("scene", "duration_s", f.duration_s)?;
    let steps = (duration / dt).ceil();
    if steps > MAX_STEPS as f64 {
        return Err(bad(
            "scene",
            "duration_s",
            format!("{steps} steps exceeds the limit of {MAX_STEPS}"),
        ));
    }
    let g = f.guidance.clone().unwrap_or_default();
    let defaults = SimConfig::default();
    // A scene's runs (`crate::run`) read rapier through the sensing alone,
    // so its collision pipeline runs only before a due query (the same run,
    // `tests/physics_step.rs`); a world whose own systems query rapier
    // every step sets `EveryStep` back.
    let mut config = SimConfig {
        dt,
        physics_step: crate::sim::PhysicsStep::WhenSensed,
        ..defaults.clone()
    };
    if let Some(v) = f.gravity_mps2 {
        config.gravity = bounded("scene", "gravity_mps2", v, MAX_GRAVITY)?;
    }
    if let Some(v) = g.horizon_s {
        config.horizon = positive("guidance", "horizon_s", v)?;
    }
    if let Some(v) = g.sensing_range_m {
        config.sensing_range = bounded("guidance", "sensing_range_m", v, MAX_COORDINATE)?;
    }
    if let Some(v) = g.convergence_tolerance_deg {
        config.convergence_tolerance =
            positive("guidance", "convergence_tolerance_deg", v)?.to_radians();
    }
    if let Some(v) = g.margin {
        if !(v.is_finite() && (0.0..1.0).contains(&v)) {
            return Err(bad(
                "guidance",
                "margin",
                format!("must be in [0, 1), got {v}"),
            ));
        }
        config.margin = v;
    }
    if let Some(v) = g.multi_threat {
        config.multi_threat = v;
    }
    match g.escape {
        None => {}
        Some(EscapeSpec::Off) => config.escape = None,
        Some(EscapeSpec::Grid {
            headings,
            climbs,
            speeds,
        }) => {
            if headings > 64 || climbs > 16 || headings + climbs == 0 || speeds > 8 {
                return Err(bad(
                    "guidance",
                    "escape",
                    format!(
                        "headings must be at most 64 and climbs at most 16, not both 0, \
                         speeds at most 8; got headings {headings}, climbs {climbs} and \
                         speeds {speeds}"
                    ),
                ));
            }
            let rated = g.max_speed_rate_mps2.is_some()
                || f.uavs.iter().any(|u| u.max_speed_rate_mps2.is_some());
            if speeds > 0 && !rated {
                return Err(bad(
                    "guidance",
                    "escape",
                    format!(
                        "speeds {speeds} needs a speed rate: set \
                         guidance.max_speed_rate_mps2 (or a UAV's)"
                    ),
                ));
            }
            config.escape = Some(crate::plan::EscapeGrid {
                headings,
                climbs,
                speeds,
            });
        }
    }
    config.sensor = f
        .sensor
        .as_ref()
        .map(|s| super::sensor_section::sensor(s, dt))
        .transpose()
        .map_err(|(field, m)| bad("sensor", field, m))?;
    config.alerting = f
        .alerting
        .as_ref()
        .map(|a| alerter(a, f.verify.as_ref().and_then(|v| v.well_clear.as_ref())))
        .transpose()
        .map_err(|(field, m)| bad("alerting", field, m))?;
    config.bands = f.bands;
    if let Some(every) = f.bands_every_s {
        if !f.bands {
            return Err(bad(
                "scene",
                "bands_every_s",
                "set while bands is false".into(),
            ));
        }
        let steps = (every / dt).round();
        if !(every.is_finite() && steps >= 1.0 && (steps * dt - every).abs() <= 1e-9 * every) {
            return Err(bad(
                "scene",
                "bands_every_s",
                format!("must be a whole number (≥ 1) of steps of {dt} s, got {every}"),
            ));
        }
        if steps > f64::from(crate::sim::MAX_BANDS_EVERY) {
            return Err(bad(
                "scene",
                "bands_every_s",
                format!(
                    "at most {} steps, got {every} s",
                    crate::sim::MAX_BANDS_EVERY
                ),
            ));
        }
        config.bands_every = steps as u32;
    }
    config
        .validate()
        .map_err(|e| bad("scene", "settings", e.to_string()))?;
    let default_overload = match g.max_overload_g {
        Some(v) => bounded("guidance", "max_overload_g", v, MAX_OVERLOAD_G)?,
        None => crate::sim::limits::DEFAULT_MAX_OVERLOAD_G,
    };
    let speed_rate = g
        .max_speed_rate_mps2
        .map(|v| bounded("guidance", "max_speed_rate_mps2", v, MAX_SPEED_RATE))
        .transpose()?;
    let defaults = UavDefaults {
        dt,
        gain: g.gain,
        overload: default_overload,
        speed_rate,
    };
    Ok(Settings {
        config,
        dt,
        duration,
        steps,
        defaults,
    })
}

/// The `alerting` section, defaults filled in and checked: the field as
/// written and why, on error.
fn alerter(
    spec: &super::AlertingSpec,
    verify_well_clear: Option<&super::WellClearSpec>,
) -> Result<crate::plan::Alerter, (&'static str, String)> {
    use crate::plan::{AlerterError, Cylinder};
    const WELL_CLEAR: [&str; 3] = [
        "preventive.well_clear",
        "corrective.well_clear",
        "warning.well_clear",
    ];
    let cylinder = |w: &super::WellClearSpec| Cylinder {
        horizontal: w.horizontal_m,
        vertical: w.vertical_m,
    };
    let specs =
        [&spec.preventive, &spec.corrective, &spec.warning].map(|s| s.clone().unwrap_or_default());
    let given = specs.iter().position(|s| s.well_clear.is_some());
    let on = spec
        .well_clear
        .unwrap_or(verify_well_clear.is_some() || given.is_some());
    let mut d = crate::plan::Alerter::default();
    if on {
        match verify_well_clear {
            Some(w) => d = d.with_well_clear(cylinder(w)),
            None => {
                if let Some(k) = specs.iter().position(|s| s.well_clear.is_none()) {
                    return Err((
                        WELL_CLEAR[k],
                        "needed: no verify.well_clear to derive it from".into(),
                    ));
                }
            }
        }
    } else if let Some(k) = given {
        return Err((
            WELL_CLEAR[k],
            "set while alerting.well_clear is false".into(),
        ));
    }
    let level =
        |s: &super::AlertLevelSpec, t: crate::plan::AlertThreshold| crate::plan::AlertThreshold {
            volume_scale: s.volume_scale.unwrap_or(t.volume_scale),
            alerting_time: s.alerting_time_s.unwrap_or(t.alerting_time),
            well_clear: s.well_clear.as_ref().map(cylinder).or(t.well_clear),
        };
    let a = crate::plan::Alerter {
        preventive: level(&specs[0], d.preventive),
        corrective: level(&specs[1], d.corrective),
        warning: level(&specs[2], d.warning),
    };
    // the alerter's fields as the scene file spells them
    let written = |field: &str| -> &'static str {
        match field {
            "preventive.volume_scale" => "preventive.volume_scale",
            "corrective.volume_scale" => "corrective.volume_scale",
            "warning.volume_scale" => "warning.volume_scale",
            "preventive.alerting_time" => "preventive.alerting_time_s",
            "corrective.alerting_time" => "corrective.alerting_time_s",
            "warning.alerting_time" => "warning.alerting_time_s",
            "preventive.well_clear.horizontal" => "preventive.well_clear.horizontal_m",
            "corrective.well_clear.horizontal" => "corrective.well_clear.horizontal_m",
            "warning.well_clear.horizontal" => "warning.well_clear.horizontal_m",
            "preventive.well_clear.vertical" => "preventive.well_clear.vertical_m",
            "corrective.well_clear.vertical" => "corrective.well_clear.vertical_m",
            "warning.well_clear.vertical" => "warning.well_clear.vertical_m",
            "preventive.well_clear" => "preventive.well_clear",
            "corrective.well_clear" => "corrective.well_clear",
            _ => "warning.well_clear",
        }
    };
    match a.validate() {
        Ok(()) => Ok(a),
        Err(AlerterError::OutOfRange {
            field,
            value,
            expected,
        }) => Err((written(field), format!("must be {expected}, got {value}"))),
        Err(AlerterError::OutOfOrder {
            field,
            value,
            before,
            before_value,
        }) => Err((
            written(field),
            format!(
                "{value} exceeds {} = {before_value}: a more severe level's volume and \
                 alerting time may not exceed the less severe level's",
                written(before)
            ),
        )),
        Err(AlerterError::WellClearOnSome { field, other }) => Err((
            written(field),
            format!(
                "not set while {} is: the well-clear volume is every level's or none's",
                written(other)
            ),
        )),
    }
}
