//! Guidance bands every step (`SimConfig::bands`, `bands: true` in a
//! scene): each UAV's `GuidanceBands` are the exact bands of the state the
//! guidance saw (checked against the closed form of a head-on obstacle),
//! empty while off or arrived, and computing them changes no flight; with
//! `bands_every` k each UAV's bands are the every-step bands of a step at
//! most k − 1 old, every UAV updated once in k steps.

use std::path::{Path, PathBuf};

use bevy_ecs::prelude::*;
use glam::DVec3;
use pn_avoid::plan::Band;
use pn_avoid::sim::*;

mod common;

/// One UAV at the origin flying east at 100 m/s (radius 5 m) and a still
/// obstacle of radius 100 m 2 km ahead, after one step.
fn head_on(bands: bool) -> (World, Entity) {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    let cfg = SimConfig {
        dt: 0.05,
        bands,
        ..Default::default()
    };
    install(&mut world, &mut schedule, cfg).unwrap();
    let uav = world
        .spawn(UavBundle::new(
            Uav::default().with_radius(5.0),
            DVec3::ZERO,
            Flight {
                speed: 100.0,
                heading: 0.0,
                flight_path: 0.0,
            },
        ))
        .id();
    world.spawn(ObstacleBundle::new(
        Obstacle::still(100.0),
        DVec3::new(2_000.0, 0.0, 0.0),
    ));
    schedule.run(&mut world);
    (world, uav)
}

fn blocked(bands: &[Band]) -> Vec<(f64, f64)> {
    bands
        .iter()
        .filter(|b| !b.free)
        .map(|b| (b.lo, b.hi))
        .collect()
}

#[test]
fn a_head_on_obstacle_blocks_the_bands_the_geometry_gives() {
    let (world, uav) = head_on(true);
    let b = &world.get::<GuidanceBands>(uav).unwrap().bands;
    // R_p = (100 + 5)(1 + margin 0.005); seen from 2 km (the state at the
    // step's start), the cone's half-angle is asin(R_p / ρ) in heading and
    // in flight-path angle alike
    let rp: f64 = 105.0 * 1.005;
    let half = (rp / 2_000.0).asin();
    for (name, kind) in [("heading", &b.heading), ("flight path", &b.flight_path)] {
        let x = blocked(kind);
        assert_eq!(x.len(), 1, "{name}: {kind:?}");
        assert!(
            (x[0].0 + half).abs() < 1e-9 && (x[0].1 - half).abs() < 1e-9,
            "{name}: {x:?} against ±{half}"
        );
    }
    // along the current direction: the speeds that reach R_p within the
    // 60 s horizon, (ρ − R_p) / 60 and faster, up to the unbounded limit
    let x = blocked(&b.speed);
    assert_eq!(x.len(), 1, "{:?}", b.speed);
    assert!(
        (x[0].0 - (2_000.0 - rp) / 60.0).abs() < 1e-9 && x[0].1 == f64::INFINITY,
        "{x:?}"
    );
    assert!(b.speed[0].free && b.speed[0].lo == Uav::default().min_speed);
}

#[test]
fn bands_stay_empty_while_off() {
    let (world, uav) = head_on(false);
    assert_eq!(
        world.get::<GuidanceBands>(uav).unwrap().bands,
        pn_avoid::plan::Bands::default()
    );
}

fn tmp(name: &str) -> PathBuf {
    common::tmp("bands_step", name)
}

fn run(scene: &str, sets: &[&str], out: &Path) -> serde_json::Value {
    common::run_scene(scene, &[], sets, out, &[0])
}

