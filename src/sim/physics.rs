//! The rapier side: the [`Physics`] resource and the systems that create,
//! move, step and read back the bodies (a standalone ball collider each).

use std::collections::HashMap;

use bevy_ecs::prelude::*;
use glam::DVec3;
use rapier3d_f64::prelude::*;

use super::components::{
    Flight, Guidance, Intent, Mode, Motion, Neighbor, Neighbors, Obstacle, ObstaclePath,
    PhysicsHandle, Uav,
};
use super::limits::{MAX_COORDINATE, MAX_OVERLOAD_G, MAX_SPEED, MAX_SPEED_LIMIT, MIN_UAV_SPEED};
use super::{PendingEvents, SimClock, SimConfig, SimError, SimEvent, SimEventKind};

/// Bit 64 of a collider's `user_data` marks a UAV; the low 64 bits are the
/// entity.
const UAV_FLAG: u128 = 1 << 64;

/// The schedule's acceleration bound per body, as a multiple of the largest
/// UAV normal acceleration (see [`super::guide::guide_uavs`]: a saturated PN
/// command also changes the speed, 0.1–0.6 % beyond the normal limit in the
/// crossing flows; a larger excess only voids the certificates).
const SCHEDULE_ACCEL_FACTOR: f64 = 1.25;

/// The rapier sets (a resource): a [`PhysicsWorld`] with zero gravity and the
/// scene's dt, and the handles of every body by entity.
#[derive(Resource)]
pub struct Physics {
    /// The rapier world. Read it freely; change bodies only through the
    /// plugin's components.
    pub world: PhysicsWorld,
    handles: HashMap<Entity, PhysicsHandle>,
    /// What sensing needs of each body, indexed like the colliders (and the
    /// BVH's leaves): kept up to date at creation, removal and writeback so
    /// that sensing touches neither the body nor the collider sets.
    pub(crate) table: Vec<Option<Neighbor>>,
    /// Copies of `table` after the last writebacks, newest first, as many
    /// as the sensor model's latency needs (empty without latency).
    pub(crate) history: std::collections::VecDeque<Vec<Option<Neighbor>>>,
    /// Each table entry's position alone (NaN where there is no body): the
    /// BVH search reads a body's centre in 24 bytes instead of its 88-byte
    /// record.
    centres: Vec<DVec3>,
    /// Bodies inserted so far: a candidate list older than an insertion may
    /// miss the new body and is rebuilt.
    pub(crate) generation: u64,
    /// The largest body speed at the last writeback, m/s.
    pub(crate) max_speed: f64,
    /// The acceleration bound of the time-to-threat schedule, m/s²: 1.25 ×
    /// the largest normal acceleration a UAV may command (max overload × g;
    /// see [`super::guide::guide_uavs`]).
    pub(crate) accel_bound: f64,
    /// Bumped whenever a body's velocity changed by more than
    /// `accel_bound · dt` in a step: it voids every certificate.
    pub(crate) accel_epoch: u64,
    /// Colliders were created, moved or removed since rapier's collision
    /// pipeline last ran ([`super::PhysicsStep::WhenSensed`]).
    stale: bool,
}

