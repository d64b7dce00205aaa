//! Figures of a run (plotters; PNG with the bundled DejaVu Sans font, so no
//! system font library is needed, and SVG beside it when asked, for
//! papers): for each UAV that manoeuvred, the paper's figures — heading,
//! flight-path angle and the avoidance-vector angle θ against time, θ drawn
//! against the angle of its manoeuvre's plane (Fig. 7/11), normal overload
//! with its limit (Fig. 8/12), the horizontal track with the bodies it met
//! and their paths (Fig. 14), the 3-D trajectory with their spheres (Fig.
//! 9/13) — and a top-down overview of every track and obstacle with the
//! closest encounters and collisions marked, each marker in the legend.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::guidance::Plane;
use crate::run::{ObstacleTrack, Summary};

pub use crate::run::TrackPoint;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

fn init_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

type PlotResult<T> = Result<T, Box<dyn std::error::Error>>;

/// The formats figures are written in: PNG always, SVG beside it when
/// `svg` (an overview of many tracks makes a large SVG).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Formats {
    /// Also write `.svg`.
    pub svg: bool,
}

/// Draws a figure with `$draw(root, args…)` into `$dir/$stem.png` (and
/// `.svg`), pushing the files written onto `$files`.
macro_rules! render {
    ($files:expr, $formats:expr, $dir:expr, $stem:expr, $size:expr, $draw:ident ( $($arg:expr),* )) => {{
        let png = $dir.join(format!("{}.png", $stem));
        $draw(BitMapBackend::new(&png, $size).into_drawing_area(), $($arg),*)?;
        $files.push(png);
        if $formats.svg {
            let svg = $dir.join(format!("{}.svg", $stem));
            $draw(SVGBackend::new(&svg, $size).into_drawing_area(), $($arg),*)?;
            $files.push(svg);
        }
    }};
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    // at least one unit (a metre, a degree, a second) shown, so a
    // constant value is not drawn on a scale of 10⁻⁹
    let pad = ((hi - lo) * 0.05).max(0.5 * (1.0 - (hi - lo)).max(0.0));
    (lo - pad, hi + pad)
}

/// Tick labels for an axis spanning `lo..hi`: at most the decimals a
/// tick a hundredth of the span apart needs, trailing zeros dropped, so
/// that metres read `2500`, not `2500.0`, and half-units `2.5`.
fn ticks(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let step = (hi - lo).abs() / 100.0;
    let decimals = if step >= 1.0 || step <= 0.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    move |v| {
        let mut s = format!("{v:.decimals$}");
        if s.contains('.') {
            s = s.trim_end_matches('0').trim_end_matches('.').to_string();
        }
        // no "-0"
        if s == "-0" { "0".to_string() } else { s }
    }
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

/// A body a UAV met, for its figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Met {
    /// Its name.
    pub name: String,
    /// The expanded radius R_p (its radius plus the UAV's), m.
    pub expanded_radius: f64,
    /// Its centre over the run, m (one point for a still body).
    pub path: Vec<[f64; 3]>,
    /// Its centre at the closest approach, m.
    pub at_closest: [f64; 3],
}

/// What the per-UAV figures show.
#[derive(Debug, Clone, Copy)]
pub struct UavFigures<'a> {
    /// The UAV's name.
    pub name: &'a str,
    /// Its samples.
    pub track: &'a [TrackPoint],
    /// Its overload limit, g.
    pub max_overload_g: f64,
    /// The bodies it came close to.
    pub met: &'a [Met],
}

/// Writes the per-UAV figures; returns the files written (named from
/// [`file_stem`] of the UAV's name).
pub fn uav_figures(dir: &Path, fig: &UavFigures, formats: Formats) -> PlotResult<Vec<PathBuf>> {
    init_font();
    let mut files = vec![];
    let stem = file_stem(fig.name);
    render!(
        files,
        formats,
        dir,
        format!("{stem}_heading"),
        (900, 700),
        draw_angles(fig)
    );
    render!(
        files,
        formats,
        dir,
        format!("{stem}_overload"),
        (900, 500),
        draw_overload(fig)
    );
    render!(
        files,
        formats,
        dir,
        format!("{stem}_track"),
        (800, 800),
        draw_track(fig)
    );
    render!(
        files,
        formats,
        dir,
        format!("{stem}_3d"),
        (900, 800),
        draw_3d(fig)
    );
    Ok(files)
}

