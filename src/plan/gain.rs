//! The gain policy: which navigation gain N a new manoeuvre flies, from
//! the encounter's bounds (eq. 23's completion time for N_min, the
//! maximum overload for N_max; [`crate::guidance::gain_bounds`]).

use crate::guidance::{
    AvoidanceVector, GAIN_LOWER_BOUND, OverloadLimit, PlaneDecomposition, UavState, gain_bounds,
};

/// How a UAV picks its navigation gain N when a manoeuvre starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GainPolicy {
    /// Always this N (must be > 2).
    Fixed(f64),
    /// `N = N_min + fraction (N_max − N_min)` from the gain bounds of the
    /// encounter at the start of the manoeuvre ([`crate::guidance::gain_bounds`]:
    /// N_min from the completion time, N_max from the maximum overload);
    /// `fraction` in [0, 1] stays inside the bounds, a fraction below 0 or
    /// above 1 deliberately leaves them (sweeps outside the envelope), but N
    /// never goes below the law's N > 2. When the bounds are infeasible
    /// (N_max <= N_min) N_min is used and the command may saturate; when
    /// N_max is unbounded, `N_min + fraction · 10 N_min`.
    FromBounds {
        /// Where in [N_min, N_max] to sit.
        fraction: f64,
    },
}

impl Default for GainPolicy {
    fn default() -> Self {
        GainPolicy::FromBounds { fraction: 0.5 }
    }
}

/// The gain of a new manoeuvre under `policy` (see [`GainPolicy`]) and the
/// encounter's bounds (N_min, N_max) when they can be computed. Without
/// bounds (for example η0 already below the completion threshold), N = 3
/// under `FromBounds`. `convergence_tolerance` (rad): its sine is eq.
/// (23)'s ε.
pub fn gain_for(
    policy: GainPolicy,
    state: &UavState,
    geom: &PlaneDecomposition,
    av: &AvoidanceVector,
    limit: &OverloadLimit,
    convergence_tolerance: f64,
) -> (f64, Option<(f64, Option<f64>)>) {
    let bounds = gain_bounds(state, geom, av, limit, convergence_tolerance.sin())
        .ok()
        .map(|b| (b.n_min.n_min, b.n_max));
    let gain = match (policy, bounds) {
        (GainPolicy::Fixed(n), _) => n,
        (GainPolicy::FromBounds { fraction }, Some((n_min, n_max))) => {
            // strictly above the law's lower bound
            let floor = GAIN_LOWER_BOUND * (1.0 + 1e-6);
            let lo = (n_min * (1.0 + 1e-6)).max(floor);
            let hi = n_max.unwrap_or(lo * 11.0);
            let n = if hi > lo {
                lo + fraction * (hi - lo)
            } else {
                lo
            };
            n.max(floor)
        }
        (GainPolicy::FromBounds { .. }, None) => GAIN_LOWER_BOUND + 1.0,
    };
    (gain, bounds)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::{ObstacleState, Side, avoidance_vector, plane_decomposition};
    use nalgebra::Vector3;

    /// Table 1: N_min = 2 (the completion time does not bind), N_max =
    /// 160.9 (tests/paper_table1.rs derives both).
    fn table1() -> (UavState, PlaneDecomposition, AvoidanceVector, OverloadLimit) {
        let uav = UavState::new(
            Vector3::zeros(),
            244.0,
            137f64.to_radians(),
            35f64.to_radians(),
        );
        let obs = ObstacleState::still(Vector3::new(-10e3, 10e3, 10e3));
        let g = plane_decomposition(&uav, &obs, 2000.0).unwrap();
        let av = avoidance_vector(&g, Side::Left).unwrap();
        (uav, g, av, OverloadLimit::new(5.0))
    }

    #[test]
    fn fixed_gain_is_kept_and_bounds_reported() {
        let (u, g, av, l) = table1();
        let (n, b) = gain_for(GainPolicy::Fixed(2.6), &u, &g, &av, &l, 1e-3);
        assert_eq!(n, 2.6);
        let (n_min, n_max) = b.unwrap();
        assert!(n_min >= GAIN_LOWER_BOUND && n_max.unwrap() > 150.0);
    }

    #[test]
    fn fraction_interpolates_inside_the_bounds() {
        let (u, g, av, l) = table1();
        let (lo, _) = gain_for(
            GainPolicy::FromBounds { fraction: 0.0 },
            &u,
            &g,
            &av,
            &l,
            1e-3,
        );
        let (mid, b) = gain_for(
            GainPolicy::FromBounds { fraction: 0.5 },
            &u,
            &g,
            &av,
            &l,
            1e-3,
        );
        let (hi, _) = gain_for(
            GainPolicy::FromBounds { fraction: 1.0 },
            &u,
            &g,
            &av,
            &l,
            1e-3,
        );
        let (n_min, n_max) = b.unwrap();
        let n_max = n_max.unwrap();
        // strictly above the law's N > 2, a relative 1e-6 above N_min
        assert!(lo > GAIN_LOWER_BOUND && (lo - n_min.max(2.0)).abs() <= 1e-5 * lo);
        assert!((hi - n_max).abs() <= 1e-5 * n_max, "{hi} vs {n_max}");
        assert!((mid - 0.5 * (lo + hi)).abs() <= 1e-9 * mid);
    }
}
