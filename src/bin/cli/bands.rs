//! `pn-avoid bands SCENE --uav NAME --at T_S [--json] [--plot FILE]`: a
//! UAV's guidance bands ([`pn_avoid::plan::bands`]) at a time of the
//! scene's run, against every body within its sensing range, as the run
//! had them then; each interval labelled with the alert level it reaches
//! ([`pn_avoid::plan::alert_bands`], the scene's alerter or, without one,
//! the default, with the scene's well-clear volume against UAVs when it
//! has one), recovery bands when nothing is below corrective, and the
//! figure.

use std::path::Path;
use std::process::ExitCode;

use nalgebra::Vector3;
use pn_avoid::guidance::{OverloadLimit, UavState, geometry::velocity_from_angles};
use pn_avoid::plan::{Band, LevelBands, Own, PlainBody, alert_bands, bands};
use pn_avoid::report::replay::{BodyKind, Sample, parse_trajectories};
use pn_avoid::scene::overrides::Overrides;

fn fail(msg: String) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(2)
}

/// `pn-avoid bands`.
pub fn bands_command(
    path: &Path,
    overrides: &Overrides,
    uav: &str,
    at_s: f64,
    json: bool,
    plot: Option<&Path>,
) -> ExitCode {
    let mut scene = match pn_avoid::scene::load_with(path, overrides) {
        Ok(l) => l.scene,
        Err(e) => return fail(e.to_string()),
    };
    let Some((_, bundle)) = scene.uavs.iter().find(|(n, _)| n == uav).cloned() else {
        return fail(format!(
            "--uav {uav:?}: no UAV of that name in {}",
            scene.name
        ));
    };
    let dt = scene.config.dt;
    let end = scene.steps as f64 * dt;
    if !(at_s.is_finite() && (0.0..=end).contains(&at_s)) {
        return fail(format!("--at {at_s}: must be a time in [0, {end}] s"));
    }
    // run to the step of `at_s` and record every body there
    let k = (at_s / dt).round() as u64;
    scene.steps = k + 1;
    scene.until_goals = false;
    let mut csv = Vec::new();
    if let Err(e) = pn_avoid::run::run_with(
        &scene,
        Some(&mut csv as &mut dyn std::io::Write),
        k.max(1),
        None,
        |_, _| {},
    ) {
        return fail(e.to_string());
    }
    let t = pn_avoid::run::tidy_time(k as f64 * dt);
    let rec = match parse_trajectories(Path::new("trajectories.csv"), &csv) {
        Ok(r) => r,
        Err(e) => return fail(e.to_string()),
    };
    // every body's row at `t`: (name, kind, radius, state there)
    let rows: Vec<(&str, BodyKind, f64, &Sample)> = rec
        .tracks
        .iter()
        .filter_map(|tr| {
            let s = tr.samples.iter().find(|s| s.t == t)?;
            Some((tr.name.as_str(), tr.kind, tr.radius, s))
        })
        .collect();
    let Some(&(_, _, my_radius, me)) = rows.iter().find(|r| r.0 == uav && r.1 == BodyKind::Uav)
    else {
        return fail(format!(
            "--uav {uav:?} is not in the air at {t} s (not spawned yet, or home)"
        ));
    };
    let position = |s: &Sample| Vector3::from(s.position);
    let velocity = |s: &Sample| {
        velocity_from_angles(
            s.speed,
            s.heading_deg.to_radians(),
            s.flight_path_deg.to_radians(),
        )
    };
    let (heading, flight_path) = (me.heading_deg.to_radians(), me.flight_path_deg.to_radians());
    let state = UavState::new(position(me), me.speed, heading, flight_path);
    let own = Own {
        id: 0,
        state,
        velocity: state.velocity(),
        radius: my_radius,
        limit: OverloadLimit::new(bundle.uav.max_overload).with_gravity(scene.config.gravity),
        maneuver: None,
    };
    let range = scene.config.sensing_range;
    let bodies: Vec<PlainBody> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.0 != uav && (position(r.3) - position(me)).norm() <= range)
        .map(|(i, &(_, kind, radius, s))| PlainBody {
            id: i as u64 + 1,
            position: position(s),
            velocity: velocity(s),
            radius,
            is_uav: kind == BodyKind::Uav,
            intent: None,
        })
        .collect();
    let cfg = scene.config.plan_config();
    let alerter = scene.config.alerting.unwrap_or_else(|| {
        let d = pn_avoid::plan::Alerter::default();
        match scene.verify.well_clear {
            Some(w) => d.with_well_clear(pn_avoid::plan::Cylinder {
                horizontal: w.horizontal,
                vertical: w.vertical,
            }),
            None => d,
        }
    });
    let (min_speed, max_speed) = (bundle.uav.min_speed, bundle.uav.max_speed);
    let labelled = alert_bands(&own, &bodies, &cfg, &alerter, min_speed, max_speed);
    if let Some(file) = plot {
        let figure = pn_avoid::report::plots::BandFigure {
            title: format!(
                "{}: {uav} at {t} s, {} bodies sensed",
                scene.name,
                bodies.len()
            ),
            bands: &labelled,
            heading,
            flight_path,
            speed: me.speed,
            speed_top: if max_speed.is_finite() {
                max_speed
            } else {
                2.0 * me.speed.max(min_speed).max(1.0)
            },
        };
        if let Err(e) = pn_avoid::report::plots::band_figure(file, &figure) {
            return fail(format!("--plot {}: {e}", file.display()));
        }
    }
    let b = bands(
        &own,
        &bodies,
        &cfg,
        bundle.uav.min_speed,
        bundle.uav.max_speed,
    );
    // a band kind as JSON, its ends scaled by `k` (degrees or m/s)
    let band_json = |v: &[Band], k: f64| -> Vec<serde_json::Value> {
        v.iter()
            .map(|x| serde_json::json!({"lo": x.lo * k, "hi": x.hi * k, "free": x.free}))
            .collect()
    };
    // labelled intervals and recovery bands as JSON, ends scaled by `k`
    let level_json = |v: &LevelBands, k: f64| -> serde_json::Value {
        serde_json::json!({
            "bands": v.bands.iter().map(|x| serde_json::json!({
                "lo": x.lo * k, "hi": x.hi * k, "level": x.level.name()
            })).collect::<Vec<_>>(),
            "recovery": v.recovery.as_ref().map(|(t, r)| serde_json::json!({
                "time_s": t, "bands": band_json(r, k)
            })),
        })
    };
    let deg = 1f64.to_degrees();
    if json {
        let out = serde_json::json!({
            "scene": scene.name, "uav": uav, "time_s": t,
            "speed_mps": me.speed, "heading_deg": me.heading_deg,
            "flight_path_deg": me.flight_path_deg,
            "bodies_sensed": bodies.len(), "horizon_s": cfg.horizon,
            "heading_deg_bands": band_json(&b.heading, deg),
            "flight_path_deg_bands": band_json(&b.flight_path, deg),
            "speed_mps_bands": band_json(&b.speed, 1.0),
            "alerting": pn_avoid::run::AlerterSettings::of(&alerter),
            "alert_levels": {
                "heading_deg": level_json(&labelled.heading, deg),
                "flight_path_deg": level_json(&labelled.flight_path, deg),
                "speed_mps": level_json(&labelled.speed, 1.0),
            },
        });
        println!("{}", serde_json::to_string_pretty(&out).expect("json"));
    } else {
        println!(
            "{uav} at {t} s: speed {:.2} m/s, ψ {:.2}°, φ {:.2}°; {} bodies within {range} m, horizon {} s",
            me.speed,
            me.heading_deg,
            me.flight_path_deg,
            bodies.len(),
            cfg.horizon
        );
        let show = |name: &str, v: &[Band], unit: &str, k: f64| {
            println!("{name}:");
            for x in v {
                println!(
                    "  {:>9.3} .. {:>9.3} {unit}  {}",
                    x.lo * k,
                    x.hi * k,
                    if x.free { "free" } else { "CONFLICT" }
                );
            }
        };
        show("heading", &b.heading, "°", deg);
        show("flight-path angle", &b.flight_path, "°", deg);
        show("speed", &b.speed, "m/s", 1.0);
        let levels = |name: &str, v: &LevelBands, unit: &str, k: f64| {
            println!("{name}, by alert level:");
            for x in &v.bands {
                println!(
                    "  {:>9.3} .. {:>9.3} {unit}  {}",
                    x.lo * k,
                    x.hi * k,
                    x.level.name()
                );
            }
            if let Some((t, r)) = &v.recovery {
                println!("  recovery (corrective volume clear for {t:.2} s):");
                for x in r {
                    println!("  {:>9.3} .. {:>9.3} {unit}", x.lo * k, x.hi * k);
                }
            }
        };
        levels("heading", &labelled.heading, "°", deg);
        levels("flight-path angle", &labelled.flight_path, "°", deg);
        levels("speed", &labelled.speed, "m/s", 1.0);
    }
    ExitCode::SUCCESS
}
