//! Sensing: each UAV's candidate bodies from rapier's BVH, every
//! [`SimConfig::sense_every`] steps, at most [`MAX_TRACKED`] of them.

use bevy_ecs::prelude::*;
use bevy_tasks::ParallelSliceMut;
use glam::DVec3;
use rapier3d_f64::parry::partitioning::BvhNode;

use super::components::{DUE_NEVER, Guidance, Mode, Motion, Neighbors, PhysicsHandle, Uav};
use super::{Physics, SimConfig};

/// Keeps each UAV's [`Neighbors`] candidates: every
/// [`SimConfig::sense_every`] steps (and whenever bodies were inserted) the
/// BVH is searched for the bodies whose centres lie within the enlarged
/// reach (see there) of the UAV, and those are kept; the guidance then
/// reads those within [`SimConfig::sensing_range`] in place
/// ([`Neighbors::sensed`]: the centres' distance too).
///
/// The UAVs due for a search are taken in groups of [`SENSE_GROUP`]
/// neighbours along a Morton curve: one descent per group collects the
/// leaves whose boxes come within reach of the group's box, and each member
/// keeps the bodies among them whose centres lie within reach of itself —
/// the same bodies, in the same (depth-first) order, as a descent of its
/// own (a body within reach of the UAV has its box and every ancestor
/// within reach too), for a fraction of the node visits. (Testing each
/// member against the leaves' boxes instead, as first written, kept the
/// same bodies but for a few at the reach's edge, at twice the cost per
/// test.) In the 10 000-UAV crossing a search cost 2.3 µs per UAV
/// with a descent each, 1.1–1.5 µs in groups (Sense 0.23 against
/// 0.11–0.15 µs per UAV-step, BENCHMARKS.md); the summaries of the scenes
/// are byte-identical. The result does not depend on the grouping, so
/// groups run in parallel — on the pool's worker threads when there are
/// two or more, on the calling thread alone when there is one (a scope's
/// tasks also run on the thread that waits for them: before, the
/// "one-thread" benchmarks searched on two cores).
pub fn sense_neighbors(
    physics: Res<Physics>,
    cfg: Res<SimConfig>,
    clock: Res<super::SimClock>,
    mut pending: Local<Vec<Pending>>,
    mut q: Query<(&PhysicsHandle, &Motion, &Guidance, &mut Neighbors), With<Uav>>,
) {
    let physics = &*physics;
    let bvh = physics.world.query_pipeline().bvh;
    let every = cfg.sense_every.max(1);
    let reach = sense_reach(&cfg, physics.max_speed);
    let all_pairs = cfg.sensing == super::Sensing::AllPairs;
    let step = clock.step;
    // the UAVs due for a search, their candidate lists taken out
    let pending = &mut *pending;
    pending.clear();
    for (seq, (handle, motion, g, cand)) in q.iter_mut().enumerate() {
        // (read first, without marking a change: most steps nothing is due)
        let due = cand.search_due(physics.generation, step, every, all_pairs);
        if !due {
            continue;
        }
        let cand = cand.into_inner();
        cand.all_pairs = all_pairs;
        // the schedule of the bodies still candidates carries over, unless
        // bodies were inserted (a slot may hold a new body)
        let keep = cand.generation == physics.generation;
        cand.generation = physics.generation;
        cand.base = step;
        let base = std::mem::replace(&mut cand.due_base, step);
        if g.mode == Mode::Arrived || all_pairs {
            cand.leaves.clear();
            cand.dues.clear();
            continue;
        }
        pending.push(Pending {
            seq: seq as u32,
            order: 0,
            own: Physics::slot(handle.collider) as u32,
            position: motion.position,
            keep,
            base,
            leaves: std::mem::take(&mut cand.leaves),
            dues: std::mem::take(&mut cand.dues),
            grown: None,
        });
    }
    if pending.is_empty() {
        return;
    }
    // neighbours along a Morton curve are near in space
    let lo = pending
        .iter()
        .fold(DVec3::splat(f64::INFINITY), |a, p| a.min(p.position));
    let cell = (reach / MORTON_CELLS).max(1e-3);
    for p in pending.iter_mut() {
        p.order = morton((p.position - lo) / cell);
    }
    pending.sort_unstable_by_key(|p| (p.order, p.seq));
    let pool = bevy_tasks::ComputeTaskPool::get();
    let table_len = physics.table.len();
    let search = |_, part: &mut [Pending]| {
        // a map from slot to the steps until its due step (capped at
        // DUE_NEVER; 0, due now, for the bodies not on the old list), all
        // zero between uses: one byte a body, so that it stays in cache
        let mut old = vec![0u8; table_len];
        let mut shared: Vec<(u32, DVec3)> = Vec::new();
        let mut fresh: Vec<(u32, u8)> = Vec::new();
        let mut ranked: Vec<(f64, u32)> = Vec::new();
        // each group member's bodies within reach
        let mut members: [Vec<u32>; SENSE_GROUP] = Default::default();
        for group in part.chunks_mut(SENSE_GROUP) {
            let (mut lo, mut hi) = (group[0].position, group[0].position);
            for p in group.iter() {
                lo = lo.min(p.position);
                hi = hi.max(p.position);
            }
            // the leaves whose boxes come within `reach` of the group's box
            let r2 = reach * reach;
            shared.clear();
            let near_group = |node: &BvhNode| {
                let gap = (lo - node.maxs()).max(DVec3::ZERO) + (node.mins() - hi).max(DVec3::ZERO);
                gap.length_squared() <= r2
            };
            // (a leaf beyond the table is no body of the plugin's: a
            // collider added to the rapier world from outside)
            shared.extend(
                bvh.leaves(near_group)
                    .filter_map(|leaf| Some((leaf, physics.sensed_centre(leaf)?))),
            );
            // each member's own test, the body's centre within reach (what
            // the guidance senses is its centre's distance), for the whole
            // group at once: each shared body read once, its distances to
            // the members side by side (unused members far away)
            let mut centres = [[f64::INFINITY; SENSE_GROUP]; 3];
            let mut own = [u32::MAX; SENSE_GROUP];
            for (j, p) in group.iter().enumerate() {
                (centres[0][j], centres[1][j], centres[2][j]) =
                    (p.position.x, p.position.y, p.position.z);
                own[j] = p.own;
            }
            for m in members.iter_mut() {
                m.clear();
            }
            for &(leaf, c) in &shared {
                let mut mask = 0u32;
                for j in 0..SENSE_GROUP {
                    let (dx, dy, dz) = (
                        c.x - centres[0][j],
                        c.y - centres[1][j],
                        c.z - centres[2][j],
                    );
                    let near = dx * dx + dy * dy + dz * dz <= r2;
                    mask |= u32::from(near & (leaf != own[j])) << j;
                }
                while mask != 0 {
                    members[mask.trailing_zeros() as usize].push(leaf);
                    mask &= mask - 1;
                }
            }
            for (p, near) in group.iter_mut().zip(members.iter_mut()) {
                keep_nearest(near, p.position, physics, &mut ranked);
                if p.keep {
                    for (&leaf, &due) in p.leaves.iter().zip(&p.dues) {
                        if let Some(o) = old.get_mut(leaf as usize) {
                            *o = (p.base + u64::from(due))
                                .saturating_sub(step)
                                .min(u64::from(DUE_NEVER)) as u8;
                        }
                    }
                }
                fresh.clear();
                fresh.extend(near.iter().map(|&leaf| {
                    // (0: due now)
                    let due = if p.keep {
                        old.get(leaf as usize).copied().unwrap_or(0)
                    } else {
                        0
                    };
                    (leaf, due)
                }));
                if p.keep {
                    for &leaf in &p.leaves {
                        if let Some(o) = old.get_mut(leaf as usize) {
                            *o = 0;
                        }
                    }
                }
                // in place while it fits (and fills more than a quarter),
                // else into new lists, allocated below in query order (see
                // `Pending::grown`)
                let n = fresh.len();
                p.leaves.clear();
                p.dues.clear();
                let fits = |cap: usize| n <= cap && 4 * n > cap;
                if fits(p.leaves.capacity()) && fits(p.dues.capacity()) {
                    unzip_into(&fresh, &mut p.leaves, &mut p.dues);
                } else {
                    p.grown = Some(fresh.clone());
                }
            }
        }
    };
    // With one worker thread, on the calling thread: a scope's tasks also
    // run on the thread that waits for them, so spread over the pool they
    // took a second core besides the one worker.
    let threads = pool.thread_num();
    if threads <= 1 {
        search(0, pending);
    } else {
        let chunk = pending
            .len()
            .div_ceil(4 * threads)
            .next_multiple_of(SENSE_GROUP);
        pending.par_chunk_map_mut(pool, chunk, search);
    }
    // back to their UAVs, in query order
    pending.sort_unstable_by_key(|p| p.seq);
    let mut next = pending.iter_mut().peekable();
    for (seq, (_, _, _, mut cand)) in q.iter_mut().enumerate() {
        match next.peek_mut() {
            Some(p) if p.seq as usize == seq => {
                match &p.grown {
                    None => {
                        cand.leaves = std::mem::take(&mut p.leaves);
                        cand.dues = std::mem::take(&mut p.dues);
                    }
                    Some(grown) => {
                        let cap = grown.len().next_power_of_two();
                        // (the old lists freed with the others, below)
                        let nb = &mut *cand;
                        nb.leaves = Vec::with_capacity(cap);
                        nb.dues = Vec::with_capacity(cap);
                        unzip_into(grown, &mut nb.leaves, &mut nb.dues);
                    }
                }
                next.next();
            }
            Some(_) => {}
            None => break,
        }
    }
    // (the old lists and the copies freed only now: freed one by one
    // above, the next new list would take the hole, away from its
    // neighbours)
    pending.clear();
}

