//! Physical ranges every body and setting must lie in. Each is far beyond
//! any UAV (or missile) a scene would model, and small enough that a
//! state integrated for the longest run stays finite: a value that is
//! finite but overflows in flight (`speed_mps: 1e308` became an infinite
//! position after one step) is refused up front instead.

/// The largest speed of a UAV or an obstacle, m/s (Mach 29 at sea level).
pub const MAX_SPEED: f64 = 10_000.0;

/// The smallest speed of a UAV, m/s (a millimetre a second), and the
/// default of [`crate::sim::Uav::min_speed`]: the turn rates are the
/// acceleration over the speed (`ψ̇ = a·ê_ψ / (v cos φ)`), so a speed that
/// is positive but tiny overflows them (`speed_mps: 1e-320` gave an
/// infinite heading rate, then a NaN position, in the first step). Above
/// this, with at most [`MAX_OVERLOAD_G`] × [`MAX_GRAVITY`], the rates stay
/// finite. Obstacles do not turn by a rate and need only a speed > 0.
pub const MIN_UAV_SPEED: f64 = 1e-3;

/// The largest speed limit a UAV may carry, m/s: generators give their
/// UAVs 1.5 × their speed.
pub const MAX_SPEED_LIMIT: f64 = 2.0 * MAX_SPEED;

/// The largest deliberate speed rate of a UAV, m/s² (100 g: the overload
/// bound's).
pub const MAX_SPEED_RATE: f64 = 100.0 * 9.80665;

/// The largest maximum overload, g.
pub const MAX_OVERLOAD_G: f64 = 100.0;

/// The default maximum overload, g: the paper's UAV (§3, n = 5), of
/// `Uav::default()` and of a scene that names none.
pub const DEFAULT_MAX_OVERLOAD_G: f64 = 5.0;

/// The largest gravity, m/s² (ten times Jupiter's).
pub const MAX_GRAVITY: f64 = 250.0;

/// The largest coordinate, length or radius, m (a million kilometres):
/// with [`MAX_SPEED`] over the longest run (10⁸ steps) positions stay
/// finite with metre resolution left.
pub const MAX_COORDINATE: f64 = 1e9;

/// The longest time step, s: a step moves a body by up to
/// [`MAX_SPEED`] × this, and the guidance samples the geometry once a step.
pub const MAX_DT: f64 = 10.0;
