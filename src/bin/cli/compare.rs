//! `pn-avoid compare A B`: the key figures of two runs side by side, and
//! the UAVs whose outcome changed. Exit codes as `diff`'s: 0 the same, 1
//! different, 2 bad input.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use serde_json::{Value, json};

/// The figures compared, as paths into `summary.json`.
const FIGURES: [(&str, &[&str]); 13] = [
    ("collisions", &["key", "collisions"]),
    ("tangent misses", &["key", "tangent_misses"]),
    ("encounters", &["key", "encounters"]),
    (
        "closest clearance, m",
        &["key", "closest", "min_clearance_m"],
    ),
    ("closest at, s", &["key", "closest", "time_s"]),
    ("UAVs", &["key", "uavs"]),
    ("manoeuvres", &["key", "maneuvers"]),
    ("saturated steps", &["key", "saturated_steps"]),
    ("goals", &["key", "goals"]),
    ("goals reached", &["key", "goals_reached"]),
    ("losses of separation", &["key", "losses_of_separation"]),
    ("steps", &["steps"]),
    ("end, s", &["t_end_s"]),
];

/// Reads a run's summary: `summary.json` in a directory, or the file.
fn read(path: &Path) -> Result<Value, String> {
    let file: PathBuf = if path.is_dir() {
        path.join("summary.json")
    } else {
        path.to_path_buf()
    };
    let text = std::fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))?;
    let v: Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: not JSON: {e}", file.display()))?;
    if v.get("key").is_none() {
        return Err(format!(
            "{}: no key figures (a summary older than schema 2, or not a summary): run the scene again",
            file.display()
        ));
    }
    Ok(v)
}

fn at<'a>(v: &'a Value, path: &[&str]) -> &'a Value {
    path.iter().fold(v, |v, k| &v[*k])
}

fn change(a: &Value, b: &Value) -> String {
    match (a.as_f64(), b.as_f64()) {
        _ if a == b => String::new(),
        // 12 significant digits: 70.1227665024 − 70.5042361318 is
        // −0.3814696294, not −0.3814696294000015
        (Some(x), Some(y)) => format!("{:+}", pn_avoid::run::tidy_time(y - x)),
        _ => "changed".into(),
    }
}

/// One UAV's outcome: manoeuvres, goal, peak overload, saturated steps.
fn outcome(u: &Value) -> Value {
    json!({
        "maneuvers": u["maneuvers"].as_array().map_or(0, Vec::len),
        "reached_goal": u["reached_goal"],
        "peak_overload_g": u["peak_overload_g"],
        "saturated_steps": u["saturated_steps"],
    })
}

/// `pn-avoid compare`.
pub fn compare(a_path: &Path, b_path: &Path, json_out: bool) -> ExitCode {
    let (a, b) = match (read(a_path), read(b_path)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let figures: Vec<Value> = FIGURES
        .iter()
        .map(|(name, path)| {
            let (x, y) = (at(&a, path), at(&b, path));
            json!({ "figure": name, "a": x, "b": y, "change": change(x, y) })
        })
        .collect();
    // UAVs by name: those in both whose outcome changed, and those in one
    let uavs = |v: &Value| -> Vec<(String, Value)> {
        v["uavs"]
            .as_array()
            .map(|us| {
                us.iter()
                    .map(|u| (u["name"].as_str().unwrap_or("").to_string(), outcome(u)))
                    .collect()
            })
            .unwrap_or_default()
    };
    let (ua, ub) = (uavs(&a), uavs(&b));
    let in_b: std::collections::HashMap<&str, &Value> =
        ub.iter().map(|(n, o)| (n.as_str(), o)).collect();
    let in_a: std::collections::HashSet<&str> = ua.iter().map(|(n, _)| n.as_str()).collect();
    let changed: Vec<Value> = ua
        .iter()
        .filter_map(|(n, o)| match in_b.get(n.as_str()) {
            Some(ob) if *ob != o => Some(json!({ "uav": n, "a": o, "b": ob })),
            None => Some(json!({ "uav": n, "a": o, "b": null })),
            _ => None,
        })
        .chain(
            ub.iter()
                .filter(|(n, _)| !in_a.contains(n.as_str()))
                .map(|(n, o)| json!({ "uav": n, "a": null, "b": o })),
        )
        .collect();
    let scene = |v: &Value| {
        json!({
            "scene": v["scene"],
            "scene_sha256": v["provenance"]["scene_sha256"],
            "pn_avoid_version": v["provenance"]["pn_avoid_version"],
            "git_commit": v["provenance"]["git_commit"],
        })
    };
    let same = figures.iter().all(|f| f["change"] == "") && changed.is_empty();
    if json_out {
        let out = json!({
            "a": scene(&a),
            "b": scene(&b),
            "figures": figures,
            "uavs_changed": changed,
            "same": same,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&out).expect("serialises")
        );
    } else {
        let name = |v: &Value| v["scene"].as_str().unwrap_or("?").to_string();
        println!("A: {} ({})", name(&a), a_path.display());
        println!("B: {} ({})", name(&b), b_path.display());
        let (sa, sb) = (scene(&a), scene(&b));
        if sa["scene_sha256"] != sb["scene_sha256"] {
            println!("(different scene files)");
        }
        if sa["git_commit"] != sb["git_commit"] || sa["pn_avoid_version"] != sb["pn_avoid_version"]
        {
            println!(
                "(built from {} vs {})",
                sa["git_commit"].as_str().unwrap_or("unknown"),
                sb["git_commit"].as_str().unwrap_or("unknown")
            );
        }
        println!("{:<22} {:>16} {:>16} {:>16}", "", "A", "B", "change");
        let show = |v: &Value| match v {
            Value::Null => "-".to_string(),
            v => v.to_string(),
        };
        for f in &figures {
            println!(
                "{:<22} {:>16} {:>16} {:>16}",
                f["figure"].as_str().unwrap_or(""),
                show(&f["a"]),
                show(&f["b"]),
                f["change"].as_str().unwrap_or("")
            );
        }
        println!("UAVs whose outcome changed: {}", changed.len());
        for c in changed.iter().take(20) {
            println!(
                "  {}: {} -> {}",
                c["uav"].as_str().unwrap_or(""),
                c["a"],
                c["b"]
            );
        }
        if changed.len() > 20 {
            println!(
                "  ... and {} more (--json lists them all)",
                changed.len() - 20
            );
        }
        if same {
            println!("no change");
        }
    }
    ExitCode::from(if same { 0 } else { 1 })
}
