//! The two planes of the decomposition (its own file: the error type names
//! it, and everything else names the error type).

/// The plane an avoidance manoeuvre works in (paper §2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Plane {
    /// The horizontal plane XOY: the heading ψ changes.
    Horizontal,
    /// The vertical plane rOZ: the flight-path angle φ changes.
    Vertical,
}
