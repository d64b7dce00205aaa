//! The ECS components a user spawns (UAVs, obstacles) and reads back
//! (motion, guidance state). SI units and radians; vectors are glam `DVec3`.

use bevy_ecs::prelude::*;
use glam::DVec3;

use crate::guidance::{GuidanceError, ManeuverStatus, Side, UavRates};

pub use crate::plan::GainPolicy;

/// A UAV's fixed properties.
#[derive(Component, Debug, Clone, PartialEq)]
#[require(Motion, Guidance, Neighbors, Alert, GuidanceBands)]
pub struct Uav {
    /// Radius r_uav, m (added to every obstacle's radius: R_p = r_obs + r_uav).
    pub radius: f64,
    /// Maximum normal overload, g.
    pub max_overload: f64,
    /// Navigation-gain policy.
    pub gain: GainPolicy,
    /// Goal waypoint, m; `None`: hold course after each manoeuvre.
    pub goal: Option<DVec3>,
    /// Lowest allowed speed, m/s: at least (and by default)
    /// [`super::limits::MIN_UAV_SPEED`].
    pub min_speed: f64,
    /// Highest allowed speed, m/s.
    pub max_speed: f64,
    /// Whether it avoids anything (default true). A UAV with `false` flies
    /// to its goal (or straight on) through everything: a non-cooperative
    /// intruder, or a baseline.
    pub avoids: bool,
    /// Its own sensor model, instead of [`super::SimConfig::sensor`]
    /// (default `None`: the scene's; a perfect one senses perfectly).
    pub sensor: Option<Box<super::sensor_model::SensorModel>>,
    /// Deliberate speed changes (default `None`: the guidance changes the
    /// speed only through the PN command's component along the velocity).
    pub speed_control: Option<SpeedControl>,
}

/// A UAV's deliberate speed changes: the escape ([`crate::plan::escape`],
/// with [`crate::plan::EscapeGrid::speeds`]) may slow it down to its
/// `min_speed`, and with no manoeuvre under way it returns to `cruise`,
/// in both cases at most `max_rate` along its velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedControl {
    /// The speed it returns to, m/s (within its speed limits).
    pub cruise: f64,
    /// The largest deliberate speed rate, m/s² (> 0, at most
    /// [`super::limits::MAX_SPEED_RATE`]).
    pub max_rate: f64,
}

/// The defaults: a point UAV (radius 0 m) with the paper's maximum overload
/// of 5 g (the scene format's default too), the default gain policy, no
/// goal, speed limits [`super::limits::MIN_UAV_SPEED`] and ∞, avoiding.
impl Default for Uav {
    fn default() -> Self {
        Self {
            radius: 0.0,
            max_overload: super::limits::DEFAULT_MAX_OVERLOAD_G,
            gain: GainPolicy::default(),
            goal: None,
            min_speed: super::limits::MIN_UAV_SPEED,
            max_speed: f64::INFINITY,
            avoids: true,
            sensor: None,
            speed_control: None,
        }
    }
}

impl Uav {
    /// A UAV of radius `radius` (m) and maximum overload `max_overload` (g),
    /// otherwise the defaults.
    #[deprecated(
        since = "0.1.0",
        note = "positional; use `Uav::default().with_radius(r).with_max_overload(g)`"
    )]
    pub fn new(radius: f64, max_overload: f64) -> Self {
        Self::default()
            .with_radius(radius)
            .with_max_overload(max_overload)
    }

    /// With radius r_uav, m.
    pub fn with_radius(mut self, radius: f64) -> Self {
        self.radius = radius;
        self
    }

    /// With maximum normal overload, g.
    pub fn with_max_overload(mut self, max_overload: f64) -> Self {
        self.max_overload = max_overload;
        self
    }

    /// Without avoidance (see [`Uav::avoids`]).
    pub fn without_avoidance(mut self) -> Self {
        self.avoids = false;
        self
    }

    /// With a gain policy.
    pub fn with_gain(mut self, gain: GainPolicy) -> Self {
        self.gain = gain;
        self
    }

    /// With a goal waypoint.
    pub fn with_goal(mut self, goal: DVec3) -> Self {
        self.goal = Some(goal);
        self
    }

    /// With speed limits, m/s.
    pub fn with_speed_limits(mut self, min_speed: f64, max_speed: f64) -> Self {
        self.min_speed = min_speed;
        self.max_speed = max_speed;
        self
    }

    /// With deliberate speed changes: back to `cruise` (m/s), at most
    /// `max_rate` (m/s²) ([`SpeedControl`]).
    pub fn with_speed_control(mut self, cruise: f64, max_rate: f64) -> Self {
        self.speed_control = Some(SpeedControl { cruise, max_rate });
        self
    }

    /// With its own sensor model (over the scene's).
    pub fn with_sensor(mut self, sensor: super::sensor_model::SensorModel) -> Self {
        self.sensor = Some(Box::new(sensor));
        self
    }
}

