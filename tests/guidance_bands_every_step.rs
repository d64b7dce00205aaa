//! Guidance bands every step (`SimConfig::bands`, `bands: true` in a
//! scene): each UAV's `GuidanceBands` are the exact bands of the state the
//! guidance saw (checked against the closed form of a head-on obstacle),
//! empty while off or arrived, and computing them changes no flight.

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
    let b = &world.get::<GuidanceBands>(uav).unwrap().0;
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
        world.get::<GuidanceBands>(uav).unwrap().0,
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
