//! Seeded scene generators that spawn many UAVs and obstacles into a world
//! in a few lines (tests, benches, and the scene files' generators).

use bevy_ecs::prelude::*;
use glam::DVec3;

use crate::sim::limits::MIN_UAV_SPEED;
use crate::sim::{Flight, GainPolicy, Obstacle, ObstacleBundle, Uav, UavBundle};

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
pub const SPAWN_GAP: f64 = 10.0;

impl CrossingFlows {
    /// What its UAVs share.
    fn fleet(&self) -> Fleet {
        Fleet {
            speed: self.speed,
            uav_radius: self.uav_radius,
            max_overload: self.max_overload,
            gain: self.gain,
        }
    }

    /// Spawns the scene; returns the UAV entities. UAVs sit on jittered
    /// grids outside the crossing square; obstacles inside it, at least
    /// [`SPAWN_GAP`] apart and from the square's edge.
    pub fn spawn(&self, world: &mut World) -> Vec<Entity> {
        self.spawn_all(world).0
    }

    /// Spawns the scene; returns the UAV and the obstacle entities.
    pub fn spawn_all(&self, world: &mut World) -> (Vec<Entity>, Vec<Entity>) {
        self.generate().spawn(world)
    }

    /// The scene's bodies, not spawned.
    pub fn generate(&self) -> Generated {
        let mut rng = SplitMix64::new(self.seed);
        let b = self.block;
        let half = b / 2.0;
        // obstacles inside the crossing square
        // placed obstacles, in a hash grid (a list scan is quadratic)
        let mut placed = Occupancy::new(4.0 * (self.obstacle_radius.1 + SPAWN_GAP));
        let mut out = Generated::default();
        let mut tries = 0;
        while out.obstacles.len() < self.obstacles
            && tries < 100usize.saturating_mul(self.obstacles.max(1))
        {
            tries += 1;
            let r = rng.range(self.obstacle_radius.0, self.obstacle_radius.1);
            // inside the crossing square, clear of both UAV blocks
            let m = half - self.obstacle_radius.1 - SPAWN_GAP;
            let p = DVec3::new(
                rng.range(-m, m),
                rng.range(-m, m),
                rng.range(-self.band, self.band),
            );
            if !placed.clear(p, r + SPAWN_GAP) {
                continue;
            }
            let dir = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
            let s = rng.range(self.obstacle_speed.0, self.obstacle_speed.1);
            let v = DVec3::new(dir.cos(), dir.sin(), 0.0) * s;
            out.obstacles
                .push(ObstacleBundle::new(Obstacle::moving(r, v), p));
            placed.insert(p, r);
        }
        // UAV blocks: a square grid per flow, jittered
        let per_flow = self.uavs.div_ceil(2);
        let side = (per_flow as f64).sqrt().ceil() as usize;
        let cell = b / side as f64;
        for flow in 0..2 {
            for k in 0..per_flow {
                if out.uavs.len() == self.uavs {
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
                let uav = self.fleet().uav(goal);
                let flight = Flight {
                    speed: self.speed,
                    heading,
                    flight_path: 0.0,
                };
                out.uavs.push(UavBundle::new(uav, p, flight));
            }
        }
        out
    }
}

/// Bodies a generator made, not yet spawned.
#[derive(Debug, Clone, Default)]
pub struct Generated {
    /// UAVs.
    pub uavs: Vec<UavBundle>,
    /// Obstacles.
    pub obstacles: Vec<ObstacleBundle>,
}

impl Generated {
    /// Spawns the bodies (obstacles first, then UAVs); returns the UAV and
    /// the obstacle entities in order.
    pub fn spawn(self, world: &mut World) -> (Vec<Entity>, Vec<Entity>) {
        let obstacles = world.spawn_batch(self.obstacles).collect();
        let uavs = world.spawn_batch(self.uavs).collect();
        (uavs, obstacles)
    }
}

/// What every UAV of a generated fleet shares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fleet {
    /// Speed, m/s.
    pub speed: f64,
    /// Radius, m.
    pub uav_radius: f64,
    /// Maximum overload, g.
    pub max_overload: f64,
    /// Gain policy.
    pub gain: GainPolicy,
}

