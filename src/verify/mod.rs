//! The independent encounter verifier: what actually happened, from geometry
//! alone.
//!
//! It sees only what any observer could record — each body's centre,
//! velocity and radius at every sample — and uses only parry's geometric
//! queries on balls. It knows nothing of the guidance law (it imports
//! neither the guidance module nor the plugin), so it can catch a wrong one.
//!
//! Every sample ([`Verifier::observe`]):
//!
//! 1. candidate pairs (a UAV and any other body) come from a parry BVH
//!    over each body's sphere swept along its motion since the previous
//!    sample, its box grown by half of [`VerifyConfig::radius`] (kept from
//!    sample to sample: leaves updated, refitted, incrementally optimised;
//!    rebuilt when the bodies change): the pairs of overlapping leaves, from
//!    one traversal of the tree against itself — never all pairs;
//! 2. for each pair within the verification radius: parry's `contact`
//!    query gives the signed surface gap at the sample; the minimum is
//!    refined inside the interval by the closest approach of the two
//!    straight motions; and near contact (within the tangent band) parry's
//!    `cast_shapes` along both motions over the interval records whether
//!    the spheres touched between two samples (tunnelling);
//! 3. a pair that came within the verification radius is an *encounter*;
//!    its record keeps the minimum centre distance, the minimum clearance
//!    (surface gap, negative = penetration depth), their time and both
//!    positions, and — from the moment it was first seen — whether the two
//!    bodies would have collided had both flown straight on (parry shape
//!    cast of the two spheres with the velocities they had then): evidence
//!    that a manoeuvre was needed.
//!
//! Verdicts ([`Verdict`]): `Collision` when the minimum clearance is below
//! `−collision_tolerance` (1 mm by default, and never more than
//! [`MAX_TOLERANCE_FRACTION`] of the pair's summed radii) or a shape cast
//! found contact that the clearance confirms; `TangentMiss` from there up
//! to a band of `tangent_band` × the summed radii (1 % by default, at most
//! [`MAX_TANGENT_BAND`]); `ClearMiss` above. The bounds are checked by
//! [`VerifyConfig::validate`] and applied again by [`verdict`], so no
//! setting can turn an overlap into a miss.
//!
//! Every interval is swept, the first included: a body's first sample is
//! its start (the plugin observes the bodies before their first step, and
//! again whenever bodies are spawned), so a pass within the first step is
//! found like any other.
//!
//! # Use without the plugin
//!
//! Feed it the bodies of every sample (any source: another simulator, a
//! flight log); ids are the caller's.
//!
//! ```
//! use glam::DVec3;
//! use pn_avoid::verify::{BodySample, Verdict, Verifier, VerifyConfig};
//!
//! let mut verifier = Verifier::new(VerifyConfig::default());
//! // a UAV (radius 5 m) flying through a still ball (radius 10 m) at 10 m/s
//! for step in 0..=100 {
//!     let t = step as f64 * 0.1;
//!     verifier.observe(t, &[
//!         BodySample { id: 1, position: DVec3::new(-50.0 + 10.0 * t, 0.0, 0.0),
//!                      velocity: DVec3::new(10.0, 0.0, 0.0), radius: 5.0, is_uav: true },
//!         BodySample { id: 2, position: DVec3::ZERO, velocity: DVec3::ZERO,
//!                      radius: 10.0, is_uav: false },
//!     ]);
//! }
//! let r = verifier.records()[0];
//! assert_eq!((r.uav, r.other, r.verdict), (1, 2, Verdict::Collision));
//! assert!((r.min_clearance + 15.0).abs() < 1e-9, "penetration 15 m: {}", r.min_clearance);
//! ```

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A fast hasher for the verifier's integer keys (entity bits): a
/// multiply-xorshift mix, deterministic across runs and platforms.
#[derive(Default, Clone, Copy)]
struct IdHasher(u64);

impl Hasher for IdHasher {
    fn finish(&self) -> u64 {
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0 ^ i)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .rotate_left(29);
    }
}

type IdMap<K, V> = HashMap<K, V, BuildHasherDefault<IdHasher>>;