/// The runs of consecutive samples where `value` is defined, each a line.
fn runs(track: &[TrackPoint], value: impl Fn(&TrackPoint) -> Option<f64>) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![];
    let mut open = false;
    for p in track {
        match value(p) {
            Some(v) if open => out.last_mut().expect("open").push((p.t, v)),
            Some(v) => {
                out.push(vec![(p.t, v)]);
                open = true;
            }
            None => open = false,
        }
    }
    out
}

/// Fig. 7/11 in two panels sharing the time axis: heading ψ with θ of the
/// horizontal manoeuvres (their θ is a heading), and flight-path angle φ
/// with θ of the vertical ones (a flight-path angle); θ is drawn only
/// while a manoeuvre is under way, with gaps between manoeuvres.
fn draw_angles<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &UavFigures) -> PlotResult<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(
        &format!("{}: angles against time", fig.name),
        ("sans-serif", 22),
    )?;
    let panels = root.split_evenly((2, 1));
    let track = fig.track;
    let (t0, t1) = range(track.iter().map(|p| p.t));
    let theta =
        |plane: Plane| move |p: &TrackPoint| p.theta_deg.filter(|_| p.theta_plane == Some(plane));
    let rows = [
        (
            Plane::Horizontal,
            "heading ψ",
            RGBColor(31, 119, 180),
            "θ of a horizontal manoeuvre",
            RGBColor(214, 39, 40),
            "heading (deg)",
        ),
        (
            Plane::Vertical,
            "flight-path angle φ",
            RGBColor(44, 160, 44),
            "θ of a vertical manoeuvre",
            RGBColor(148, 103, 189),
            "flight-path angle (deg)",
        ),
    ];
    for (panel, (plane, own_label, own_colour, theta_label, theta_colour, y_desc)) in
        panels.iter().zip(rows)
    {
        let own = |p: &TrackPoint| match plane {
            Plane::Horizontal => p.heading_deg,
            Plane::Vertical => p.flight_path_deg,
        };
        let (a0, a1) = range(
            track
                .iter()
                .map(own)
                .chain(track.iter().filter_map(theta(plane))),
        );
        let mut c = ChartBuilder::on(panel)
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1, a0..a1)?;
        c.configure_mesh()
            .x_desc("time (s)")
            .y_desc(y_desc)
            .x_label_formatter(&ticks(t0, t1))
            .y_label_formatter(&ticks(a0, a1))
            .draw()?;
        c.draw_series(LineSeries::new(
            track.iter().map(|p| (p.t, own(p))),
            own_colour.stroke_width(2),
        ))?
        .label(own_label)
        .legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], own_colour.stroke_width(2))
        });
        for (k, seg) in runs(track, theta(plane)).into_iter().enumerate() {
            let s = c.draw_series(LineSeries::new(seg, theta_colour.stroke_width(2)))?;
            if k == 0 {
                s.label(theta_label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], theta_colour.stroke_width(2))
                });
            }
        }
        c.configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE.mix(0.9))
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// Fig. 8/12: the commanded normal overload and its limit.
fn draw_overload<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &UavFigures,
) -> PlotResult<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let track = fig.track;
    let (t0, t1) = range(track.iter().map(|p| p.t));
    let peak = track.iter().map(|p| p.overload_g).fold(0.0, f64::max);
    let top = 1.1 * peak.max(fig.max_overload_g).max(1e-3);
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!("{}: commanded normal overload", fig.name),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, 0.0..top)?;
    c.configure_mesh()
        .x_desc("time (s)")
        .y_desc("overload (g)")
        .x_label_formatter(&ticks(t0, t1))
        .y_label_formatter(&ticks(0.0, top))
        .draw()?;
    let blue = RGBColor(31, 119, 180);
    c.draw_series(LineSeries::new(
        track.iter().map(|p| (p.t, p.overload_g)),
        blue.stroke_width(2),
    ))?
    .label("overload")
    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2)));
    let red = RGBColor(214, 39, 40);
    c.draw_series(LineSeries::new(
        [(t0, fig.max_overload_g), (t1, fig.max_overload_g)],
        red.stroke_width(2),
    ))?
    .label(format!("limit, {} g", fig.max_overload_g))
    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2)));
    c.configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.9))
        .draw()?;
    root.present()?;
    Ok(())
}

