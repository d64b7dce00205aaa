use nalgebra::Vector3;
use pn_avoid::guidance::*;
fn main() {
    let uav = UavState::new(
        Vector3::zeros(),
        244.0,
        137f64.to_radians(),
        35f64.to_radians(),
    );
    let obs = ObstacleState::still(Vector3::new(-10e3, 10e3, 10e3));
    let n: f64 = std::env::args().nth(1).unwrap().parse().unwrap();
    let cfg = EncounterConfig {
        maneuver: ManeuverConfig {
            gain: n,
            limit: OverloadLimit::new(5.0),
            convergence_tolerance: DEFAULT_CONVERGENCE_TOLERANCE,
        },
        dt: std::env::args()
            .nth(2)
            .map(|s| s.parse().unwrap())
            .unwrap_or(0.01),
        duration: 100.0,
        horizon: f64::INFINITY,
    };
    let r = simulate_encounter(uav, obs, 2000.0, &cfg).unwrap();
    let mut prev = f64::INFINITY;
    for s in &r.samples {
        if s.overload > prev + 1e-9 || (s.t > 69.0 && s.t < 70.2 && false) {
            println!(
                "t={:.2} n={:.3e} prev={:.3e} eta={:?} h={:.4} status={:?}",
                s.t, s.overload, prev, s.eta, s.horizontal_distance, s.status
            );
        }
        prev = s.overload;
    }
}