impl Physics {
    /// An empty world stepping by `dt` seconds.
    pub fn new(dt: f64) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = dt;
        Self {
            world,
            handles: HashMap::new(),
            table: Vec::new(),
            history: Default::default(),
            centres: Vec::new(),
            generation: 0,
            max_speed: 0.0,
            accel_bound: 0.0,
            accel_epoch: 0,
            stale: false,
        }
    }

    /// Runs rapier's collision pipeline if colliders changed since it last
    /// ran, so that the BVH, the contacts and scene queries are current.
    /// Needed only under [`super::PhysicsStep::WhenSensed`], by a system
    /// that queries [`Self::world`] between sensing steps; a no-op
    /// otherwise.
    pub fn refresh(&mut self) {
        if self.stale {
            self.world.detect_collisions(&(), &());
            self.stale = false;
        }
    }

    /// True when rapier's collision pipeline has run since the colliders
    /// last changed (always, after each step, under
    /// [`super::PhysicsStep::EveryStep`]).
    pub fn is_current(&self) -> bool {
        !self.stale
    }

    /// Colliders changed: run the collision pipeline now, or mark it due
    /// for the next query.
    fn changed(&mut self, when: super::PhysicsStep) {
        self.stale = true;
        if when == super::PhysicsStep::EveryStep {
            self.refresh();
        }
    }

    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.handles.len()
    }

    /// True when there is no body.
    pub fn is_empty(&self) -> bool {
        self.handles.is_empty()
    }

    /// The entity a collider belongs to, and whether it is a UAV.
    pub fn entity_of(collider: &Collider) -> (Entity, bool) {
        (
            Entity::from_bits(collider.user_data as u64),
            collider.user_data & UAV_FLAG != 0,
        )
    }

    fn insert(
        &mut self,
        entity: Entity,
        position: DVec3,
        velocity: DVec3,
        radius: f64,
        is_uav: bool,
        avoids: bool,
    ) -> PhysicsHandle {
        let user_data = entity.to_bits() as u128 | if is_uav { UAV_FLAG } else { 0 };
        let collider = ColliderBuilder::ball(radius)
            .translation(position)
            .user_data(user_data)
            .build();
        let collider = self.world.insert_collider(collider, None);
        let h = PhysicsHandle { collider };
        self.handles.insert(entity, h);
        self.generation += 1;
        let slot = Self::slot(collider);
        if self.table.len() <= slot {
            self.table.resize(slot + 1, None);
            self.centres.resize(slot + 1, DVec3::NAN);
        }
        self.centres[slot] = position;
        self.table[slot] = Some(Neighbor {
            entity,
            position,
            velocity,
            radius,
            is_uav,
            avoids,
            intent: None,
        });
        h
    }

    /// Removes an entity's body (no-op without one).
    pub(crate) fn remove(&mut self, entity: Entity) {
        if let Some(h) = self.handles.remove(&entity) {
            self.world.remove_collider(h.collider);
            self.stale = true;
            self.table[Self::slot(h.collider)] = None;
            self.centres[Self::slot(h.collider)] = DVec3::NAN;
        }
    }

    /// Records whether a body avoids (an edited `Uav::avoids`): the others
    /// plan against it as a UAV or as a moving obstacle.
    pub(crate) fn set_avoids(&mut self, entity: Entity, avoids: bool) {
        let Some(h) = self.handles.get(&entity).copied() else {
            return;
        };
        if let Some(n) = self.table[Self::slot(h.collider)].as_mut()
            && n.avoids != avoids
        {
            n.avoids = avoids;
            // certificates were issued for the old kind of body
            self.accel_epoch += 1;
        }
    }

    /// A body's new radius, in its collider and its sensing entry (no-op
    /// when it is the radius it has, or without a body).
    pub(crate) fn set_radius(&mut self, entity: Entity, radius: f64) {
        let Some(h) = self.handles.get(&entity).copied() else {
            return;
        };
        let slot = Self::slot(h.collider);
        if self.table[slot].as_ref().is_none_or(|n| n.radius == radius) {
            return;
        }
        if let Some(c) = self.world.colliders.get_mut(h.collider) {
            // a zero-radius UAV still needs a collider to be sensed
            c.set_shape(SharedShape::ball(radius.max(1e-6)));
            self.stale = true;
        }
        if let Some(n) = self.table[slot].as_mut() {
            n.radius = radius;
        }
        // the threat schedule's certificates assumed the old radius
        self.accel_epoch += 1;
    }

    /// How many times a body's velocity change exceeded the acceleration
    /// bound of the time-to-threat schedule (each time, every UAV
    /// re-evaluates all its neighbours).
    pub fn schedule_resets(&self) -> u64 {
        self.accel_epoch
    }

    /// The BVH leaf / table index of a collider.
    pub(crate) fn slot(collider: ColliderHandle) -> usize {
        collider.into_raw_parts().0 as usize
    }

    /// The sensing record of the body behind a BVH leaf.
    pub(crate) fn sensed(&self, leaf: u32) -> Option<&Neighbor> {
        self.table.get(leaf as usize).and_then(Option::as_ref)
    }

    /// The centre of the body behind a BVH leaf, as in [`Self::sensed`].
    pub(crate) fn sensed_centre(&self, leaf: u32) -> Option<DVec3> {
        self.centres
            .get(leaf as usize)
            .copied()
            .filter(|c| !c.x.is_nan())
    }
}

