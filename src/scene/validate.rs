//! A parsed [`SceneFile`] checked field by field and turned into a
//! [`Scene`]: SI units and radians, generators expanded, every bound of
//! the loader (bodies, steps, names, physical ranges) enforced, each
//! refusal a [`SceneError`] naming the file, the entity and the field.

use glam::DVec3;

use super::{
    AntipodalSpec, GainSpec, GeneratorSpec, MAX_BODIES, MAX_NAME_BYTES, MAX_STEPS, MAX_WAYPOINTS,
    Scene, SceneError, SceneFile,
};
use crate::sim::limits::{
    MAX_COORDINATE, MAX_DT, MAX_GRAVITY, MAX_OVERLOAD_G, MAX_SPEED, MIN_UAV_SPEED,
};
use crate::sim::scenarios::{
    Antipodal, CrossingFlows, Fleet, Grid, Layout, ObstacleBox, Occupancy,
};
use crate::sim::{Flight, GainPolicy, Obstacle, ObstacleBundle, SimConfig, Uav, UavBundle};
use crate::verify::VerifyConfig;

pub(super) fn validate(path: &str, f: SceneFile) -> Result<Scene, SceneError> {
    let bad = |entity: &str, field: &'static str, message: String| SceneError::Invalid {
        path: path.to_string(),
        entity: entity.to_string(),
        field,
        message,
    };
    let positive = |entity: &str, field: &'static str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(bad(
                entity,
                field,
                format!("must be a finite number > 0, got {v:?}"),
            ))
        }
    };
    // a finite number > 0 and at most `max` (the physical ranges of
    // `sim::limits`: finite values that overflow in flight are refused)
    let bounded = |entity: &str, field: &'static str, v: f64, max: f64| {
        if v.is_finite() && v > 0.0 && v <= max {
            Ok(v)
        } else {
            Err(bad(
                entity,
                field,
                format!("must be a finite number in (0, {max}], got {v:?}"),
            ))
        }
    };
    // a UAV's speed: in [MIN_UAV_SPEED, MAX_SPEED] (its turn rates divide
    // by it)
    let uav_speed = |entity: &str, v: f64| {
        if v.is_finite() && (MIN_UAV_SPEED..=MAX_SPEED).contains(&v) {
            Ok(v)
        } else {
            Err(bad(
                entity,
                "speed_mps",
                format!("must be a finite number in [{MIN_UAV_SPEED}, {MAX_SPEED}], got {v:?}"),
            ))
        }
    };
    let finite3 = |entity: &str, field: &'static str, v: (f64, f64, f64)| {
        let d = DVec3::new(v.0, v.1, v.2);
        if d.is_finite() && d.abs().max_element() <= MAX_COORDINATE {
            Ok(d)
        } else {
            Err(bad(
                entity,
                field,
                format!("must be finite, each coordinate within {MAX_COORDINATE} m, got {v:?}"),
            ))
        }
    };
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
    let mut config = SimConfig {
        dt,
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
    config
        .validate()
        .map_err(|e| bad("scene", "settings", e.to_string()))?;
    let gain_of = |entity: &str, spec: Option<GainSpec>| -> Result<GainPolicy, SceneError> {
        match spec.or(g.gain).unwrap_or(GainSpec::FromBounds(0.5)) {
            GainSpec::Fixed(n) if n.is_finite() && n > crate::guidance::GAIN_LOWER_BOUND => {
                Ok(GainPolicy::Fixed(n))
            }
            GainSpec::Fixed(n) => Err(bad(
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
            GainSpec::FromBounds(x) => Err(bad(
                entity,
                "gain",
                format!("fraction {x} must be in [0, 1]"),
            )),
        }
    };
    let default_overload = match g.max_overload_g {
        Some(v) => bounded("guidance", "max_overload_g", v, MAX_OVERLOAD_G)?,
        None => crate::sim::limits::DEFAULT_MAX_OVERLOAD_G,
    };

    // names become file names (encoded, `report::plots::file_stem`) and
    // CSV fields (quoted): any text but control characters, short enough
    // that an encoded name fits a file name
    let name_ok = |name: &str| {
        if name.is_empty() || name.len() > MAX_NAME_BYTES || name.chars().any(char::is_control) {
            Err(bad(
                name,
                "name",
                format!(
                    "must be 1 to {MAX_NAME_BYTES} bytes without control characters, got {name:?}"
                ),
            ))
        } else {
            Ok(())
        }
    };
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
        name_ok(&o.name)?;
        if !names.insert(o.name.clone()) {
            return Err(bad(&o.name, "name", "duplicate name".into()));
        }
        let p = finite3(&o.name, "position_m", o.position_m)?;
        let r = bounded(&o.name, "radius_m", o.radius_m, MAX_COORDINATE)?;
        let obstacle = match &o.waypoints_m {
            None => {
                if o.waypoint_speed_mps.is_some() || o.cyclic.is_some() {
                    return Err(bad(
                        &o.name,
                        "waypoints_m",
                        "`waypoint_speed_mps` and `cyclic` need `waypoints_m`".into(),
                    ));
                }
                let v = finite3(
                    &o.name,
                    "velocity_mps",
                    o.velocity_mps.unwrap_or((0.0, 0.0, 0.0)),
                )?;
                if v.length() > MAX_SPEED {
                    return Err(bad(
                        &o.name,
                        "velocity_mps",
                        format!("speed {} m/s exceeds {MAX_SPEED} m/s", v.length()),
                    ));
                }
                Obstacle::moving(r, v)
            }
            Some(points) => {
                if o.velocity_mps.is_some() {
                    return Err(bad(
                        &o.name,
                        "velocity_mps",
                        "give either `velocity_mps` or `waypoints_m`, not both".into(),
                    ));
                }
                if points.is_empty() || points.len() > MAX_WAYPOINTS {
                    return Err(bad(
                        &o.name,
                        "waypoints_m",
                        format!("needs 1 to {MAX_WAYPOINTS} waypoints, got {}", points.len()),
                    ));
                }
                let points = points
                    .iter()
                    .map(|w| finite3(&o.name, "waypoints_m", *w))
                    .collect::<Result<Vec<_>, _>>()?;
                let speed = match o.waypoint_speed_mps {
                    Some(v) => bounded(&o.name, "waypoint_speed_mps", v, MAX_SPEED)?,
                    None => {
                        return Err(bad(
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
        obstacles.push((o.name.clone(), ObstacleBundle::new(obstacle, p)));
    }
    let mut uavs = Vec::with_capacity(f.uavs.len());
    for u in &f.uavs {
        name_ok(&u.name)?;
        if !names.insert(u.name.clone()) {
            return Err(bad(&u.name, "name", "duplicate name".into()));
        }
        let p = finite3(&u.name, "position_m", u.position_m)?;
        let speed = uav_speed(&u.name, u.speed_mps)?;
        if !u.heading_deg.is_finite() {
            return Err(bad(
                &u.name,
                "heading_deg",
                format!("must be finite, got {}", u.heading_deg),
            ));
        }
        if !(u.flight_path_deg.is_finite() && u.flight_path_deg.abs() <= 90.0) {
            return Err(bad(
                &u.name,
                "flight_path_deg",
                format!("must be in [-90, 90], got {}", u.flight_path_deg),
            ));
        }
        if !(u.radius_m.is_finite() && (0.0..=MAX_COORDINATE).contains(&u.radius_m)) {
            return Err(bad(
                &u.name,
                "radius_m",
                format!("must be in [0, {MAX_COORDINATE}] m, got {}", u.radius_m),
            ));
        }
        let overload = match u.max_overload_g {
            Some(v) => bounded(&u.name, "max_overload_g", v, MAX_OVERLOAD_G)?,
            None => default_overload,
        };
        let mut uav = Uav::default()
            .with_radius(u.radius_m)
            .with_max_overload(overload)
            .with_gain(gain_of(&u.name, u.gain)?);
        if let Some(goal) = u.goal_m {
            uav = uav.with_goal(finite3(&u.name, "goal_m", goal)?);
        }
        if !u.avoids {
            uav = uav.without_avoidance();
        }
        let flight = Flight {
            speed,
            heading: u.heading_deg.to_radians(),
            flight_path: u.flight_path_deg.to_radians(),
        };
        uavs.push((u.name.clone(), UavBundle::new(uav, p, flight)));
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
                        format!(
                            "must be a range of speeds in [0, {MAX_SPEED}] m/s, got {speed_mps:?}"
                        ),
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
                .generate(&mut occupied);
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
            s.max_overload = default_overload;
            s
        });
    let vs = f.verify.unwrap_or_default();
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
    Ok(Scene {
        name: f.name,
        config,
        verify,
        steps: steps as u64,
        until_goals: f.until_goals,
        uavs,
        obstacles,
        sweep,
    })
}
