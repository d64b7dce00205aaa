//! Seeded scene generators that spawn many UAVs and obstacles into a world
//! in a few lines (tests, benches, and the scene files' generators).

use bevy_ecs::prelude::*;
use glam::DVec3;

use super::components::{Flight, GainPolicy, Obstacle, ObstacleBundle, Uav, UavBundle};

/// A small, fast, seeded generator (SplitMix64): the same seed gives the same
/// scene on every platform.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// Two perpendicular flows of UAVs crossing a square in which obstacles
/// wander: flow A flies along +X, flow B along +Y, each UAV to the point
/// opposite its start; obstacles move at constant velocity in random
/// horizontal directions.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossingFlows {
    /// UAVs in all (half per flow).
    pub uavs: usize,
    /// Moving obstacles.
    pub obstacles: usize,
    /// Seed.
    pub seed: u64,
    /// UAV speed, m/s.
    pub speed: f64,
    /// UAV radius, m.
    pub uav_radius: f64,
    /// UAV maximum overload, g.
    pub max_overload: f64,
    /// Gain policy of every UAV.
    pub gain: GainPolicy,
    /// Side of the square each flow's block of UAVs fills, m; the crossing
    /// square has the same side.
    pub block: f64,
    /// Half-height of the altitude band, m.
    pub band: f64,
    /// Obstacle radius range, m.
    pub obstacle_radius: (f64, f64),
    /// Obstacle speed range, m/s.
    pub obstacle_speed: (f64, f64),
}

impl Default for CrossingFlows {
    fn default() -> Self {
        Self {
            uavs: 1000,
            obstacles: 100,
            seed: 1,
            speed: 100.0,
            uav_radius: 5.0,
            max_overload: 3.0,
            gain: GainPolicy::default(),
            block: 3000.0,
            band: 50.0,
            obstacle_radius: (20.0, 50.0),
            obstacle_speed: (5.0, 20.0),
        }
    }
}

/// Clearance kept between any two spawned bodies' spheres, m.
const SPAWN_GAP: f64 = 10.0;

impl CrossingFlows {
    /// Spawns the scene; returns the UAV entities. UAVs sit on jittered
    /// grids outside the crossing square; obstacles inside it, at least
    /// [`SPAWN_GAP`] apart and from the square's edge.
    pub fn spawn(&self, world: &mut World) -> Vec<Entity> {
        self.spawn_all(world).0
    }

    /// Spawns the scene; returns the UAV and the obstacle entities.
    pub fn spawn_all(&self, world: &mut World) -> (Vec<Entity>, Vec<Entity>) {
        let mut rng = SplitMix64::new(self.seed);
        let b = self.block;
        let half = b / 2.0;
        // obstacles inside the crossing square
        let mut obstacles: Vec<(DVec3, f64)> = Vec::with_capacity(self.obstacles);
        let mut obstacle_entities = Vec::with_capacity(self.obstacles);
        let mut tries = 0;
        while obstacles.len() < self.obstacles && tries < 100 * self.obstacles.max(1) {
            tries += 1;
            let r = rng.range(self.obstacle_radius.0, self.obstacle_radius.1);
            // inside the crossing square, clear of both UAV blocks
            let m = half - self.obstacle_radius.1 - SPAWN_GAP;
            let p = DVec3::new(
                rng.range(-m, m),
                rng.range(-m, m),
                rng.range(-self.band, self.band),
            );
            if obstacles
                .iter()
                .any(|(q, rq)| (p - *q).length() < r + rq + SPAWN_GAP)
            {
                continue;
            }
            let dir = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
            let s = rng.range(self.obstacle_speed.0, self.obstacle_speed.1);
            let v = DVec3::new(dir.cos(), dir.sin(), 0.0) * s;
            obstacle_entities.push(
                world
                    .spawn(ObstacleBundle::new(Obstacle::moving(r, v), p))
                    .id(),
            );
            obstacles.push((p, r));
        }
        // UAV blocks: a square grid per flow, jittered
        let per_flow = self.uavs.div_ceil(2);
        let side = (per_flow as f64).sqrt().ceil() as usize;
        let cell = b / side as f64;
        let mut uavs = Vec::with_capacity(self.uavs);
        for flow in 0..2 {
            for k in 0..per_flow {
                if uavs.len() == self.uavs {
                    break;
                }
                let (i, j) = (k / side, k % side);
                let jit = 0.3 * cell;
                let along = -half - b + (i as f64 + 0.5) * cell + rng.range(-jit, jit);
                let across = -half + (j as f64 + 0.5) * cell + rng.range(-jit, jit);
                let z = rng.range(-self.band, self.band);
                let (p, heading, goal) = if flow == 0 {
                    (
                        DVec3::new(along, across, z),
                        0.0,
                        DVec3::new(along + 2.0 * b + b / 2.0, across, z),
                    )
                } else {
                    (
                        DVec3::new(across, along, z),
                        std::f64::consts::FRAC_PI_2,
                        DVec3::new(across, along + 2.0 * b + b / 2.0, z),
                    )
                };
                let uav = Uav::new(self.uav_radius, self.max_overload)
                    .with_gain(self.gain)
                    .with_goal(goal)
                    .with_speed_limits(0.5 * self.speed, 1.5 * self.speed);
                let flight = Flight {
                    speed: self.speed,
                    heading,
                    flight_path: 0.0,
                };
                uavs.push(world.spawn(UavBundle::new(uav, p, flight)).id());
            }
        }
        (uavs, obstacle_entities)
    }
}