pub(super) fn validate_uav(
    uav: &Uav,
    flight: Option<&Flight>,
    motion: &Motion,
) -> Result<(), SimError> {
    let f = flight.ok_or(SimError::MissingFlight)?;
    let within = |v: DVec3| v.is_finite() && v.abs().max_element() <= MAX_COORDINATE;
    super::check("UAV radius", uav.radius, uav.radius >= 0.0, ">= 0 m")?;
    super::check(
        "UAV radius",
        uav.radius,
        uav.radius <= MAX_COORDINATE,
        "<= 1e9 m",
    )?;
    super::check(
        "UAV max_overload",
        uav.max_overload,
        uav.max_overload > 0.0 && uav.max_overload <= MAX_OVERLOAD_G,
        "in (0, 100] g",
    )?;
    super::check(
        "UAV speed",
        f.speed,
        (MIN_UAV_SPEED..=MAX_SPEED).contains(&f.speed),
        "in [0.001, 10000] m/s",
    )?;
    super::check("UAV heading", f.heading, true, "finite")?;
    if let Some(s) = &uav.sensor {
        s.validate()?;
    }
    super::check(
        "UAV flight-path angle",
        f.flight_path,
        f.flight_path.abs() <= std::f64::consts::FRAC_PI_2,
        "in [-pi/2, pi/2]",
    )?;
    super::check(
        "UAV min_speed",
        uav.min_speed,
        uav.min_speed >= MIN_UAV_SPEED,
        ">= 0.001 m/s",
    )?;
    // infinite: no limit (the default)
    if uav.max_speed.is_nan()
        || uav.max_speed < uav.min_speed
        || (uav.max_speed.is_finite() && uav.max_speed > MAX_SPEED_LIMIT)
    {
        return Err(SimError::Invalid {
            what: "UAV max_speed",
            value: uav.max_speed,
            expected: ">= min_speed and <= 20000 m/s (or infinite: no limit)",
        });
    }
    if let Some(c) = &uav.speed_control {
        super::check(
            "UAV speed_control.max_rate",
            c.max_rate,
            c.max_rate > 0.0 && c.max_rate <= super::limits::MAX_SPEED_RATE,
            "in (0, 980.665] m/s^2",
        )?;
        super::check(
            "UAV speed_control.cruise",
            c.cruise,
            c.cruise >= uav.min_speed && c.cruise <= uav.max_speed.min(MAX_SPEED),
            "within the UAV's speed limits (and <= 10000 m/s)",
        )?;
    }
    if !within(motion.position) {
        return Err(SimError::Invalid {
            what: "UAV position",
            value: f64::NAN,
            expected: "finite, each coordinate within 1e9 m",
        });
    }
    if let Some(goal) = uav.goal
        && !within(goal)
    {
        return Err(SimError::Invalid {
            what: "UAV goal",
            value: f64::NAN,
            expected: "finite, each coordinate within 1e9 m",
        });
    }
    match uav.gain {
        super::GainPolicy::Fixed(n) => super::check(
            "UAV gain N",
            n,
            n > crate::guidance::GAIN_LOWER_BOUND,
            "> 2",
        ),
        super::GainPolicy::FromBounds { fraction } => super::check(
            "UAV gain fraction",
            fraction,
            fraction.is_finite(),
            "finite (in [0, 1] to stay inside the bounds)",
        ),
    }
}