mod well_clear;
pub use well_clear::{LossOfSeparation, WellClear};

use glam::DVec3;
use rapier3d_f64::parry::bounding_volume::Aabb;
use rapier3d_f64::parry::math::Pose;
use rapier3d_f64::parry::partitioning::{Bvh, BvhBuildStrategy, BvhWorkspace};
use rapier3d_f64::parry::query::{self, ShapeCastOptions};
use rapier3d_f64::parry::shape::Ball;

/// Verifier settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerifyConfig {
    /// A pair whose surfaces come within this distance is an encounter, m
    /// (default 100). It is also where the straight-line counterfactual
    /// starts: a larger radius sees pairs before their avoidance began (set
    /// it to the sensing range for that), at a cost that grows with the
    /// number of pairs inside it — every encounter's record is updated at
    /// every sample while the pair is within the radius (measured: 0.3 µs per
    /// such pair per sample, mostly cache misses on the record table).
    pub radius: f64,
    /// Penetration deeper than this is a collision, m (default 0.001).
    pub collision_tolerance: f64,
    /// A clearance up to this fraction of the summed radii is a tangent miss
    /// (default 0.01).
    pub tangent_band: f64,
    /// A well-clear volume between UAVs (default none): its losses of
    /// separation are found and listed ([`Verifier::losses`]). Candidate
    /// pairs then reach across the volume too, so a large one costs pairs.
    pub well_clear: Option<WellClear>,
}

/// The largest collision tolerance [`verdict`] applies, as a fraction of
/// a pair's summed radii: a larger tolerance (in metres) is capped there,
/// so that a setting cannot hide an overlap of a sizeable part of the
/// spheres.
pub const MAX_TOLERANCE_FRACTION: f64 = 0.01;

/// The largest collision tolerance [`VerifyConfig::validate`] accepts, m.
pub const MAX_COLLISION_TOLERANCE: f64 = 1.0;

/// The widest tangent band [`VerifyConfig::validate`] accepts, as a
/// fraction of the summed radii.
pub const MAX_TANGENT_BAND: f64 = 0.05;

/// The largest verification radius [`VerifyConfig::validate`] accepts, m:
/// every pair within it is tracked each sample, so it bounds the work.
pub const MAX_VERIFY_RADIUS: f64 = 100_000.0;

/// A verifier setting out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum VerifyConfigError {
    /// A field is not finite or not inside its range.
    #[error("{field} = {value} is invalid: must be {expected}")]
    OutOfRange {
        /// The field (`radius`, `collision_tolerance`, `tangent_band`).
        field: &'static str,
        /// Its value.
        value: f64,
        /// The range it must be in.
        expected: &'static str,
    },
}

impl VerifyConfig {
    /// Checks every field against its range: `radius` in
    /// (0, [`MAX_VERIFY_RADIUS`]] m, `collision_tolerance` in
    /// [0, [`MAX_COLLISION_TOLERANCE`]] m, `tangent_band` in
    /// [0, [`MAX_TANGENT_BAND`]], the well-clear volume's two sizes in
    /// (0, [`MAX_VERIFY_RADIUS`]] m.
    pub fn validate(&self) -> Result<(), VerifyConfigError> {
        let check = |field, value: f64, ok: bool, expected| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(VerifyConfigError::OutOfRange {
                    field,
                    value,
                    expected,
                })
            }
        };
        check(
            "radius",
            self.radius,
            self.radius > 0.0 && self.radius <= MAX_VERIFY_RADIUS,
            "in (0, 100000] m",
        )?;
        check(
            "collision_tolerance",
            self.collision_tolerance,
            (0.0..=MAX_COLLISION_TOLERANCE).contains(&self.collision_tolerance),
            "in [0, 1] m",
        )?;
        check(
            "tangent_band",
            self.tangent_band,
            (0.0..=MAX_TANGENT_BAND).contains(&self.tangent_band),
            "in [0, 0.05] (a fraction of the summed radii)",
        )?;
        if let Some(w) = self.well_clear {
            for (field, value) in [
                ("well_clear.horizontal", w.horizontal),
                ("well_clear.vertical", w.vertical),
            ] {
                check(
                    field,
                    value,
                    value > 0.0 && value <= MAX_VERIFY_RADIUS,
                    "in (0, 100000] m",
                )?;
            }
        }
        Ok(())
    }

    /// The collision tolerance applied to a pair with summed radii `radii`
    /// (m): the configured one, capped at [`MAX_TOLERANCE_FRACTION`] ×
    /// `radii` (and at [`MAX_COLLISION_TOLERANCE`]).
    pub fn collision_tolerance_for(&self, radii: f64) -> f64 {
        let t = if self.collision_tolerance.is_nan() {
            0.0
        } else {
            self.collision_tolerance
        };
        t.min(MAX_TOLERANCE_FRACTION * radii)
            .clamp(0.0, MAX_COLLISION_TOLERANCE)
    }

    /// The tangent band applied, a fraction of the summed radii: the
    /// configured one, capped at [`MAX_TANGENT_BAND`].
    pub fn tangent_band_applied(&self) -> f64 {
        if self.tangent_band.is_nan() {
            0.0
        } else {
            self.tangent_band.clamp(0.0, MAX_TANGENT_BAND)
        }
    }
}

