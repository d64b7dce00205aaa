//! The guidance-band figure, DAIDALUS's kind (`pn-avoid bands --plot`):
//! the heading bands as a compass ring, the flight-path angle and speed
//! bands as bars, each interval coloured by the alert level flying it
//! reaches, recovery bands in green beside them, the current value marked.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::alerts::LEVEL_COLOURS;
use super::{PlotResult, init_font};
use crate::plan::{AlertBands, AlertLevel, LevelBands};

/// What the figure shows: a UAV's labelled bands and its state (angles in
/// radians, speeds in m/s, as [`crate::plan::alert_bands`] gives them).
pub struct BandFigure<'a> {
    /// The title (scene, UAV, time).
    pub title: String,
    /// The bands.
    pub bands: &'a AlertBands,
    /// Current heading, rad.
    pub heading: f64,
    /// Current flight-path angle, rad.
    pub flight_path: f64,
    /// Current speed, m/s.
    pub speed: f64,
    /// Top of the speed bar, m/s (the speed range's, or a finite stand-in
    /// for an unbounded one).
    pub speed_top: f64,
}

const RECOVERY: RGBColor = RGBColor(0, 120, 220);

/// Writes the figure as PNG to `file`.
pub fn band_figure(file: &Path, f: &BandFigure) -> PlotResult<()> {
    init_font();
    draw(BitMapBackend::new(file, (1100, 620)).into_drawing_area(), f)
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &BandFigure) -> PlotResult<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(&f.title, ("sans-serif", 20))?;
    let (ring, bars) = root.split_horizontally(600);
    let (vbar, sbar) = bars.split_horizontally(250);

    // heading ring: x east (+X), y north (+Y); ψ from +X toward +Y
    let mut c = ChartBuilder::on(&ring)
        .caption("heading ψ (from +X toward +Y)", ("sans-serif", 16))
        .margin(20)
        .build_cartesian_2d(-1.3..1.3, -1.3..1.3)?;
    let arc = |lo: f64, hi: f64, r0: f64, r1: f64| {
        let n = (((hi - lo).abs() / 0.01).ceil() as usize).max(2);
        let mut pts: Vec<(f64, f64)> = (0..=n)
            .map(|k| {
                let a = lo + (hi - lo) * k as f64 / n as f64;
                (r1 * a.cos(), r1 * a.sin())
            })
            .collect();
        pts.extend((0..=n).rev().map(|k| {
            let a = lo + (hi - lo) * k as f64 / n as f64;
            (r0 * a.cos(), r0 * a.sin())
        }));
        pts
    };
    for b in &f.bands.heading.bands {
        c.draw_series(std::iter::once(Polygon::new(
            arc(b.lo, b.hi, 0.8, 1.0),
            LEVEL_COLOURS[b.level.number() as usize].filled(),
        )))?;
    }
    if let Some((_, rec)) = &f.bands.heading.recovery {
        for b in rec {
            c.draw_series(std::iter::once(Polygon::new(
                arc(b.lo, b.hi, 0.7, 0.77),
                RECOVERY.filled(),
            )))?;
        }
    }
    for k in 0..12 {
        let a = (k * 30) as f64;
        let r = a.to_radians();
        c.draw_series(std::iter::once(Text::new(
            format!("{a:.0}°"),
            (1.15 * r.cos() - 0.06, 1.15 * r.sin() + 0.03),
            ("sans-serif", 13),
        )))?;
    }
    let h = f.heading;
    c.draw_series(std::iter::once(PathElement::new(
        vec![(0.0, 0.0), (1.05 * h.cos(), 1.05 * h.sin())],
        BLACK.stroke_width(3),
    )))?;
    c.draw_series(std::iter::once(Circle::new((0.0, 0.0), 4, BLACK.filled())))?;

    bar(
        &vbar,
        "flight-path angle φ (°)",
        &f.bands.flight_path,
        -90.0,
        90.0,
        1f64.to_degrees(),
        f.flight_path.to_degrees(),
    )?;
    bar(
        &sbar,
        "speed (m/s)",
        &f.bands.speed,
        f.bands.speed.bands.first().map_or(0.0, |b| b.lo),
        f.speed_top,
        1.0,
        f.speed,
    )?;

    // legend
    let mut y = 40;
    for (l, name) in [
        (AlertLevel::None, "no alert"),
        (AlertLevel::Preventive, "preventive"),
        (AlertLevel::Corrective, "corrective"),
        (AlertLevel::Warning, "warning"),
    ] {
        root.draw(&Rectangle::new(
            [(15, y), (35, y + 14)],
            LEVEL_COLOURS[l.number() as usize].filled(),
        ))?;
        root.draw(&Text::new(name, (40, y), ("sans-serif", 14)))?;
        y += 20;
    }
    root.draw(&Rectangle::new([(15, y), (35, y + 14)], RECOVERY.filled()))?;
    root.draw(&Text::new("recovery", (40, y), ("sans-serif", 14)))?;
    root.present()?;
    Ok(())
}

/// A vertical bar of one kind's bands on [lo, hi] (shown units: the
/// bands' times `k`), with its recovery bands beside it and the current
/// value marked.
fn bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    kind: &LevelBands,
    lo: f64,
    hi: f64,
    k: f64,
    now: f64,
) -> PlotResult<()>
where
    DB::ErrorType: 'static,
{
    let hi = if hi > lo { hi } else { lo + 1.0 };
    let mut c = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 16))
        .margin(20)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    c.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_label_formatter(&|v| format!("{v:.0}"))
        .draw()?;
    let clip = |v: f64| v.clamp(lo, hi);
    for b in &kind.bands {
        c.draw_series(std::iter::once(Rectangle::new(
            [(0.15, clip(b.lo * k)), (0.6, clip(b.hi * k))],
            LEVEL_COLOURS[b.level.number() as usize].filled(),
        )))?;
    }
    if let Some((_, rec)) = &kind.recovery {
        for b in rec {
            c.draw_series(std::iter::once(Rectangle::new(
                [(0.65, clip(b.lo * k)), (0.8, clip(b.hi * k))],
                RECOVERY.filled(),
            )))?;
        }
    }
    c.draw_series(std::iter::once(PathElement::new(
        vec![(0.05, clip(now)), (0.7, clip(now))],
        BLACK.stroke_width(3),
    )))?;
    Ok(())
}