pub(super) fn validate_obstacle(o: &Obstacle, motion: &Motion) -> Result<(), SimError> {
    super::check(
        "obstacle radius",
        o.radius,
        o.radius > 0.0 && o.radius <= MAX_COORDINATE,
        "in (0, 1e9] m",
    )?;
    let bad = |what, expected| SimError::Invalid {
        what,
        value: f64::NAN,
        expected,
    };
    let within = |v: DVec3| v.is_finite() && v.abs().max_element() <= MAX_COORDINATE;
    let place = "finite, each coordinate within 1e9 m";
    if !within(motion.position) {
        return Err(bad("obstacle position", place));
    }
    match &o.path {
        ObstaclePath::Constant(v) if !(v.is_finite() && v.length() <= MAX_SPEED) => {
            Err(bad("obstacle velocity", "finite, at most 10000 m/s"))
        }
        ObstaclePath::Constant(_) => Ok(()),
        ObstaclePath::Waypoints { points, speed, .. } => {
            super::check(
                "obstacle speed",
                *speed,
                *speed > 0.0 && *speed <= MAX_SPEED,
                "in (0, 10000] m/s",
            )?;
            if points.is_empty() || points.iter().any(|p| !within(*p)) {
                Err(bad("obstacle waypoints", place))
            } else {
                Ok(())
            }
        }
    }
}

/// Marks an entity whose components were rejected at spawn, or whose edit
/// failed the same checks ([`SimEventKind::Rejected`]): it has no body, is
/// neither sensed nor stepped, and is not checked again. It keeps its
/// `Uav` or `Obstacle`; filter it out of your queries with
/// `Without<Rejected>`.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rejected;

/// Marks a UAV that reached its goal and left the scene, so that its body
/// is not created again. (Without it the arrived UAV got a new collider in
/// the next step's `Sync` — it has no [`PhysicsHandle`] — and lost it again
/// in `Actuate`, every step: others sensed it at its goal between the two,
/// the verifier sampled it there, and each insertion made every UAV's
/// neighbour search due at once.)
#[derive(Component)]
pub(crate) struct Departed;

/// Creates a standalone ball collider for every new UAV and obstacle; invalid ones are logged as
/// [`SimEventKind::Rejected`] and skipped. Refreshes the broad phase so the
/// new bodies are sensed in this very step.
#[allow(clippy::type_complexity)]
pub(crate) fn create_bodies(
    mut commands: Commands,
    mut physics: ResMut<Physics>,
    clock: Res<SimClock>,
    cfg: Res<SimConfig>,
    mut pending: ResMut<PendingEvents>,
    mut new: Query<
        (
            Entity,
            &mut Motion,
            Option<&Uav>,
            Option<&Flight>,
            Option<&Obstacle>,
        ),
        (
            Without<PhysicsHandle>,
            Without<Rejected>,
            Without<Departed>,
            Or<(With<Uav>, With<Obstacle>)>,
        ),
    >,
) {
    let mut created = false;
    for (entity, mut motion, uav, flight, obstacle) in &mut new {
        // a UAV spawned without its flight state takes it from its
        // velocity (it is inserted with the body)
        let derived = match (uav, flight) {
            (Some(_), None) => Flight::from_velocity(motion.velocity),
            _ => None,
        };
        let flight = flight.or(derived.as_ref());
        let result = match (uav, obstacle) {
            (Some(u), _) => validate_uav(u, flight, &motion).map(|_| (u.radius, true, u.avoids)),
            (None, Some(o)) => validate_obstacle(o, &motion).map(|_| (o.radius, false, true)),
            (None, None) => unreachable!("query filter"),
        };
        match result {
            Ok((radius, is_uav, avoids)) => {
                if let Some(u) = uav {
                    physics.accel_bound = physics
                        .accel_bound
                        .max(u.max_overload * cfg.gravity * SCHEDULE_ACCEL_FACTOR);
                }
                // the velocity it starts with, so that the first step's
                // sensing sees a moving obstacle move (found by the sweeps:
                // bounds computed for a still obstacle, then saturation)
                let velocity = match (flight, obstacle) {
                    (Some(f), _) => f.velocity(),
                    (None, Some(o)) => obstacle_velocity(&mut o.clone(), motion.position, cfg.dt),
                    (None, None) => DVec3::ZERO,
                };
                // the verifier's first sample (before the first step)
                // carries it too: its straight-line counterfactual starts
                // with the velocity the body really has
                motion.velocity = velocity;
                // A zero-radius UAV still needs a collider to be sensed.
                let h = physics.insert(
                    entity,
                    motion.position,
                    velocity,
                    radius.max(1e-6),
                    is_uav,
                    avoids,
                );
                physics.max_speed = physics.max_speed.max(velocity.length());
                commands.entity(entity).insert(h);
                if let Some(f) = derived {
                    commands.entity(entity).insert(f);
                }
                created = true;
            }
            Err(e) => {
                pending.0.push(SimEvent {
                    step: clock.step,
                    time: clock.time,
                    entity,
                    kind: SimEventKind::Rejected(e),
                });
                commands.entity(entity).insert(Rejected);
            }
        }
    }
    if created {
        physics.changed(cfg.physics_step);
    }
}