impl Default for VerifyConfig {
    fn default() -> Self {
        Self {
            radius: 100.0,
            collision_tolerance: 1e-3,
            tangent_band: 0.01,
            well_clear: None,
        }
    }
}

/// What the verifier concluded about an encounter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Verdict {
    /// The spheres overlapped by more than the collision tolerance.
    Collision,
    /// They touched, within the tolerance, or passed within the tangent band.
    TangentMiss,
    /// They passed farther apart.
    ClearMiss,
}

impl Verdict {
    /// Lower-case snake-case name, as used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Collision => "collision",
            Verdict::TangentMiss => "tangent_miss",
            Verdict::ClearMiss => "clear_miss",
        }
    }
}

/// One body at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodySample {
    /// A stable id (the ECS entity's bits, for the plugin).
    pub id: u64,
    /// Centre, m.
    pub position: DVec3,
    /// Velocity, m/s (used for the straight-line counterfactual).
    pub velocity: DVec3,
    /// Radius, m.
    pub radius: f64,
    /// UAVs are checked against everything; other bodies only against UAVs.
    pub is_uav: bool,
}

/// The record of one encounter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncounterRecord {
    /// The UAV (for a UAV pair, the lower id).
    pub uav: u64,
    /// The other body.
    pub other: u64,
    /// Summed radii, m.
    pub radii: f64,
    /// Time the pair first came within the verification radius, s.
    pub first_seen: f64,
    /// Last time the pair was within the verification radius, s.
    pub last_seen: f64,
    /// Minimum centre distance, m.
    pub min_distance: f64,
    /// Minimum surface gap (negative: penetration depth), m.
    pub min_clearance: f64,
    /// Time of the minimum, s.
    pub time: f64,
    /// Both centres at the minimum, m.
    pub positions: (DVec3, DVec3),
    /// A shape cast found the spheres in contact during some interval.
    pub contact_found: bool,
    /// Had both flown straight on from `first_seen`, they would have
    /// collided (parry shape cast); `None` when they already overlapped then.
    pub would_have_collided: Option<bool>,
    /// The verdict (see the module documentation).
    pub verdict: Verdict,
}

/// The verifier: feed it every sample, read its records.
#[derive(Clone, Default)]
pub struct Verifier {
    /// Settings.
    pub config: VerifyConfig,
    /// The last sample's bodies, in its order: ids and centres.
    previous_ids: Vec<u64>,
    previous_positions: Vec<DVec3>,
    previous_time: Option<f64>,
    /// The swept-sphere BVH of the last sample, leaf i = body i, each box
    /// grown by half the verification radius: two leaves overlap when the
    /// swept spheres come within the radius. When a sample has the same
    /// bodies in the same order (the usual case), its leaves are updated
    /// and the tree refitted and incrementally optimised instead of
    /// rebuilt (a rebuild was 30 % of a 10 000-UAV step); the candidate
    /// pairs are the same either way (an exact box test decides them, the
    /// tree only prunes).
    tree: Bvh,
    workspace: BvhWorkspace,
    /// Reused per-sample buffers.
    starts: Vec<DVec3>,
    boxes: Vec<Aabb>,
    pairs: Vec<(u32, u32)>,
    encounters: IdMap<(u64, u64), EncounterRecord>,
    /// Losses of separation, in the order they began, and for each pair
    /// its latest one with the time it was last extended to.
    losses: Vec<LossOfSeparation>,
    open_losses: IdMap<(u64, u64), (usize, f64)>,
    /// Candidate pairs examined so far (for cost reporting).
    pub pairs_examined: u64,
}

