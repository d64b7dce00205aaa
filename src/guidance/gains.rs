//! Bounds on the navigation gain N (end of paper §2.3 and §3): the
//! avoidance completion time of eq. (23), the same time for the exact tangent
//! geometry by numerical integration, the longest admissible completion time
//! t_max, N_min for a time budget and N_max from the maximum overload at the
//! initial condition (eqs. 5, 10, 26).
//!
//! Entry points: [`completion_time_eq23`], [`completion_time_exact`],
//! [`max_completion_time`], [`min_gain_for_time_budget`],
//! [`max_gain_for_overload`], and [`gain_bounds`] for all of them at once.

use super::avoidance::AvoidanceVector;
use super::error::{GuidanceError, finite, positive};
use super::geometry::{PlaneDecomposition, UavState};
use super::pn::{
    GAIN_LOWER_BOUND, OverloadLimit, relative_turn_direction, uav_rates_from_acceleration,
};

/// The default convergence tolerance on |η|, rad (0.1°). Its sine is the
/// default completion threshold ε of eq. (23).
pub const DEFAULT_CONVERGENCE_TOLERANCE: f64 = 0.1 * std::f64::consts::PI / 180.0;

fn check_eta0_eps(eta0: f64, epsilon: f64) -> Result<f64, GuidanceError> {
    finite("η0", eta0)?;
    if !(eta0 > 0.0 && eta0 < std::f64::consts::FRAC_PI_2) {
        return Err(GuidanceError::AngleOutOfRange {
            what: "η0",
            value: eta0,
            domain: "(0, pi/2)",
        });
    }
    finite("ε", epsilon)?;
    let s = eta0.sin();
    if !(epsilon > 0.0 && epsilon < s) {
        return Err(GuidanceError::EpsilonOutOfRange {
            epsilon,
            sin_eta0: s,
        });
    }
    Ok(s)
}

/// Checks the inputs shared by both completion times (N > 1, the formula's
/// own domain) and returns sin η0.
fn check_completion_inputs(
    gain: f64,
    eta0: f64,
    r0: f64,
    rel_speed: f64,
    epsilon: f64,
) -> Result<f64, GuidanceError> {
    finite("navigation gain N", gain)?;
    if gain <= 1.0 {
        return Err(GuidanceError::GainTooLow { gain, lower: 1.0 });
    }
    positive("initial tangent length R(0)", r0)?;
    positive("relative speed", rel_speed)?;
    check_eta0_eps(eta0, epsilon)
}

/// Eq. (23): completion time of the avoidance manoeuvre, s,
///
/// `t_f = R(0)/v · [1 − χ_f + sin²η0 / (2(2N−1)) · (1 − χ_f^(2N−1))]`,
/// `χ_f = (ε / sin η0)^(1/(N−1))`,
///
/// i.e. the time for sin η to fall from sin η0 to ε. `r0` is the initial
/// tangent length (NOTES.md: R(0) is the length of the avoidance vector, not
/// the distance to the centre), `rel_speed` the relative speed in the
/// manoeuvre plane. The model behind it is a fixed aim point (`Ṙ = −v cos η`,
/// `1/cos η ≈ 1 + sin²η/2`), whose solution is `sin η = sin η0 (R/R0)^(N−1)`.
///
/// Defined for N > 1 (the formula's own domain; the law itself needs N > 2),
/// η0 ∈ (0, π/2), ε ∈ (0, sin η0).
pub fn completion_time_eq23(
    gain: f64,
    eta0: f64,
    r0: f64,
    rel_speed: f64,
    epsilon: f64,
) -> Result<f64, GuidanceError> {
    let s = check_completion_inputs(gain, eta0, r0, rel_speed, epsilon)?;
    Ok(eq23_unchecked(gain, s, r0 / rel_speed, epsilon))
}

fn eq23_unchecked(gain: f64, sin_eta0: f64, r0_over_v: f64, epsilon: f64) -> f64 {
    let ratio = epsilon / sin_eta0;
    let chi_f = ratio.powf(1.0 / (gain - 1.0));
    let k = sin_eta0 * sin_eta0 / (2.0 * (2.0 * gain - 1.0));
    // χ_f^(2N−1) = ratio^(2 + 1/(N−1)), the paper's last term
    r0_over_v * (1.0 - chi_f + k * (1.0 - chi_f.powf(2.0 * gain - 1.0)))
}

/// Result of [`completion_time_exact`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactCompletion {
    /// Time at which sin|η| first reaches ε, s.
    pub time: f64,
    /// Remaining tangent length at that time, m.
    pub tangent_length: f64,
}

