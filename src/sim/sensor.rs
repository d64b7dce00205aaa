//! Imperfect sensing ([`super::SimConfig::sensor`]): what each UAV's guidance and
//! alerting see of the bodies around it, while the verifier keeps the
//! truth. A [`SensorModel`] gives every UAV its own seeded stream:
//!
//! - a **detection range** (bodies farther, by true distance, are not seen)
//!   and a **detection probability** per body and step;
//! - **latency**: a body is seen as it was that many steps ago (from a
//!   history of the sensing table; a body younger than that is seen as it
//!   first was), or, with `compensate_latency`, moved on from there along
//!   the velocity seen then for the latency (dead reckoning, as a tracker
//!   would: exact for bodies on constant velocities);
//! - **noise**: each seen position and velocity gets an independent
//!   Gaussian error per axis (σ), plus a **bias** per UAV, constant over
//!   the run (each axis drawn once, Gaussian with its σ).
//!
//! Every draw is a hash of (seed, observer, body, step, channel): the same
//! scene gives the same run whatever the thread count or the order UAVs
//! are guided in. A model with all of these at their perfect values is no
//! model ([`SensorModel::is_perfect`]): the run is the noiseless one, byte
//! for byte. While a model is active the time-to-threat schedule is off
//! (its certificates bound the true motion, not the noise), so every
//! sensed body is read every step.

use std::collections::VecDeque;

use bevy_ecs::entity::Entity;
use glam::DVec3;

use super::Physics;
use super::components::{Neighbor, Neighbors};

pub use super::sensor_model::{MAX_LATENCY_STEPS, MAX_SENSOR_NOISE, SensorModel};

impl SensorModel {
    /// What `obs` sees of the body in sensing-table slot `slot` (`truth`
    /// there now), or `None` when it misses it.
    fn observe(
        &self,
        obs: &Observer,
        slot: usize,
        truth: &Neighbor,
        history: &VecDeque<Vec<Option<Neighbor>>>,
    ) -> Option<Neighbor> {
        let step = obs.step;
        if (truth.position - obs.position).length_squared() > self.range * self.range {
            return None;
        }
        let (o, b) = (obs.me.to_bits(), truth.entity.to_bits());
        if self.detection_probability < 1.0
            && uniform(hash(self.seed, o, b, step, 0)) >= self.detection_probability
        {
            return None;
        }
        let mut seen = *truth;
        if self.latency_steps > 0 {
            // the newest copy at least `latency` steps old holding this
            // body, else the oldest that does
            // (history[j] is the table j steps ago)
            let k = self.latency_steps as usize;
            let old = history
                .iter()
                .enumerate()
                .skip(k)
                .chain(history.iter().enumerate().rev())
                .filter_map(|(j, t)| Some((j, t.get(slot).copied().flatten()?)))
                .find(|(_, o)| o.entity == truth.entity);
            if let Some((age, o)) = old {
                seen.position = o.position;
                seen.velocity = o.velocity;
                seen.intent = o.intent;
                if self.compensate_latency && age > 0 {
                    seen.position += o.velocity * (age as f64 * obs.dt);
                }
            }
        }
        let noise = |sigma: f64, channel: u64, key: (u64, u64)| -> DVec3 {
            if sigma == 0.0 {
                return DVec3::ZERO;
            }
            DVec3::new(
                gaussian(hash(self.seed, o, key.0, key.1, channel)),
                gaussian(hash(self.seed, o, key.0, key.1, channel + 1)),
                gaussian(hash(self.seed, o, key.0, key.1, channel + 2)),
            ) * sigma
        };
        // biases: the observer's own, the same for every body and step
        const ONCE: (u64, u64) = (u64::MAX, u64::MAX);
        seen.position +=
            noise(self.position_bias, 10, ONCE) + noise(self.position_sigma, 1, (b, step));
        seen.velocity +=
            noise(self.velocity_bias, 20, ONCE) + noise(self.velocity_sigma, 4, (b, step));
        Some(seen)
    }
}

/// The UAV that senses, and when.
pub(crate) struct Observer {
    /// Its entity.
    pub me: Entity,
    /// Its centre, m.
    pub position: DVec3,
    /// The step.
    pub step: u64,
    /// The step's length, s.
    pub dt: f64,
}

/// The bodies `obs` senses (within `range` of it by true distance, among
/// its candidates `nb`, as [`Neighbors::sensed`] selects them) as `model`
/// makes it see them, into `out` (appended), in the same order.
fn observe_sensed(
    model: &SensorModel,
    obs: &Observer,
    nb: &Neighbors,
    physics: &Physics,
    range: f64,
    out: &mut Vec<Neighbor>,
) {
    out.extend(
        nb.sensed_slots(physics, obs.me, obs.position, range)
            .filter_map(|(slot, n)| model.observe(obs, slot, n, &physics.history)),
    );
}

/// The bodies `obs` senses within `range` into `out` (appended): through
/// `model` when there is one, else as they are ([`Neighbors::sensed`]).
pub(crate) fn sensed_bodies(
    model: Option<&SensorModel>,
    obs: &Observer,
    nb: &Neighbors,
    physics: &Physics,
    range: f64,
    out: &mut Vec<Neighbor>,
) {
    match model {
        Some(m) => observe_sensed(m, obs, nb, physics, range, out),
        None => out.extend(nb.sensed(physics, obs.me, obs.position, range).copied()),
    }
}

/// SplitMix64's finaliser over the draw's key.
fn hash(seed: u64, a: u64, b: u64, c: u64, d: u64) -> u64 {
    let mut x = seed;
    for v in [a, b, c, d] {
        x = x.wrapping_add(0x9e37_79b9_7f4a_7c15) ^ v;
        x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        x ^= x >> 31;
    }
    x
}

/// A uniform draw in [0, 1) from 53 bits.
fn uniform(h: u64) -> f64 {
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// A standard normal draw (Box–Muller on two uniforms from one hash).
fn gaussian(h: u64) -> f64 {
    let u1 = ((h >> 32) as f64 + 0.5) / 4_294_967_296.0;
    let u2 = ((h & 0xffff_ffff) as f64 + 0.5) / 4_294_967_296.0;
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_standard_normal_and_uniform() {
        let n = 200_000;
        let (mut s, mut s2, mut s4) = (0.0, 0.0, 0.0);
        let mut below = 0;
        for k in 0..n {
            let g = gaussian(hash(7, k, 1, 2, 3));
            s += g;
            s2 += g * g;
            s4 += g * g * g * g;
            below += usize::from(uniform(hash(7, k, 1, 2, 4)) < 0.3);
        }
        let nf = n as f64;
        // standard errors: mean 1/√n, variance √(2/n), fourth moment √(96/n)
        assert!((s / nf).abs() < 5.0 / nf.sqrt());
        assert!((s2 / nf - 1.0).abs() < 5.0 * (2.0 / nf).sqrt());
        assert!((s4 / nf - 3.0).abs() < 5.0 * (96.0 / nf).sqrt());
        let p = below as f64 / nf;
        assert!((p - 0.3).abs() < 5.0 * (0.21 / nf).sqrt(), "{p}");
    }
}