impl std::fmt::Debug for Verifier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Verifier")
            .field("config", &self.config)
            .field("bodies", &self.previous_ids.len())
            .field("previous_time", &self.previous_time)
            .field("encounters", &self.encounters.len())
            .field("pairs_examined", &self.pairs_examined)
            .finish()
    }
}

fn pose(p: DVec3) -> Pose {
    Pose::from_translation(p)
}

impl Verifier {
    /// A verifier with these settings.
    pub fn new(config: VerifyConfig) -> Self {
        Self {
            config,
            ..Default::default()
        }
    }

    /// Observes the bodies at time `t` (s). The motion since the previous
    /// sample is taken to be straight, from the previous position to this
    /// one (exact for the plugin's bodies, which move along straight
    /// segments each step). A body seen for the first time has no
    /// interval yet; a body missing from `bodies` has left.
    pub fn observe(&mut self, t: f64, bodies: &[BodySample]) {
        let dt = self.previous_time.map(|t0| t - t0).filter(|d| *d > 0.0);
        let same_bodies = self.previous_ids.len() == bodies.len()
            && self
                .previous_ids
                .iter()
                .zip(bodies)
                .all(|(&id, b)| id == b.id);
        // each body's sphere swept since the previous sample
        let mut starts = std::mem::take(&mut self.starts);
        starts.clear();
        if same_bodies {
            starts.extend_from_slice(&self.previous_positions);
        } else {
            let previous: IdMap<u64, DVec3> = self
                .previous_ids
                .iter()
                .copied()
                .zip(self.previous_positions.iter().copied())
                .collect();
            starts.extend(
                bodies
                    .iter()
                    .map(|b| previous.get(&b.id).copied().unwrap_or(b.position)),
            );
        }
        let mut boxes = std::mem::take(&mut self.boxes);
        boxes.clear();
        // half the reach per axis: two boxes overlap when the swept
        // spheres come within the radius, or the centres within the
        // well-clear volume
        let half = 0.5 * self.config.radius;
        let grow = self.config.well_clear.map_or(DVec3::splat(half), |w| {
            DVec3::new(
                half.max(0.5 * w.horizontal),
                half.max(0.5 * w.horizontal),
                half.max(0.5 * w.vertical),
            )
        });
        boxes.extend(bodies.iter().zip(&starts).map(|(b, s)| {
            let r = DVec3::splat(b.radius) + grow;
            Aabb::new(s.min(b.position) - r, s.max(b.position) + r)
        }));
        if same_bodies && !bodies.is_empty() {
            for (i, b) in boxes.iter().enumerate() {
                self.tree.insert_or_update_partially(*b, i as u32, 0.0);
            }
            self.tree.refit(&mut self.workspace);
            self.tree.optimize_incremental(&mut self.workspace);
        } else {
            self.tree = Bvh::from_leaves(BvhBuildStrategy::default(), &boxes);
        }
        // the overlapping leaves, each pair once (one traversal of the tree
        // against itself; a descent per UAV cost 20 % of a verified
        // 10 000-UAV step), examined from its UAV (UAV pairs from the
        // lower id); pairs without a UAV are not encounters
        let mut pairs = std::mem::take(&mut self.pairs);
        pairs.clear();
        self.tree
            .traverse_bvtt_single_tree::<false>(&mut self.workspace, &mut |i, j| {
                pairs.push((i, j));
            });
        for &(i, j) in &pairs {
            let (i, j) = (i as usize, j as usize);
            let (a, b) = (&bodies[i], &bodies[j]);
            let (i, j) = match (a.is_uav, b.is_uav) {
                (true, true) if a.id < b.id => (i, j),
                (true, true) => (j, i),
                (true, false) => (i, j),
                (false, true) => (j, i),
                (false, false) => continue,
            };
            self.pairs_examined += 1;
            if let Some(w) = self.config.well_clear
                && bodies[j].is_uav
            {
                self.examine_separation(&w, t, dt, &bodies[i], starts[i], &bodies[j], starts[j]);
            }
            self.examine(t, dt, &bodies[i], starts[i], &bodies[j], starts[j]);
        }
        self.pairs = pairs;
        if !same_bodies {
            self.previous_ids.clear();
            self.previous_ids.extend(bodies.iter().map(|b| b.id));
        }
        self.previous_positions.clear();
        self.previous_positions
            .extend(bodies.iter().map(|b| b.position));
        self.previous_time = Some(t);
        self.starts = starts;
        self.boxes = boxes;
    }

