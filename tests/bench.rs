//! `illum bench --quick` under validation writes its CSV files and both charts, with one row
//! per variant and measured (non-zero) numbers.

mod common;

use std::process::Command;

#[test]
fn quick_bench_writes_csv_and_charts() {
    if !common::validation_available() {
        return;
    }
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("bench-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = Command::new(env!("CARGO_BIN_EXE_illum"))
        .args(["bench", "--quick", "--validation", "--out"])
        .arg(&out)
        .output()
        .expect("run bench");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "bench failed:\n{stdout}\n{}", String::from_utf8_lossy(&run.stderr));
    let csv = std::fs::read_to_string(out.join("bench.csv")).expect("bench.csv");
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    for name in [
        "default (auto-LOD)",
        "per-vertex (Gouraud)",
        "sphere 8x4",
        "sphere 256x128",
        "wood 1 octaves",
        "standard Z",
        "lines: absolute depth",
        "lines: geometry (vs detector truth)",
        "render scale 0.5",
        "clear-and-copy floor",
    ] {
        let row = rows.iter().find(|r| r[0] == name).unwrap_or_else(|| panic!("no row {name:?} in\n{csv}"));
        let gpu: f64 = row[2].parse().expect("gpu ms");
        assert!(gpu > 0.0, "{name}: GPU time {gpu}");
    }
    let default = rows.iter().find(|r| r[0] == "default (auto-LOD)").unwrap();
    let gouraud = rows.iter().find(|r| r[0] == "per-vertex (Gouraud)").unwrap();
    let mean = |r: &Vec<&str>| r[7].parse::<f64>().unwrap();
    assert!(mean(gouraud) > mean(default), "per-vertex shading should be less accurate than per-pixel");
    // Every pixel against the integrated truth (column image_mean_255, edge_mean_255): half
    // resolution shows its error at the edges, supersampling lowers it, and the default
    // (analytic coverage) lowers it further.
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    let value = |r: &Vec<&str>, name: &str| r[column(name)].parse::<f64>().unwrap();
    let half = rows.iter().find(|r| r[0] == "render scale 0.5").unwrap();
    let ssaa = rows.iter().find(|r| r[0] == "aa ssaa").expect("an anti-aliasing row");
    let off = rows.iter().find(|r| r[0] == "aa off").expect("the single-sample row");
    assert!(value(half, "edge_mean_255") > 1.5 * value(default, "edge_mean_255"), "{csv}");
    assert!(value(half, "image_mean_255") > 1.5 * value(default, "image_mean_255"), "{csv}");
    assert!(value(ssaa, "edge_mean_255") < 0.8 * value(off, "edge_mean_255"), "{csv}");
    assert!(value(default, "edge_mean_255") < 0.6 * value(ssaa, "edge_mean_255"), "{csv}");
    assert!(value(default, "flip_mean") > 0.0 && value(default, "flip_mean") < 0.1, "{csv}");
    for heat in ["heat-default.png", "heat-worst.png"] {
        let map = illum::image::RgbaImage::read_png(&out.join(heat)).expect(heat);
        assert_eq!((map.width, map.height), (320, 180), "{heat}");
    }
    for chart in ["speed-vs-accuracy.svg", "cpu-vs-nodes.svg"] {
        let svg = std::fs::read_to_string(out.join(chart)).expect(chart);
        assert!(svg.starts_with("<svg") && svg.contains("<circle"), "{chart} has no points");
    }
    let nodes = std::fs::read_to_string(out.join("bench-nodes.csv")).expect("bench-nodes.csv");
    assert_eq!(nodes.lines().count(), 4, "{nodes}");
    // Particles: every integrator at each step, the failure cases, the scale rows.
    let particles = std::fs::read_to_string(out.join("bench-particles.csv")).expect("bench-particles.csv");
    let prow = |case: &str, method: &str| -> Vec<String> {
        let line = particles
            .lines()
            .find(|l| l.starts_with(&format!("{case},{method},")))
            .unwrap_or_else(|| panic!("{case} {method}: {particles}"));
        line.split(',').map(str::to_string).collect()
    };
    assert_eq!(particles.lines().filter(|l| l.starts_with("integrator,")).count(), 8, "{particles}");
    let error = |dt_row: usize, method: &str| -> f64 {
        let rows: Vec<&str> = particles.lines().filter(|l| l.starts_with(&format!("integrator,{method},"))).collect();
        rows[dt_row].split(',').nth(6).unwrap().parse().unwrap()
    };
    assert!(error(1, "explicit-euler") > 10.0 * error(1, "rk4"), "RK4 beats Euler: {particles}");
    assert!(error(1, "explicit-euler") > 1.5 * error(0, "explicit-euler"), "first order: {particles}");
    assert_eq!(prow("tunnelling", "Swept")[6], "0", "{particles}");
    assert!(prow("tunnelling", "Discrete")[6].parse::<usize>().unwrap() > 100, "{particles}");
    assert!(prow("stiff-drag", "explicit-euler")[6].parse::<f64>().unwrap() > 1e6, "{particles}");
    assert!(prow("stiff-drag", "exact")[6].parse::<f64>().unwrap() < 0.2, "{particles}");
    let report = std::fs::read_to_string(out.join("bench.txt")).expect("bench.txt");
    assert!(report.contains("large mesh: 20000 triangles"), "the large-mesh row: {report}");
    // bench.json: the same run for programs (its variants; bench.csv adds the floor and the four
    // demo rows). Start-up, with the warm run's own account of
    // where its time went (its `capture --report`).
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("bench.json")).expect("bench.json")).expect("JSON");
    let names: Vec<&str> =
        json["variants"].as_array().expect("variants").iter().filter_map(|v| v["name"].as_str()).collect();
    assert!(names.contains(&"default (auto-LOD)") && names.len() + 5 == rows.len(), "{names:?}");
    let startup = &json["startup"][0];
    let ms = |key: &str| startup[key].as_f64().unwrap_or_else(|| panic!("no {key}: {startup}"));
    assert!(ms("warm_setup_ms") > 0.0 && ms("warm_pipelines_ms") >= 0.0, "{startup}");
    // The cold run starts with an empty driver shader cache, so it compiles what the warm runs
    // find cached (on lavapipe, Mesa's).
    let (cold, warm) = (ms("cold_ms"), ms("warm_ms"));
    assert!(cold > 1.5 * warm, "cold {cold} ms against warm {warm} ms: {startup}");
    // Under xvfb-run (CI) there is a display: the windowed frame is measured.
    if std::env::var_os("DISPLAY").is_some() {
        assert!(report.contains("demo in a real window (mailbox"), "the windowed row: {report}");
        assert!(report.contains("demo with 4096 particles in a real window: median frame"), "{report}");
    }
    let svg = std::fs::read_to_string(out.join("particles.svg")).expect("particles.svg");
    assert!(svg.contains("<circle"), "particles.svg has no points");
    check_mesh_rows(&out);
    check_pbr_rows(&out);
    check_light_rows(&out);
    check_shadow_rows(&out);
}

