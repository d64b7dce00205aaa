//! PNG plots of a run (plotters, bitmap backend, the bundled DejaVu Sans font
//! so no system font library is needed): for each UAV that manoeuvred, the
//! paper's figures — avoidance-vector angle and heading against time
//! (Fig. 7/11), normal overload against time (Fig. 8/12), the horizontal
//! track with the obstacle circle (Fig. 14), the 3-D trajectory with the
//! obstacle sphere (Fig. 9/13) — and a top-down overview of
//! all tracks with the closest encounters marked.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::run::Summary;

pub use crate::run::TrackPoint;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

fn init_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

type PlotResult<T> = Result<T, Box<dyn std::error::Error>>;

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

/// A file-name stem for an entity name that is safe inside any directory:
/// ASCII letters, digits, `_` and `-` stay, every other byte becomes `%XX`
/// (so `../../x` is `%2E%2E%2F%2E%2E%2Fx`: no separator, no `..`, never a
/// path outside the directory); distinct names give distinct stems. An
/// empty name is `%`.
pub fn file_stem(name: &str) -> String {
    if name.is_empty() {
        return "%".into();
    }
    let mut out = String::with_capacity(name.len());
    for b in name.bytes() {
        if b.is_ascii_alphanumeric() || b == b'_' || b == b'-' {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// Writes the per-UAV figures for `name`'s track; returns the files written
/// (named from [`file_stem`]`(name)`).
/// `spheres` are the expanded obstacles (centre x, y, z and radius R_p, m),
/// drawn as spheres on the 3-D trajectory and as circles on the horizontal
/// track.
pub fn uav_figures(
    dir: &Path,
    name: &str,
    track: &[TrackPoint],
    spheres: &[[f64; 4]],
) -> PlotResult<Vec<PathBuf>> {
    init_font();
    let circles: Vec<(f64, f64, f64)> = spheres.iter().map(|s| (s[0], s[1], s[3])).collect();
    let circles = &circles[..];
    let mut files = vec![];
    let stem = file_stem(name);
    // Fig. 7/11: θ and ψ against time
    let f = dir.join(format!("{stem}_heading.png"));
    {
        let root = BitMapBackend::new(&f, (900, 500)).into_drawing_area();
        root.fill(&WHITE)?;
        let (t0, t1) = range(track.iter().map(|p| p.t));
        let (a0, a1) = range(
            track
                .iter()
                .flat_map(|p| [Some(p.heading_deg), p.theta_deg])
                .flatten(),
        );
        let mut c = ChartBuilder::on(&root)
            .caption(
                format!("{name}: avoidance-vector angle and heading"),
                ("sans-serif", 22),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1, a0..a1)?;
        c.configure_mesh()
            .x_desc("time (s)")
            .y_desc("angle (deg)")
            .draw()?;
        c.draw_series(LineSeries::new(
            track.iter().map(|p| (p.t, p.heading_deg)),
            &BLUE,
        ))?
        .label("heading ψ")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
        c.draw_series(LineSeries::new(
            track.iter().filter_map(|p| p.theta_deg.map(|a| (p.t, a))),
            &RED,
        ))?
        .label("avoidance vector θ")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        c.configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE)
            .draw()?;
        root.present()?;
    }
    files.push(f);
    // Fig. 8/12: normal overload against time
    let f = dir.join(format!("{stem}_overload.png"));
    {
        let root = BitMapBackend::new(&f, (900, 500)).into_drawing_area();
        root.fill(&WHITE)?;
        let (t0, t1) = range(track.iter().map(|p| p.t));
        let (_, n1) = range(track.iter().map(|p| p.overload_g));
        let mut c = ChartBuilder::on(&root)
            .caption(
                format!("{name}: commanded normal overload"),
                ("sans-serif", 22),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1, 0.0..n1.max(1e-3))?;
        c.configure_mesh()
            .x_desc("time (s)")
            .y_desc("overload (g)")
            .draw()?;
        c.draw_series(LineSeries::new(
            track.iter().map(|p| (p.t, p.overload_g)),
            &BLUE,
        ))?;
        root.present()?;
    }
    files.push(f);
    // Fig. 14: the horizontal track with the obstacle circles, equal axes
    let f = dir.join(format!("{stem}_track.png"));
    {
        let root = BitMapBackend::new(&f, (800, 800)).into_drawing_area();
        root.fill(&WHITE)?;
        let xs = track
            .iter()
            .map(|p| p.position[0])
            .chain(circles.iter().flat_map(|c| [c.0 - c.2, c.0 + c.2]));
        let ys = track
            .iter()
            .map(|p| p.position[1])
            .chain(circles.iter().flat_map(|c| [c.1 - c.2, c.1 + c.2]));
        let ((x0, x1), (y0, y1)) = (range(xs), range(ys));
        let half = 0.5 * (x1 - x0).max(y1 - y0);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let mut c = ChartBuilder::on(&root)
            .caption(format!("{name}: horizontal track"), ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)?;
        c.configure_mesh().x_desc("x (m)").y_desc("y (m)").draw()?;
        for &(ox, oy, r) in circles {
            let n = 200;
            c.draw_series(LineSeries::new(
                (0..=n).map(|k| {
                    let a = k as f64 / n as f64 * std::f64::consts::TAU;
                    (ox + r * a.cos(), oy + r * a.sin())
                }),
                &RED,
            ))?;
        }
        c.draw_series(LineSeries::new(
            track.iter().map(|p| (p.position[0], p.position[1])),
            &BLUE,
        ))?;
        root.present()?;
    }
    files.push(f);
    files.push(trajectory_3d(dir, name, track, spheres)?);
    Ok(files)
}

/// Fig. 9/13: the 3-D trajectory with the expanded obstacle spheres (a
/// wireframe of parallels and meridians), equal scales, z up.
fn trajectory_3d(
    dir: &Path,
    name: &str,
    track: &[TrackPoint],
    spheres: &[[f64; 4]],
) -> PlotResult<PathBuf> {
    let f = dir.join(format!("{}_3d.png", file_stem(name)));
    draw_3d(&f, name, track, spheres)?;
    Ok(f)
}

fn draw_3d(f: &Path, name: &str, track: &[TrackPoint], spheres: &[[f64; 4]]) -> PlotResult<()> {
    let root = BitMapBackend::new(f, (900, 800)).into_drawing_area();
    root.fill(&WHITE)?;
    let axis = |i: usize| {
        range(
            track
                .iter()
                .map(|p| p.position[i])
                .chain(spheres.iter().flat_map(|s| [s[i] - s[3], s[i] + s[3]])),
        )
    };
    let (x, y, z) = (axis(0), axis(1), axis(2));
    let half = 0.5 * (x.1 - x.0).max(y.1 - y.0).max(z.1 - z.0);
    let mid = |r: (f64, f64)| 0.5 * (r.0 + r.1);
    let span = |r: (f64, f64)| mid(r) - half..mid(r) + half;
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!("{name}: 3-D trajectory (x, y, z in m; z up)"),
            ("sans-serif", 22),
        )
        .margin(20)
        // plotters' 3-D y axis is the vertical one: plot (x, z, y)
        .build_cartesian_3d(span(x), span(z), span(y))?;
    c.with_projection(|mut p| {
        p.pitch = 0.5;
        p.yaw = 0.7;
        p.scale = 0.85;
        p.into_matrix()
    });
    c.configure_axes()
        .light_grid_style(BLACK.mix(0.1))
        .max_light_lines(3)
        .draw()?;
    let n = 72;
    let red = RED.mix(0.45);
    for s in spheres {
        let at = |lat: f64, lon: f64| {
            (
                s[0] + s[3] * lat.cos() * lon.cos(),
                s[2] + s[3] * lat.sin(),
                s[1] + s[3] * lat.cos() * lon.sin(),
            )
        };
        for k in -3..=3 {
            let lat = k as f64 * std::f64::consts::FRAC_PI_8;
            c.draw_series(LineSeries::new(
                (0..=n).map(|j| at(lat, j as f64 / n as f64 * std::f64::consts::TAU)),
                red,
            ))?;
        }
        for k in 0..8 {
            let lon = k as f64 * std::f64::consts::FRAC_PI_4;
            c.draw_series(LineSeries::new(
                (0..=n).map(|j| {
                    at(
                        -std::f64::consts::FRAC_PI_2 + j as f64 / n as f64 * std::f64::consts::PI,
                        lon,
                    )
                }),
                red,
            ))?;
        }
    }
    // shadows on the floor, for depth
    let floor = mid(z) - half;
    for s in spheres {
        c.draw_series(LineSeries::new(
            (0..=n).map(|j| {
                let a = j as f64 / n as f64 * std::f64::consts::TAU;
                (s[0] + s[3] * a.cos(), floor, s[1] + s[3] * a.sin())
            }),
            RED.mix(0.25),
        ))?;
    }
    c.draw_series(LineSeries::new(
        track.iter().map(|p| (p.position[0], floor, p.position[1])),
        BLACK.mix(0.3),
    ))?;
    c.draw_series(LineSeries::new(
        track
            .iter()
            .map(|p| (p.position[0], p.position[2], p.position[1])),
        BLUE.stroke_width(2),
    ))?;
    root.present()?;
    Ok(())
}

/// A top-down overview of every track (each a thin line), the closest
/// encounters (orange) and any collision (red).
pub fn overview(dir: &Path, summary: &Summary, tracks: &[Vec<[f64; 2]>]) -> PlotResult<PathBuf> {
    init_font();
    let f = dir.join("overview.png");
    draw_overview(&f, summary, tracks)?;
    Ok(f)
}

fn draw_overview(f: &Path, summary: &Summary, tracks: &[Vec<[f64; 2]>]) -> PlotResult<()> {
    let root = BitMapBackend::new(f, (1000, 1000)).into_drawing_area();
    root.fill(&WHITE)?;
    let ((x0, x1), (y0, y1)) = (
        range(tracks.iter().flatten().map(|p| p[0])),
        range(tracks.iter().flatten().map(|p| p[1])),
    );
    let half = 0.5 * (x1 - x0).max(y1 - y0);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let collisions = summary
        .encounters
        .iter()
        .filter(|e| e.verdict == "collision")
        .count();
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: {} tracks, {} collisions",
                summary.scene,
                tracks.len(),
                collisions
            ),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)?;
    c.configure_mesh().x_desc("x (m)").y_desc("y (m)").draw()?;
    let line = RGBColor(70, 110, 200).mix(0.35);
    for t in tracks {
        c.draw_series(LineSeries::new(t.iter().map(|p| (p[0], p[1])), line))?;
    }
    let mut closest: Vec<_> = summary.encounters.iter().collect();
    closest.sort_by(|a, b| a.min_clearance_m.total_cmp(&b.min_clearance_m));
    for e in closest.iter().take(10) {
        let colour = if e.verdict == "collision" {
            RED
        } else {
            RGBColor(255, 140, 0)
        };
        c.draw_series(std::iter::once(Circle::new(
            (e.uav_position_m[0], e.uav_position_m[1]),
            6,
            colour.stroke_width(2),
        )))?;
    }
    for e in summary
        .encounters
        .iter()
        .filter(|e| e.verdict == "collision")
    {
        c.draw_series(std::iter::once(Cross::new(
            (e.uav_position_m[0], e.uav_position_m[1]),
            8,
            RED.stroke_width(2),
        )))?;
    }
    root.present()?;
    Ok(())
}

/// A sweep's histogram of minimum clearance / R_p
/// (`clearance_histogram.png`), collisions in red.
pub fn clearance_histogram(dir: &Path, agg: &crate::sweep::Aggregate) -> PlotResult<PathBuf> {
    init_font();
    let f = dir.join("clearance_histogram.png");
    draw_histogram(&f, agg)?;
    Ok(f)
}

fn draw_histogram(f: &Path, agg: &crate::sweep::Aggregate) -> PlotResult<()> {
    use crate::sweep::HISTOGRAM_EDGES as E;
    let root = BitMapBackend::new(f, (1000, 550)).into_drawing_area();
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
        let colour = if k == 0 { RED } else { RGBColor(70, 110, 200) };
        Rectangle::new(
            [(SegmentValue::Exact(k), 0), (SegmentValue::Exact(k + 1), n)],
            colour.filled(),
        )
    }))?;
    root.present()?;
    Ok(())
}