    fn examine(
        &mut self,
        t: f64,
        dt: Option<f64>,
        a: &BodySample,
        a0: DVec3,
        b: &BodySample,
        b0: DVec3,
    ) {
        let radii = a.radius + b.radius;
        // closest approach of the two straight motions over the interval
        let (mut min_d, mut s_min) = ((b.position - a.position).length(), 1.0);
        if dt.is_some() {
            let rel0 = b0 - a0;
            let drel = (b.position - b0) - (a.position - a0);
            let dd = drel.length_squared();
            if dd > 0.0 {
                let s = (-rel0.dot(drel) / dd).clamp(0.0, 1.0);
                let d = (rel0 + drel * s).length();
                if d < min_d {
                    (min_d, s_min) = (d, s);
                }
            }
        }
        // Outside the verification radius nothing is recorded: a minimum
        // there cannot beat one inside it, and a pair that comes back is
        // picked up again.
        if min_d - radii > self.config.radius {
            return;
        }
        let key = (a.id, b.id);
        let (ball_a, ball_b) = (Ball::new(a.radius), Ball::new(b.radius));
        // the signed surface gap at the sample, by parry's contact query
        let gap = query::contact(
            &pose(a.position),
            &ball_a,
            &pose(b.position),
            &ball_b,
            self.config.radius,
        )
        .ok()
        .flatten()
        .map(|c| c.dist);
        if let Some(g) = gap
            && g + radii < min_d
        {
            (min_d, s_min) = (g + radii, 1.0);
        }
        // tunnelling: near contact, do the spheres touch anywhere along the
        // interval? (parry shape cast of both motions)
        let near_contact = min_d - radii
            <= self.config.tangent_band_applied() * radii
                + self.config.collision_tolerance_for(radii);
        let contact = match dt {
            Some(dt) if near_contact => {
                let (va, vb) = ((a.position - a0) / dt, (b.position - b0) / dt);
                let opts = ShapeCastOptions {
                    max_time_of_impact: dt,
                    ..ShapeCastOptions::default()
                };
                query::cast_shapes(&pose(a0), va, &ball_a, &pose(b0), vb, &ball_b, opts)
                    .ok()
                    .flatten()
                    .is_some()
            }
            _ => false,
        };
        let time = t - dt.map_or(0.0, |dt| (1.0 - s_min) * dt);
        let at = |p0: DVec3, p1: DVec3| p0 + (p1 - p0) * s_min;
        let positions = (at(a0, a.position), at(b0, b.position));
        let cfg = self.config;
        let rec = self.encounters.entry(key).or_insert_with(|| {
            // the straight-line counterfactual from first sight
            let would = if (b.position - a.position).length() <= radii {
                None
            } else {
                let opts = ShapeCastOptions {
                    max_time_of_impact: f64::MAX,
                    ..ShapeCastOptions::default()
                };
                Some(
                    query::cast_shapes(
                        &pose(a.position),
                        a.velocity,
                        &ball_a,
                        &pose(b.position),
                        b.velocity,
                        &ball_b,
                        opts,
                    )
                    .ok()
                    .flatten()
                    .is_some(),
                )
            };
            EncounterRecord {
                uav: a.id,
                other: b.id,
                radii,
                first_seen: t,
                last_seen: t,
                min_distance: f64::INFINITY,
                min_clearance: f64::INFINITY,
                time: t,
                positions,
                contact_found: false,
                would_have_collided: would,
                verdict: Verdict::ClearMiss,
            }
        });
        rec.last_seen = t;
        rec.contact_found |= contact;
        // a NaN distance (a body at a non-finite place) proves nothing: it
        // sticks, and its verdict is a collision
        if min_d < rec.min_distance || min_d.is_nan() {
            rec.min_distance = min_d;
            rec.min_clearance = min_d - radii;
            rec.time = time;
            rec.positions = positions;
        }
        rec.verdict = verdict(rec.min_clearance, radii, &cfg);
    }