/// A UAV's flight state: speed (m/s), heading ψ (rad, from +X toward +Y) and
/// flight-path angle φ (rad). The guidance integrates it every step.
#[derive(Component, Debug, Clone, Copy, PartialEq)]
pub struct Flight {
    /// Speed, m/s.
    pub speed: f64,
    /// Heading ψ, rad.
    pub heading: f64,
    /// Flight-path angle φ, rad.
    pub flight_path: f64,
}

impl Flight {
    /// The flight state of a velocity (m/s): its speed, heading and
    /// flight-path angle (heading 0 for a vertical velocity); `None` for a
    /// velocity that is zero or not finite.
    pub fn from_velocity(velocity: DVec3) -> Option<Self> {
        let (speed, heading, flight_path) =
            crate::guidance::geometry::angles_from_velocity(&super::convert::to_na(velocity))
                .ok()?;
        Some(Self {
            speed,
            heading,
            flight_path,
        })
    }

    /// Velocity vector, m/s.
    pub fn velocity(&self) -> DVec3 {
        crate::sim::convert::to_glam(&crate::guidance::geometry::velocity_from_angles(
            self.speed,
            self.heading,
            self.flight_path,
        ))
    }
}

/// Position and velocity of any body (UAV or obstacle), m and m/s. Set it
/// when spawning; afterwards the plugin writes it back from rapier after
/// every step.
#[derive(Component, Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Position (centre), m.
    pub position: DVec3,
    /// Velocity, m/s.
    pub velocity: DVec3,
}

/// How an obstacle moves.
#[derive(Debug, Clone, PartialEq)]
pub enum ObstaclePath {
    /// Constant velocity, m/s (zero: still).
    Constant(DVec3),
    /// Through `points` (m) in order at `speed` (m/s); with `cyclic` it
    /// starts over at the first point, else it stops at the last one.
    Waypoints {
        /// The waypoints, m.
        points: Vec<DVec3>,
        /// Speed along the path, m/s.
        speed: f64,
        /// Loop back to the first waypoint.
        cyclic: bool,
    },
}

/// An obstacle: a sphere of radius `radius` (m) moving along `path`.
#[derive(Component, Debug, Clone, PartialEq)]
#[require(Motion)]
pub struct Obstacle {
    /// Radius r_obs, m.
    pub radius: f64,
    /// Its motion.
    pub path: ObstaclePath,
    /// Index of the waypoint it is heading for.
    pub next_waypoint: usize,
}

impl Obstacle {
    /// A still obstacle.
    pub fn still(radius: f64) -> Self {
        Self::moving(radius, DVec3::ZERO)
    }

    /// An obstacle with constant velocity (m/s).
    pub fn moving(radius: f64, velocity: DVec3) -> Self {
        Self {
            radius,
            path: ObstaclePath::Constant(velocity),
            next_waypoint: 0,
        }
    }

    /// An obstacle flying through `points` (m) in order at `speed` (m/s),
    /// stopping at the last one.
    pub fn route(radius: f64, points: Vec<DVec3>, speed: f64) -> Self {
        Self::along(radius, points, speed, false)
    }

    /// An obstacle flying through `points` (m) in order at `speed` (m/s),
    /// starting over at the first after the last.
    pub fn patrol(radius: f64, points: Vec<DVec3>, speed: f64) -> Self {
        Self::along(radius, points, speed, true)
    }

