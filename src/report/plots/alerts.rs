//! The alert levels against time (`alerts.png`): how many UAVs are at
//! each level or above, and, for the few UAVs most alerted, each one's
//! level as a step line (DAIDALUS's alert timeline).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Formats, PlotResult, TrackPoint, init_font, line_key, ticks};
use crate::plan::AlertLevel;

/// The colours of the levels: DAIDALUS's (preventive yellow-ish,
/// corrective amber, warning red).
pub(crate) const LEVEL_COLOURS: [RGBColor; 4] = [
    RGBColor(60, 160, 60),
    RGBColor(200, 170, 0),
    RGBColor(240, 120, 0),
    RGBColor(210, 0, 0),
];

/// UAVs drawn one by one in the lower panel.
const SHOWN: usize = 6;

/// `alerts.png` (and `.svg`) into `dir` from the tracks (`names` in the
/// same order); nothing when no UAV was ever alerted.
pub fn alert_timeline(
    dir: &Path,
    names: &[String],
    tracks: &[Vec<TrackPoint>],
    formats: Formats,
) -> PlotResult<Vec<std::path::PathBuf>> {
    init_font();
    let mut files = Vec::new();
    if !tracks.iter().flatten().any(|p| p.alert != AlertLevel::None) {
        return Ok(files);
    }
    render!(
        files,
        formats,
        dir,
        "alerts",
        (1100, 800),
        draw_alerts(names, tracks)
    );
    Ok(files)
}

fn draw_alerts<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    names: &[String],
    tracks: &[Vec<TrackPoint>],
) -> PlotResult<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(400);
    // UAVs at each level or above, per sample time
    let mut times: Vec<f64> = tracks.iter().flatten().map(|p| p.t).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let index = |t: f64| times.partition_point(|x| *x < t);
    let mut counts = vec![[0u32; 3]; times.len()];
    for p in tracks.iter().flatten() {
        let k = index(p.t);
        for l in 1..=p.alert.number() as usize {
            counts[k][l - 1] += 1;
        }
    }
    let (t0, t1) = (
        times.first().copied().unwrap_or(0.0),
        times.last().copied().unwrap_or(1.0).max(1e-9),
    );
    let peak = counts.iter().map(|c| c[0]).max().unwrap_or(1).max(1);
    let mut c = ChartBuilder::on(&top)
        .caption(
            "UAVs alerted, by level (at it or above)",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, 0.0..f64::from(peak) * 1.1)?;
    c.configure_mesh()
        .x_desc("t (s)")
        .y_desc("UAVs")
        .y_labels((peak as usize + 1).min(10))
        .x_label_formatter(&ticks(t0, t1))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .draw()?;
    for (l, level) in AlertLevel::ALERTS.iter().enumerate() {
        let colour = LEVEL_COLOURS[l + 1];
        c.draw_series(LineSeries::new(
            times
                .iter()
                .zip(&counts)
                .map(|(t, n)| (*t, f64::from(n[l]))),
            colour.stroke_width(2),
        ))?
        .label(level.name())
        .legend(line_key(colour.stroke_width(2)));
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;

    // the most alerted UAVs: the highest level reached, then the longest
    // time at or above preventive
    let mut rank: Vec<(usize, u8, usize)> = tracks
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let max = t.iter().map(|p| p.alert.number()).max().unwrap_or(0);
            let n = t.iter().filter(|p| p.alert != AlertLevel::None).count();
            (k, max, n)
        })
        .filter(|r| r.1 > 0)
        .collect();
    rank.sort_by(|a, b| b.1.cmp(&a.1).then(b.2.cmp(&a.2)).then(a.0.cmp(&b.0)));
    rank.truncate(SHOWN);
    let mut c = ChartBuilder::on(&bottom)
        .caption(
            format!("alert level of the {} most alerted UAVs", rank.len()),
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(90)
        .build_cartesian_2d(t0..t1, -0.2..3.4)?;
    c.configure_mesh()
        .x_desc("t (s)")
        .x_label_formatter(&ticks(t0, t1))
        .y_labels(4)
        .y_label_formatter(&|v: &f64| {
            let k = v.round() as i64;
            match k {
                0..=3 if (v - k as f64).abs() < 1e-6 => [
                    AlertLevel::None,
                    AlertLevel::Preventive,
                    AlertLevel::Corrective,
                    AlertLevel::Warning,
                ][k as usize]
                    .name()
                    .to_string(),
                _ => String::new(),
            }
        })
        .draw()?;
    for (j, (k, _, _)) in rank.iter().enumerate() {
        let colour = Palette99::pick(j).to_rgba();
        // step line, a little offset per UAV so that equal levels show
        let off = 0.06 * j as f64;
        let mut pts = Vec::new();
        for w in tracks[*k].windows(2) {
            let y = f64::from(w[0].alert.number()) + off;
            pts.push((w[0].t, y));
            pts.push((w[1].t, y));
        }
        c.draw_series(LineSeries::new(pts, colour.stroke_width(2)))?
            .label(names.get(*k).cloned().unwrap_or_default())
            .legend(line_key(colour.stroke_width(2)));
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}
