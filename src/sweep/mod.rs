//! Monte Carlo sweeps: many randomised single encounters (one UAV, one
//! obstacle on a collision course) drawn from the ranges of a scene's
//! `sweep` section, each run through the plugin and certified by the
//! verifier, aggregated into rates and distributions.
//!
//! Run `i` of a sweep with seed `S` depends only on `(S, i)`: a sweep can be
//! split into shards (`i ≡ I mod K`) that run anywhere, and [`merge`] of the
//! shards' records gives exactly the records — and so the [`Aggregate`] —
//! of one machine running them all.
//!
//! Each encounter is built inside the 3-D collision cone: the UAV at the
//! origin with its drawn speed, heading and flight-path angle; the obstacle
//! at the drawn distance along a line of sight that makes the drawn
//! fraction (`aim_offset`) of the cone's half-angle with the relative
//! velocity, so the straight line would hit R_p. The guidance then picks its
//! plane and side; nothing here steers it.

pub mod batch;

use serde::{Deserialize, Serialize};

use crate::run;
use crate::scene::Scene;
use crate::scene::generators::SplitMix64;
pub use crate::scene::sweep_section::{SpecError, Sweep, SweepGain, SweepSpec};
use crate::sim::{Flight, GainPolicy, Obstacle, ObstacleBundle, Uav, UavBundle};

/// Most runs in one sweep.
pub const MAX_RUNS: u64 = 100_000_000;

/// One run's drawn inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// UAV speed, m/s; heading, flight-path angle, rad.
    pub flight: Flight,
    /// Obstacle position, m.
    pub obstacle_position: glam::DVec3,
    /// Obstacle velocity, m/s.
    pub obstacle_velocity: glam::DVec3,
    /// Obstacle radius, m.
    pub obstacle_radius: f64,
    /// Aim offset drawn (fraction of the cone half-angle).
    pub aim_offset: f64,
    /// Gain policy.
    pub gain: GainPolicy,
    /// Predicted time to closest approach on the straight line, s.
    pub t_ca: f64,
}

impl Sweep {
    /// The inputs of run `index` of a sweep with `seed`.
    pub fn draw(&self, seed: u64, index: u64) -> Draw {
        use glam::DVec3;
        let mut rng = SplitMix64::new(seed ^ SplitMix64::new(index).next_u64());
        let mut u = |r: (f64, f64)| rng.range(r.0, r.1);
        let flight = Flight {
            speed: u(self.speed),
            heading: u(self.heading),
            flight_path: u(self.flight_path),
        };
        let distance = u(self.distance);
        let radius = u(self.obstacle_radius);
        let still = u((0.0, 1.0)) < self.still_fraction || self.obstacle_speed.1 == 0.0;
        let (az, el) = (
            u((-std::f64::consts::PI, std::f64::consts::PI)),
            u(self.obstacle_elevation),
        );
        let w_speed = u(self.obstacle_speed);
        let aim_offset = u(self.aim_offset);
        let around = u((-std::f64::consts::PI, std::f64::consts::PI));
        let gain = match self.gain {
            SweepGain::Fraction(lo, hi) => GainPolicy::FromBounds {
                fraction: u((lo, hi)),
            },
            SweepGain::Fixed(lo, hi) => GainPolicy::Fixed(u((lo, hi))),
        };
        let v = flight.velocity();
        let mut w = if still {
            DVec3::ZERO
        } else {
            DVec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin()) * w_speed
        };
        // a relative velocity too small to define a cone: turn the obstacle
        if (v - w).length() < 0.05 * flight.speed {
            w = -w;
        }
        let vrel = v - w;
        let dir_rel = vrel.normalize();
        let helper = if dir_rel.z.abs() < 0.9 {
            DVec3::Z
        } else {
            DVec3::X
        };
        let e1 = helper.cross(dir_rel).normalize();
        let e2 = dir_rel.cross(e1);
        let rp = radius + self.uav_radius;
        let angle = aim_offset * (rp / distance).asin();
        let los = dir_rel * angle.cos() + (e1 * around.cos() + e2 * around.sin()) * angle.sin();
        Draw {
            flight,
            obstacle_position: los * distance,
            obstacle_velocity: w,
            obstacle_radius: radius,
            aim_offset,
            gain,
            t_ca: distance * angle.cos() / vrel.length(),
        }
    }
}