    /// Whether two UAVs were inside the well-clear volume during the
    /// interval; a loss that goes on from the previous interval is
    /// extended, else a new one begins.
    #[allow(clippy::too_many_arguments)]
    fn examine_separation(
        &mut self,
        w: &WellClear,
        t: f64,
        dt: Option<f64>,
        a: &BodySample,
        a0: DVec3,
        b: &BodySample,
        b0: DVec3,
    ) {
        let key = (a.id, b.id);
        let (r0, d, t0, span) = match dt {
            Some(dt) => (b0 - a0, (b.position - b0) - (a.position - a0), t - dt, dt),
            None => (b.position - a.position, DVec3::ZERO, t, 0.0),
        };
        let Some((lo, hi, min_h, min_v)) = well_clear::inside(w, r0, d) else {
            self.open_losses.remove(&key);
            return;
        };
        let (start, end) = (t0 + lo * span, t0 + hi * span);
        match self.open_losses.get_mut(&key) {
            Some((k, last)) if lo == 0.0 && *last == t0 => {
                let l = &mut self.losses[*k];
                l.end = end;
                l.min_horizontal = l.min_horizontal.min(min_h);
                l.min_vertical = l.min_vertical.min(min_v);
                *last = t;
            }
            _ => {
                self.losses.push(LossOfSeparation {
                    uav: a.id,
                    other: b.id,
                    start,
                    end,
                    min_horizontal: min_h,
                    min_vertical: min_v,
                });
                self.open_losses.insert(key, (self.losses.len() - 1, t));
            }
        }
        if hi < 1.0 && dt.is_some() {
            self.open_losses.remove(&key);
        }
    }

    /// Every loss of separation so far (with
    /// [`VerifyConfig::well_clear`]), ordered by start, then (uav, other).
    pub fn losses(&self) -> Vec<LossOfSeparation> {
        let mut v = self.losses.clone();
        v.sort_by(|x, y| {
            x.start
                .total_cmp(&y.start)
                .then((x.uav, x.other).cmp(&(y.uav, y.other)))
        });
        v
    }

    /// Every encounter so far, ordered by (uav, other).
    pub fn records(&self) -> Vec<EncounterRecord> {
        let mut v: Vec<_> = self.encounters.values().copied().collect();
        v.sort_by_key(|r| (r.uav, r.other));
        v
    }

    /// Removes and returns, ordered by (uav, other), the encounters whose
    /// pair has not been within the verification radius since `before` (s):
    /// finished encounters. A long run that drains them as it goes keeps
    /// the verifier's memory bounded by the pairs currently close; a pair
    /// that meets again later starts a new record.
    pub fn drain_finished(&mut self, before: f64) -> Vec<EncounterRecord> {
        let mut done: Vec<EncounterRecord> = self
            .encounters
            .values()
            .filter(|r| r.last_seen < before)
            .copied()
            .collect();
        self.encounters.retain(|_, r| r.last_seen >= before);
        done.sort_by_key(|r| (r.uav, r.other));
        done
    }

    /// Number of encounters judged collisions.
    pub fn collisions(&self) -> usize {
        self.encounters
            .values()
            .filter(|r| r.verdict == Verdict::Collision)
            .count()
    }
}

