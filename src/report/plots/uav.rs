//! The per-UAV figures: angles, overload, horizontal track, 3-D
//! trajectory.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    Formats, PlotResult, TrackPoint, circle, file_stem, init_font, line_key, range, ticks,
};
use crate::guidance::Plane;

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
        .legend(line_key(own_colour.stroke_width(2)));
        for (k, seg) in runs(track, theta(plane)).into_iter().enumerate() {
            let s = c.draw_series(LineSeries::new(seg, theta_colour.stroke_width(2)))?;
            if k == 0 {
                s.label(theta_label)
                    .legend(line_key(theta_colour.stroke_width(2)));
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
    .legend(line_key(blue.stroke_width(2)));
    let red = RGBColor(214, 39, 40);
    c.draw_series(LineSeries::new(
        [(t0, fig.max_overload_g), (t1, fig.max_overload_g)],
        red.stroke_width(2),
    ))?
    .label(format!("limit, {} g", fig.max_overload_g))
    .legend(line_key(red.stroke_width(2)));
    c.configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.9))
        .draw()?;
    root.present()?;
    Ok(())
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
                .legend(line_key(red.stroke_width(2)));
        }
    }
    let mut path_labelled = false;
    for m in fig.met.iter().filter(|m| m.path.len() > 1) {
        let s = c.draw_series(LineSeries::new(m.path.iter().map(clip), red.mix(0.5)))?;
        if !path_labelled {
            path_labelled = true;
            s.label("its path").legend(line_key(red.mix(0.5)));
        }
    }
    let blue = RGBColor(31, 119, 180);
    c.draw_series(LineSeries::new(
        track.iter().map(|p| (p.position[0], p.position[1])),
        blue.stroke_width(2),
    ))?
    .label(fig.name.to_string())
    .legend(line_key(blue.stroke_width(2)));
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

#[cfg(test)]
mod tests {
    use super::*;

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
            alert: Default::default(),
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