    /// An obstacle following waypoints.
    #[deprecated(
        since = "0.1.0",
        note = "a positional bool; use `Obstacle::route` (stops) or `Obstacle::patrol` (loops)"
    )]
    pub fn waypoints(radius: f64, points: Vec<DVec3>, speed: f64, cyclic: bool) -> Self {
        Self::along(radius, points, speed, cyclic)
    }

    fn along(radius: f64, points: Vec<DVec3>, speed: f64, cyclic: bool) -> Self {
        Self {
            radius,
            path: ObstaclePath::Waypoints {
                points,
                speed,
                cyclic,
            },
            next_waypoint: 0,
        }
    }
}

/// What a UAV's guidance is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Mode {
    /// No threat, no goal to turn to: holding course, or flying straight at
    /// its goal.
    #[default]
    Cruise,
    /// A manoeuvre against `Guidance::threat` is under way.
    Avoiding,
    /// After a manoeuvre: turning back toward the goal.
    Resuming,
    /// Reached its goal (within [`super::SimConfig::goal_tolerance`]); it has
    /// left the scene: its rapier collider is removed and others no longer
    /// see it.
    Arrived,
}

/// A UAV's guidance state, written by the plugin every step.
#[derive(Component, Debug, Clone, PartialEq, Default)]
pub struct Guidance {
    /// Current mode.
    pub mode: Mode,
    /// The threat being avoided (`Avoiding` only).
    pub threat: Option<Entity>,
    /// The tangent chosen against it (plane and side).
    pub side: Option<Side>,
    /// Status of the manoeuvre.
    pub status: Option<ManeuverStatus>,
    /// Navigation gain N of the current manoeuvre.
    pub gain: Option<f64>,
    /// Avoidance-vector angle θ, rad.
    pub theta: Option<f64>,
    /// η = θ − (relative heading or flight-path angle), rad.
    pub eta: Option<f64>,
    /// Rates commanded this step.
    pub rates: UavRates,
    /// Normal overload commanded this step, g.
    pub overload: f64,
    /// The command hit the overload limit this step.
    pub saturated: bool,
    /// The current manoeuvre has converged (|η| reached the tolerance).
    pub converged: bool,
    /// The current manoeuvre's law has stopped at least once because the
    /// straight relative line already missed R_p.
    pub cleared: bool,
    /// Manoeuvres started so far.
    pub maneuvers: u32,
    /// Steps flown toward an escape velocity so far
    /// ([`super::SimConfig::escape`]).
    pub escapes: u32,
    /// The last guidance error (the UAV then holds course for that step).
    pub error: Option<GuidanceError>,
    /// Events of this step, moved into [`super::SimLog`] after guidance.
    pub(crate) events: Vec<super::SimEventKind>,
}

/// A UAV's alert levels ([`super::SimConfig::alerting`]), written every
/// step by the alert stage from the state the guidance saw: `None` and
/// empty while alerting is off or the UAV has arrived.
#[derive(Component, Debug, Clone, PartialEq, Default)]
pub struct Alert {
    /// The most severe level against any sensed body.
    pub level: crate::plan::AlertLevel,
    /// Every sensed body at preventive or above, in sensing order.
    pub against: Vec<AlertAgainst>,
}

/// A UAV's guidance bands ([`super::SimConfig::bands`]): the heading,
/// flight-path and speed intervals whose straight flight is conflict-free
/// within the horizon against every body it senses
/// ([`crate::plan::bands`], with the guidance's margin and horizon and
/// the UAV's speed limits), written by the alert stage from the state the
/// guidance saw, every step or every [`super::SimConfig::bands_every`]
/// steps; empty while bands are off or the UAV has arrived.
#[derive(Component, Debug, Clone, PartialEq, Default)]
pub struct GuidanceBands {
    /// The bands.
    pub bands: crate::plan::Bands,
    /// The step whose starting state they are of.
    pub step: u64,
}

/// A UAV's alert against one body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlertAgainst {
    /// The body.
    pub entity: Entity,
    /// The level.
    pub level: crate::plan::AlertLevel,
    /// Time until that level's separation is lost, s (0: lost).
    pub time_to_loss: f64,
}