impl Default for Fleet {
    fn default() -> Self {
        Self {
            speed: 50.0,
            uav_radius: 5.0,
            max_overload: 3.0,
            gain: GainPolicy::default(),
        }
    }
}

impl Fleet {
    /// A UAV of this fleet flying to `goal`, with speed limits 0.5–1.5 ×
    /// its speed (the lower one at least [`MIN_UAV_SPEED`]).
    fn uav(&self, goal: DVec3) -> Uav {
        Uav::default()
            .with_radius(self.uav_radius)
            .with_max_overload(self.max_overload)
            .with_gain(self.gain)
            .with_goal(goal)
            .with_speed_limits((0.5 * self.speed).max(MIN_UAV_SPEED), 1.5 * self.speed)
    }

    /// A UAV at `p` flying straight at `goal`.
    fn uav_to(&self, p: DVec3, goal: DVec3) -> UavBundle {
        let d = goal - p;
        let horizontal = d.x.hypot(d.y);
        let flight = Flight {
            speed: self.speed,
            heading: if horizontal > 0.0 {
                d.y.atan2(d.x)
            } else {
                0.0
            },
            flight_path: d.z.atan2(horizontal),
        };
        UavBundle::new(self.uav(goal), p, flight)
    }
}

/// Where [`Antipodal`] puts its UAVs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// Evenly on a horizontal circle.
    Ring,
    /// Evenly on a sphere (a Fibonacci lattice).
    Sphere,
}

/// UAVs evenly on a ring or a sphere around `centre`, each flying to the
/// antipodal point: every path crosses the centre at the same time, the
/// classic stress test of reciprocal avoidance (RVO2-3D's "sphere" example).
#[derive(Debug, Clone, PartialEq)]
pub struct Antipodal {
    /// Ring or sphere.
    pub layout: Layout,
    /// UAVs.
    pub uavs: usize,
    /// Radius of the ring or sphere, m.
    pub radius: f64,
    /// Its centre, m.
    pub centre: DVec3,
    /// Seed of the jitter.
    pub seed: u64,
    /// Random displacement of each start, as a fraction of the spacing
    /// between neighbours (0: exact lattice; at most 0.25).
    pub jitter: f64,
    /// The UAVs' shared properties.
    pub fleet: Fleet,
}

impl Antipodal {
    /// Mean distance between neighbouring starts, m.
    pub fn spacing(&self) -> f64 {
        let n = self.uavs.max(1) as f64;
        match self.layout {
            Layout::Ring => std::f64::consts::TAU * self.radius / n,
            // area per point on the sphere, as a hexagonal cell
            Layout::Sphere => (4.0 * std::f64::consts::PI / n).sqrt() * self.radius * 0.95,
        }
    }

    /// The bodies, not spawned.
    pub fn generate(&self) -> Generated {
        let mut rng = SplitMix64::new(self.seed);
        let n = self.uavs;
        let spacing = self.spacing();
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let mut out = Generated::default();
        out.uavs.reserve(n);
        for i in 0..n {
            let dir = match self.layout {
                Layout::Ring => {
                    let a = std::f64::consts::TAU * i as f64 / n as f64;
                    DVec3::new(a.cos(), a.sin(), 0.0)
                }
                Layout::Sphere => {
                    let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    let a = golden * i as f64;
                    DVec3::new(r * a.cos(), r * a.sin(), z)
                }
            };
            let mut p = dir * self.radius;
            if self.jitter > 0.0 {
                let j = self.jitter * spacing;
                let off = DVec3::new(rng.range(-j, j), rng.range(-j, j), rng.range(-j, j));
                p = match self.layout {
                    // along the ring and vertically
                    Layout::Ring => {
                        let t = DVec3::new(-dir.y, dir.x, 0.0);
                        p + t * off.x + DVec3::Z * off.z
                    }
                    // on the sphere
                    Layout::Sphere => (p + off).normalize_or(dir) * self.radius,
                };
            }
            let start = self.centre + p;
            let goal = self.centre - p;
            out.uavs.push(self.fleet.uav_to(start, goal));
        }
        out
    }
}

