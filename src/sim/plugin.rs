//! The plugin as a `bevy_app` plugin (feature `app`), for apps that run
//! their own schedules: it adds the systems of [`super::install`] to an
//! existing schedule ([`bevy_app::FixedUpdate`] unless told otherwise,
//! [`PnAvoidPlugin::in_schedule`]), beside the app's own systems there,
//! and sets bevy's fixed timestep to the configured step.
//!
//! ```
//! use bevy_app::{App, FixedUpdate};
//! use bevy_ecs::prelude::*;
//! use glam::DVec3;
//! use pn_avoid::sim::*;
//!
//! let mut app = App::new();
//! // what drives FixedUpdate (in bevy's MinimalPlugins and DefaultPlugins)
//! app.add_plugins(bevy_time::TimePlugin);
//! app.add_plugins(PnAvoidPlugin::new(SimConfig { dt: 0.05, ..Default::default() }));
//! app.world_mut().spawn(UavBundle::new(
//!     Uav::default().with_radius(5.0).with_max_overload(3.0),
//!     DVec3::ZERO,
//!     Flight { speed: 50.0, heading: 0.0, flight_path: 0.0 },
//! ));
//! app.update();
//! assert!(app.world().get_resource::<PnAvoidError>().is_none());
//! ```
//!
//! # The step
//!
//! One run of the schedule is one step of `SimConfig::dt`, so the plugin
//! inserts `Time<Fixed>` with that timestep: in `FixedUpdate`, simulated
//! time follows app time (with bevy's default 64 Hz and `dt = 0.05`, 100 s
//! of app time were 320 s of simulated time before). Something must run the
//! fixed schedule: bevy_time's `TimePlugin` (part of `MinimalPlugins` and
//! `DefaultPlugins`); a bare `App::new()` never steps, and the plugin
//! warns (through `log`) when `TimePlugin` is missing. Changing the fixed
//! timestep afterwards leaves `dt` as configured: each step is still `dt`
//! of simulated time (the plugin warns once when they differ). In another
//! schedule ([`PnAvoidPlugin::in_schedule`]) each run is one step, whoever
//! runs it.
//!
//! # Events
//!
//! [`super::SimEvent`]s are registered as messages (`add_message`): read
//! them with a `MessageReader<SimEvent>` in any schedule; the app's message
//! update drains them as for any message. [`super::SimLog`] keeps them too
//! unless its `keep` is set to false.
//!
//! # A bad configuration
//!
//! The plugin never panics on it: it logs the error (`log::error!`, which
//! bevy's `LogPlugin` shows), inserts it as the [`PnAvoidError`] resource
//! and adds no systems.

use bevy_app::{App, FixedUpdate, Plugin};
use bevy_ecs::intern::Interned;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;
use bevy_time::{Fixed, Time};

use super::{SimConfig, SimError, SimSystems};

/// The bevy_app plugin: [`super::install`] into an app's schedule.
#[derive(Debug, Clone)]
pub struct PnAvoidPlugin {
    config: SimConfig,
    schedule: Interned<dyn ScheduleLabel>,
}

impl PnAvoidPlugin {
    /// The plugin with `config`, in [`FixedUpdate`].
    pub fn new(config: SimConfig) -> Self {
        Self {
            config,
            schedule: FixedUpdate.intern(),
        }
    }

    /// In the schedule `label` instead (created if the app has none):
    /// each run of it is one step. `Time<Fixed>` is still set to the step.
    pub fn in_schedule(mut self, label: impl ScheduleLabel) -> Self {
        self.schedule = label.intern();
        self
    }
}

/// The configuration [`PnAvoidPlugin`] was given, and why it was refused
/// (a resource; the plugin added no systems).
#[derive(Resource, Debug, Clone, PartialEq)]
pub struct PnAvoidError(pub SimError);

impl Plugin for PnAvoidPlugin {
    fn build(&self, app: &mut App) {
        if let Err(e) = self.config.validate() {
            log::error!("pn-avoid: the SimConfig was refused, no systems added: {e}");
            app.insert_resource(PnAvoidError(e));
            return;
        }
        // registered first: the app's message update then drains them
        app.add_message::<super::SimEvent>();
        super::insert_resources(app.world_mut(), self.config.clone());
        app.insert_resource(Time::<Fixed>::from_seconds(self.config.dt));
        app.edit_schedule(self.schedule, super::add_systems);
        if self.schedule == FixedUpdate.intern() {
            app.add_systems(
                FixedUpdate,
                warn_on_another_timestep.before(SimSystems::Sync),
            );
        }
    }

    fn finish(&self, app: &mut App) {
        if self.schedule == FixedUpdate.intern() && !app.is_plugin_added::<bevy_time::TimePlugin>()
        {
            log::warn!(
                "pn-avoid: no bevy_time::TimePlugin, so nothing runs FixedUpdate and the \
                 simulation never steps (add MinimalPlugins, DefaultPlugins or TimePlugin)"
            );
        }
    }
}

/// Warns once when the fixed timestep is no longer the configured step.
fn warn_on_another_timestep(
    time: Option<Res<Time<Fixed>>>,
    cfg: Res<SimConfig>,
    mut warned: Local<bool>,
) {
    let Some(time) = time else { return };
    let timestep = time.timestep().as_secs_f64();
    // (a Duration holds whole nanoseconds)
    if !*warned && (timestep - cfg.dt).abs() > 1e-9 {
        *warned = true;
        log::warn!(
            "pn-avoid: the fixed timestep is {timestep} s but SimConfig::dt is {} s: \
             each step still advances the simulation by dt",
            cfg.dt
        );
    }
}