/// The most bodies a UAV tracks: a search that finds more keeps the
/// [`MAX_TRACKED`] nearest (centre distance at the search; ties by BVH
/// leaf), in the search's order. It bounds what any scene can make the
/// sensing hold (5 bytes a candidate: at most 1 GB for 200 000 UAVs, where
/// a dense `Sphere` of 200 000 had exhausted 10 GB) and the bodies each
/// guidance decision weighs, as a real sensor's track capacity does. No
/// committed scene reaches it (the 1 000-UAV sphere's centre holds at most
/// 1 099 bodies and its UAVs see far fewer within reach).
pub const MAX_TRACKED: usize = 1024;

/// Keeps the [`MAX_TRACKED`] bodies of `near` (BVH leaves) nearest to
/// `position`, in their order; `ranked` is scratch.
fn keep_nearest(
    near: &mut Vec<u32>,
    position: DVec3,
    physics: &Physics,
    ranked: &mut Vec<(f64, u32)>,
) {
    if near.len() <= MAX_TRACKED {
        return;
    }
    ranked.clear();
    ranked.extend(near.iter().map(|&leaf| {
        let c = physics.sensed_centre(leaf).unwrap_or(DVec3::INFINITY);
        ((c - position).length_squared(), leaf)
    }));
    let key = |a: &(f64, u32), b: &(f64, u32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
    let (_, &mut last, _) = ranked.select_nth_unstable_by(MAX_TRACKED - 1, key);
    near.retain(|&leaf| {
        let c = physics.sensed_centre(leaf).unwrap_or(DVec3::INFINITY);
        key(&((c - position).length_squared(), leaf), &last).is_le()
    });
    debug_assert_eq!(near.len(), MAX_TRACKED);
}

/// How far a BVH search reaches ([`SimConfig::sense_every`]): the sensing
/// range, plus what two bodies at `max_speed` (with the schedule's 1.25
/// margin) close until the next search, plus 1 m.
pub(crate) fn sense_reach(cfg: &SimConfig, max_speed: f64) -> f64 {
    let every = cfg.sense_every.max(1);
    if every > 1 {
        cfg.sensing_range + 1.25 * 2.0 * max_speed * f64::from(every) * cfg.dt + 1.0
    } else {
        cfg.sensing_range
    }
}

/// Appends the (leaf, due step) pairs to a candidate list's two halves.
fn unzip_into(pairs: &[(u32, u8)], leaves: &mut Vec<u32>, dues: &mut Vec<u8>) {
    leaves.extend(pairs.iter().map(|p| p.0));
    dues.extend(pairs.iter().map(|p| p.1));
}

/// UAVs per BVH descent in [`sense_neighbors`] (at most 32: one bit each
/// in the members' masks). On one core (pinned runs side by side), 16
/// took 14 % less time to sense than 8 in the 10 000-UAV crossing, and 32
/// 9 % less again (24 % less than 8 in the 1 000-UAV crossing); 4 took
/// 25 % more than 8. (Measured on two cores, as the earlier rounds'
/// "one-thread" benchmarks did, 4 and 16 had looked no better than 8.)
pub const SENSE_GROUP: usize = 32;
const _: () = assert!(SENSE_GROUP <= u32::BITS as usize);

/// Morton cells per reach in [`sense_neighbors`]' grouping.
const MORTON_CELLS: f64 = 4.0;

/// The Morton key of a point in cells (21 bits per axis, clamped).
fn morton(c: DVec3) -> u64 {
    fn spread(x: f64) -> u64 {
        let mut v = (x.max(0.0) as u64).min((1 << 21) - 1);
        v = (v | (v << 32)) & 0x1f00000000ffff;
        v = (v | (v << 16)) & 0x1f0000ff0000ff;
        v = (v | (v << 8)) & 0x100f00f00f00f00f;
        v = (v | (v << 4)) & 0x10c30c30c30c30c3;
        (v | (v << 2)) & 0x1249249249249249
    }
    spread(c.x) | (spread(c.y) << 1) | (spread(c.z) << 2)
}

/// A UAV due for a BVH search in [`sense_neighbors`].
#[doc(hidden)]
pub struct Pending {
    /// Its index in query order.
    seq: u32,
    /// Its key on a Morton curve.
    order: u64,
    /// Its own leaf.
    own: u32,
    position: DVec3,
    /// Its candidates' due steps carry over.
    keep: bool,
    /// The step its candidates' due steps count from.
    base: u64,
    /// Its candidates' leaves and due steps, taken out of [`Neighbors`]
    /// while searching, and replaced in place by the new ones if they fit.
    leaves: Vec<u32>,
    dues: Vec<u8>,
    /// The new candidates (leaf, due step) when they do not fit in its
    /// lists (or fill less than a quarter of them): they get new lists,
    /// allocated (to a power of two) in query order with all others that
    /// changed. The guidance reads the lists in query order and runs
    /// faster when they lie in that order in memory: lists reallocated
    /// while searching (in group order) cost it half as much time again in
    /// the 10 000-UAV crossing, and in the 10 000-UAV sphere, where the
    /// lists grow as the UAVs converge, lists reallocated one by one (each
    /// taking the hole the last freed) nearly twice the time.
    grown: Option<Vec<(u32, u8)>>,
}
