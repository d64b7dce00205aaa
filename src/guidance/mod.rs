//! The guidance core: the paper's 3-D collision-cone check, proportional
//! navigation (PN) avoidance law and gain bounds, as pure `f64` maths on
//! nalgebra. No ECS, no physics engine, no clock: every function takes the
//! state (and the `dt`) it needs.
//!
//! One file per idea:
//!
//! | module | paper | what |
//! |---|---|---|
//! | [`geometry`] | §2.1, Figs. 1–3 | states, velocity ⇄ (v, ψ, φ), plane decomposition ρ, r, σ1, σ2, ε1, ε2 |
//! | [`cone`] | §2.2, eqs. 1–2 | planar and exact 3-D cone tests, look-ahead, the four tangent options |
//! | [`avoidance`] | §2.3, eqs. 6–22 | avoidance vector θ and θ̇ in both planes, range rates |
//! | [`pn`] | eqs. 3–5, 24–26 | PN command, UAV rates, overload, saturation |
//! | [`gains`] | eq. 23, §3 | completion times, t_max, N_min, N_max |
//! | [`maneuver`] | — | when a manoeuvre ends, and resuming toward a goal |
//! | [`integrate`] | §3 | a small fixed-step integrator of one encounter |
//!
//! Units: SI and radians throughout. Frame: right-handed, Z up, heading ψ from
//! +X toward +Y, flight-path angle φ above the XY plane.

pub mod avoidance;
pub mod cone;
pub mod error;
pub mod gains;
pub mod geometry;
pub mod integrate;
pub mod maneuver;
mod plane;
pub mod pn;

pub use avoidance::{AvoidanceVector, avoidance_vector};
pub use cone::{ConeCheck, Plane, Side, TangentOption, collision_cone_check};
pub use error::GuidanceError;
pub use gains::{
    DEFAULT_CONVERGENCE_TOLERANCE, GainBounds, completion_time_eq23, completion_time_exact,
    gain_bounds, gains_feasible, max_completion_time, max_gain_for_overload,
    min_gain_for_time_budget,
};
pub use geometry::{
    MIN_RELATIVE_SPEED, ObstacleState, PlaneDecomposition, UavState, expanded_radius,
    plane_decomposition,
};
pub use integrate::{EncounterConfig, EncounterRun, simulate_encounter};
pub use maneuver::{ManeuverConfig, ManeuverStatus, maneuver_step, resume_command};
pub use pn::{GAIN_LOWER_BOUND, OverloadLimit, PnCommand, STANDARD_GRAVITY, UavRates, pn_command};