/// One body as sensing sees it (found through rapier's broad-phase BVH).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbor {
    /// Its entity.
    pub entity: Entity,
    /// Its centre, m.
    pub position: DVec3,
    /// Its velocity, m/s.
    pub velocity: DVec3,
    /// Its radius, m.
    pub radius: f64,
    /// It is another UAV.
    pub is_uav: bool,
    /// It avoids ([`Uav::avoids`]; true for obstacles, which never
    /// manoeuvre anyway).
    pub avoids: bool,
    /// The manoeuvre this UAV announced at the end of the last step (`None`
    /// for obstacles and for UAVs not avoiding): the pair it is avoiding
    /// picks the matching side, as TCAS aircraft coordinate their senses.
    pub intent: Option<Intent>,
}

impl Neighbor {
    /// A UAV that avoids, so may manoeuvre and coordinate its side: what
    /// the planner treats as a UAV. A UAV that does not avoid (a
    /// non-cooperative intruder) is to the planner a moving obstacle: it
    /// takes no pair side, and its velocity is taken as held.
    pub fn cooperates(&self) -> bool {
        self.is_uav && self.avoids
    }
}

/// The planner's view of a neighbour record: ids are entity bits, and
/// `is_uav` is [`Neighbor::cooperates`].
impl crate::plan::Body for Neighbor {
    fn id(&self) -> u64 {
        self.entity.to_bits()
    }
    fn position(&self) -> nalgebra::Vector3<f64> {
        super::convert::to_na(self.position)
    }
    fn velocity(&self) -> nalgebra::Vector3<f64> {
        super::convert::to_na(self.velocity)
    }
    fn radius(&self) -> f64 {
        self.radius
    }
    fn is_uav(&self) -> bool {
        self.cooperates()
    }
    fn is_aircraft(&self) -> bool {
        self.is_uav
    }
    fn intent(&self) -> Option<crate::plan::Maneuver> {
        self.intent.map(|i| crate::plan::Maneuver {
            threat: i.threat.to_bits(),
            side: i.side,
        })
    }
}

/// A UAV's manoeuvre as others sense it: against which body, on which side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Intent {
    /// The body it avoids.
    pub threat: Entity,
    /// The tangent it steers to.
    pub side: crate::guidance::Side,
}

/// A UAV's neighbour candidates, kept by the sense system: the BVH leaves
/// found by the last BVH query, with an enlarged reach, reused for
/// [`super::SimConfig::sense_every`] steps. [`Neighbors::sensed`] reads the
/// bodies within the sensing range from them, in place.
#[derive(Component, Debug, Clone, PartialEq, Default)]
pub struct Neighbors {
    /// The candidates' BVH leaves.
    pub(crate) leaves: Vec<u32>,
    /// Each candidate's due step: the step, counted from `due_base`, at
    /// which the guidance reads it next (the time-to-threat schedule of
    /// [`super::guide::guide_uavs`]), at most [`DUE_NEVER`] (a due step
    /// cut short only makes a read come earlier). One byte apart from the
    /// leaves: the guidance scans every UAV's dues every step.
    pub(crate) dues: Vec<u8>,
    /// The step the due steps count from: the step of the last BVH query,
    /// or a later one the guidance moved it to (when it fell
    /// [`DUE_REBASE`] steps behind: a long [`super::SimConfig::sense_every`],
    /// a clock advanced without sensing), so that every due step fits its
    /// byte.
    pub(crate) due_base: u64,
    /// [`super::Physics`]'s insertion count at the query.
    pub(crate) generation: u64,
    /// Every body is a candidate ([`super::Sensing::AllPairs`]).
    pub(crate) all_pairs: bool,
    /// [`super::Physics`]'s acceleration epoch the schedule belongs to.
    pub(crate) epoch: u64,
    /// The step of the last BVH query (the next is due
    /// [`super::SimConfig::sense_every`] steps later).
    pub(crate) base: u64,
    /// The UAV's velocity at its last guidance, m/s: a different one now
    /// means it accelerated since.
    pub(crate) velocity: DVec3,
    /// Some certificate was issued assuming the UAV itself keeps its
    /// velocity (it had not accelerated since the step before); the first
    /// change of its velocity voids them all.
    pub(crate) still: bool,
}

