//! Reads criterion's results (`target/criterion/**/new/estimates.json` and
//! `benchmark.json`, written by `cargo bench --bench step`) and prints the
//! tables of BENCHMARKS.md — medians, ns per UAV-step, ratios between
//! variants measured in the same run — and draws the log-log plot of step
//! time against UAV count (`docs/bench_step.png`).
//!
//! `cargo run --release --example bench_report [-- CRITERION_DIR [PNG]]`

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

#[derive(Debug, Clone)]
struct Result {
    group: String,
    function: String,
    value: Option<u64>,
    median_ns: f64,
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            walk(&p, out);
        } else if p.ends_with("new/benchmark.json") {
            out.push(p);
        }
    }
}

fn load(dir: &Path) -> Vec<Result> {
    let mut files = Vec::new();
    walk(dir, &mut files);
    let mut out = Vec::new();
    for f in files {
        let (Ok(b), Ok(e)) = (
            std::fs::read_to_string(&f),
            std::fs::read_to_string(f.with_file_name("estimates.json")),
        ) else {
            continue;
        };
        let (Ok(b), Ok(e)) = (
            serde_json::from_str::<serde_json::Value>(&b),
            serde_json::from_str::<serde_json::Value>(&e),
        ) else {
            continue;
        };
        out.push(Result {
            group: b["group_id"].as_str().unwrap_or_default().to_string(),
            function: b["function_id"].as_str().unwrap_or_default().to_string(),
            value: b["value_str"].as_str().and_then(|v| v.parse().ok()),
            median_ns: e["median"]["point_estimate"].as_f64().unwrap_or(f64::NAN),
        });
    }
    out.sort_by(|a, b| (&a.group, &a.function, a.value).cmp(&(&b.group, &b.function, b.value)));
    out
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = PathBuf::from(args.first().map_or("target/criterion", String::as_str));
    let png = PathBuf::from(args.get(1).map_or("docs/bench_step.png", String::as_str));
    let results = load(&dir);
    if results.is_empty() {
        eprintln!("no criterion results under {}", dir.display());
        std::process::exit(2);
    }
    // single measurements
    for r in results.iter().filter(|r| r.value.is_none()) {
        println!("{}/{}: median {:.1} ns", r.group, r.function, r.median_ns);
    }
    // avoidance-only: PN vs ORCA per agent
    println!("\n| group | scene | UAVs | PN, ns/UAV | ORCA, ns/UAV | ORCA / PN |");
    println!("|---|---|---|---|---|---|");
    let by_key: BTreeMap<(String, String, u64), f64> = results
        .iter()
        .filter_map(|r| Some(((r.group.clone(), r.function.clone(), r.value?), r.median_ns)))
        .collect();
    for ((group, function, n), pn) in &by_key {
        // `avoidance`: scene/pn; `avoidance_system_*`: scene/pn_guide_scheduled
        let Some(scene) = function
            .strip_suffix("/pn")
            .or_else(|| function.strip_suffix("/pn_guide_scheduled"))
        else {
            continue;
        };
        if !group.starts_with("avoidance") {
            continue;
        }
        if let Some(orca) = by_key.get(&(group.clone(), format!("{scene}/orca"), *n)) {
            let (a, b) = (pn / *n as f64, orca / *n as f64);
            println!(
                "| {group} | {scene} | {n} | {a:.1} | {b:.1} | {:.2} |",
                b / a
            );
        }
    }
    // whole step
    println!(
        "\n| group | scene | UAVs | PN off, ns/UAV-step | PN on | on / off | ORCA | ORCA / PN | all-pairs | all-pairs / PN | PN step, ms |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    let mut series: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for ((group, function, n), t) in &by_key {
        if group.starts_with("step") {
            series
                .entry(format!("{group} {function}"))
                .or_default()
                .push((*n as f64, t / 1e6));
        }
        if !group.starts_with("step") || !function.ends_with("/pn_verifier_off") {
            continue;
        }
        let scene = function.trim_end_matches("/pn_verifier_off");
        let get = |v: &str| {
            by_key
                .get(&(group.clone(), format!("{scene}/{v}"), *n))
                .copied()
        };
        let per = |x: f64| x / *n as f64;
        let cell = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{:.0}", per(x)));
        let ratio = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{:.2}", x / t));
        let (on, orca, all) = (
            get("pn_verifier_on"),
            get("orca_verifier_off"),
            get("pn_all_pairs"),
        );
        println!(
            "| {group} | {scene} | {n} | {:.0} | {} | {} | {} | {} | {} | {} | {:.3} |",
            per(*t),
            cell(on),
            ratio(on),
            cell(orca),
            ratio(orca),
            cell(all),
            ratio(all),
            t / 1e6
        );
    }
    if let Err(e) = plot(&png, &series) {
        eprintln!("plot: {e}");
        std::process::exit(2);
    }
    println!("\nwrote {}", png.display());
}

