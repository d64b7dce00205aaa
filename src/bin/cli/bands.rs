//! `pn-avoid bands SCENE --uav NAME --at T_S [--json]`: a UAV's guidance
//! bands ([`pn_avoid::plan::bands`]) at a time of the scene's run, against
//! every body within its sensing range, as the run had them then.

use std::path::Path;
use std::process::ExitCode;

use nalgebra::Vector3;
use pn_avoid::guidance::{OverloadLimit, UavState, geometry::velocity_from_angles};
use pn_avoid::plan::{Band, Own, PlainBody, PlanConfig, bands};
use pn_avoid::scene::overrides::Overrides;

fn fail(msg: String) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(2)
}

/// One row of the run's trajectories at the time asked.
struct Row {
    name: String,
    kind: String,
    position: Vector3<f64>,
    speed: f64,
    heading: f64,
    flight_path: f64,
    radius: f64,
}

/// `pn-avoid bands`.
pub fn bands_command(
    path: &Path,
    overrides: &Overrides,
    uav: &str,
    at_s: f64,
    json: bool,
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
    let mut reader = csv::Reader::from_reader(csv.as_slice());
    let rows: Vec<Row> = reader
        .records()
        .filter_map(Result::ok)
        .filter(|r| r[0].parse::<f64>().ok() == Some(t))
        .filter_map(|r| {
            let f = |i: usize| r[i].parse::<f64>().ok();
            Some(Row {
                name: r[1].to_string(),
                kind: r[12].to_string(),
                position: Vector3::new(f(2)?, f(3)?, f(4)?),
                speed: f(5)?,
                heading: f(6)?.to_radians(),
                flight_path: f(7)?.to_radians(),
                radius: f(13)?,
            })
        })
        .collect();
    let Some(me) = rows.iter().find(|r| r.name == uav && r.kind == "uav") else {
        return fail(format!(
            "--uav {uav:?} is not in the air at {t} s (not spawned yet, or home)"
        ));
    };
    let state = UavState::new(me.position, me.speed, me.heading, me.flight_path);
    let own = Own {
        id: 0,
        state,
        velocity: state.velocity(),
        radius: me.radius,
        limit: OverloadLimit::new(bundle.uav.max_overload).with_gravity(scene.config.gravity),
        maneuver: None,
    };
    let range = scene.config.sensing_range;
    let bodies: Vec<PlainBody> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.name != uav && (r.position - me.position).norm() <= range)
        .map(|(i, r)| PlainBody {
            id: i as u64 + 1,
            position: r.position,
            velocity: velocity_from_angles(r.speed, r.heading, r.flight_path),
            radius: r.radius,
            is_uav: r.kind == "uav",
            intent: None,
        })
        .collect();
    let cfg = PlanConfig {
        margin: scene.config.margin,
        horizon: scene.config.horizon,
        convergence_tolerance: scene.config.convergence_tolerance,
    };
    let b = bands(
        &own,
        &bodies,
        &cfg,
        bundle.uav.min_speed,
        bundle.uav.max_speed,
    );
    let deg = |v: &[Band]| -> Vec<serde_json::Value> {
        v.iter()
            .map(|x| serde_json::json!({"lo": x.lo.to_degrees(), "hi": x.hi.to_degrees(), "free": x.free}))
            .collect()
    };
    let mps = |v: &[Band]| -> Vec<serde_json::Value> {
        v.iter()
            .map(|x| serde_json::json!({"lo": x.lo, "hi": x.hi, "free": x.free}))
            .collect()
    };
    if json {
        let out = serde_json::json!({
            "scene": scene.name, "uav": uav, "time_s": t,
            "speed_mps": me.speed, "heading_deg": me.heading.to_degrees(),
            "flight_path_deg": me.flight_path.to_degrees(),
            "bodies_sensed": bodies.len(), "horizon_s": cfg.horizon,
            "heading_deg_bands": deg(&b.heading),
            "flight_path_deg_bands": deg(&b.flight_path),
            "speed_mps_bands": mps(&b.speed),
        });
        println!("{}", serde_json::to_string_pretty(&out).expect("json"));
    } else {
        println!(
            "{uav} at {t} s: speed {:.2} m/s, ψ {:.2}°, φ {:.2}°; {} bodies within {range} m, horizon {} s",
            me.speed,
            me.heading.to_degrees(),
            me.flight_path.to_degrees(),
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
        show("heading", &b.heading, "°", 1f64.to_degrees());
        show("flight-path angle", &b.flight_path, "°", 1f64.to_degrees());
        show("speed", &b.speed, "m/s", 1.0);
    }
    ExitCode::SUCCESS
}