impl Neighbors {
    /// The bodies other than `me` whose centre lies within `range` of
    /// `position`, among the candidates, in a stable order (BVH leaves in
    /// query order; the whole table for [`super::Sensing::AllPairs`]). They
    /// are read from the sensing table as it is now: between `Sense` and
    /// `Writeback` the state at the start of the step, after `Writeback`
    /// the new one. With `range` up to [`super::SimConfig::sensing_range`]
    /// nothing within it is missed (see [`super::SimConfig::sense_every`]).
    pub fn sensed<'a>(
        &'a self,
        physics: &'a super::Physics,
        me: Entity,
        position: DVec3,
        range: f64,
    ) -> impl Iterator<Item = &'a Neighbor> + 'a {
        self.sensed_slots(physics, me, position, range)
            .map(|(_, n)| n)
    }

    /// [`Self::sensed`], each body with its slot in the sensing table
    /// (what a sensor's latency looks up in the table's history).
    pub(crate) fn sensed_slots<'a>(
        &'a self,
        physics: &'a super::Physics,
        me: Entity,
        position: DVec3,
        range: f64,
    ) -> impl Iterator<Item = (usize, &'a Neighbor)> + 'a {
        let r2 = range * range;
        let all = self.all_pairs.then(|| {
            physics
                .table
                .iter()
                .enumerate()
                .filter_map(|(slot, n)| Some((slot, n.as_ref()?)))
        });
        let some = (!self.all_pairs).then(|| {
            self.leaves
                .iter()
                .filter_map(|&leaf| Some((leaf as usize, physics.sensed(leaf)?)))
        });
        all.into_iter()
            .flatten()
            .chain(some.into_iter().flatten())
            .filter(move |(_, n)| n.entity != me && (n.position - position).length_squared() <= r2)
    }

    /// A new query is due at `step`: bodies were inserted since the last
    /// (`generation`, [`super::Physics`]'s insertion count), its window of
    /// `every` steps ran out (or the clock went back), or the sensing mode
    /// changed.
    pub(crate) fn search_due(
        &self,
        generation: u64,
        step: u64,
        every: u32,
        all_pairs: bool,
    ) -> bool {
        self.generation != generation
            || step >= self.base + u64::from(every)
            || step < self.base
            || self.all_pairs != all_pairs
    }

    /// Number of candidates (bodies that may be within the sensing range).
    pub fn candidates(&self) -> usize {
        self.leaves.len()
    }

    /// Number of candidates the time-to-threat schedule will not read at
    /// `step` (certified threat-free until a later step).
    pub fn certified_beyond(&self, step: u64) -> usize {
        let now = step.saturating_sub(self.due_base).min(u64::from(DUE_NEVER)) as u8;
        self.dues.iter().filter(|&&d| d > now).count()
    }
}

/// The latest due step a candidate can have (a removed body's: not read
/// again before its UAV's list is rebuilt, or its dues rebased).
pub(crate) const DUE_NEVER: u8 = u8::MAX;

/// How far the guidance lets [`Neighbors::due_base`] fall behind the
/// current step before it moves it up (due steps are at most this plus 33
/// from it, well within a byte).
pub(crate) const DUE_REBASE: u64 = 64;

/// The rapier handle of a body (added by the plugin): its ball collider, a
/// standalone one (no rigid body; see the `sim` module's "Bodies").
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhysicsHandle {
    /// The ball collider, at the body's centre.
    pub collider: rapier3d_f64::prelude::ColliderHandle,
}

/// A UAV with everything it needs.
#[derive(Bundle, Debug, Clone)]
pub struct UavBundle {
    /// Properties.
    pub uav: Uav,
    /// Flight state.
    pub flight: Flight,
    /// Position (velocity follows from `flight`).
    pub motion: Motion,
}

impl UavBundle {
    /// A UAV at `position` with the given flight state.
    pub fn new(uav: Uav, position: DVec3, flight: Flight) -> Self {
        Self {
            uav,
            motion: Motion {
                position,
                velocity: flight.velocity(),
            },
            flight,
        }
    }
}

/// An obstacle with its initial position.
#[derive(Bundle, Debug, Clone)]
pub struct ObstacleBundle {
    /// Properties.
    pub obstacle: Obstacle,
    /// Initial position (the velocity follows from the path).
    pub motion: Motion,
}

impl ObstacleBundle {
    /// An obstacle at `position`.
    pub fn new(obstacle: Obstacle, position: DVec3) -> Self {
        Self {
            obstacle,
            motion: Motion {
                position,
                velocity: DVec3::ZERO,
            },
        }
    }
}
