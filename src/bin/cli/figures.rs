//! `run`'s figures: what each UAV met, gathered from the summary and the
//! tracks, handed to `report::plots`.

use pn_avoid::report::plots::{self, Formats, Met, TrackPoint, UavFigures};
use pn_avoid::run::{Summary, Tracks};

/// The centre of a UAV's track at `t` (s), from the nearest sample at or
/// after it (or the last).
fn at(track: &[TrackPoint], t: f64) -> Option<[f64; 3]> {
    let k = track.partition_point(|p| p.t < t);
    track.get(k).or(track.last()).map(|p| p.position)
}

/// A body's centres, or the one centre of a body that did not move.
fn still_or_path(points: impl Iterator<Item = [f64; 3]>) -> Vec<[f64; 3]> {
    let mut v: Vec<[f64; 3]> = points.collect();
    if v.windows(2).all(|w| w[0] == w[1]) {
        v.truncate(1);
    }
    v
}

/// Per-UAV figures for (up to 10) UAVs that manoeuvred, and the overview.
pub fn draw(
    out: &std::path::Path,
    summary: &Summary,
    tracks: &Tracks,
    formats: Formats,
) -> Result<(), Box<dyn std::error::Error>> {
    let uav_index = |name: &str| summary.uavs.iter().position(|u| u.name == name);
    for (k, u) in summary
        .uavs
        .iter()
        .enumerate()
        .filter(|(_, u)| !u.maneuvers.is_empty())
        .take(10)
    {
        let Some(track) = tracks.uavs.get(k) else {
            continue;
        };
        let own_r = tracks.uav_radii.get(k).copied().unwrap_or(0.0);
        // every body it came close to (not a clear miss): an obstacle with
        // its path, another UAV with its track
        let met: Vec<Met> = summary
            .encounters
            .iter()
            .filter(|e| e.verdict != "clear_miss" && (e.uav == u.name || e.other == u.name))
            .filter_map(|e| {
                let other = if e.uav == u.name { &e.other } else { &e.uav };
                if let Some(o) = tracks.obstacles.iter().find(|o| &o.name == other) {
                    return Some(Met {
                        name: other.clone(),
                        expanded_radius: o.radius + own_r,
                        path: still_or_path(o.points.iter().map(|p| [p[1], p[2], p[3]])),
                        at_closest: o.at(e.time_s)?,
                    });
                }
                let j = uav_index(other)?;
                let t = tracks.uavs.get(j)?;
                Some(Met {
                    name: other.clone(),
                    expanded_radius: tracks.uav_radii.get(j).copied().unwrap_or(0.0) + own_r,
                    path: still_or_path(t.iter().map(|p| p.position)),
                    at_closest: at(t, e.time_s)?,
                })
            })
            .collect();
        plots::uav_figures(
            out,
            &UavFigures {
                name: &u.name,
                track,
                max_overload_g: u.max_overload_g,
                met: &met,
            },
            formats,
        )?;
    }
    let flat: Vec<Vec<[f64; 2]>> = tracks
        .uavs
        .iter()
        .map(|t| t.iter().map(|p| [p.position[0], p.position[1]]).collect())
        .collect();
    plots::overview(out, summary, &flat, &tracks.obstacles, formats)?;
    let names: Vec<String> = summary.uavs.iter().map(|u| u.name.clone()).collect();
    plots::alert_timeline(out, &names, &tracks.uavs, formats)?;
    Ok(())
}
