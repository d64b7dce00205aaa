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

use serde::{Deserialize, Serialize};

use crate::report;
use crate::scene::Scene;
use crate::sim::limits::{MAX_SPEED, MIN_UAV_SPEED};
use crate::sim::scenarios::SplitMix64;
use crate::sim::{Flight, GainPolicy, Obstacle, ObstacleBundle, Uav, UavBundle};

/// Most runs in one sweep.
pub const MAX_RUNS: u64 = 100_000_000;

/// How each run's N is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
pub enum SweepGain {
    /// `N = N_min + f (N_max − N_min)` at the manoeuvre's start, f uniform
    /// in the range: [0, 1] stays inside the bounds, below 0 or above 1
    /// leaves them (N never below the law's 2).
    Fraction(f64, f64),
    /// A fixed N, uniform in the range (each > 2).
    Fixed(f64, f64),
}

/// The ranges a sweep draws from (uniformly), as written in a scene's
/// `sweep` section.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// UAV speed, m/s.
    pub speed_mps: (f64, f64),
    /// UAV heading, degrees.
    pub heading_deg: (f64, f64),
    /// UAV flight-path angle, degrees (within ±90).
    pub flight_path_deg: (f64, f64),
    /// Initial distance UAV–obstacle centre, m.
    pub distance_m: (f64, f64),
    /// Obstacle radius, m.
    pub obstacle_radius_m: (f64, f64),
    /// Obstacle speed, m/s (default still).
    #[serde(default)]
    pub obstacle_speed_mps: Option<(f64, f64)>,
    /// Elevation of the obstacle's velocity, degrees (default ±30).
    #[serde(default)]
    pub obstacle_elevation_deg: Option<(f64, f64)>,
    /// Fraction of runs with a still obstacle when obstacles move (default 0.5).
    #[serde(default)]
    pub still_fraction: Option<f64>,
    /// Angle between line of sight and relative velocity, as a fraction of
    /// the cone's half-angle (default 0–0.9: always on a collision course).
    #[serde(default)]
    pub aim_offset: Option<(f64, f64)>,
    /// The gain (default `Fraction(0, 1)`: inside the bounds).
    #[serde(default)]
    pub gain: Option<SweepGain>,
    /// UAV radius, m (default 0).
    #[serde(default)]
    pub uav_radius_m: Option<f64>,
}

/// Why a sweep section is invalid: the field and what is wrong.
pub type SpecError = (&'static str, String);

/// A validated sweep, SI and radians.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    speed: (f64, f64),
    heading: (f64, f64),
    flight_path: (f64, f64),
    distance: (f64, f64),
    obstacle_radius: (f64, f64),
    obstacle_speed: (f64, f64),
    obstacle_elevation: (f64, f64),
    still_fraction: f64,
    aim_offset: (f64, f64),
    gain: SweepGain,
    uav_radius: f64,
    /// The UAV's maximum overload, g (the scene's guidance default).
    pub max_overload: f64,
}

fn range(field: &'static str, r: (f64, f64), min: f64, max: f64) -> Result<(f64, f64), SpecError> {
    if !(r.0.is_finite() && r.1.is_finite()) || r.0 > r.1 || r.0 < min || r.1 > max {
        return Err((
            field,
            format!("must be a finite range lo <= hi within [{min}, {max}], got {r:?}"),
        ));
    }
    Ok(r)
}

impl SweepSpec {
    /// Validates the ranges.
    pub fn validate(&self) -> Result<Sweep, SpecError> {
        let deg = |r: (f64, f64)| (r.0.to_radians(), r.1.to_radians());
        let speed = range("speed_mps", self.speed_mps, MIN_UAV_SPEED, MAX_SPEED)?;
        let heading = deg(range("heading_deg", self.heading_deg, -1e6, 1e6)?);
        let flight_path = deg(range("flight_path_deg", self.flight_path_deg, -90.0, 90.0)?);
        let distance = range("distance_m", self.distance_m, f64::MIN_POSITIVE, 1e8)?;
        let obstacle_radius = range(
            "obstacle_radius_m",
            self.obstacle_radius_m,
            f64::MIN_POSITIVE,
            1e8,
        )?;
        let uav_radius = self.uav_radius_m.unwrap_or(0.0);
        if !(uav_radius.is_finite() && uav_radius >= 0.0) {
            return Err(("uav_radius_m", format!("must be >= 0, got {uav_radius}")));
        }
        if obstacle_radius.1 + uav_radius >= distance.0 {
            return Err((
                "distance_m",
                format!(
                    "the nearest start ({} m) must be outside the largest R_p ({} m)",
                    distance.0,
                    obstacle_radius.1 + uav_radius
                ),
            ));
        }
        let obstacle_speed = range(
            "obstacle_speed_mps",
            self.obstacle_speed_mps.unwrap_or((0.0, 0.0)),
            0.0,
            MAX_SPEED,
        )?;
        let obstacle_elevation = deg(range(
            "obstacle_elevation_deg",
            self.obstacle_elevation_deg.unwrap_or((-30.0, 30.0)),
            -90.0,
            90.0,
        )?);
        let still_fraction = self.still_fraction.unwrap_or(0.5);
        if !(0.0..=1.0).contains(&still_fraction) {
            return Err((
                "still_fraction",
                format!("must be in [0, 1], got {still_fraction}"),
            ));
        }
        let aim_offset = range(
            "aim_offset",
            self.aim_offset.unwrap_or((0.0, 0.9)),
            0.0,
            10.0,
        )?;
        let gain = self.gain.unwrap_or(SweepGain::Fraction(0.0, 1.0));
        match gain {
            SweepGain::Fraction(lo, hi) => {
                range("gain", (lo, hi), -1e3, 1e3)?;
            }
            SweepGain::Fixed(lo, hi) => {
                let r = (lo, hi);
                range("gain", r, crate::guidance::GAIN_LOWER_BOUND, 1e6)?;
                if r.0 <= crate::guidance::GAIN_LOWER_BOUND {
                    return Err(("gain", format!("fixed N must be > 2, got {r:?}")));
                }
            }
        }
        Ok(Sweep {
            speed,
            heading,
            flight_path,
            distance,
            obstacle_radius,
            obstacle_speed,
            obstacle_elevation,
            still_fraction,
            aim_offset,
            gain,
            uav_radius,
            max_overload: 5.0,
        })
    }
}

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
    let summary = report::run(&s, |_, _| {});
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
    (s, d)
}

fn record(index: u64, d: &Draw, rp: f64, summary: &report::Summary) -> RunRecord {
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