/// The result of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Run index in the sweep.
    pub index: u64,
    /// UAV speed, m/s.
    pub speed_mps: f64,
    /// UAV heading, degrees.
    pub heading_deg: f64,
    /// UAV flight-path angle, degrees.
    pub flight_path_deg: f64,
    /// Initial distance, m.
    pub distance_m: f64,
    /// R_p, m.
    pub rp_m: f64,
    /// Obstacle speed, m/s.
    pub obstacle_speed_mps: f64,
    /// Aim offset, fraction of the cone half-angle.
    pub aim_offset: f64,
    /// Whether the UAV manoeuvred.
    pub maneuvered: bool,
    /// Plane of the first manoeuvre ("horizontal", "vertical", "" if none).
    pub plane: String,
    /// Side of the first manoeuvre.
    pub side: String,
    /// N of the first manoeuvre (NaN if none).
    pub gain_n: f64,
    /// N_min at its start (NaN if unknown).
    pub n_min: f64,
    /// N_max at its start (inf: unbounded; NaN if unknown).
    pub n_max: f64,
    /// N_min <= N <= N_max with N_min < N_max: inside the guaranteed envelope.
    pub inside_bounds: bool,
    /// Verifier's verdict ("collision", "tangent_miss", "clear_miss").
    pub verdict: String,
    /// Minimum surface gap, m (verifier).
    pub min_clearance_m: f64,
    /// Peak commanded overload, g.
    pub peak_overload_g: f64,
    /// Steps the command was saturated (demand above the maximum overload).
    pub saturated_steps: u64,
    /// Completion time, s: the first of convergence (|η| within the
    /// tolerance) and the law's stop on a straight relative line already
    /// clear of R_p, less the start; NaN if neither came.
    pub completion_s: f64,
}

/// Runs run `index` of the sweep: one UAV and one obstacle through the
/// plugin and the verifier, with the scene's settings (dt, guidance, g).
pub fn run_one(scene: &Scene, sweep: &Sweep, seed: u64, index: u64) -> RunRecord {
    let (s, d) = encounter(scene, sweep, seed, index);
    let rp = d.obstacle_radius + sweep.uav_radius;
    let summary = run::run(&s, |_, _| {});
    record(index, &d, rp, &summary)
}

/// The scene of run `index` (one UAV, one obstacle, the scene's settings,
/// run until well past the straight line's closest approach), to run or
/// inspect on its own.
pub fn encounter_scene(scene: &Scene, sweep: &Sweep, seed: u64, index: u64) -> Scene {
    encounter(scene, sweep, seed, index).0
}

fn encounter(scene: &Scene, sweep: &Sweep, seed: u64, index: u64) -> (Scene, Draw) {
    let d = sweep.draw(seed, index);
    let uav = Uav::default()
        .with_radius(sweep.uav_radius)
        .with_max_overload(sweep.max_overload)
        .with_gain(d.gain);
    let rp = d.obstacle_radius + sweep.uav_radius;
    let mut s = scene.clone();
    s.name = format!("{}#{index}", scene.name);
    s.uavs = vec![(
        "uav".into(),
        UavBundle::new(uav, glam::DVec3::ZERO, d.flight),
    )];
    s.obstacles = vec![(
        "obstacle".into(),
        ObstacleBundle::new(
            Obstacle::moving(d.obstacle_radius, d.obstacle_velocity),
            d.obstacle_position,
        ),
    )];
    // every pass recorded, whatever its clearance
    s.verify.radius = s.verify.radius.max(rp);
    // until well past the straight line's closest approach
    let until = 1.5 * d.t_ca + 10.0;
    s.steps = s.steps.min((until / s.config.dt).ceil() as u64).max(1);
    s.until_goals = false;
    // one UAV and one obstacle: the scene's own bodies and events are not
    // the sweep's
    s.events.clear();
    (s, d)
}

