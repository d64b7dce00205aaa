//! Reporting a run ([`crate::run`]): the encounters (CSV), the cone check
//! and gain bounds of a scene's start (`pn-avoid check`, `gains`) and the
//! plots ([`plots`]), the 3-D replay and the Tacview export (`replay`).

#[cfg(feature = "plots")]
pub mod plots;
#[cfg(feature = "replay")]
pub mod replay;

use serde::Serialize;

use crate::run::Summary;
use crate::scene::Scene;

/// The encounters as CSV text (header and one row each), quoted where a
/// field needs it; the alert columns (the UAV's most severe level against
/// the other body and its time at each level, s) are empty without
/// alerting.
pub fn encounters_csv(s: &Summary) -> String {
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
    let mut w = csv::Writer::from_writer(Vec::new());
    let row = |w: &mut csv::Writer<Vec<u8>>, r: [String; 11]| {
        w.write_record(r).expect("writing to memory");
    };
    row(
        &mut w,
        [
            "uav",
            "other",
            "min_distance_m",
            "min_clearance_m",
            "time_s",
            "verdict",
            "would_have_collided",
            "max_alert",
            "preventive_s",
            "corrective_s",
            "warning_s",
        ]
        .map(String::from),
    );
    for e in &s.encounters {
        row(
            &mut w,
            [
                e.uav.clone(),
                e.other.clone(),
                e.min_distance_m.to_string(),
                e.min_clearance_m.to_string(),
                e.time_s.to_string(),
                e.verdict.to_string(),
                e.would_have_collided.map_or("".into(), |b| b.to_string()),
                e.max_alert.unwrap_or_default().to_string(),
                opt(e.alert_time_s.map(|a| a.preventive)),
                opt(e.alert_time_s.map(|a| a.corrective)),
                opt(e.alert_time_s.map(|a| a.warning)),
            ],
        );
    }
    String::from_utf8(w.into_inner().expect("writing to memory")).expect("UTF-8 fields")
}

/// The cone check and gain bounds of one UAV against one body (what
/// `pn-avoid check` and `pn-avoid gains` print). Angles in degrees.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckRow {
    /// The UAV.
    pub name: String,
    /// The body checked against.
    pub threat: String,
    /// Horizontal LOS angle σ1, degrees.
    pub sigma1_deg: f64,
    /// Vertical LOS angle σ2, degrees.
    pub sigma2_deg: f64,
    /// Horizontal cone half-angle ε1, degrees (`null` inside the footprint).
    pub eps1_deg: Option<f64>,
    /// Vertical cone half-angle ε2, degrees.
    pub eps2_deg: f64,
    /// The paper's planar tests, eqs (1)–(2), both hold.
    pub planar_predicts_collision: bool,
    /// The exact 3-D test within the look-ahead.
    pub collision_predicted: bool,
    /// Time to closest approach on straight lines, s.
    pub t_ca_s: Option<f64>,
    /// Chosen plane.
    pub plane: Option<&'static str>,
    /// Chosen side.
    pub side: Option<&'static str>,
    /// Initial avoidance-vector angle θ0, degrees.
    pub avoidance_angle_deg: Option<f64>,
    /// |η0|, degrees.
    pub eta0_deg: Option<f64>,
    /// Initial tangent length, m.
    pub tangent_length_m: Option<f64>,
    /// Longest admissible completion time, s.
    pub t_max_s: Option<f64>,
    /// Lower gain bound (N must exceed it).
    pub n_min: Option<f64>,
    /// Upper gain bound from the maximum overload (`null`: unbounded).
    pub n_max: Option<f64>,
}

