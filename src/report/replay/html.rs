//! `replay.html`: one self-contained page (three.js r160.1, MIT, vendored
//! in `assets/three/` and inlined; the run's data embedded) that opens from
//! the file system with no server and no network.
//!
//! The data: a JSON header (bodies, frame times, encounters, the
//! quantisation) and a gzip-compressed, base64-encoded block of arrays,
//! body-major (index `body · frames + frame`), each field contiguous and
//! stored as differences from the body's previous frame (wrapping; the
//! first frame's from 0), which gzip packs into a few bits where bodies
//! fly straight:
//! position as three u16 per sample (the scene's box over 65 534 steps
//! per axis; 65 535: the body is not there), then i16 speed (0.1 m/s),
//! heading, flight-path angle, θ, η (0.01°) and overload (0.001 g)
//! (−32 768: none), then a u8 state (the mode's index in the header's
//! list, +128 when the command is at the overload limit). The page
//! inflates it with the browser's `DecompressionStream`.

use std::io::Write;

use serde_json::json;

use super::tracks::{BodyKind, Recording};
use super::{ReplayOptions, ReplayStats};

const THREE: &str = include_str!("../../../assets/three/three.min.js");
const THREE_LICENSE: &str = include_str!("../../../assets/three/LICENSE");
const PAGE: &str = include_str!("page.html");
const APP: &str = include_str!("app.js");

/// Absent sample / no value.
const NO_POS: u16 = u16::MAX;
const NO_VAL: i16 = i16::MIN;