fn record(index: u64, d: &Draw, rp: f64, summary: &run::Summary) -> RunRecord {
    let u = &summary.uavs[0];
    let m = u.maneuvers.first();
    let n = m.map_or(f64::NAN, |m| m.gain_n);
    let n_min = m.and_then(|m| m.n_min).unwrap_or(f64::NAN);
    let n_max = match m {
        Some(m) if m.n_min.is_some() => m.n_max.unwrap_or(f64::INFINITY),
        _ => f64::NAN,
    };
    let e = summary.encounters.first();
    RunRecord {
        index,
        speed_mps: d.flight.speed,
        heading_deg: d.flight.heading.to_degrees(),
        flight_path_deg: d.flight.flight_path.to_degrees(),
        distance_m: d.obstacle_position.length(),
        rp_m: rp,
        obstacle_speed_mps: d.obstacle_velocity.length(),
        aim_offset: d.aim_offset,
        maneuvered: m.is_some(),
        plane: m.map_or("", |m| m.plane).to_string(),
        side: m.map_or("", |m| m.side).to_string(),
        gain_n: n,
        n_min,
        n_max,
        inside_bounds: n_min < n_max && n_min <= n && n <= n_max,
        verdict: e.map_or("clear_miss", |e| e.verdict).to_string(),
        min_clearance_m: e.map_or(f64::INFINITY, |e| e.min_clearance_m),
        peak_overload_g: u.peak_overload_g,
        saturated_steps: u.saturated_steps,
        // completed: |η| reached the tolerance, or the law stopped because
        // the straight relative line already missed R_p, whichever came
        // first (the summary tells the two apart)
        completion_s: m
            .and_then(|m| {
                let done = match (m.converged_s, m.cleared_s) {
                    (Some(a), Some(b)) => Some(a.min(b)),
                    (a, b) => a.or(b),
                };
                done.map(|c| c - m.start_s)
            })
            .unwrap_or(f64::NAN),
    }
}

/// The run indices of shard `shard` of `shards` among `runs`.
pub fn shard_indices(runs: u64, shard: u64, shards: u64) -> impl Iterator<Item = u64> {
    (0..runs).filter(move |i| i % shards.max(1) == shard)
}

/// Runs `indices` on `threads` threads (each run single-threaded), calling
/// `progress(done)` as runs finish; the records come back in index order,
/// whatever the thread count.
pub fn run_many(
    scene: &Scene,
    sweep: &Sweep,
    seed: u64,
    indices: &[u64],
    threads: usize,
    progress: impl Fn(u64) + Sync,
) -> Vec<RunRecord> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let done = std::sync::atomic::AtomicU64::new(0);
    let mut out: Vec<RunRecord> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads.max(1))
            .map(|_| {
                s.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(&i) = indices.get(k) else { break };
                        mine.push(run_one(scene, sweep, seed, i));
                        let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                        progress(d);
                    }
                    mine
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("sweep worker"))
            .collect()
    });
    out.sort_by_key(|r| r.index);
    out
}

/// Counts for one part of a sweep.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Counts {
    /// Runs.
    pub runs: u64,
    /// Runs the verifier judged collisions.
    pub collisions: u64,
    /// Runs with a saturated command (demand above the maximum overload).
    pub overload_violations: u64,
    /// Runs that manoeuvred but never converged onto the avoidance vector.
    pub not_converged: u64,
    /// Runs without a manoeuvre.
    pub no_maneuver: u64,
}

impl Counts {
    fn add(&mut self, r: &RunRecord) {
        self.runs += 1;
        self.collisions += u64::from(r.verdict == "collision");
        self.overload_violations += u64::from(r.saturated_steps > 0);
        self.not_converged += u64::from(r.maneuvered && r.completion_s.is_nan());
        self.no_maneuver += u64::from(!r.maneuvered);
    }
}

/// Quantiles of a sample (nearest rank), `null` when empty.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Quantiles {
    /// Smallest.
    pub min: Option<f64>,
    /// 1st percentile.
    pub p01: Option<f64>,
    /// Median.
    pub p50: Option<f64>,
    /// 99th percentile.
    pub p99: Option<f64>,
    /// Largest.
    pub max: Option<f64>,
    /// Mean.
    pub mean: Option<f64>,
}

fn quantiles(mut v: Vec<f64>) -> Quantiles {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return Quantiles::default();
    }
    v.sort_by(f64::total_cmp);
    let q = |p: f64| Some(v[((p * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)]);
    Quantiles {
        min: q(0.0),
        p01: q(0.01),
        p50: q(0.5),
        p99: q(0.99),
        max: q(1.0),
        mean: Some(v.iter().sum::<f64>() / v.len() as f64),
    }
}

