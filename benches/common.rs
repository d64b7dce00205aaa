//! ORCA (dodgy_3d's raw `Agent::compute_avoiding_velocity`) as a drop-in
//! replacement for the PN guidance, for the benchmarks and the quality
//! comparison: the same scenes, the same neighbour candidates (the plugin's
//! `Neighbors`, from the same BVH), the same actuation and rapier step.
//!
//! dodgy_3d uses f32 and its own glam: each UAV's neighbours are passed
//! relative to the UAV (so f32 keeps centimetres at 100 km), through arrays.
//! Obstacles get avoidance responsibility 0 (they do not avoid: the UAV takes
//! all of it), other UAVs 1 (half each). ORCA sets the velocity directly —
//! no overload limit — and the UAV flies it at once; the PN guidance of the
//! UAVs is switched off (`Uav::avoids = false`, so `guide_uavs` only steers
//! to the goal, which ORCA's preferred velocity replaces).

#![allow(dead_code)]

use std::borrow::Cow;

use bevy_ecs::prelude::*;
use dodgy_3d::{Agent, AvoidanceOptions, Vec3};
use pn_avoid::sim::*;

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

/// The new velocity of one UAV by ORCA, m/s, from its neighbours.
pub fn orca_velocity(
    uav: &Uav,
    flight: &Flight,
    motion: &Motion,
    neighbors: &[Neighbor],
    cfg: &SimConfig,
    scratch: &mut Vec<Agent>,
) -> glam::DVec3 {
    let p = motion.position;
    let me = Agent {
        position: Vec3::ZERO,
        velocity: v3(flight.velocity().to_array()),
        radius: (uav.radius * (1.0 + cfg.margin)) as f32,
        avoidance_responsibility: 1.0,
    };
    scratch.clear();
    scratch.extend(neighbors.iter().map(|n| Agent {
        position: v3((n.position - p).to_array()),
        velocity: v3(n.velocity.to_array()),
        radius: (n.radius * (1.0 + cfg.margin)) as f32,
        avoidance_responsibility: if n.is_uav { 1.0 } else { 0.0 },
    }));
    let cows: Vec<Cow<'_, Agent>> = scratch.iter().map(Cow::Borrowed).collect();
    let cruise = if uav.max_speed.is_finite() {
        0.5 * (uav.min_speed + uav.max_speed) / 1.0
    } else {
        flight.speed
    };
    let preferred = match uav.goal {
        Some(goal) if (goal - p).length() > 1e-9 => (goal - p).normalize() * cruise,
        _ => flight.velocity(),
    };
    let v = me.compute_avoiding_velocity(
        &cows,
        v3(preferred.to_array()),
        uav.max_speed.min(1e6) as f32,
        cfg.dt as f32,
        &AvoidanceOptions {
            time_horizon: cfg.horizon as f32,
        },
    );
    glam::DVec3::new(v.x as f64, v.y as f64, v.z as f64)
}

/// Sets the flight state of a UAV to fly `v` (speed within its limits; the
/// old direction when `v` is zero) and clears the PN command.
pub fn fly(uav: &Uav, flight: &mut Flight, g: &mut Guidance, v: glam::DVec3) {
    let speed = v.length();
    if speed > 1e-9 {
        let h = v.x.hypot(v.y);
        flight.heading = if h > 0.0 {
            v.y.atan2(v.x)
        } else {
            flight.heading
        };
        flight.flight_path = v.z.atan2(h);
    }
    flight.speed = speed.clamp(uav.min_speed, uav.max_speed);
    g.rates = Default::default();
    g.overload = 0.0;
}

/// With this resource the ORCA system changes each UAV's velocity by at
/// most its maximum overload × g × dt per step (the PN guidance's limit)
/// instead of flying ORCA's new velocity at once.
#[derive(Resource, Debug, Clone, Copy)]
pub struct OrcaOverloadLimit;

/// `new`, or the velocity one step of the UAV's maximum overload takes
/// `old` toward it.
pub fn within_overload(
    uav: &Uav,
    cfg: &SimConfig,
    old: glam::DVec3,
    new: glam::DVec3,
) -> glam::DVec3 {
    let dv = new - old;
    let max = uav.max_overload * cfg.gravity * cfg.dt;
    if dv.length() > max {
        old + dv * (max / dv.length())
    } else {
        new
    }
}

/// The ORCA system: after the plugin's Guide set, before Actuate.
pub fn orca_uavs(
    physics: Res<Physics>,
    cfg: Res<SimConfig>,
    limit: Option<Res<OrcaOverloadLimit>>,
    mut q: Query<(
        Entity,
        &Uav,
        &mut Flight,
        &Motion,
        &Neighbors,
        &mut Guidance,
    )>,
) {
    let cfg = &*cfg;
    let physics = &*physics;
    q.par_iter_mut().for_each_init(
        || (Vec::new(), Vec::new()),
        |(sensed, scratch), (me, uav, mut flight, motion, n, mut g)| {
            if g.mode == Mode::Arrived {
                return;
            }
            // the same bodies the PN guidance reads, the same way
            sensed.clear();
            sensed.extend(
                n.sensed(physics, me, motion.position, cfg.sensing_range)
                    .copied(),
            );
            let mut v = orca_velocity(uav, &flight, motion, sensed, cfg, scratch);
            if limit.is_some() {
                v = within_overload(uav, cfg, flight.velocity(), v);
            }
            fly(uav, &mut flight, &mut g, v);
        },
    );
}