/// Completion time of the manoeuvre for the exact tangent geometry, by
/// numerical integration (the counterpart of eq. 23 without its fixed-aim
/// approximation), s.
///
/// The planar problem with constant relative speed v: the tangent length L,
/// the angle η between relative velocity and avoidance vector and
/// `tan γ = R_p / L` obey (derived from eq. 10 in the form of NOTES.md)
///
/// `θ̇ = v sin η / L`, `η̇ = θ̇ − N θ̇ = −(N−1) v sin η / L`,
/// `L̇ = −v (cos η + sin η tan γ)`.
///
/// Integrated by RK4 in `s = ln(L0/L)` (scale-free, so N = 165 and N = 2.6
/// are equally well resolved) until sin η = ε, interpolated inside the last
/// step. Errors as [`completion_time_eq23`], plus
/// [`GuidanceError::Infeasible`] when η does not reach ε before the tangent
/// point.
pub fn completion_time_exact(
    gain: f64,
    eta0: f64,
    l0: f64,
    rel_speed: f64,
    expanded_radius: f64,
    epsilon: f64,
) -> Result<ExactCompletion, GuidanceError> {
    check_completion_inputs(gain, eta0, l0, rel_speed, epsilon)?;
    positive("expanded radius R_p", expanded_radius)?;

    let k = gain - 1.0;
    let rp = expanded_radius;
    let v = rel_speed;
    // derivatives w.r.t. s of (η, t), at tangent length l
    let f = |eta: f64, l: f64| -> (f64, f64) {
        let (se, ce) = eta.sin_cos();
        let den = l * ce + rp * se;
        (-k * l * se / den, l * l / (v * den))
    };
    let h = (0.02 / k).min(1e-3);
    let s_max = 40.0; // L = L0 e^−40: the tangent point, to f64 precision
    let (mut s, mut eta, mut t) = (0.0f64, eta0, 0.0f64);
    while s < s_max {
        let l = |s: f64| l0 * (-s).exp();
        let (k1e, k1t) = f(eta, l(s));
        let (k2e, k2t) = f(eta + 0.5 * h * k1e, l(s + 0.5 * h));
        let (k3e, k3t) = f(eta + 0.5 * h * k2e, l(s + 0.5 * h));
        let (k4e, k4t) = f(eta + h * k3e, l(s + h));
        let eta1 = eta + h / 6.0 * (k1e + 2.0 * k2e + 2.0 * k3e + k4e);
        let t1 = t + h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
        if eta1.sin() <= epsilon {
            // ln sin η is nearly linear in s over one step
            let (a, b) = (eta.sin().ln(), eta1.sin().ln());
            let frac = ((a - epsilon.ln()) / (a - b)).clamp(0.0, 1.0);
            return Ok(ExactCompletion {
                time: t + frac * (t1 - t),
                tangent_length: l(s + frac * h),
            });
        }
        s += h;
        eta = eta1;
        t = t1;
    }
    Err(GuidanceError::Infeasible {
        reason: "η does not fall to ε before the tangent point",
    })
}

/// The longest admissible completion time, s: `t_max = R(0) / v`, the time the
/// relative motion takes to cover the initial tangent length. The manoeuvre
/// must be complete before the tangent point is reached (paper §1: "the
/// completion time … should be less than the time that the UAV reaches the
/// obstacle"); for Table 1, 14 000 m / 199.87 m/s = 70.0 s.
pub fn max_completion_time(tangent_length: f64, rel_speed: f64) -> Result<f64, GuidanceError> {
    positive("tangent length", tangent_length)?;
    positive("relative speed", rel_speed)?;
    Ok(tangent_length / rel_speed)
}

/// Result of [`min_gain_for_time_budget`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinGain {
    /// The N at which eq. (23) equals the budget (1 when every N > 1 meets
    /// it, since eq. 23 is at most `R0/v (1 + sin²η0/2)`).
    pub from_time: f64,
    /// `max(from_time, GAIN_LOWER_BOUND)`: the gain must exceed this.
    pub n_min: f64,
    /// True when the time budget, not the law's lower bound, sets `n_min`.
    pub time_binding: bool,
}