/// Histogram bins of the minimum clearance as a fraction of R_p.
pub const HISTOGRAM_EDGES: [f64; 12] = [
    f64::NEG_INFINITY,
    0.0,
    0.001,
    0.002,
    0.005,
    0.01,
    0.02,
    0.05,
    0.1,
    0.2,
    0.5,
    1.0,
];

/// What a sweep found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Aggregate {
    /// Scene name.
    pub scene: String,
    /// Seed.
    pub seed: u64,
    /// Runs aggregated.
    pub runs: u64,
    /// Collisions / runs.
    pub collision_rate: f64,
    /// The 95 % Wilson score interval of the collision rate, [lo, hi]:
    /// with 0 collisions in n runs the rate is below hi ≈ 3.84 / n at 95 %
    /// confidence, not 0.
    pub collision_rate_95: [f64; 2],
    /// All runs.
    pub all: Counts,
    /// Runs inside the guaranteed envelope (N_min <= N <= N_max).
    pub inside_bounds: Counts,
    /// Runs outside it (N outside the bounds, or infeasible bounds: a threat
    /// seen inside its completion-time horizon).
    pub outside_bounds: Counts,
    /// Runs per plane of the first manoeuvre.
    pub horizontal: u64,
    /// Runs per plane of the first manoeuvre.
    pub vertical: u64,
    /// Runs with a moving obstacle.
    pub moving_obstacle: u64,
    /// Minimum clearance, m.
    pub min_clearance_m: Quantiles,
    /// Minimum clearance / R_p.
    pub min_clearance_fraction: Quantiles,
    /// Completion time (converged − start), s.
    pub completion_s: Quantiles,
    /// Peak overload, g.
    pub peak_overload_g: Quantiles,
    /// Counts of clearance / R_p in the bins [edge k, edge k+1) of
    /// [`HISTOGRAM_EDGES`] (the last bin: ≥ 1).
    pub clearance_histogram: Vec<u64>,
    /// The lower edge of each bin of `clearance_histogram`, a fraction of
    /// R_p (`null`: −∞); a bin ends where the next begins, the last one
    /// has no end.
    pub clearance_histogram_edges: Vec<Option<f64>>,
}

/// The z of a two-sided 95 % interval.
const Z_95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval of a proportion of `k` in `n` at two-sided
/// confidence given by `z` ([0, 1] when n = 0): unlike the normal
/// approximation it stays inside [0, 1] and is not empty at k = 0.
pub fn wilson_interval(k: u64, n: u64, z: f64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let d = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / d;
    let half = z / d * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // at k = 0 (k = n) the bound is exactly 0 (1); the subtraction of two
    // equal terms would leave a rounding residue (2e-19)
    let lo = if k == 0.0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    [lo, hi]
}

/// Aggregates records (in any order: the result depends only on the set).
pub fn aggregate(scene: &str, seed: u64, records: &[RunRecord]) -> Aggregate {
    let mut sorted: Vec<&RunRecord> = records.iter().collect();
    sorted.sort_by_key(|r| r.index);
    let mut all = Counts::default();
    let mut inside = Counts::default();
    let mut outside = Counts::default();
    let mut hist = vec![0u64; HISTOGRAM_EDGES.len()];
    for r in &sorted {
        all.add(r);
        if r.inside_bounds {
            inside.add(r);
        } else {
            outside.add(r);
        }
        let f = r.min_clearance_m / r.rp_m;
        let bin = HISTOGRAM_EDGES.iter().rposition(|&e| f >= e).unwrap_or(0);
        hist[bin] += 1;
    }
    let pick = |f: &dyn Fn(&RunRecord) -> f64| quantiles(sorted.iter().map(|r| f(r)).collect());
    Aggregate {
        scene: scene.to_string(),
        seed,
        runs: all.runs,
        collision_rate: if all.runs > 0 {
            all.collisions as f64 / all.runs as f64
        } else {
            0.0
        },
        collision_rate_95: wilson_interval(all.collisions, all.runs, Z_95),
        horizontal: sorted.iter().filter(|r| r.plane == "horizontal").count() as u64,
        vertical: sorted.iter().filter(|r| r.plane == "vertical").count() as u64,
        moving_obstacle: sorted.iter().filter(|r| r.obstacle_speed_mps > 0.0).count() as u64,
        min_clearance_m: pick(&|r| r.min_clearance_m),
        min_clearance_fraction: pick(&|r| r.min_clearance_m / r.rp_m),
        completion_s: pick(&|r| r.completion_s),
        peak_overload_g: pick(&|r| r.peak_overload_g),
        all,
        inside_bounds: inside,
        outside_bounds: outside,
        clearance_histogram: hist,
        clearance_histogram_edges: HISTOGRAM_EDGES
            .iter()
            .map(|&e| e.is_finite().then_some(e))
            .collect(),
    }
}

