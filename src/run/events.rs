//! The bodies of a run as timed events change them, and the events'
//! application ([`crate::scene::events`]): each at the start of the step
//! at its time, before anything of that step reads the world.

use std::collections::HashMap;

use bevy_ecs::name::Name;
use bevy_ecs::prelude::*;
use serde::Serialize;

use super::{UavSummary, tidy_time};
use crate::scene::events::{Action, TimedEvent};
use crate::sim::{Flight, Guidance, Mode, Motion, Obstacle, Uav};

/// An event as it happened, in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventSummary {
    /// When it applied, s (on the step grid).
    pub at_s: f64,
    /// Its index in the scene's `events` list.
    pub index: usize,
    /// `spawn_uav`, `spawn_obstacle`, `remove`, `set_goal`,
    /// `set_velocity` or `set_waypoints`.
    pub action: &'static str,
    /// The body.
    pub name: String,
    /// Whether it took effect (a goal set for a UAV that has already
    /// arrived does not).
    pub applied: bool,
    /// Why not, when it did not.
    pub note: Option<String>,
}

/// A run's bodies by name and entity, as events change them.
#[derive(Default)]
pub(super) struct Bodies {
    /// UAVs still in the world, in spawn order.
    pub uavs: Vec<(String, Entity)>,
    /// Obstacles still in the world, in spawn order.
    pub obstacles: Vec<(String, Entity)>,
    /// Every UAV of the run, in spawn order: the summary's order.
    pub every_uav: Vec<(String, Entity)>,
    /// A UAV's place in `every_uav`.
    pub index: HashMap<Entity, usize>,
    /// An obstacle's place among every obstacle of the run.
    pub obstacle_index: HashMap<Entity, usize>,
    /// Every body's name (removed ones too: encounters name them).
    pub name_of: HashMap<Entity, String>,
    /// The bodies in the world, by name.
    pub by_name: HashMap<String, Entity>,
    /// Per UAV: peak overload, its time, saturated steps.
    pub peak: HashMap<Entity, (f64, f64, u64)>,
    /// Removed UAVs, as they were when removed.
    pub removed: HashMap<Entity, UavSummary>,
    /// When UAVs spawned by events spawned, s.
    pub spawned_at: HashMap<Entity, f64>,
}

impl Bodies {
    pub fn add_uav(&mut self, name: String, e: Entity) {
        self.index.insert(e, self.every_uav.len());
        self.every_uav.push((name.clone(), e));
        self.uavs.push((name.clone(), e));
        self.peak.insert(e, (0.0, 0.0, 0));
        self.name_of.insert(e, name.clone());
        self.by_name.insert(name, e);
    }

    pub fn add_obstacle(&mut self, name: String, e: Entity) {
        self.obstacle_index.insert(e, self.obstacle_index.len());
        self.obstacles.push((name.clone(), e));
        self.name_of.insert(e, name.clone());
        self.by_name.insert(name, e);
    }
}

/// A UAV's summary from the world (without its manoeuvres, which come
/// from the log at the end).
pub(super) fn uav_summary(world: &World, bodies: &Bodies, name: &str, e: Entity) -> UavSummary {
    let m = world.get::<Motion>(e).expect("UAV has Motion");
    let f = world.get::<Flight>(e).expect("UAV has Flight");
    let g = world.get::<Guidance>(e).expect("UAV has Guidance");
    let has_goal = world.get::<Uav>(e).is_some_and(|u| u.goal.is_some());
    let (po, pt, saturated_steps) = bodies.peak[&e];
    UavSummary {
        name: name.to_string(),
        final_position_m: m.position.to_array(),
        final_heading_deg: f.heading.to_degrees(),
        final_flight_path_deg: f.flight_path.to_degrees(),
        final_speed_mps: f.speed,
        peak_overload_g: po,
        peak_overload_time_s: tidy_time(pt),
        max_overload_g: world.get::<Uav>(e).map_or(0.0, |u| u.max_overload),
        saturated_steps,
        escape_steps: g.escapes,
        reached_goal: has_goal.then_some(g.mode == Mode::Arrived),
        spawned_s: bodies.spawned_at.get(&e).copied(),
        removed_s: None,
        maneuvers: Vec::new(),
    }
}

/// Applies one event at time `t` (s).
pub(super) fn apply(
    world: &mut World,
    bodies: &mut Bodies,
    event: &TimedEvent,
    t: f64,
) -> EventSummary {
    let mut note = None;
    let name = event.action.name().to_string();
    // validation saw every named body alive at its time
    let entity = || bodies.by_name.get(&name).copied();
    match &event.action {
        Action::SpawnUav(n, bundle) => {
            let e = world.spawn(((**bundle).clone(), Name::new(n.clone()))).id();
            bodies.add_uav(n.clone(), e);
            bodies.spawned_at.insert(e, tidy_time(t));
        }
        Action::SpawnObstacle(n, bundle) => {
            let e = world.spawn(((**bundle).clone(), Name::new(n.clone()))).id();
            bodies.add_obstacle(n.clone(), e);
        }
        Action::Remove(_) => {
            let e = entity().expect("validated: alive");
            if bodies.index.contains_key(&e) {
                let mut s = uav_summary(world, bodies, &name, e);
                s.removed_s = Some(tidy_time(t));
                bodies.removed.insert(e, s);
                bodies.uavs.retain(|(_, x)| *x != e);
            } else {
                bodies.obstacles.retain(|(_, x)| *x != e);
            }
            bodies.by_name.remove(&name);
            world.despawn(e);
        }
        Action::SetGoal(_, goal) => {
            let e = entity().expect("validated: alive");
            if world
                .get::<Guidance>(e)
                .is_some_and(|g| g.mode == Mode::Arrived)
            {
                note = Some("the UAV had already arrived: its goal is unchanged".to_string());
            } else if let Some(mut u) = world.get_mut::<Uav>(e) {
                u.goal = *goal;
            }
        }
        Action::SetPath(_, path) => {
            let e = entity().expect("validated: alive");
            if let Some(mut o) = world.get_mut::<Obstacle>(e) {
                o.path = path.clone();
                o.next_waypoint = 0;
            }
        }
    }
    EventSummary {
        at_s: tidy_time(t),
        index: event.index,
        action: event.action.kind(),
        name,
        applied: note.is_none(),
        note,
    }
}