/// One UAV's inputs to an avoidance computation.
pub struct AgentInputs {
    pub entity: Entity,
    pub uav: Uav,
    pub flight: Flight,
    pub motion: Motion,
    pub guidance: Guidance,
    /// The bodies it senses now.
    pub sensed: Vec<Neighbor>,
}

/// Every active UAV's inputs, its sensed bodies read from the plugin's
/// candidates (as the Guide and ORCA systems read them).
pub fn sensed_lists(world: &mut World) -> Vec<AgentInputs> {
    let range = world.resource::<SimConfig>().sensing_range;
    let mut q = world.query::<(Entity, &Uav, &Flight, &Motion, &Guidance, &Neighbors)>();
    let physics = world.resource::<Physics>();
    q.iter(world)
        .filter(|(_, _, _, _, g, _)| g.mode != Mode::Arrived)
        .map(|(e, u, f, m, g, n)| AgentInputs {
            entity: e,
            uav: u.clone(),
            flight: *f,
            motion: *m,
            guidance: g.clone(),
            sensed: n.sensed(physics, e, m.position, range).copied().collect(),
        })
        .collect()
}

/// [`use_orca`] with the velocity change per step held to the UAV's
/// maximum overload ([`OrcaOverloadLimit`]).
pub fn use_orca_limited(world: &mut World, schedule: &mut Schedule) {
    world.insert_resource(OrcaOverloadLimit);
    use_orca(world, schedule);
}

/// Switches a world's UAVs from PN to ORCA and adds the ORCA system.
pub fn use_orca(world: &mut World, schedule: &mut Schedule) {
    let mut q = world.query::<&mut Uav>();
    for mut u in q.iter_mut(world) {
        u.avoids = false;
    }
    schedule.add_systems(
        orca_uavs
            .after(SimSystems::Guide)
            .before(SimSystems::Actuate),
    );
}

/// The benchmark scenes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Two crossing flows (100 m/s) with wandering obstacles, at the
    /// 1 000-UAV test's density whatever the size (the square grows with √n).
    Crossing,
    /// UAVs on a sphere (50 m/s) flying to their antipodes, obstacles moving
    /// in 3-D inside it; the sphere grows with √n (constant spacing).
    Sphere,
}

impl Kind {
    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Crossing => "crossing",
            Kind::Sphere => "sphere",
        }
    }
}

/// The settings every benchmark scene runs with.
pub fn bench_config() -> SimConfig {
    SimConfig {
        dt: 0.05,
        sensing_range: 600.0,
        horizon: 6.0,
        ..Default::default()
    }
}

/// Spawns `n` UAVs and `n / 10` moving obstacles of `kind` (seeded).
pub fn spawn_scene(kind: Kind, n: usize, world: &mut World) {
    use pn_avoid::scene::generators::*;
    let scale = (n as f64 / 1000.0).sqrt();
    match kind {
        Kind::Crossing => {
            CrossingFlows {
                uavs: n,
                obstacles: n / 10,
                block: 3000.0 * scale,
                ..Default::default()
            }
            .spawn(world);
        }
        Kind::Sphere => {
            let radius = 5000.0 * scale;
            let g = Antipodal {
                layout: Layout::Sphere,
                uavs: n,
                radius,
                centre: Default::default(),
                seed: 1,
                jitter: 0.1,
                fleet: Fleet::default(),
            }
            .generate();
            let mut occ = Occupancy::new(200.0);
            for u in &g.uavs {
                occ.insert(u.motion.position, u.uav.radius);
            }
            let h = 0.6 * radius;
            let o = ObstacleBox {
                count: n / 10,
                min: glam::DVec3::splat(-h),
                max: glam::DVec3::splat(h),
                radius: (20.0, 50.0),
                speed: (5.0, 20.0),
                horizontal: false,
                seed: 2,
            }
            .generate(&mut occ);
            o.spawn(world);
            g.spawn(world);
        }
    }
}

/// The bands benchmark's encounter: a UAV at 50 m/s (heading 0.3 rad,
/// flight-path 0.05 rad, radius 5 m) and 20 moving bodies spread around it
/// by the golden angle, 300–1 915 m away, radius 20 m, every other one a
/// UAV; the planning config (margin 0.5 %, horizon 60 s).
pub fn bands_encounter() -> (
    pn_avoid::plan::Own,
    Vec<pn_avoid::plan::PlainBody>,
    pn_avoid::plan::PlanConfig,
) {
    use nalgebra::Vector3;
    use pn_avoid::guidance::{OverloadLimit, UavState};
    let state = UavState::new(Vector3::zeros(), 50.0, 0.3, 0.05);
    let own = pn_avoid::plan::Own {
        id: 0,
        state,
        velocity: state.velocity(),
        radius: 5.0,
        limit: OverloadLimit::new(3.0),
        maneuver: None,
    };
    let bodies = (0..20)
        .map(|i| {
            let a = i as f64 * 2.399_963; // golden angle: spread around
            let d = 300.0 + 85.0 * i as f64;
            pn_avoid::plan::PlainBody {
                id: i + 1,
                position: Vector3::new(d * a.cos(), d * a.sin(), 40.0 * (a * 3.0).sin()),
                velocity: Vector3::new(-30.0 * a.cos(), 20.0 * (2.0 * a).sin(), 0.0),
                radius: 20.0,
                is_uav: i % 2 == 0,
                intent: None,
            }
        })
        .collect();
    let cfg = pn_avoid::plan::PlanConfig {
        margin: 0.005,
        horizon: 60.0,
        convergence_tolerance: 1e-3,
    };
    (own, bodies, cfg)
}
