//! The rules pn-avoid adds to the paper for many UAVs, as pure functions
//! over plain types (no ECS, no rapier): they depend on
//! [`crate::guidance`] only and are unit-tested without a `World`.
//!
//! Entry points:
//! - [`gain_for`] with [`GainPolicy`]: the navigation gain a new
//!   manoeuvre flies, from the encounter's bounds;
//! - [`reciprocal_side`] and [`pair_mirror`]: how two UAVs avoiding each
//!   other agree on their sides.
//!
//! The threat evaluation, plan search and holding rule still live in
//! `sim::guide` (they read the plugin's neighbour records); moving them
//! here over a plain body type is the next step of the dense-traffic work.

mod gain;
mod pair;

pub use gain::{GainPolicy, gain_for};
pub use pair::{pair_mirror, reciprocal_side};
