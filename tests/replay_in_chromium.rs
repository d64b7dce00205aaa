//! The replay page (`pn-avoid run … --html`, `pn-avoid view`) in a real
//! browser: headless Chromium (Debian's `chromium`, which `.ci/run`
//! installs) loads `replay.html` of the paper scene and of the 1 000-UAV
//! crossing from the file system. The page's self-test
//! (`#selftest&frame=K&uav=NAME`) moves the slider to frame K, reads back
//! where it drew the UAV, clicks on it and reads the state panel, counts
//! the canvas's non-background pixels, and writes all that as JSON into
//! the page, which Chromium's `--dump-dom` prints. The test checks it
//! against `trajectories.csv`, and decodes a screenshot too.
//!
//! Without Chromium the tests fail, saying so: a replay that was never
//! opened in a browser is not tested.
//!
//! Also: the Tacview export parses back by ACMI 2.2's rules with every
//! body's whole track, and `view` refuses a directory without a run.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_pn-avoid");

fn chromium() -> PathBuf {
    let candidates = [
        std::env::var("PN_AVOID_CHROMIUM").unwrap_or_default(),
        "/usr/bin/chromium".into(),
        "/usr/bin/chromium-browser".into(),
        "/usr/bin/google-chrome".into(),
    ];
    for c in candidates.iter().filter(|c| !c.is_empty()) {
        if Path::new(c).is_file() {
            return PathBuf::from(c);
        }
    }
    panic!(
        "\n\n*** Chromium NOT FOUND: the replay cannot be tested in a browser. ***\n\
         Install Debian's `chromium` (`apt-get install -y chromium`; .ci/run does) or set\n\
         PN_AVOID_CHROMIUM to a Chromium binary. This test fails rather than pass untested.\n"
    );
}