/// A block of `nx × ny × nz` UAVs on a grid, all flying the same way for
/// `distance`: two such blocks facing each other make head-on traffic.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Counts along the block's axes (across-track, along-track, vertical).
    pub counts: [usize; 3],
    /// Distance between neighbours, m.
    pub spacing: f64,
    /// Centre of the block, m.
    pub centre: DVec3,
    /// Heading of every UAV, radians.
    pub heading: f64,
    /// How far each flies to its goal, m.
    pub distance: f64,
    /// Seed of the jitter.
    pub seed: u64,
    /// Random displacement as a fraction of the spacing (at most 0.25).
    pub jitter: f64,
    /// The UAVs' shared properties.
    pub fleet: Fleet,
}

impl Grid {
    /// UAVs in the block.
    pub fn len(&self) -> usize {
        self.counts.iter().fold(1usize, |a, &b| a.saturating_mul(b))
    }

    /// Whether the block is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The bodies, not spawned.
    pub fn generate(&self) -> Generated {
        let mut rng = SplitMix64::new(self.seed);
        let along = DVec3::new(self.heading.cos(), self.heading.sin(), 0.0);
        let across = DVec3::new(-along.y, along.x, 0.0);
        let [nx, ny, nz] = self.counts;
        let half = |n: usize| (n as f64 - 1.0) / 2.0;
        let j = self.jitter * self.spacing;
        let mut out = Generated::default();
        out.uavs.reserve(self.len());
        for k in 0..nz {
            for i in 0..ny {
                for c in 0..nx {
                    let mut p = self.centre
                        + across * (c as f64 - half(nx)) * self.spacing
                        + along * (i as f64 - half(ny)) * self.spacing
                        + DVec3::Z * (k as f64 - half(nz)) * self.spacing;
                    if j > 0.0 {
                        p += DVec3::new(rng.range(-j, j), rng.range(-j, j), rng.range(-j, j));
                    }
                    out.uavs
                        .push(self.fleet.uav_to(p, p + along * self.distance));
                }
            }
        }
        out
    }
}

/// Obstacles at random places in a box, each moving at a constant velocity
/// in a random 3-D direction (or horizontally), kept [`SPAWN_GAP`] clear of
/// each other and of the bodies already placed.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleBox {
    /// Obstacles.
    pub count: usize,
    /// Lower corner, m.
    pub min: DVec3,
    /// Upper corner, m.
    pub max: DVec3,
    /// Radius range, m.
    pub radius: (f64, f64),
    /// Speed range, m/s (both 0: still obstacles).
    pub speed: (f64, f64),
    /// Move only horizontally.
    pub horizontal: bool,
    /// Seed.
    pub seed: u64,
}

impl ObstacleBox {
    /// The obstacles, not spawned, clear of `occupied` (which they are added
    /// to). Gives up after `100 × count` rejected draws, so a box too small
    /// for its count yields fewer obstacles (see [`Generated::obstacles`];
    /// the scene loader refuses such a generator by name).
    pub fn generate(&self, occupied: &mut Occupancy) -> Generated {
        let mut rng = SplitMix64::new(self.seed);
        let mut out = Generated::default();
        let mut tries = 0usize;
        while out.obstacles.len() < self.count && tries < 100usize.saturating_mul(self.count) {
            tries += 1;
            let r = rng.range(self.radius.0, self.radius.1);
            let p = DVec3::new(
                rng.range(self.min.x, self.max.x),
                rng.range(self.min.y, self.max.y),
                rng.range(self.min.z, self.max.z),
            );
            let dir = if self.horizontal {
                let a = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
                DVec3::new(a.cos(), a.sin(), 0.0)
            } else {
                // uniform on the sphere
                let z = rng.range(-1.0, 1.0);
                let a = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
                let s = (1.0 - z * z).sqrt();
                DVec3::new(s * a.cos(), s * a.sin(), z)
            };
            let v = dir * rng.range(self.speed.0, self.speed.1);
            if occupied.clear(p, r + SPAWN_GAP) {
                occupied.insert(p, r);
                out.obstacles
                    .push(ObstacleBundle::new(Obstacle::moving(r, v), p));
            }
        }
        out
    }
}

