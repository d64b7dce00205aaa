//! Physical ranges every body and setting must lie in. Each is far beyond
//! any UAV (or missile) a scene would model, and small enough that a
//! state integrated for the longest run stays finite: a value that is
//! finite but overflows in flight (`speed_mps: 1e308` became an infinite
//! position after one step) is refused up front instead.

/// The largest speed of a UAV or an obstacle, m/s (Mach 29 at sea level).
pub const MAX_SPEED: f64 = 10_000.0;

/// The largest speed limit a UAV may carry, m/s: generators give their
/// UAVs 1.5 × their speed.
pub const MAX_SPEED_LIMIT: f64 = 2.0 * MAX_SPEED;

/// The largest maximum overload, g.
pub const MAX_OVERLOAD_G: f64 = 100.0;

/// The largest gravity, m/s² (ten times Jupiter's).
pub const MAX_GRAVITY: f64 = 250.0;

/// The largest coordinate, length or radius, m (a million kilometres):
/// with [`MAX_SPEED`] over the longest run (10⁸ steps) positions stay
/// finite with metre resolution left.
pub const MAX_COORDINATE: f64 = 1e9;

/// The longest time step, s: a step moves a body by up to
/// [`MAX_SPEED`] × this, and the guidance samples the geometry once a step.
pub const MAX_DT: f64 = 10.0;