/// Runs a scene with `--html` into a fresh directory.
fn run_html(scene: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pn_avoid_replay_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(BIN)
        .args(["run", scene, "--no-plots", "--html", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.code() == Some(0),
        "{scene}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "replay.html",
        "run.acmi",
        "trajectories.csv",
        "summary.json",
    ] {
        assert!(dir.join(f).is_file(), "{scene}: no {f}");
    }
    dir
}

fn headless(extra: &[&str], url: &str) -> std::process::Output {
    let profile = tempdir("chromium_profile");
    Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--window-size=1200,800",
            "--virtual-time-budget=30000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .output()
        .expect("chromium starts")
}

fn tempdir(name: &str) -> PathBuf {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("pn_avoid_{name}_{}_{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// trajectories.csv: the names in order of first row, each name's rows
/// (t, x, y, z, speed) and kind.
type Rows = (
    Vec<String>,
    HashMap<String, Vec<[f64; 5]>>,
    HashMap<String, String>,
);

fn rows(dir: &Path) -> Rows {
    let mut r = csv::Reader::from_path(dir.join("trajectories.csv")).unwrap();
    let mut order = Vec::new();
    let mut by: HashMap<String, Vec<[f64; 5]>> = HashMap::new();
    let mut kind = HashMap::new();
    for row in r.records() {
        let row = row.unwrap();
        let name = row[1].to_string();
        let f = |i: usize| row[i].parse::<f64>().unwrap();
        if !by.contains_key(&name) {
            order.push(name.clone());
            kind.insert(name.clone(), row[12].to_string());
        }
        by.entry(name)
            .or_default()
            .push([f(0), f(2), f(3), f(4), f(5)]);
    }
    (order, by, kind)
}

/// The page's self-test result at frame `k` for UAV `uav`.
fn selftest(page: &Path, k: usize, uav: &str) -> serde_json::Value {
    let url = format!("file://{}#selftest&frame={k}&uav={uav}", page.display());
    let out = headless(&["--dump-dom"], &url);
    let dom = String::from_utf8_lossy(&out.stdout);
    let start = dom
        .find("<pre id=\"selftest-result\"")
        .expect("the page's self-test element");
    let body = &dom[start..];
    let body = &body[body.find('>').unwrap() + 1..body.find("</pre>").unwrap()];
    assert!(
        !body.is_empty(),
        "the self-test did not finish (Chromium stderr: {})",
        String::from_utf8_lossy(&out.stderr)
    );
    let json = body
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    serde_json::from_str(&json).unwrap()
}

fn check_page(scene: &str, name: &str, expect: &[&str]) {
    let dir = run_html(scene, name);
    let (order, by, kind) = rows(&dir);
    let page = dir.join("replay.html");
    let size = std::fs::metadata(&page).unwrap().len();
    // frames of the page: the recorded times, thinned (the same rule as the
    // writer: read back from the library)
    let rec = pn_avoid::report::replay::read_run(&dir).unwrap();
    let (_, stats) = pn_avoid::report::replay::replay_html(
        &rec,
        &pn_avoid::report::replay::ReplayOptions::default(),
    );
    assert_eq!(
        stats.bytes as u64, size,
        "the page is what the library writes"
    );
    let k = stats.frames / 2;
    let t = stats.frame_times[k];
    // a UAV with a row at that time
    let uav = order
        .iter()
        .find(|n| kind[*n] == "uav" && by[*n].iter().any(|r| r[0] == t))
        .expect("a UAV in the air at mid-run");
    let row = by[uav].iter().find(|r| r[0] == t).unwrap();
    let r = selftest(&page, k, uav);
    println!(
        "{scene}: {} bytes, {} frames; self-test {r}",
        size, stats.frames
    );
    assert_eq!(
        r["errors"],
        serde_json::json!([]),
        "{scene}: console errors"
    );
    assert_eq!(r["ok"], true);
    assert_eq!(
        r["time"].as_f64().unwrap(),
        t,
        "the slider moved to frame {k}"
    );
    // where the page drew it is where trajectories.csv has it: within the
    // page's quantisation (the scene's box / 65 534 per axis) and float32
    let drawn = r["drawn"].as_array().unwrap();
    let meta_scale: Vec<f64> = {
        let html = std::fs::read_to_string(&page).unwrap();
        let m = &html[html.find("\"scale\":[").unwrap() + 9..];
        m[..m.find(']').unwrap()]
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect()
    };
    for a in 0..3 {
        let got = drawn[a].as_f64().unwrap();
        let want = row[1 + a];
        let tol = meta_scale[a] * 0.51 + 1e-6 * want.abs().max(1.0) + 1e-3;
        assert!(
            (got - want).abs() <= tol,
            "{scene}: {uav} axis {a} drawn at {got}, trajectories.csv {want} (tol {tol})"
        );
    }
    // the click selected it and its state shows
    assert_eq!(r["selected"].as_str(), Some(uav.as_str()), "{scene}: click");
    let info = r["info"].as_str().unwrap();
    // (the page keeps speeds to 0.1 m/s)
    let speed = (row[4] / 0.1).round() * 0.1;
    assert!(
        info.contains(&format!("speed{speed:.2} m/s")),
        "{scene}: {info}"
    );
    assert!(info.contains("ψ heading") && info.contains("overload") && info.contains("threat"));
    for e in expect {
        assert!(info.contains(e), "{scene}: {e:?} not in {info}");
    }
    // not blank: the canvas read back in the page, and a screenshot
    let (w, h) = (r["width"].as_f64().unwrap(), r["height"].as_f64().unwrap());
    let differ = r["non_background_pixels"].as_f64().unwrap();
    assert!(
        differ > 0.01 * w * h,
        "{scene}: {differ} drawn pixels of {w}×{h}"
    );
    let shot = dir.join("screenshot.png");
    let url = format!("file://{}#selftest&frame={k}&uav={uav}", page.display());
    headless(&[&format!("--screenshot={}", shot.display())], &url);
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let bg = [0xf4u8, 0xf6, 0xf8];
    let colourful = buf[..info.buffer_size()]
        .chunks(channels)
        .filter(|p| (0..3).map(|c| p[c].abs_diff(bg[c]) as u32).sum::<u32>() > 24)
        .count();
    let pixels = (info.width * info.height) as usize;
    assert!(
        colourful > pixels / 50,
        "{scene}: screenshot has {colourful} non-background pixels of {pixels}"
    );
}

#[test]
fn paper_scene_replays_in_chromium() {
    // mid-run the UAV flies the paper's horizontal manoeuvre, left of the
    // obstacle (summary.json's manoeuvre)
    check_page(
        "scenes/paper_n165.ron",
        "paper",
        &[
            "stateAvoiding",
            "threatobstacle",
            "plane, sidehorizontal, left",
        ],
    );
}

#[test]
fn thousand_uav_crossing_replays_in_chromium() {
    check_page("scenes/crossing_flows_1000.ron", "crossing", &[]);
}

/// ACMI 2.2 text read back: the header, `#t` frames in increasing time,
/// object lines `id,T=…` with `Name` on first sight, `-id` removals.
fn parse_acmi(text: &str) -> HashMap<String, Vec<(f64, [f64; 3])>> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("FileType=text/acmi/tacview"));
    assert_eq!(lines.next(), Some("FileVersion=2.2"));
    let mut t = f64::NEG_INFINITY;
    let mut names: HashMap<String, String> = HashMap::new();
    let mut removed: Vec<String> = Vec::new();
    let mut tracks: HashMap<String, Vec<(f64, [f64; 3])>> = HashMap::new();
    for line in lines {
        if let Some(rest) = line.strip_prefix('#') {
            let nt: f64 = rest.parse().unwrap();
            assert!(nt > t, "frames in increasing time");
            t = nt;
            continue;
        }
        if let Some(id) = line.strip_prefix('-') {
            u64::from_str_radix(id, 16).unwrap();
            removed.push(id.to_string());
            continue;
        }
        let (id, props) = line.split_once(',').unwrap();
        if id == "0" {
            continue; // global properties
        }
        u64::from_str_radix(id, 16).expect("hexadecimal object id");
        assert!(
            !removed.contains(&id.to_string()),
            "an object used after removal"
        );
        let mut pos = None;
        for p in props.split(',') {
            let (k, v) = p.split_once('=').unwrap();
            match k {
                "T" => {
                    let f: Vec<f64> = v.split('|').map(|x| x.parse().unwrap()).collect();
                    assert_eq!(f.len(), 9, "T=Lon|Lat|Alt|Roll|Pitch|Yaw|U|V|Heading");
                    let deg = pn_avoid::report::replay::METRES_PER_DEGREE;
                    // U, V are the flat-world metres; lon/lat agree with them
                    assert!((f[0] * deg - f[6]).abs() <= 1e-6 * f[6].abs().max(1.0));
                    assert!((f[1] * deg - f[7]).abs() <= 1e-6 * f[7].abs().max(1.0));
                    pos = Some([f[6], f[7], f[2]]);
                }
                "Name" => {
                    names.insert(id.to_string(), v.to_string());
                }
                _ => {}
            }
        }
        let name = names.get(id).expect("Name given on first sight").clone();
        tracks.entry(name).or_default().push((t, pos.expect("a T")));
    }
    tracks
}

#[test]
fn acmi_export_holds_every_track() {
    let dir = tempdir("acmi");
    let out = Command::new(BIN)
        .args(["run", "scenes/ring_64.ron", "--no-plots", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.code().is_some_and(|c| c <= 1));
    let view = Command::new(BIN).arg("view").arg(&dir).output().unwrap();
    assert!(
        view.status.success(),
        "{}",
        String::from_utf8_lossy(&view.stderr)
    );
    let tracks = parse_acmi(&std::fs::read_to_string(dir.join("run.acmi")).unwrap());
    let (order, by, _) = rows(&dir);
    assert_eq!(tracks.len(), order.len(), "every body is an object");
    for name in &order {
        let got = &tracks[name];
        let want = &by[name];
        assert_eq!(got.len(), want.len(), "{name}: every row is a sample");
        for ((t, p), w) in got.iter().zip(want) {
            assert_eq!(*t, w[0]);
            for a in 0..3 {
                assert!(
                    (p[a] - w[1 + a]).abs() <= 1e-9 * w[1 + a].abs().max(1.0),
                    "{name} at {t}"
                );
            }
        }
    }
}

#[test]
fn view_refuses_a_directory_without_a_run() {
    let dir = tempdir("empty_view");
    let out = Command::new(BIN).arg("view").arg(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("summary.json is missing"), "{err}");
    // a run without trajectories.csv: the message says how to get one
    std::fs::write(dir.join("summary.json"), "{}").unwrap();
    let out = Command::new(BIN).arg("view").arg(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("trajectories.csv is missing") && err.contains("--trajectory-every"),
        "{err}"
    );
    // a malformed one: the line is named
    std::fs::write(
        dir.join("trajectories.csv"),
        format!(
            "{}0,a,1,2,x,1,0,0,,,,Cruise,uav,1\n",
            pn_avoid::run::TRAJECTORY_HEADER
        ),
    )
    .unwrap();
    let out = Command::new(BIN).arg("view").arg(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 2") && err.contains("z_m"), "{err}");
}