/// Header of `runs.csv`.
pub const RUNS_HEADER: &str = "index,speed_mps,heading_deg,flight_path_deg,distance_m,rp_m,obstacle_speed_mps,aim_offset,maneuvered,plane,side,gain_n,n_min,n_max,inside_bounds,verdict,min_clearance_m,peak_overload_g,saturated_steps,completion_s";

/// Records as CSV (header [`RUNS_HEADER`]); floats in Rust's shortest
/// round-trip form, so [`parse_runs_csv`] gives back the same records.
pub fn runs_csv(records: &[RunRecord]) -> String {
    let mut s = String::from(RUNS_HEADER);
    s.push('\n');
    for r in records {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.index,
            r.speed_mps,
            r.heading_deg,
            r.flight_path_deg,
            r.distance_m,
            r.rp_m,
            r.obstacle_speed_mps,
            r.aim_offset,
            r.maneuvered,
            r.plane,
            r.side,
            r.gain_n,
            r.n_min,
            r.n_max,
            r.inside_bounds,
            r.verdict,
            r.min_clearance_m,
            r.peak_overload_g,
            r.saturated_steps,
            r.completion_s
        ));
    }
    s
}

/// Parses `runs.csv` text; errors name the line.
pub fn parse_runs_csv(text: &str) -> Result<Vec<RunRecord>, String> {
    let mut lines = text.lines();
    if lines.next() != Some(RUNS_HEADER) {
        return Err("line 1: not a runs.csv header".into());
    }
    let mut out = Vec::new();
    for (k, line) in lines.enumerate() {
        let at = |what: &str| format!("line {}: bad {what}", k + 2);
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 20 {
            return Err(at("field count"));
        }
        let num = |i: usize| {
            f[i].parse::<f64>()
                .map_err(|_| at(RUNS_HEADER.split(',').nth(i).unwrap_or("field")))
        };
        let boolean = |i: usize| f[i].parse::<bool>().map_err(|_| at("boolean"));
        out.push(RunRecord {
            index: f[0].parse().map_err(|_| at("index"))?,
            speed_mps: num(1)?,
            heading_deg: num(2)?,
            flight_path_deg: num(3)?,
            distance_m: num(4)?,
            rp_m: num(5)?,
            obstacle_speed_mps: num(6)?,
            aim_offset: num(7)?,
            maneuvered: boolean(8)?,
            plane: f[9].to_string(),
            side: f[10].to_string(),
            gain_n: num(11)?,
            n_min: num(12)?,
            n_max: num(13)?,
            inside_bounds: boolean(14)?,
            verdict: f[15].to_string(),
            min_clearance_m: num(16)?,
            peak_overload_g: num(17)?,
            saturated_steps: f[18].parse().map_err(|_| at("saturated_steps"))?,
            completion_s: num(19)?,
        });
        check_record(out.last().expect("just pushed"))
            .map_err(|e| format!("line {}: {e}", k + 2))?;
    }
    Ok(out)
}