/// shadows.csv: the quick run's 1024² maps under both filters with 1 and 4 cascades, each timed
/// still and redrawn, beside the demo without shadows; four cascades sharpen the demo's
/// outlines; the chart drawn.
fn check_shadow_rows(out: &std::path::Path) {
    let csv = std::fs::read_to_string(out.join("shadows.csv")).expect("shadows.csv");
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4, "{csv}");
    let num = |r: &[&str], i: usize| -> f64 { r[i].parse().expect("a number") };
    for r in &rows {
        assert!(r[0] == "1024" && (3..6).all(|i| num(r, i) > 0.0), "timed: {csv}");
        assert!(num(r, 8) <= 2.0, "shadowed pixels: {csv}");
    }
    let outline = |filter: &str, cascades: &str| {
        rows.iter().find(|r| r[1] == filter && r[2] == cascades).map(|r| num(r, 6)).expect("row")
    };
    assert!(outline("pcf", "4") < outline("pcf", "1"), "cascades: {csv}");
    let svg = std::fs::read_to_string(out.join("shadows.svg")).expect("shadows.svg");
    assert!(svg.contains("<circle"), "shadows.svg has no points");
}

/// lights.csv: the quick run's counts (1, 64, 1024), both paths timed, the tiles listing fewer
/// lights than the scene has; the chart drawn.
fn check_light_rows(out: &std::path::Path) {
    let csv = std::fs::read_to_string(out.join("lights.csv")).expect("lights.csv");
    let counts: Vec<&str> = csv.lines().skip(1).filter_map(|l| l.split(',').next()).collect();
    assert_eq!(counts, ["1", "64", "1024"], "{csv}");
    for line in csv.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().expect("a number")).collect();
        assert!(v[1] > 0.0 && v[4] > 0.0 && v[5] > 0.0, "timed: {csv}");
        assert!(v[7] >= 1.0 && (v[0] < 64.0 || v[7] < v[0] / 2.0), "lights a tile lists: {csv}");
        assert!(v[6] >= 1.0 && v[6] <= v[7], "lights a cluster lists: {csv}");
    }
    let svg = std::fs::read_to_string(out.join("lights.svg")).expect("lights.svg");
    assert!(svg.contains("<circle"), "lights.svg has no points");
}