/// Removes the bodies of despawned entities (and of entities whose
/// [`PhysicsHandle`] was removed).
pub(crate) fn remove_despawned(
    mut physics: ResMut<Physics>,
    mut removed: RemovedComponents<PhysicsHandle>,
) {
    for entity in removed.read() {
        physics.remove(entity);
    }
}

/// Integrates each UAV's flight state over dt with the commanded rates
/// (speed clamped to its limits) and moves it (its [`Motion`] and its
/// collider) by the mean of the old and new velocity times dt; its
/// `Motion::velocity` becomes the new velocity. UAVs that arrived leave the
/// scene.
pub(crate) fn actuate_uavs(
    mut commands: Commands,
    cfg: Res<SimConfig>,
    ticks: bevy_ecs::system::SystemChangeTick,
    mut actuated: ResMut<Actuated>,
    mut physics: ResMut<Physics>,
    mut q: Query<(
        Entity,
        &Uav,
        &mut Flight,
        &mut Motion,
        &Guidance,
        &PhysicsHandle,
    )>,
) {
    let dt = cfg.dt;
    actuated.0 = ticks.this_run();
    for (entity, uav, mut flight, mut motion, g, h) in &mut q {
        if g.mode == Mode::Arrived {
            physics.remove(entity);
            commands
                .entity(entity)
                .remove::<PhysicsHandle>()
                .insert(Departed);
            continue;
        }
        // the velocity at the start of the step: the last actuation's
        // (bit for bit `flight.velocity()`), unless the flight state was
        // changed since (spawned, or set by a user's or another
        // controller's system) — trigonometry is most of a cruising UAV's
        // actuation
        let v0 = if flight.is_changed() {
            flight.velocity()
        } else {
            motion.velocity
        };
        let r = g.rates;
        let speed = (flight.speed + r.speed_rate * dt).clamp(uav.min_speed, uav.max_speed);
        let (heading, flight_path) = r.advance_angles(flight.heading, flight.flight_path, dt);
        let v1 = if speed == flight.speed
            && heading == flight.heading
            && flight_path == flight.flight_path
        {
            v0
        } else {
            let f = &mut *flight;
            (f.speed, f.heading, f.flight_path) = (speed, heading, flight_path);
            f.velocity()
        };
        // the trapezoidal step of the guidance core's integrator
        let p1 = motion.position + (v0 + v1) * 0.5 * dt;
        move_body(&mut physics, h, &mut motion, p1, v1);
    }
}