/// N_min for a time budget (paper §2.3: "we can get the bound of N … when the
/// collision avoidance time is given based on (23)"): the smallest N whose
/// eq. (23) completion time does not exceed `t_budget`, combined with the
/// law's lower bound N > 2.
///
/// Eq. (23) decreases monotonically in N, from `R0/v (1 + sin²η0/2)` as
/// N → 1 to 0; the root is found by bisection on ln(N − 1) to 1e-12
/// relative. Errors: bad inputs as [`completion_time_eq23`];
/// [`GuidanceError::Infeasible`] if even N = 1e9 is too slow.
pub fn min_gain_for_time_budget(
    t_budget: f64,
    eta0: f64,
    r0: f64,
    rel_speed: f64,
    epsilon: f64,
) -> Result<MinGain, GuidanceError> {
    let from_time = min_gain_search(t_budget, eta0, r0, rel_speed, epsilon)?.root(|_, _| false);
    Ok(MinGain {
        from_time,
        n_min: from_time.max(GAIN_LOWER_BOUND),
        time_binding: from_time > GAIN_LOWER_BOUND,
    })
}

/// The root search of [`min_gain_for_time_budget`], set up: its inputs
/// checked and its bracket found.
enum MinGainSearch<T: Fn(f64) -> f64> {
    /// Every N > 1 meets the budget: the root is 1.
    Any,
    /// Bisection on ln(N − 1) over `[lo, hi]`, for `t(N) = budget`.
    Bisect { t: T, budget: f64, lo: f64, hi: f64 },
}

fn min_gain_search(
    t_budget: f64,
    eta0: f64,
    r0: f64,
    rel_speed: f64,
    epsilon: f64,
) -> Result<MinGainSearch<impl Fn(f64) -> f64>, GuidanceError> {
    positive("time budget", t_budget)?;
    positive("initial tangent length R(0)", r0)?;
    positive("relative speed", rel_speed)?;
    let s = check_eta0_eps(eta0, epsilon)?;
    let t = move |n: f64| eq23_unchecked(n, s, r0 / rel_speed, epsilon);
    let slowest = r0 / rel_speed * (1.0 + 0.5 * s * s);
    if t_budget >= slowest {
        return Ok(MinGainSearch::Any);
    }
    let (lo, hi) = ((1e-12f64).ln(), (1e9f64).ln()); // ln(N − 1)
    if t(1.0 + hi.exp()) > t_budget {
        return Err(GuidanceError::Infeasible {
            reason: "the time budget is shorter than any finite gain achieves",
        });
    }
    Ok(MinGainSearch::Bisect {
        t,
        budget: t_budget,
        lo,
        hi,
    })
}

impl<T: Fn(f64) -> f64> MinGainSearch<T> {
    /// The root, 1 + e^hi at the end of the bisection; or, as soon as
    /// `settled(1 + e^lo, 1 + e^hi)` says the caller's question is
    /// answered, the bracket's upper end there. The root always lies in
    /// the current bracket (lo only rises, hi only falls), so a question
    /// about where the root lies is answered exactly as the full search
    /// would answer it.
    fn root(self, settled: impl Fn(f64, f64) -> bool) -> f64 {
        let Self::Bisect {
            t,
            budget,
            mut lo,
            mut hi,
        } = self
        else {
            return 1.0;
        };
        for _ in 0..200 {
            if settled(1.0 + lo.exp(), 1.0 + hi.exp()) {
                break;
            }
            let mid = 0.5 * (lo + hi);
            if t(1.0 + mid.exp()) > budget {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo < 1e-13 {
                break;
            }
        }
        1.0 + hi.exp()
    }
}

/// N_max from the maximum overload at the initial condition (eqs. 5, 10, 26):
/// the command `a = N v_rel θ̇` (eq. 5, θ̇ from eq. 10 or 17) gives the UAV a
/// normal acceleration proportional to N (eq. 26, `|a cos(ψ_rel − ψ_uav)|`
/// in the horizontal plane); N_max is where its overload equals
/// `limit.max_overload`. The overload is largest at the initial time (paper
/// §2.3), so N <= N_max keeps the whole manoeuvre inside the limit.
///
/// `None` when the initial command is zero (θ̇ = 0: no finite bound).
pub fn max_gain_for_overload(
    uav: &UavState,
    geom: &PlaneDecomposition,
    av: &AvoidanceVector,
    limit: &OverloadLimit,
) -> Result<Option<f64>, GuidanceError> {
    uav.validate()?;
    limit.validate()?;
    finite("θ̇", av.theta_dot)?;
    let unit = relative_turn_direction(geom, av.plane()) * (av.rel_speed * av.theta_dot);
    let (_, normal_per_gain) = uav_rates_from_acceleration(uav, &unit);
    Ok((normal_per_gain > 0.0).then(|| limit.max_normal_accel() / normal_per_gain))
}

/// All gain bounds of one encounter at its initial condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainBounds {
    /// |η0|, rad.
    pub eta0: f64,
    /// Initial tangent length R(0), m.
    pub tangent_length: f64,
    /// Relative speed in the manoeuvre plane, m/s.
    pub rel_speed: f64,
    /// t_max = R(0)/v, s ([`max_completion_time`]).
    pub t_max: f64,
    /// N_min for t_max ([`min_gain_for_time_budget`]).
    pub n_min: MinGain,
    /// N_max ([`max_gain_for_overload`]); `None` when unbounded.
    pub n_max: Option<f64>,
}