/// A circle of `r` around `(x, y)`, as a closed line.
fn circle(x: f64, y: f64, r: f64) -> impl Iterator<Item = (f64, f64)> {
    let n = 360;
    (0..=n).map(move |k| {
        let a = k as f64 / n as f64 * std::f64::consts::TAU;
        (x + r * a.cos(), y + r * a.sin())
    })
}

/// Fig. 14: the horizontal track, equal axes, with each body met: its
/// path and its expanded circle at the closest approach.
fn draw_track<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &UavFigures) -> PlotResult<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let track = fig.track;
    let xs = track
        .iter()
        .map(|p| p.position[0])
        .chain(fig.met.iter().flat_map(|m| {
            [
                m.at_closest[0] - m.expanded_radius,
                m.at_closest[0] + m.expanded_radius,
            ]
        }));
    let ys = track
        .iter()
        .map(|p| p.position[1])
        .chain(fig.met.iter().flat_map(|m| {
            [
                m.at_closest[1] - m.expanded_radius,
                m.at_closest[1] + m.expanded_radius,
            ]
        }));
    let ((x0, x1), (y0, y1)) = (range(xs), range(ys));
    let half = 0.5 * (x1 - x0).max(y1 - y0);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (xr, yr) = ((cx - half, cx + half), (cy - half, cy + half));
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!("{}: horizontal track", fig.name),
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
    let red = RGBColor(214, 39, 40);
    let clip = |p: &[f64; 3]| (p[0].clamp(xr.0, xr.1), p[1].clamp(yr.0, yr.1));
    for (k, m) in fig.met.iter().enumerate() {
        let s = c.draw_series(LineSeries::new(
            circle(m.at_closest[0], m.at_closest[1], m.expanded_radius),
            red.stroke_width(2),
        ))?;
        if k == 0 {
            s.label("R_p of a body met, at the closest approach")
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2))
                });
        }
    }
    let mut path_labelled = false;
    for m in fig.met.iter().filter(|m| m.path.len() > 1) {
        let s = c.draw_series(LineSeries::new(m.path.iter().map(clip), red.mix(0.5)))?;
        if !path_labelled {
            path_labelled = true;
            s.label("its path")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.mix(0.5)));
        }
    }
    let blue = RGBColor(31, 119, 180);
    c.draw_series(LineSeries::new(
        track.iter().map(|p| (p.position[0], p.position[1])),
        blue.stroke_width(2),
    ))?
    .label(fig.name.to_string())
    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2)));
    c.configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.9))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Fig. 9/13: the 3-D trajectory with the expanded spheres of the bodies