/// The change tick of the last `actuate_uavs` run (a resource): a UAV
/// whose [`Flight`] has not changed since has `Motion::velocity` equal, bit
/// for bit, to `flight.velocity()` (the actuation wrote both), so the
/// guidance can skip the trigonometry.
#[derive(Resource, Debug, Clone, Copy, Default)]
pub struct Actuated(pub(crate) bevy_ecs::change_detection::Tick);

/// Moves a body to `position` with `velocity`: its [`Motion`] and its
/// collider (the BVH follows in [`step_physics`]).
fn move_body(
    physics: &mut Physics,
    h: &PhysicsHandle,
    motion: &mut Motion,
    position: DVec3,
    velocity: DVec3,
) {
    physics.world.colliders[h.collider].set_translation(position);
    motion.position = position;
    motion.velocity = velocity;
}

/// Moves each obstacle by its path's velocity over dt.
pub(crate) fn actuate_obstacles(
    cfg: Res<SimConfig>,
    mut physics: ResMut<Physics>,
    mut q: Query<(&mut Obstacle, &mut Motion, &PhysicsHandle)>,
) {
    for (mut o, mut motion, h) in &mut q {
        // the progress written only when it moves: `Changed<Obstacle>` then
        // means an edit (or a waypoint passed), not every step
        let (v, next) = path_velocity(&o, motion.position, cfg.dt);
        if next != o.next_waypoint {
            o.next_waypoint = next;
        }
        let p = motion.position + v * cfg.dt;
        move_body(&mut physics, h, &mut motion, p, v);
    }
}

/// The velocity an obstacle flies with over the next step, with its path's
/// progress advanced ([`path_velocity`]).
fn obstacle_velocity(o: &mut Obstacle, position: DVec3, dt: f64) -> DVec3 {
    let (v, next) = path_velocity(o, position, dt);
    o.next_waypoint = next;
    v
}

/// The velocity an obstacle flies with over the next step, and the index of
/// the waypoint it then flies to. A waypoint path aims at the next waypoint
/// and lands on it exactly; waypoints reached are passed over.
fn path_velocity(o: &Obstacle, position: DVec3, dt: f64) -> (DVec3, usize) {
    let next = o.next_waypoint;
    match &o.path {
        ObstaclePath::Constant(v) => (*v, next),
        ObstaclePath::Waypoints {
            points,
            speed,
            cyclic,
        } => {
            let n = points.len();
            let mut i = next;
            // skip waypoints already reached (at most one full lap)
            for _ in 0..n {
                if i >= n {
                    if *cyclic {
                        i = 0;
                    } else {
                        break;
                    }
                }
                if (points[i] - position).length() > 1e-9 {
                    break;
                }
                i += 1;
            }
            if i >= n && !*cyclic {
                return (DVec3::ZERO, n);
            }
            let i = i % n;
            let d = points[i] - position;
            let dist = d.length();
            if dist <= 1e-9 {
                return (DVec3::ZERO, i);
            }
            (d / dist * speed.min(dist / dt), i)
        }
    }
}

/// The rapier step: its collision pipeline (broad-phase BVH update for the
/// moved colliders, narrow phase). The bodies are standalone colliders that
/// the actuation moves; rapier's dynamics would have nothing to integrate
/// or solve (see [`super`]'s "Bodies").
pub(crate) fn step_physics(mut physics: ResMut<Physics>, cfg: Res<SimConfig>) {
    physics.changed(cfg.physics_step);
}