impl GainBounds {
    /// True when some N satisfies both bounds.
    pub fn feasible(&self) -> bool {
        self.n_max.is_none_or(|m| m > self.n_min.n_min)
    }
}

/// [`max_completion_time`], [`min_gain_for_time_budget`] (budget t_max,
/// threshold `epsilon`) and [`max_gain_for_overload`] for one avoidance
/// vector.
pub fn gain_bounds(
    uav: &UavState,
    geom: &PlaneDecomposition,
    av: &AvoidanceVector,
    limit: &OverloadLimit,
    epsilon: f64,
) -> Result<GainBounds, GuidanceError> {
    let eta0 = av.eta.abs();
    let t_max = max_completion_time(av.tangent_length, av.rel_speed)?;
    let n_min = min_gain_for_time_budget(t_max, eta0, av.tangent_length, av.rel_speed, epsilon)?;
    let n_max = max_gain_for_overload(uav, geom, av, limit)?;
    Ok(GainBounds {
        eta0,
        tangent_length: av.tangent_length,
        rel_speed: av.rel_speed,
        t_max,
        n_min,
        n_max,
    })
}

/// `gain_bounds(uav, geom, av, limit, epsilon).is_ok_and(|b| b.feasible())`,
/// exactly, without finding N_min: some N exceeds N_min and stays within
/// N_max. The bisection for N_min stops as soon as N_max lies above its
/// bracket (feasible) or at or below it (not), a few steps instead of about
/// fifty; the plan search asks this of every candidate tangent
/// (`plan::reachable`), where the full search was a fifth of the 1 000-UAV
/// sphere's run.
pub fn gains_feasible(
    uav: &UavState,
    geom: &PlaneDecomposition,
    av: &AvoidanceVector,
    limit: &OverloadLimit,
    epsilon: f64,
) -> bool {
    let eta0 = av.eta.abs();
    let Ok(t_max) = max_completion_time(av.tangent_length, av.rel_speed) else {
        return false;
    };
    let Ok(search) = min_gain_search(t_max, eta0, av.tangent_length, av.rel_speed, epsilon) else {
        return false;
    };
    let Ok(n_max) = max_gain_for_overload(uav, geom, av, limit) else {
        return false;
    };
    let Some(n_max) = n_max else {
        return true;
    };
    if n_max <= GAIN_LOWER_BOUND {
        return false;
    }
    // N_min = max(root, 2) < n_max ⇔ root < n_max, n_max > 2 given
    let root = search.root(|lo, hi| n_max > hi || n_max <= lo);
    n_max > root
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn eq23_matches_its_integral_form() {
        // the first line of eq. (23), integrated numerically (Simpson)
        let (n, eta0, r0, v, eps) = (2.6, 6.13f64.to_radians(), 14_000.0, 200.0, 1e-3);
        let s = f64::sin(eta0);
        let lo = (eps / s).powf(1.0 / (n - 1.0));
        let m = 20_000;
        let h = (1.0 - lo) / m as f64;
        let g = |x: f64| 1.0 + 0.5 * s * s * x.powf(2.0 * (n - 1.0));
        let mut sum = g(lo) + g(1.0);
        for i in 1..m {
            sum += g(lo + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        let integral = r0 / v * sum * h / 3.0;
        let closed = completion_time_eq23(n, eta0, r0, v, eps).unwrap();
        assert_relative_eq!(integral, closed, max_relative = 1e-12);
    }

    #[test]
    fn exact_completion_tends_to_eq23_for_a_tiny_obstacle() {
        // With R_p → 0 the tangent geometry becomes the fixed aim point, and
        // for small η the only difference left is 1/cos η vs 1 + sin²η/2
        // (O(η⁴) ≈ 1e-8 here).
        let (n, eta0, l0, v, eps) = (3.0, 0.02, 10_000.0, 100.0, 1e-4);
        let exact = completion_time_exact(n, eta0, l0, v, 1e-6, eps).unwrap();
        let formula = completion_time_eq23(n, eta0, l0, v, eps).unwrap();
        assert_relative_eq!(exact.time, formula, max_relative = 1e-7);
    }

    #[test]
    fn min_gain_inverts_eq23() {
        let (eta0, r0, v, eps) = (0.3, 5_000.0, 150.0, 1e-3);
        let budget = 0.8 * r0 / v;
        let m = min_gain_for_time_budget(budget, eta0, r0, v, eps).unwrap();
        assert!(m.time_binding);
        let t = completion_time_eq23(m.from_time, eta0, r0, v, eps).unwrap();
        assert_relative_eq!(t, budget, max_relative = 1e-10);
        // a generous budget: only the law's bound remains
        let m = min_gain_for_time_budget(10.0 * r0 / v, eta0, r0, v, eps).unwrap();
        assert_eq!((m.from_time, m.n_min, m.time_binding), (1.0, 2.0, false));
    }

    #[test]
    fn gains_feasible_is_gain_bounds_feasible_exactly() {
        // random encounters, every side, and overload limits put right at
        // the boundary N_max = N_min (N_max is proportional to the limit),
        // where an approximate test would disagree
        use crate::guidance::geometry::{ObstacleState, plane_decomposition};
        use crate::guidance::{Side, avoidance_vector};
        use nalgebra::Vector3;
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut checked, mut feasible, mut boundary) = (0, 0, 0);
        for _ in 0..400 {
            let uav = UavState {
                position: Vector3::zeros(),
                speed: 20.0 + 400.0 * next(),
                heading: 0.4 * (next() - 0.5),
                flight_path: 0.6 * (next() - 0.5),
            };
            let d = 300.0 + 8000.0 * next();
            let obstacle = ObstacleState::moving(
                Vector3::new(d, d * 0.3 * (next() - 0.5), d * 0.2 * (next() - 0.5)),
                Vector3::new(30.0 * (next() - 0.5), 30.0 * (next() - 0.5), 0.0),
            );
            let rp = 0.05 * d + 0.5 * d * next();
            let Ok(geom) = plane_decomposition(&uav, &obstacle, rp) else {
                continue;
            };
            for side in Side::PRIORITY {
                let Ok(av) = avoidance_vector(&geom, side) else {
                    continue;
                };
                let base = OverloadLimit::new(0.2 + 6.0 * next());
                let mut limits = vec![base];
                if let Ok(b) = gain_bounds(&uav, &geom, &av, &base, 1e-3)
                    && let Some(m) = b.n_max
                {
                    for dx in [-1e-12, -1e-15, 0.0, 1e-15, 1e-12] {
                        let scale = b.n_min.n_min / m * (1.0 + dx);
                        limits.push(OverloadLimit::new(base.max_overload * scale));
                        boundary += 1;
                    }
                }
                for limit in limits {
                    let full =
                        gain_bounds(&uav, &geom, &av, &limit, 1e-3).is_ok_and(|b| b.feasible());
                    assert_eq!(
                        gains_feasible(&uav, &geom, &av, &limit, 1e-3),
                        full,
                        "{uav:?} {obstacle:?} {rp} {side:?} {limit:?}"
                    );
                    checked += 1;
                    feasible += usize::from(full);
                }
            }
        }
        assert!(
            checked > 2000 && feasible > 200 && feasible < checked - 200 && boundary > 400,
            "{checked} {feasible} {boundary}"
        );
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(completion_time_eq23(1.0, 0.1, 1.0, 1.0, 1e-3).is_err());
        assert!(completion_time_eq23(3.0, 0.1, 1.0, 1.0, 0.2).is_err());
        assert!(completion_time_eq23(3.0, 0.0, 1.0, 1.0, 1e-3).is_err());
        assert!(completion_time_eq23(3.0, 0.1, -1.0, 1.0, 1e-3).is_err());
        assert!(completion_time_eq23(3.0, 0.1, 1.0, 0.0, 1e-3).is_err());
        assert!(completion_time_eq23(f64::NAN, 0.1, 1.0, 1.0, 1e-3).is_err());
        assert!(completion_time_exact(3.0, 0.1, 1.0, 1.0, 0.0, 1e-3).is_err());
        assert!(min_gain_for_time_budget(1e-9, 0.1, 1.0, 1.0, 1e-3).is_err());
        assert!(max_completion_time(0.0, 1.0).is_err());
    }
}