/// met at the closest approach (a wireframe of parallels and meridians)
/// and their paths, equal scales, z up.
fn draw_3d<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &UavFigures) -> PlotResult<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let track = fig.track;
    let axis = |i: usize| {
        range(
            track
                .iter()
                .map(|p| p.position[i])
                .chain(fig.met.iter().flat_map(|m| {
                    [
                        m.at_closest[i] - m.expanded_radius,
                        m.at_closest[i] + m.expanded_radius,
                    ]
                })),
        )
    };
    let (x, y, z) = (axis(0), axis(1), axis(2));
    let half = 0.5 * (x.1 - x.0).max(y.1 - y.0).max(z.1 - z.0);
    let mid = |r: (f64, f64)| 0.5 * (r.0 + r.1);
    let span = |r: (f64, f64)| mid(r) - half..mid(r) + half;
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!("{}: 3-D trajectory (x, y, z in m; z up)", fig.name),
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
    let (lo, hi) = (
        mid(x).min(mid(y)).min(mid(z)) - half,
        mid(x).max(mid(y)).max(mid(z)) + half,
    );
    c.configure_axes()
        .light_grid_style(BLACK.mix(0.1))
        .max_light_lines(3)
        .x_formatter(&ticks(lo, hi))
        .y_formatter(&ticks(lo, hi))
        .z_formatter(&ticks(lo, hi))
        .draw()?;
    let n = 72;
    let red = RGBColor(214, 39, 40);
    let inside = |p: &[f64; 3]| {
        let (a, b, c) = (span(x), span(y), span(z));
        a.contains(&p[0]) && b.contains(&p[1]) && c.contains(&p[2])
    };
    for m in fig.met {
        let (s, r) = (m.at_closest, m.expanded_radius);
        let at = |lat: f64, lon: f64| {
            (
                s[0] + r * lat.cos() * lon.cos(),
                s[2] + r * lat.sin(),
                s[1] + r * lat.cos() * lon.sin(),
            )
        };
        for k in -3..=3 {
            let lat = k as f64 * std::f64::consts::FRAC_PI_8;
            c.draw_series(LineSeries::new(
                (0..=n).map(|j| at(lat, j as f64 / n as f64 * std::f64::consts::TAU)),
                red.mix(0.45),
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
                red.mix(0.45),
            ))?;
        }
        if m.path.len() > 1 {
            c.draw_series(LineSeries::new(
                m.path
                    .iter()
                    .filter(|p| inside(p))
                    .map(|p| (p[0], p[2], p[1])),
                red.mix(0.6),
            ))?;
        }
    }
    // shadows on the floor, for depth
    let floor = mid(z) - half;
    for m in fig.met {
        let s = m.at_closest;
        c.draw_series(LineSeries::new(
            circle(s[0], s[1], m.expanded_radius).map(|(a, b)| (a, floor, b)),
            red.mix(0.25),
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
        RGBColor(31, 119, 180).stroke_width(2),
    ))?;
    root.present()?;
    Ok(())
}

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
            s.label("UAV tracks")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], line));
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_carry_only_the_decimals_the_ticks_need() {
        let km = ticks(-3000.0, 3000.0);
        assert_eq!(
            (km(&2500.0), km(&-500.0), km(&0.0)),
            ("2500".into(), "-500".into(), "0".into())
        );
        let g = ticks(0.0, 5.5);
        assert_eq!(
            (g(&5.0), g(&2.5), g(&0.0)),
            ("5".into(), "2.5".into(), "0".into())
        );
        assert_eq!(ticks(0.0, 0.5)(&0.25), "0.25");
        assert_eq!(ticks(-1.0, 1.0)(&-0.0), "0");
        assert_eq!(ticks(-1.0, 1.0)(&-0.1), "-0.1");
    }

    #[test]
    fn theta_is_split_into_its_manoeuvres() {
        let p = |t: f64, th: Option<f64>| TrackPoint {
            t,
            position: [0.0; 3],
            heading_deg: 0.0,
            flight_path_deg: 0.0,
            theta_deg: th,
            theta_plane: th.map(|_| Plane::Horizontal),
            overload_g: 0.0,
        };
        let track = [
            p(0.0, None),
            p(1.0, Some(5.0)),
            p(2.0, Some(6.0)),
            p(3.0, None),
            p(4.0, Some(7.0)),
        ];
        let r = runs(&track, |p| p.theta_deg);
        assert_eq!(r, vec![vec![(1.0, 5.0), (2.0, 6.0)], vec![(4.0, 7.0)]]);
    }
}