/// Under [`super::PhysicsStep::WhenSensed`]: rapier's collision pipeline,
/// for the colliders changed since it last ran, when some UAV's BVH query
/// is due in this step's `Sense` (the same test as
/// [`super::sense::sense_neighbors`]'s), so that the query reads the BVH
/// at the bodies' current positions, as it would after every step.
pub(crate) fn refresh_for_sensing(
    mut physics: ResMut<Physics>,
    cfg: Res<SimConfig>,
    clock: Res<SimClock>,
    q: Query<(&Neighbors, &Guidance), With<Uav>>,
) {
    if physics.is_current() || cfg.sensing == super::Sensing::AllPairs {
        return;
    }
    let every = cfg.sense_every.max(1);
    let due = q.iter().any(|(n, g)| {
        g.mode != Mode::Arrived && n.search_due(physics.generation, clock.step, every, false)
    });
    if due {
        physics.refresh();
    }
}

/// Each body's new [`Motion`] into the sensing table: what the others sense
/// next step.
pub(crate) fn write_back(
    mut physics: ResMut<Physics>,
    cfg: Res<SimConfig>,
    q: Query<(&PhysicsHandle, &Motion, Option<&Guidance>, Option<&Uav>)>,
) {
    let physics = &mut *physics;
    let mut max_speed2 = 0.0f64;
    // a velocity change beyond the schedule's bound (with a rounding margin
    // far below what the certificates keep)
    let max_dv = physics.accel_bound * physics.world.integration_parameters.dt * (1.0 - 1e-9);
    let mut jolt = false;
    // the longest latency any UAV senses with
    let mut latency = cfg.active_sensor().map_or(0, |s| s.latency_steps as usize);
    for (h, m, g, u) in &q {
        if let Some(s) = u.and_then(|u| cfg.sensor_of(u)) {
            latency = latency.max(s.latency_steps as usize);
        }
        let slot = Physics::slot(h.collider);
        if let Some(n) = physics.table[slot].as_mut() {
            n.position = m.position;
            physics.centres[slot] = m.position;
            jolt |= (m.velocity - n.velocity).length() > max_dv;
            n.velocity = m.velocity;
            n.intent = g.filter(|g| g.mode == Mode::Avoiding).and_then(|g| {
                Some(Intent {
                    threat: g.threat?,
                    side: g.side?,
                })
            });
        }
        max_speed2 = max_speed2.max(m.velocity.length_squared());
    }
    physics.max_speed = max_speed2.sqrt();
    if jolt {
        physics.accel_epoch += 1;
    }
    // what a sensor with latency reads: the table after each writeback
    let k = latency;
    if k == 0 {
        physics.history.clear();
    } else {
        while physics.history.len() > k + 1 {
            physics.history.pop_back();
        }
        let mut copy = if physics.history.len() > k {
            physics.history.pop_back().unwrap_or_default()
        } else {
            Vec::new()
        };
        copy.clear();
        copy.extend_from_slice(&physics.table);
        physics.history.push_front(copy);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waypoints_are_followed_and_landed_on() {
        let mut o = Obstacle::route(
            1.0,
            vec![DVec3::new(10.0, 0.0, 0.0), DVec3::new(10.0, 10.0, 0.0)],
            4.0,
        );
        let dt = 1.0;
        let mut p = DVec3::ZERO;
        let mut trace = vec![];
        for _ in 0..8 {
            let v = obstacle_velocity(&mut o, p, dt);
            p += v * dt;
            trace.push(p);
        }
        assert_eq!(trace[2], DVec3::new(10.0, 0.0, 0.0)); // 4 + 4 + 2
        assert_eq!(trace[5], DVec3::new(10.0, 10.0, 0.0));
        assert_eq!(trace[7], DVec3::new(10.0, 10.0, 0.0)); // stops at the end
    }

    #[test]
    fn cyclic_waypoints_loop() {
        let pts = vec![DVec3::ZERO, DVec3::new(2.0, 0.0, 0.0)];
        let mut o = Obstacle::patrol(1.0, pts, 1.0);
        let mut p = DVec3::ZERO;
        let mut xs = vec![];
        for _ in 0..6 {
            p += obstacle_velocity(&mut o, p, 1.0);
            xs.push(p.x);
        }
        assert_eq!(xs, vec![1.0, 2.0, 1.0, 0.0, 1.0, 2.0]);
    }
}