/// 64 UAVs meeting at the ring's centre fly the same with bands computed
/// for every UAV every step as without; the summary says they were.
#[test]
fn bands_every_step_change_no_flight() {
    let (a, b) = (tmp("off"), tmp("on"));
    let off = run("scenes/ring_64.ron", &[], &a);
    let on = run("scenes/ring_64.ron", &["bands=true"], &b);
    assert_eq!(
        std::fs::read(a.join("trajectories.csv")).unwrap(),
        std::fs::read(b.join("trajectories.csv")).unwrap()
    );
    assert_eq!(off["provenance"]["config"]["bands"], false);
    assert_eq!(on["provenance"]["config"]["bands"], true);
    assert_eq!(off["collisions"], on["collisions"]);
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

/// Five UAVs converging on a point with two obstacles on the way, bands
/// updated every `every` steps.
fn converging(every: u32) -> (World, Schedule, Vec<Entity>) {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    let cfg = SimConfig {
        dt: 0.05,
        bands: true,
        bands_every: every,
        ..Default::default()
    };
    install(&mut world, &mut schedule, cfg).unwrap();
    let uavs = (0..5)
        .map(|k| {
            let a = f64::from(k) * std::f64::consts::TAU / 5.0;
            world
                .spawn(UavBundle::new(
                    Uav::default().with_radius(5.0),
                    DVec3::new(-1_500.0 * a.cos(), -1_500.0 * a.sin(), 10.0 * f64::from(k)),
                    Flight {
                        speed: 60.0,
                        heading: a,
                        flight_path: 0.0,
                    },
                ))
                .id()
        })
        .collect();
    for x in [-600.0, 400.0] {
        world.spawn(ObstacleBundle::new(
            Obstacle::still(40.0),
            DVec3::new(x, 0.5 * x, 0.0),
        ));
    }
    (world, schedule, uavs)
}

#[test]
fn bands_every_k_steps_are_the_every_step_bands_of_their_step() {
    let k = 4u64;
    let (mut all, mut s1, uavs) = converging(1);
    let (mut some, mut sk, uavs_k) = converging(k as u32);
    assert_eq!(uavs, uavs_k);
    let mut history = std::collections::HashMap::new();
    let mut updated = vec![0u32; uavs.len()];
    for step in 0..40u64 {
        s1.run(&mut all);
        sk.run(&mut some);
        for (i, &u) in uavs.iter().enumerate() {
            let every = all.get::<GuidanceBands>(u).unwrap();
            assert_eq!(every.step, step);
            assert!(!every.bands.heading.is_empty());
            history.insert((u, step), every.bands.clone());
            let b = some.get::<GuidanceBands>(u).unwrap();
            if step + 1 < k && b.bands.heading.is_empty() {
                continue; // not yet its turn
            }
            assert!(b.step <= step && step - b.step < k, "{step}: {}", b.step);
            assert_eq!(b.bands, history[&(u, b.step)], "uav {i} at {step}");
            updated[i] += u32::from(b.step == step);
        }
    }
    // once in k steps each
    assert!(updated.iter().all(|&n| n == 10), "{updated:?}");
    // the same flights
    for &u in &uavs {
        assert_eq!(all.get::<Motion>(u), some.get::<Motion>(u));
    }
}

#[test]
fn bad_band_periods_are_refused_naming_the_field() {
    let scene = |bands: &str| {
        let text = format!(
            r#"(name: "x", dt_s: 0.05, duration_s: 1.0, {bands},
                uavs: [(name: "a", position_m: (0, 0, 0), speed_mps: 50, heading_deg: 0,
                        flight_path_deg: 0, radius_m: 10)])"#
        );
        pn_avoid::scene::parse("x.ron", &text)
            .map(|s| (s.config.bands, s.config.bands_every))
            .map_err(|e| e.to_string())
    };
    assert_eq!(scene("bands: true, bands_every_s: 1.0"), Ok((true, 20)));
    assert_eq!(scene("bands: true"), Ok((true, 1)));
    for (bands, want) in [
        ("bands_every_s: 1.0", "set while bands is false"),
        (
            "bands: true, bands_every_s: 0.07",
            "whole number (≥ 1) of steps",
        ),
        (
            "bands: true, bands_every_s: 0",
            "whole number (≥ 1) of steps",
        ),
        (
            "bands: true, bands_every_s: -1",
            "whole number (≥ 1) of steps",
        ),
        ("bands: true, bands_every_s: 5001", "at most 100000 steps"),
    ] {
        let err = scene(bands).unwrap_err();
        assert!(
            err.contains("bands_every_s") && err.contains(want),
            "{bands}: {err}"
        );
    }
    let mut cfg = SimConfig {
        bands_every: 0,
        ..Default::default()
    };
    assert!(
        cfg.validate()
            .unwrap_err()
            .to_string()
            .contains("bands_every")
    );
    cfg.bands_every = MAX_BANDS_EVERY + 1;
    assert!(cfg.validate().is_err());
}