/// A row of `runs.csv` is one this program can have written: a known
/// verdict, plane and side; a clearance that agrees with the verdict; no
/// NaN where a number is always known; N, N_min and N_max known exactly
/// when the UAV manoeuvred.
pub fn check_record(r: &RunRecord) -> Result<(), String> {
    let finite = [
        ("speed_mps", r.speed_mps),
        ("heading_deg", r.heading_deg),
        ("flight_path_deg", r.flight_path_deg),
        ("distance_m", r.distance_m),
        ("rp_m", r.rp_m),
        ("obstacle_speed_mps", r.obstacle_speed_mps),
        ("aim_offset", r.aim_offset),
        ("peak_overload_g", r.peak_overload_g),
    ];
    if let Some((f, v)) = finite.iter().find(|(_, v)| !v.is_finite()) {
        return Err(format!("{f} = {v} must be finite"));
    }
    if r.speed_mps <= 0.0 || r.rp_m <= 0.0 || r.distance_m <= 0.0 || r.peak_overload_g < 0.0 {
        return Err("speed, R_p and distance must be > 0, the overload >= 0".into());
    }
    if r.min_clearance_m.is_nan() {
        return Err("min_clearance_m is NaN".into());
    }
    // the verdict's bands (verify::verdict): a collision is below zero, a
    // miss at or above minus the tolerance (at most 1 % of R_p), a clear
    // miss above zero
    let ok = match r.verdict.as_str() {
        "collision" => r.min_clearance_m < 0.0,
        "tangent_miss" => r.min_clearance_m >= -0.01 * r.rp_m,
        "clear_miss" => r.min_clearance_m > 0.0,
        v => return Err(format!("unknown verdict `{v}`")),
    };
    if !ok {
        return Err(format!(
            "min_clearance_m = {} contradicts the verdict `{}`",
            r.min_clearance_m, r.verdict
        ));
    }
    let planes_ok = matches!(
        (r.maneuvered, r.plane.as_str(), r.side.as_str()),
        (false, "", "")
            | (true, "horizontal", "left" | "right")
            | (true, "vertical", "up" | "down")
    );
    if !planes_ok {
        return Err(format!(
            "plane `{}` and side `{}` do not fit maneuvered = {}",
            r.plane, r.side, r.maneuvered
        ));
    }
    if r.maneuvered && !(r.gain_n.is_finite() && r.gain_n > crate::guidance::GAIN_LOWER_BOUND) {
        return Err(format!("gain_n = {} for a manoeuvre", r.gain_n));
    }
    if r.completion_s.is_finite() && r.completion_s < 0.0 {
        return Err(format!("completion_s = {} is negative", r.completion_s));
    }
    Ok(())
}

/// Combines shards' records: sorted by index; an index present twice must
/// be the same record (overlapping shards of one sweep), else an error.
pub fn merge(shards: Vec<Vec<RunRecord>>) -> Result<Vec<RunRecord>, String> {
    let mut all: Vec<RunRecord> = shards.into_iter().flatten().collect();
    all.sort_by_key(|r| r.index);
    let mut out: Vec<RunRecord> = Vec::with_capacity(all.len());
    for r in all {
        match out.last() {
            Some(last) if last.index == r.index => {
                // compared through their text: NaN fields (no manoeuvre)
                // are equal there, not under `PartialEq`
                if format!("{last:?}") != format!("{r:?}") {
                    return Err(format!(
                        "run {} differs between shards (different sweeps?)",
                        r.index
                    ));
                }
            }
            _ => out.push(r),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_published_values() {
        // Wilson (1927) at 95 %: 0 of 10 is [0, 0.2775], 5 of 10
        // [0.2366, 0.7634], 10 of 10 [0.7225, 1]
        let close = |a: [f64; 2], b: [f64; 2]| {
            assert!(
                (a[0] - b[0]).abs() < 5e-5 && (a[1] - b[1]).abs() < 5e-5,
                "{a:?} vs {b:?}"
            );
        };
        close(wilson_interval(0, 10, Z_95), [0.0, 0.2775]);
        close(wilson_interval(5, 10, Z_95), [0.2366, 0.7634]);
        close(wilson_interval(10, 10, Z_95), [0.7225, 1.0]);
        // no collisions in 100 000 runs: below 3.84e-5, not "0"
        let [lo, hi] = wilson_interval(0, 100_000, Z_95);
        assert_eq!(lo, 0.0);
        assert!((hi - Z_95 * Z_95 / 100_000.0).abs() < 1e-8, "{hi}");
        assert_eq!(wilson_interval(0, 0, Z_95), [0.0, 1.0]);
        // the interval holds the rate and narrows with n
        for (k, n) in [(1, 7), (3, 1000), (999, 1000)] {
            let [lo, hi] = wilson_interval(k, n, Z_95);
            let p = k as f64 / n as f64;
            assert!(lo <= p && p <= hi);
            let [lo2, hi2] = wilson_interval(k * 100, n * 100, Z_95);
            assert!(hi2 - lo2 < hi - lo);
        }
    }
}