/// pbr.csv: every specular AA × energy compensation variant, measured; the subpixel lobe's
/// error on the sub-pixel highlights below the point-sampled lobe's (the bench's own run of
/// tests/pbr.rs's case), and the chart drawn.
fn check_pbr_rows(out: &std::path::Path) {
    let csv = std::fs::read_to_string(out.join("pbr.csv")).expect("pbr.csv");
    assert_eq!(csv.lines().count(), 7, "six variants: {csv}");
    let row = |aa: &str| -> Vec<f64> {
        let line = csv.lines().find(|l| l.starts_with(&format!("{aa},true,"))).unwrap_or_else(|| panic!("{aa}: {csv}"));
        line.split(',').skip(2).map(|v| v.parse().expect("a number")).collect()
    };
    let (subpixel, off) = (row("subpixel"), row("off"));
    assert!(subpixel[0] > 0.0 && subpixel[1] > 0.0, "timed: {csv}");
    assert!(subpixel[5] < off[5], "the aliasing case's error: {csv}");
    let svg = std::fs::read_to_string(out.join("pbr.svg")).expect("pbr.svg");
    assert!(svg.contains("<circle"), "pbr.svg has no points");
}

/// meshes.csv: every anti-aliasing method for each model of the quick run, the default's edge
/// error below one sample's and within the mesh bound, every GPU time measured.
fn check_mesh_rows(out: &std::path::Path) {
    let csv = std::fs::read_to_string(out.join("meshes.csv")).expect("meshes.csv");
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let edge = |model: &str, aa: &str| -> f64 {
        let row = rows.iter().find(|r| r[0] == model && r[1] == aa).unwrap_or_else(|| panic!("no {model} {aa}: {csv}"));
        assert!(row[6].parse::<f64>().unwrap() > 0.0, "{model} {aa}: no GPU time: {csv}");
        row[3].parse().unwrap()
    };
    for model in ["demo", "teapot"] {
        for aa in ["msaa", "ssaa", "fxaa"] {
            edge(model, aa);
        }
        assert!(edge(model, "analytic") <= 2.0 && edge(model, "analytic") < edge(model, "off"), "{csv}");
    }
    let svg = std::fs::read_to_string(out.join("meshes.svg")).expect("meshes.svg");
    assert_eq!(svg.matches("<circle").count(), rows.len(), "a point per row: {svg}");
}

/// `--only meshes`: that section alone, its files rewritten, nothing else written.
#[test]
fn one_section_runs_alone() {
    if !common::validation_available() {
        return;
    }
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("bench-only-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = Command::new(env!("CARGO_BIN_EXE_illum"))
        .args(["bench", "--quick", "--validation", "--only", "meshes", "--out"])
        .arg(&out)
        .output()
        .expect("run bench");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "bench failed:\n{stdout}\n{}", String::from_utf8_lossy(&run.stderr));
    assert!(stdout.contains("meshes (wood and lines off"), "{stdout}");
    check_mesh_rows(&out);
    let mut written: Vec<String> =
        std::fs::read_dir(&out).expect("out").map(|e| e.expect("entry").file_name().to_string_lossy().into()).collect();
    written.sort();
    assert_eq!(written, ["meshes.csv", "meshes.svg"], "only the section's files");
}

/// The chart of the committed bench run (assets/bench/bench.csv, real measurements): every
/// variant is named, both axes carry tick labels, and no two labels overlap.
#[test]
fn the_committed_runs_chart_reads_at_a_glance() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let csv = std::fs::read_to_string(root.join("assets/bench/bench.csv")).expect("bench.csv");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (gpu, edge, image, family) =
        (column("gpu_ms_median"), column("edge_mean_255"), column("image_mean_255"), column("family"));
    let points: Vec<illum::bench::chart::Point> = csv
        .lines()
        .skip(1)
        .map(|line| line.split(',').collect::<Vec<_>>())
        // A name with a comma in it shifted its row in runs before names were made comma-free.
        .filter(|f| f.len() == header.len())
        .filter(|f| f[edge].parse::<f64>().is_ok() || f[image].parse::<f64>().is_ok())
        .map(|f| illum::bench::chart::Point {
            label: f[0].to_string(),
            ms: f[gpu].parse().unwrap_or(0.0),
            error: f[edge].parse().unwrap_or(0.0),
            highlight: f[family] == "default",
        })
        .collect();
    assert!(points.len() > 20, "{} rows with an error", points.len());
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("committed-speed-vs-accuracy.svg");
    illum::bench::chart::speed_vs_accuracy(&out, "the committed bench run", &points).expect("chart");
    let svg = std::fs::read_to_string(&out).expect("svg");
    let boxes = illum::bench::chart::text_boxes(&svg);
    for p in &points {
        assert!(boxes.iter().any(|b| b.4.starts_with(&p.label)), "{} has no label", p.label);
    }
    let numbers = boxes.iter().filter(|b| b.4.parse::<f64>().is_ok());
    let (left, bottom) = numbers.fold((0, 0), |(l, b), t| (l + (t.2 < 100.0) as usize, b + (t.1 > 560.0) as usize));
    assert!(left >= 3 && bottom >= 3, "tick labels: {left} on the error axis, {bottom} on the time axis");
    let overlaps = illum::bench::chart::overlapping(&boxes);
    assert!(overlaps.is_empty(), "overlapping labels: {overlaps:?}");
}
