//! A run as a Tacview recording: ACMI 2.2 text (`run.acmi`).
//!
//! The scene's frame (X east, Y north, Z up, metres) is placed on a flat
//! patch at longitude 0, latitude 0 (`ReferenceLongitude/Latitude`): each
//! object's `T` gives longitude and latitude offsets (degrees, 1° =
//! [`METRES_PER_DEGREE`] m, exact on the equator to 10⁻⁵ over the 20 km
//! of the largest scenes) and the altitude, and also the flat-world
//! coordinates U (X) and V (Y) in metres, which Tacview uses as they are:
//! `T=Lon|Lat|Alt|Roll|Pitch|Yaw|U|V|Heading`. Yaw and heading are
//! Tacview's, degrees clockwise from north: 90° − ψ. Each body is an
//! object (hexadecimal id from 1 in the order of first appearance), named
//! as in the scene; a body that leaves the recording (a UAV home) is
//! removed (`-id`) at the time of its last row, after it.

use std::fmt::Write;

use super::tracks::{BodyKind, Recording};

/// Metres per degree of latitude (and of longitude on the equator), the
/// WGS 84 equatorial circumference / 360.
pub const METRES_PER_DEGREE: f64 = 111_319.490_793_273_57;

/// The recording as ACMI 2.2 text.
pub fn to_acmi(rec: &Recording) -> String {
    let mut out = String::new();
    out.push_str("FileType=text/acmi/tacview\nFileVersion=2.2\n");
    let title = escape(&rec.scene);
    let _ = writeln!(
        out,
        "0,ReferenceTime=2000-01-01T00:00:00Z,ReferenceLongitude=0,ReferenceLatitude=0,Title={title},DataSource=pn-avoid,Comments=Flat-world scene: U = X and V = Y in metres"
    );
    // every row, in time order: one frame per recorded time
    let mut next = vec![0usize; rec.tracks.len()];
    let mut declared = vec![false; rec.tracks.len()];
    for &t in &rec.times {
        let _ = writeln!(out, "#{}", fmt(t));
        for (i, track) in rec.tracks.iter().enumerate() {
            let Some(s) = track.samples.get(next[i]).filter(|s| s.t == t) else {
                continue;
            };
            next[i] += 1;
            let [x, y, z] = s.position;
            let yaw = (90.0 - s.heading_deg).rem_euclid(360.0);
            let _ = write!(
                out,
                "{:x},T={}|{}|{}|0|{}|{}|{}|{}|{}",
                i + 1,
                fmt(x / METRES_PER_DEGREE),
                fmt(y / METRES_PER_DEGREE),
                fmt(z),
                fmt(s.flight_path_deg),
                fmt(yaw),
                fmt(x),
                fmt(y),
                fmt(yaw)
            );
            if !declared[i] {
                declared[i] = true;
                let kind = match track.kind {
                    BodyKind::Uav => "Air+FixedWing",
                    BodyKind::Obstacle => "Misc",
                };
                let colour = match track.kind {
                    BodyKind::Uav => "Blue",
                    BodyKind::Obstacle => "Red",
                };
                let _ = write!(
                    out,
                    ",Name={},Type={kind},Color={colour},Radius={}",
                    escape(&track.name),
                    fmt(track.radius)
                );
            }
            let _ = writeln!(out, ",IAS={}", fmt(s.speed));
            if next[i] == track.samples.len() && t < *rec.times.last().unwrap_or(&t) {
                let _ = writeln!(out, "-{:x}", i + 1);
            }
        }
    }
    out
}

/// A number as ACMI writes it: shortest round-trip decimal.
fn fmt(v: f64) -> String {
    if v == 0.0 { "0".into() } else { format!("{v}") }
}

/// ACMI property text: commas and line breaks escaped with a backslash.
fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            ',' => o.push_str("\\,"),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\\n"),
            c => o.push(c),
        }
    }
    o
}