/// The page for `rec`, and what went into it.
pub fn replay_html(rec: &Recording, opts: &ReplayOptions) -> (String, ReplayStats) {
    let bodies = rec.tracks.len();
    // frames: every `stride`-th recorded time and the last
    let n = rec.times.len();
    let budget = opts.max_samples.max(bodies);
    let stride = (n * bodies)
        .div_ceil(budget)
        .max(n.div_ceil(opts.max_frames.max(1)))
        .max(1);
    let mut frames: Vec<usize> = (0..n).step_by(stride).collect();
    if frames.last() != Some(&(n - 1)) {
        frames.push(n - 1);
    }
    let times: Vec<f64> = frames.iter().map(|&k| rec.times[k]).collect();
    // the box of every position
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for s in rec.tracks.iter().flat_map(|t| &t.samples) {
        for k in 0..3 {
            lo[k] = lo[k].min(s.position[k]);
            hi[k] = hi[k].max(s.position[k]);
        }
    }
    let scale: [f64; 3] = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / 65_534.0).max(1e-4));
    let mut modes: Vec<String> = vec![
        "Cruise".into(),
        "Avoiding".into(),
        "Resuming".into(),
        "Arrived".into(),
        "Obstacle".into(),
    ];
    let total = times.len() * bodies;
    let mut pos = vec![[NO_POS; 3]; total];
    let mut vals = vec![[NO_VAL; 6]; total];
    let mut state = vec![0u8; total];
    let q = |v: f64, unit: f64| (v / unit).round().clamp(-32_767.0, 32_767.0) as i16;
    for (b, track) in rec.tracks.iter().enumerate() {
        let mut k = 0;
        let arrived = track.kind == BodyKind::Uav && track.reached_goal == Some(true);
        for (f, &t) in times.iter().enumerate() {
            while k + 1 < track.samples.len() && track.samples[k + 1].t <= t {
                k += 1;
            }
            let s = &track.samples[k];
            let i = b * times.len() + f;
            let last = track.samples.last().expect("a track has a row");
            let here = s.t == t;
            if !(here || (arrived && t > last.t)) {
                continue;
            }
            pos[i] = [0, 1, 2].map(|a| ((s.position[a] - lo[a]) / scale[a]).round() as u16);
            let mode = if here { s.mode.as_str() } else { "Arrived" };
            let m = match modes.iter().position(|x| x == mode) {
                Some(m) => m,
                None => {
                    modes.push(mode.to_string());
                    modes.len() - 1
                }
            };
            let saturated = here
                && track
                    .max_overload_g
                    .zip(s.overload_g)
                    .is_some_and(|(max, g)| g >= max * (1.0 - 1e-9));
            state[i] = (m.min(127) as u8) | if saturated { 128 } else { 0 };
            if here {
                vals[i] = [
                    q(s.speed, 0.1),
                    q(s.heading_deg, 0.01),
                    q(s.flight_path_deg, 0.01),
                    s.theta_deg.map_or(NO_VAL, |v| q(v, 0.01)),
                    s.eta_deg.map_or(NO_VAL, |v| q(v, 0.01)),
                    s.overload_g.map_or(NO_VAL, |v| q(v, 0.001)),
                ];
            }
        }
    }
    // field by field, each a run of per-body differences along time
    let frames_n = times.len();
    let mut raw: Vec<u8> = Vec::with_capacity(total * 19);
    for a in 0..3 {
        for row in pos.chunks(frames_n) {
            let mut prev = 0u16;
            for p in row {
                raw.extend(p[a].wrapping_sub(prev).to_le_bytes());
                prev = p[a];
            }
        }
    }
    for a in 0..6 {
        for row in vals.chunks(frames_n) {
            let mut prev = 0i16;
            for v in row {
                raw.extend(v[a].wrapping_sub(prev).to_le_bytes());
                prev = v[a];
            }
        }
    }
    raw.extend(&state);
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    gz.write_all(&raw).expect("writing to memory");
    let packed = base64(&gz.finish().expect("writing to memory"));
    // the closest encounters (and every collision), nearest first
    let mut enc: Vec<&super::tracks::Encounter> = rec.encounters.iter().collect();
    enc.sort_by(|a, b| a.min_clearance_m.total_cmp(&b.min_clearance_m));
    let collisions = enc.iter().filter(|e| e.verdict == "collision").count();
    enc.truncate(opts.max_encounters.max(collisions));
    let meta = json!({
        "scene": rec.scene,
        "dt_s": rec.dt_s,
        "times": times,
        "origin": lo,
        "scale": scale,
        "modes": modes,
        "bodies": rec.tracks.iter().map(|t| json!({
            "name": t.name,
            "kind": match t.kind { BodyKind::Uav => "uav", BodyKind::Obstacle => "obstacle" },
            "radius": t.radius,
            "max_overload_g": t.max_overload_g,
            "reached_goal": t.reached_goal,
            "maneuvers": t.maneuvers.iter().map(|m| json!({
                "threat": m.threat, "start": m.start_s, "end": m.end_s,
                "plane": m.plane, "side": m.side,
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "encounters": enc.iter().map(|e| json!({
            "uav": e.uav, "other": e.other, "t": e.time_s,
            "distance": e.min_distance_m, "clearance": e.min_clearance_m,
            "verdict": e.verdict, "at": e.uav_position_m,
        })).collect::<Vec<_>>(),
        "collisions": collisions,
        "encounters_total": rec.encounters.len(),
    });
    // `</` inside a script element would end it
    let meta = meta.to_string().replace("</", "<\\/");
    let license = THREE_LICENSE.replace("*/", "* /");
    let html = fill(
        PAGE,
        &[
            ("{{TITLE}}", &html_escape(&rec.scene)),
            ("{{THREE_LICENSE}}", &license),
            ("{{THREE}}", THREE),
            ("{{META}}", &meta),
            ("{{BLOB}}", &packed),
            ("{{APP}}", APP),
        ],
    );
    let stats = ReplayStats {
        bytes: html.len(),
        frames: times.len(),
        bodies,
        stride,
        frame_times: times,
    };
    (html, stats)
}

/// The template with each placeholder replaced, looked up in the template
/// alone (never in what was put in: a body named `{{APP}}` stays a name).
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some((at, key, value)) = values
        .iter()
        .filter_map(|(k, v)| rest.find(k).map(|at| (at, *k, *v)))
        .min_by_key(|x| x.0)
    {
        out.push_str(&rest[..at]);
        out.push_str(value);
        rest = &rest[at + key.len()..];
    }
    out.push_str(rest);
    out
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Standard base64 with padding.
fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut o = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                o.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                o.push('=');
            }
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::base64;

    #[test]
    fn base64_matches_the_rfc_4648_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }
}
