//! Figures of a run (plotters; PNG with the bundled DejaVu Sans font, so no
//! system font library is needed, and SVG beside it when asked, for
//! papers): for each UAV that manoeuvred, the paper's figures — heading,
//! flight-path angle and the avoidance-vector angle θ against time, θ drawn
//! against the angle of its manoeuvre's plane (Fig. 7/11), normal overload
//! with its limit (Fig. 8/12), the horizontal track with the bodies it met
//! and their paths (Fig. 14), the 3-D trajectory with their spheres (Fig.
//! 9/13) — and a top-down overview of every track and obstacle with the
//! closest encounters and collisions marked, each marker in the legend;
//! with alerting, the alert levels against time (`alerts.png`); a UAV's
//! guidance bands coloured by alert level ([`band_figure`]).

use plotters::prelude::*;

pub use crate::run::TrackPoint;

static FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");

pub(crate) fn init_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

pub(crate) type PlotResult<T> = Result<T, Box<dyn std::error::Error>>;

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

pub(crate) fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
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
pub(crate) fn ticks(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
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

/// A legend key for a line series: a short line in its style.
pub(crate) fn line_key<S: Into<ShapeStyle> + Copy>(
    style: S,
) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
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

/// A circle of `r` around `(x, y)`, as a closed line.
pub(crate) fn circle(x: f64, y: f64, r: f64) -> impl Iterator<Item = (f64, f64)> {
    let n = 360;
    (0..=n).map(move |k| {
        let a = k as f64 / n as f64 * std::f64::consts::TAU;
        (x + r * a.cos(), y + r * a.sin())
    })
}

mod alerts;
mod bands;
mod histogram;
mod overview;
mod uav;

pub use alerts::alert_timeline;
pub use bands::{BandFigure, band_figure};
pub use histogram::clearance_histogram;
pub use overview::overview;
pub use uav::{Met, UavFigures, uav_figures};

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
}