fn plot(
    png: &Path,
    series: &BTreeMap<String, Vec<(f64, f64)>>,
) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let _ = plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        include_bytes!("../assets/DejaVuSans.ttf"),
    );
    let root = BitMapBackend::new(png, (1600, 750)).into_drawing_area();
    root.fill(&WHITE)?;
    let all = series.values().flatten();
    let (x1, y0, y1) = all.fold((1.0f64, f64::INFINITY, 0.0f64), |(a, b, c), p| {
        (a.max(p.0), b.min(p.1), c.max(p.1))
    });
    // one panel per thread count (the group name, "step_1t" / "step_2t")
    let groups: Vec<String> = {
        let mut g: Vec<String> = series
            .keys()
            .filter_map(|k| k.split(' ').next().map(str::to_string))
            .collect();
        g.dedup();
        g
    };
    let panels = root.split_evenly((1, groups.len().max(1)));
    for (panel, group) in panels.iter().zip(&groups) {
        let mut c = ChartBuilder::on(panel)
            .caption(
                match group.trim_start_matches("step_") {
                    "1t" => "Whole step, one thread (criterion medians)".to_string(),
                    "2t" => "Whole step, two threads (criterion medians)".to_string(),
                    g => format!("Whole step, {g} (criterion medians)"),
                },
                ("sans-serif", 22),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(
                (50.0..x1 * 2.0).log_scale(),
                (y0 * 0.5..y1 * 2.0).log_scale(),
            )?;
        c.configure_mesh()
            .x_desc("UAVs (and 10 % as many moving obstacles)")
            .y_desc("step time (ms)")
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| {
                let s = format!("{v:.3}");
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            })
            .draw()?;
        let mine: Vec<(&String, &Vec<(f64, f64)>)> = series
            .iter()
            .filter(|(k, _)| k.starts_with(group.as_str()))
            .collect();
        // colour by method, line by scene: the crossing solid and thick
        // with discs, the sphere thin with triangles
        for (name, pts) in &mine {
            let variant = name.trim_start_matches(group.as_str()).trim();
            let (scene, method) = variant.split_once('/').unwrap_or((variant, ""));
            let (colour, what) = match method {
                "pn_verifier_off" => (RGBColor(31, 119, 180), "PN, verifier off"),
                "pn_verifier_on" => (RGBColor(255, 127, 14), "PN, verifier on"),
                "orca_verifier_off" => (RGBColor(214, 39, 40), "ORCA (dodgy_3d), verifier off"),
                "pn_all_pairs" => (RGBColor(127, 127, 127), "PN, all-pairs sensing"),
                _ => (RGBColor(148, 103, 189), method),
            };
            let sphere = scene == "sphere";
            let width = if sphere { 1 } else { 3 };
            c.draw_series(LineSeries::new(
                pts.iter().copied(),
                colour.stroke_width(width),
            ))?
            .label(format!("{scene}: {what}"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(width))
            });
            if sphere {
                c.draw_series(
                    pts.iter()
                        .map(|&p| TriangleMarker::new(p, 5, colour.filled())),
                )?;
            } else {
                c.draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
            }
        }
        // slope 1 through the smallest PN point: linear cost
        if let Some((_, pts)) = mine.iter().find(|(k, _)| k.ends_with("pn_verifier_off"))
            && let Some(&(x, y)) = pts.first()
        {
            c.draw_series(LineSeries::new(
                [(x, y), (x * 1000.0, y * 1000.0)],
                BLACK.mix(0.4),
            ))?
            .label("slope 1 (linear cost)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.4)));
        }
        c.configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.9))
            .label_font(("sans-serif", 13))
            .draw()?;
    }
    root.present()?;
    Ok(())
}
