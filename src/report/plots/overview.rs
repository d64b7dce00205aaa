//! The overview: every track and obstacle, the closest encounters and
//! the collisions.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Formats, PlotResult, circle, init_font, line_key, range, ticks};
use crate::run::{ObstacleTrack, Summary};

/// A top-down overview of every track (each a thin line) and obstacle
/// (its circle where it started, and its path), the ten closest
/// encounters and every collision, each kind in the legend.
pub fn overview(
    dir: &Path,
    summary: &Summary,
    tracks: &[Vec<[f64; 2]>],
    obstacles: &[ObstacleTrack],
    formats: Formats,
) -> PlotResult<Vec<PathBuf>> {
    init_font();
    let mut files = vec![];
    render!(
        files,
        formats,
        dir,
        "overview",
        (1000, 1000),
        draw_overview(summary, tracks, obstacles)
    );
    Ok(files)
}

fn draw_overview<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    summary: &Summary,
    tracks: &[Vec<[f64; 2]>],
    obstacles: &[ObstacleTrack],
) -> PlotResult<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let first = |o: &ObstacleTrack| o.points.first().map(|p| (p[1], p[2], o.radius));
    let ((x0, x1), (y0, y1)) = (
        range(
            tracks.iter().flatten().map(|p| p[0]).chain(
                obstacles
                    .iter()
                    .filter_map(first)
                    .flat_map(|(x, _, r)| [x - r, x + r]),
            ),
        ),
        range(
            tracks.iter().flatten().map(|p| p[1]).chain(
                obstacles
                    .iter()
                    .filter_map(first)
                    .flat_map(|(_, y, r)| [y - r, y + r]),
            ),
        ),
    );
    let half = 0.5 * (x1 - x0).max(y1 - y0);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (xr, yr) = ((cx - half, cx + half), (cy - half, cy + half));
    let collisions: Vec<_> = summary
        .encounters
        .iter()
        .filter(|e| e.verdict == "collision")
        .collect();
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: {} UAV tracks, {} obstacles, {} collisions",
                summary.scene,
                tracks.len(),
                obstacles.len(),
                collisions.len()
            ),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
    c.configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .x_label_formatter(&ticks(xr.0, xr.1))
        .y_label_formatter(&ticks(yr.0, yr.1))
        .draw()?;
    let line = RGBColor(31, 119, 180).mix(0.35);
    for (k, t) in tracks.iter().enumerate() {
        let s = c.draw_series(LineSeries::new(t.iter().map(|p| (p[0], p[1])), line))?;
        if k == 0 {
            s.label("UAV tracks").legend(line_key(line));
        }
    }
    let grey = RGBColor(90, 90, 90);
    let clip = |p: &[f64; 4]| (p[1].clamp(xr.0, xr.1), p[2].clamp(yr.0, yr.1));
    for (k, o) in obstacles.iter().enumerate() {
        let Some((x, y, r)) = first(o) else { continue };
        let s = c.draw_series(LineSeries::new(circle(x, y, r), grey.stroke_width(1)))?;
        if k == 0 {
            s.label("obstacles, where they started (radius) and their paths")
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, grey.stroke_width(1)));
        }
        if o.points.len() > 1 {
            c.draw_series(LineSeries::new(o.points.iter().map(clip), grey.mix(0.5)))?;
        }
    }
    let mut closest: Vec<_> = summary.encounters.iter().collect();
    closest.sort_by(|a, b| a.min_clearance_m.total_cmp(&b.min_clearance_m));
    let orange = RGBColor(255, 127, 14);
    let closest: Vec<_> = closest.into_iter().take(10).collect();
    if !closest.is_empty() {
        c.draw_series(closest.iter().map(|e| {
            Circle::new(
                (e.uav_position_m[0], e.uav_position_m[1]),
                6,
                orange.stroke_width(2),
            )
        }))?
        .label(format!(
            "the {} closest encounters (the UAV's place)",
            closest.len()
        ))
        .legend(move |(x, y)| Circle::new((x + 10, y), 6, orange.stroke_width(2)));
    }
    if !collisions.is_empty() {
        let red = RGBColor(214, 39, 40);
        c.draw_series(collisions.iter().map(|e| {
            Cross::new(
                (e.uav_position_m[0], e.uav_position_m[1]),
                8,
                red.stroke_width(2),
            )
        }))?
        .label("collisions")
        .legend(move |(x, y)| Cross::new((x + 10, y), 8, red.stroke_width(2)));
    }
    c.configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.9))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    root.present()?;
    Ok(())
}