/// A placed sphere: centre, radius, index.
type Placed = (DVec3, f64, usize);

/// A hash grid of placed spheres, to keep new bodies clear of old ones in
/// O(1) per query.
#[derive(Debug, Clone)]
pub struct Occupancy {
    cell: f64,
    largest: f64,
    len: usize,
    cells: std::collections::HashMap<(i64, i64, i64), Vec<Placed>>,
}

impl Occupancy {
    /// An empty grid with cells of side `cell` m.
    pub fn new(cell: f64) -> Self {
        Self {
            cell: cell.max(1e-3),
            largest: 0.0,
            len: 0,
            cells: Default::default(),
        }
    }

    fn key(&self, p: DVec3) -> (i64, i64, i64) {
        let c = (p / self.cell).floor();
        (c.x as i64, c.y as i64, c.z as i64)
    }

    /// Adds a sphere; returns its index (0, 1, … in insertion order).
    pub fn insert(&mut self, p: DVec3, r: f64) -> usize {
        self.largest = self.largest.max(r);
        let k = self.key(p);
        let id = self.len;
        self.len += 1;
        self.cells.entry(k).or_default().push((p, r, id));
        id
    }

    /// The indices of the placed spheres whose centres are within `range`
    /// of `p` (any radius), in index order: the neighbour search of
    /// `report::check_scene`, with cells of the sensing range.
    pub fn within(&self, p: DVec3, range: f64) -> Vec<usize> {
        let span = (range / self.cell).ceil().min(1e6) as i64;
        let (x, y, z) = self.key(p);
        let around = |c: i64| c.saturating_sub(span)..=c.saturating_add(span);
        let mut out = Vec::new();
        for i in around(x) {
            for j in around(y) {
                for k in around(z) {
                    for hit in self.cells.get(&(i, j, k)).into_iter().flatten() {
                        if (p - hit.0).length() <= range {
                            out.push(hit.2);
                        }
                    }
                }
            }
        }
        out.sort_unstable();
        out
    }

    /// The lowest-index placed sphere that a sphere of radius `r` at `p`
    /// would overlap (centre distance < sum of radii), as (centre, radius,
    /// index).
    pub fn touching(&self, p: DVec3, r: f64) -> Option<Placed> {
        let reach = r + self.largest;
        let span = (reach / self.cell).ceil() as i64;
        let (x, y, z) = self.key(p);
        // a huge sphere (more cells around it than occupied ones): scan
        // every occupied cell instead, so that a query costs at most the
        // number of placed spheres (radii far larger than the cells made a
        // generator that could not place its bodies run for hours)
        let side = 2 * span.min(1 << 20) + 1;
        if side.saturating_mul(side).saturating_mul(side) > self.cells.len() as i64 {
            return self
                .cells
                .values()
                .flatten()
                .filter(|(q, rq, _)| (p - *q).length() < r + rq)
                .min_by_key(|h| h.2)
                .copied();
        }
        let mut best: Option<Placed> = None;
        let around = |c: i64| c.saturating_sub(span)..=c.saturating_add(span);
        for i in around(x) {
            for j in around(y) {
                for k in around(z) {
                    for hit in self.cells.get(&(i, j, k)).into_iter().flatten() {
                        if (p - hit.0).length() < r + hit.1 && best.is_none_or(|b| hit.2 < b.2) {
                            best = Some(*hit);
                        }
                    }
                }
            }
        }
        best
    }

    /// Whether a sphere of radius `r` at `p` touches nothing placed.
    pub fn clear(&self, p: DVec3, r: f64) -> bool {
        self.touching(p, r).is_none()
    }
}