/// [`CheckRow`] for a UAV against a body (expanded radius `rp`, m), with
/// look-ahead `horizon` (s), the overload limit and the convergence
/// tolerance (rad) whose sine is eq. (23)'s ε.
#[allow(clippy::too_many_arguments)]
pub fn check_row(
    name: &str,
    uav: &crate::guidance::UavState,
    threat: &str,
    obstacle: &crate::guidance::ObstacleState,
    rp: f64,
    horizon: f64,
    limit: &crate::guidance::OverloadLimit,
    tolerance: f64,
) -> Result<CheckRow, crate::guidance::GuidanceError> {
    use crate::guidance::{
        avoidance_vector, collision_cone_check, gain_bounds, plane_decomposition,
    };
    let g = plane_decomposition(uav, obstacle, rp)?;
    let c = collision_cone_check(&g, horizon)?;
    let mut row = CheckRow {
        name: name.to_string(),
        threat: threat.to_string(),
        sigma1_deg: g.sigma1.to_degrees(),
        sigma2_deg: g.sigma2.to_degrees(),
        eps1_deg: g.eps1.map(f64::to_degrees),
        eps2_deg: g.eps2.to_degrees(),
        planar_predicts_collision: c.planar_predicts_collision,
        collision_predicted: c.collision_predicted,
        t_ca_s: c.time_to_closest_approach,
        plane: None,
        side: None,
        avoidance_angle_deg: None,
        eta0_deg: None,
        tangent_length_m: None,
        t_max_s: None,
        n_min: None,
        n_max: None,
    };
    if let Some(opt) = c.smallest_change() {
        row.plane = Some(opt.side.plane().name());
        row.side = Some(opt.side.name());
        row.avoidance_angle_deg = Some(opt.target.to_degrees());
        row.eta0_deg = Some(opt.change.abs().to_degrees());
        if let Ok(av) = avoidance_vector(&g, opt.side) {
            row.tangent_length_m = Some(av.tangent_length);
            if let Ok(b) = gain_bounds(uav, &g, &av, limit, tolerance.sin()) {
                row.t_max_s = Some(b.t_max);
                row.n_min = Some(b.n_min.n_min);
                row.n_max = b.n_max;
            }
        }
    }
    Ok(row)
}

/// Up to this many UAV × body pairs, [`check_scene`] looks at every pair;
/// beyond it, only at bodies within the sensing range (as the simulation
/// does).
pub const CHECK_ALL_PAIRS: usize = 4_000_000;

/// For each UAV of the scene (generated ones included), the check against
/// its first threat: the body (obstacle or other UAV) with the smallest
/// predicted time to closest approach, or, when none is predicted, the
/// nearest. Bodies beyond the sensing range are considered only while the
/// scene has at most [`CHECK_ALL_PAIRS`] UAV × body pairs.
pub fn check_scene(scene: &Scene) -> Vec<CheckRow> {
    use crate::guidance::{ObstacleState, OverloadLimit};
    let mut bodies: Vec<(String, ObstacleState, f64)> = scene
        .obstacles
        .iter()
        .map(|(n, b)| (n.clone(), b.as_seen(), b.obstacle.radius))
        .collect();
    for (n, b) in &scene.uavs {
        bodies.push((n.clone(), b.as_seen(), b.uav.radius));
    }
    // all pairs for small scenes; within the sensing range (as the
    // simulation senses) when that would be too many, through the
    // generators' hash grid
    let all_pairs = scene.uavs.len().saturating_mul(bodies.len()) <= CHECK_ALL_PAIRS;
    let range = scene.config.sensing_range;
    let mut grid = crate::scene::generators::Occupancy::new(range);
    if !all_pairs {
        let places = scene.obstacles.iter().map(|(_, b)| b.motion.position);
        for p in places.chain(scene.uavs.iter().map(|(_, b)| b.motion.position)) {
            grid.insert(p, 0.0);
        }
    }
    let mut rows = Vec::new();
    for (n, b) in &scene.uavs {
        let candidates: Vec<usize> = if all_pairs {
            (0..bodies.len()).collect()
        } else {
            grid.within(b.motion.position, range)
        };
        let uav = b.guidance_state();
        let limit = OverloadLimit::new(b.uav.max_overload).with_gravity(scene.config.gravity);
        let mut best: Option<(bool, f64, CheckRow)> = None;
        for (m, o, r) in candidates.iter().map(|&i| &bodies[i]).filter(|x| &x.0 != n) {
            let rp = (r + b.uav.radius) * (1.0 + scene.config.margin);
            let Ok(row) = check_row(
                n,
                &uav,
                m,
                o,
                rp,
                scene.config.horizon,
                &limit,
                scene.config.convergence_tolerance,
            ) else {
                continue;
            };
            let key = (
                row.collision_predicted,
                if row.collision_predicted {
                    row.t_ca_s.unwrap_or(f64::INFINITY)
                } else {
                    (o.position - uav.position).norm()
                },
            );
            let better = best
                .as_ref()
                .is_none_or(|(p, k, _)| (key.0 && !p) || (key.0 == *p && key.1 < *k));
            if better {
                best = Some((key.0, key.1, row));
            }
        }
        if let Some((_, _, row)) = best {
            rows.push(row);
        }
    }
    rows
}
