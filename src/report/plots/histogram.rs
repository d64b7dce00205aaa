//! A sweep's clearance histogram.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{PlotResult, init_font};

/// A sweep's histogram of minimum clearance / R_p
/// (`clearance_histogram.png`), collisions in red.
pub fn clearance_histogram(dir: &Path, agg: &crate::sweep::Aggregate) -> PlotResult<PathBuf> {
    init_font();
    let f = dir.join("clearance_histogram.png");
    draw_histogram(BitMapBackend::new(&f, (1000, 550)).into_drawing_area(), agg)?;
    Ok(f)
}

fn draw_histogram<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    agg: &crate::sweep::Aggregate,
) -> PlotResult<()>
where
    DB::ErrorType: 'static,
{
    use crate::sweep::HISTOGRAM_EDGES as E;
    root.fill(&WHITE)?;
    let labels: Vec<String> = (0..E.len())
        .map(|k| match (k, E.get(k + 1)) {
            (0, _) => "< 0 (collision)".to_string(),
            (_, Some(hi)) => format!("[{}, {})", E[k], hi),
            (_, None) => format!(">= {}", E[k]),
        })
        .collect();
    let top = agg
        .clearance_histogram
        .iter()
        .copied()
        .max()
        .unwrap_or(1)
        .max(1);
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: minimum clearance / R_p over {} runs (seed {})",
                agg.scene, agg.runs, agg.seed
            ),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(60)
        .y_label_area_size(60)
        .build_cartesian_2d((0..E.len()).into_segmented(), 0u64..top + top / 10 + 1)?;
    c.configure_mesh()
        .disable_x_mesh()
        .x_labels(E.len())
        .x_label_style(("sans-serif", 11))
        .x_label_formatter(&|k| match k {
            SegmentValue::CenterOf(k) | SegmentValue::Exact(k) => {
                labels.get(*k).cloned().unwrap_or_default()
            }
            SegmentValue::Last => String::new(),
        })
        .x_desc("minimum clearance / R_p (bin)")
        .y_desc("runs")
        .draw()?;
    c.draw_series(agg.clearance_histogram.iter().enumerate().map(|(k, &n)| {
        let colour = if k == 0 {
            RGBColor(214, 39, 40)
        } else {
            RGBColor(31, 119, 180)
        };
        Rectangle::new(
            [(SegmentValue::Exact(k), 0), (SegmentValue::Exact(k + 1), n)],
            colour.filled(),
        )
    }))?;
    root.present()?;
    Ok(())
}