/// The verdict for a minimum clearance (m) of a pair with summed radii
/// `radii` (m), with the bounded thresholds
/// ([`VerifyConfig::collision_tolerance_for`],
/// [`VerifyConfig::tangent_band_applied`]). A NaN clearance is a collision:
/// nothing was proven.
pub fn verdict(min_clearance: f64, radii: f64, cfg: &VerifyConfig) -> Verdict {
    if min_clearance.is_nan() || min_clearance < -cfg.collision_tolerance_for(radii) {
        Verdict::Collision
    } else if min_clearance <= cfg.tangent_band_applied() * radii {
        Verdict::TangentMiss
    } else {
        Verdict::ClearMiss
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(id: u64, p: DVec3, v: DVec3, r: f64, is_uav: bool) -> BodySample {
        BodySample {
            id,
            position: p,
            velocity: v,
            radius: r,
            is_uav,
        }
    }

    /// Two bodies on straight lines, sampled every `dt`.
    fn run_straight(p: [DVec3; 2], v: [DVec3; 2], r: [f64; 2], dt: f64, steps: usize) -> Verifier {
        let mut ver = Verifier::new(VerifyConfig::default());
        for k in 0..=steps {
            let t = k as f64 * dt;
            let bodies = [
                body(1, p[0] + v[0] * t, v[0], r[0], true),
                body(2, p[1] + v[1] * t, v[1], r[1], false),
            ];
            ver.observe(t, &bodies);
        }
        ver
    }

    #[test]
    fn tunnelling_between_samples_is_a_collision() {
        // two 1 m balls closing at 2 000 m/s, sampled every 0.1 s: at the
        // samples they are 100 m apart on either side, never overlapping
        let v = DVec3::new(1000.0, 0.0, 0.0);
        let ver = run_straight(
            [DVec3::new(-50.0, 0.0, 0.0), DVec3::new(50.0, 0.0, 0.0)],
            [v, -v],
            [1.0, 1.0],
            0.1,
            1,
        );
        let r = ver.records();
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].verdict, Verdict::Collision);
        assert!(r[0].contact_found);
        assert!(r[0].min_distance < 1e-9);
        assert!((r[0].time - 0.05).abs() < 1e-12);
        assert_eq!(r[0].would_have_collided, Some(true));
    }

    #[test]
    fn straight_line_minimum_matches_the_analytic_closest_approach() {
        let (p0, p1) = (DVec3::new(0.0, 0.0, 0.0), DVec3::new(400.0, -300.0, 20.0));
        let (v0, v1) = (DVec3::new(30.0, 0.0, 0.0), DVec3::new(-10.0, 25.0, -1.0));
        let ver = run_straight([p0, p1], [v0, v1], [5.0, 7.0], 0.37, 60);
        let r = ver.records()[0];
        // analytic: d(t) = rel0 + t rel_v, minimum at t* = −rel0·rel_v/|rel_v|²
        let (rel0, relv) = (p1 - p0, v1 - v0);
        let t_star = -rel0.dot(relv) / relv.length_squared();
        let d_star = (rel0 + relv * t_star).length();
        assert!(
            (r.min_distance - d_star).abs() <= 1e-9 * d_star,
            "{} vs {d_star}",
            r.min_distance
        );
        assert!(
            (r.time - t_star).abs() <= 1e-9 * t_star,
            "{} vs {t_star}",
            r.time
        );
        assert_eq!(r.verdict, Verdict::ClearMiss);
        assert_eq!(r.would_have_collided, Some(false));
    }

    #[test]
    fn verdict_bands() {
        let c = VerifyConfig::default();
        assert_eq!(verdict(-0.01, 100.0, &c), Verdict::Collision);
        assert_eq!(verdict(-0.0005, 100.0, &c), Verdict::TangentMiss);
        assert_eq!(verdict(0.9, 100.0, &c), Verdict::TangentMiss);
        assert_eq!(verdict(1.1, 100.0, &c), Verdict::ClearMiss);
    }

    #[test]
    fn far_pairs_are_not_encounters() {
        let ver = run_straight(
            [DVec3::ZERO, DVec3::new(5_000.0, 0.0, 0.0)],
            [DVec3::X, DVec3::X],
            [1.0, 1.0],
            0.1,
            10,
        );
        assert!(ver.records().is_empty());
    }

    /// The kept tree (same bodies, same order) and a rebuilt one (the order
    /// changed every other sample, one body leaving for a while) give the
    /// same records: the tree only prunes.
    #[test]
    fn kept_and_rebuilt_trees_find_the_same_encounters() {
        let mut a = Verifier::new(VerifyConfig::default());
        let mut b = Verifier::new(VerifyConfig::default());
        let dt = 0.1;
        for k in 0..300 {
            let t = k as f64 * dt;
            let mut bodies: Vec<BodySample> = (0..60u64)
                .map(|i| {
                    let f = i as f64;
                    let p = DVec3::new(f * 37.0 % 400.0, (f * 53.0) % 300.0, f % 7.0 * 10.0);
                    let v = DVec3::new((f * 0.7).sin(), (f * 1.3).cos(), 0.1) * 20.0;
                    body(i, p + v * t, v, 5.0 + f % 3.0, i % 4 != 0)
                })
                .collect();
            if (100..120).contains(&k) {
                bodies.retain(|x| x.id != 7);
            }
            a.observe(t, &bodies);
            if k % 2 == 1 {
                bodies.reverse();
            }
            b.observe(t, &bodies);
        }
        assert!(a.records().len() > 50, "{}", a.records().len());
        assert_eq!(a.records(), b.records());
        assert_eq!(a.pairs_examined, b.pairs_examined);
    }

    /// The encounters are exactly the pairs with a UAV that came within
    /// the verification radius, found by brute force over every pair (the
    /// tree only prunes): sampled distances and the closest approach of
    /// the straight motions between samples, pairs within a millimetre of
    /// the radius left out as undecidable by rounding.
    #[test]
    fn encounters_are_the_pairs_within_the_radius() {
        let cfg = VerifyConfig::default();
        let mut ver = Verifier::new(cfg);
        let dt = 0.5;
        let n = 150u64;
        let at = |i: u64, t: f64| {
            let f = i as f64;
            let p = DVec3::new((f * 37.0) % 900.0, (f * 53.0) % 700.0, (f * 11.0) % 90.0);
            let v = DVec3::new((f * 0.7).sin(), (f * 1.3).cos(), (f * 0.3).sin() * 0.2) * 15.0;
            (p + v * t, v, 3.0 + f % 4.0)
        };
        let mut expect = std::collections::BTreeSet::new();
        let mut borderline = std::collections::BTreeSet::new();
        for k in 0..40 {
            let t = k as f64 * dt;
            let bodies: Vec<BodySample> = (0..n)
                .map(|i| {
                    let (p, v, r) = at(i, t);
                    body(i, p, v, r, i % 3 != 0)
                })
                .collect();
            ver.observe(t, &bodies);
            for a in &bodies {
                for b in &bodies {
                    if !a.is_uav || a.id == b.id || (b.is_uav && b.id < a.id) {
                        continue;
                    }
                    let mut d = (b.position - a.position).length();
                    if k > 0 {
                        let (a0, b0) = (at(a.id, t - dt).0, at(b.id, t - dt).0);
                        let (rel0, drel) = (b0 - a0, (b.position - b0) - (a.position - a0));
                        let s = (-rel0.dot(drel) / drel.length_squared()).clamp(0.0, 1.0);
                        d = d.min((rel0 + drel * s).length());
                    }
                    let clearance = d - a.radius - b.radius;
                    if (clearance - cfg.radius).abs() < 1e-3 {
                        borderline.insert((a.id, b.id));
                    } else if clearance < cfg.radius {
                        expect.insert((a.id, b.id));
                    }
                }
            }
        }
        let found: std::collections::BTreeSet<_> = ver
            .records()
            .iter()
            .map(|r| (r.uav, r.other))
            .filter(|k| !borderline.contains(k))
            .collect();
        let expect: std::collections::BTreeSet<_> =
            expect.difference(&borderline).copied().collect();
        assert!(expect.len() > 100, "{}", expect.len());
        assert_eq!(found, expect);
    }
}
