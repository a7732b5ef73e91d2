//! `illum bench`: speed against accuracy. Each method variant is timed (GPU timestamps:
//! median and spread over the measured frames after warm-up; CPU build + record time) and
//! compared with the f64 reference (mean, 99th percentile and max error, contour F1). Also:
//! the demo scene against a clear-and-copy floor, CPU cost against node count, start-up time.

pub mod chart;
pub mod floor;
pub mod stats;
pub mod variants;

use crate::app::cli::BenchArgs;
use crate::image::RgbaImage;
use crate::reference::compare::{self, Accuracy};
use crate::reference::raycast;
use crate::render::headless::Headless;
use crate::render::settings::{Model, RenderSettings};
use crate::render::FrameReport;
use crate::scene::demo;
use anyhow::{Context, Result};
use ash::vk;
use stats::Summary;
use std::fmt::Write as _;
use std::time::Instant;
use variants::Variant;

struct Row {
    variant: Variant,
    gpu: Summary,
    cpu: Summary,
    accuracy: Accuracy,
    silhouette_error_px: Option<f64>,
}

fn speed(reports: &[FrameReport], warmup: usize) -> (Summary, Summary) {
    let r = &reports[warmup.min(reports.len().saturating_sub(1))..];
    let gpu: Vec<f64> = r.iter().filter_map(|r| r.gpu.map(|g| g.total_ms)).collect();
    let cpu: Vec<f64> = r.iter().map(|r| r.cpu_build_ms + r.cpu_record_ms).collect();
    (Summary::of(&gpu), Summary::of(&cpu))
}

/// Nearest-neighbour upscale to `w`×`h` (render-scale variants are compared at output size).
fn upscale(img: &RgbaImage, w: u32, h: u32) -> RgbaImage {
    let mut out = RgbaImage::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let sx = ((x as f64 + 0.5) * img.width as f64 / w as f64) as u32;
            let sy = ((y as f64 + 0.5) * img.height as f64 / h as f64) as u32;
            out.set(x, y, img.pixel(sx.min(img.width - 1), sy.min(img.height - 1)));
        }
    }
    out
}

/// Largest silhouette error (px) of the fixed tessellation `slices` over the scene's spheres.
fn silhouette_error(scene: &crate::scene::Scene, slices: u32, height: f64) -> f64 {
    let (camera, _) = scene.camera.sanitized();
    scene
        .nodes
        .iter()
        .filter_map(|n| match n.shape {
            Some(crate::scene::Shape::Sphere { radius, .. }) => {
                let rho = crate::render::frame_data::sphere_radius_px(&n.world(), radius, &camera, height);
                Some(rho * (1.0 - (std::f64::consts::PI / slices as f64).cos()))
            }
            _ => None,
        })
        .fold(0.0, f64::max)
}

pub fn run(args: &BenchArgs) -> Result<()> {
    let started = Instant::now();
    let (width, height) = if args.quick { (320, 180) } else { (args.size.width, args.size.height) };
    let extent = vk::Extent2D { width, height };
    let frames = if args.quick { 6 } else { args.frames.max(50) as usize };
    let warmup = if args.quick { 2 } else { 5 };
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let all = variants::all(args.quick);
    let node_counts: &[usize] = if args.quick { &[1, 100, 1000] } else { &[1, 10, 100, 1000, 3000, 10_000] };
    let steps = all.len() as u64 + node_counts.len() as u64 + 5;
    let bar = indicatif::ProgressBar::new(steps);
    bar.set_style(indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {msg} [{elapsed}]").unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()));

    let mut headless = Headless::new(extent, args.gpu.validation, args.gpu.device.clone())?;
    let device_name = headless.device.name.clone();
    bar.set_message("floor");
    let floor = floor::measure(&headless.device, extent, frames)?;
    bar.inc(1);

    // Variants on the analytic scene (exact reference).
    let mut rows = Vec::new();
    let base_scene = demo::analytic_auto();
    for variant in &all {
        bar.set_message(variant.name.clone());
        let mut scene = base_scene.clone();
        let truth = variants::truth(&variant.settings);
        let (gpu, cpu, accuracy) = if variant.scale == 1.0 {
            let (_, reports) = headless.capture(&mut scene, &variant.settings, (warmup + frames) as u32)?;
            let (gpu, cpu) = speed(&reports, warmup);
            let (accuracy, _, _) = compare::evaluate_against(&mut headless, &mut scene, &variant.settings, &truth)?;
            (gpu, cpu, accuracy)
        } else {
            let small = vk::Extent2D { width: ((width as f64 * variant.scale) as u32).max(1), height: ((height as f64 * variant.scale) as u32).max(1) };
            let mut scaled = Headless::new(small, args.gpu.validation, args.gpu.device.clone())?;
            let (_, reports) = scaled.capture(&mut scene, &variant.settings, (warmup + frames) as u32)?;
            let (gpu, cpu) = speed(&reports, warmup);
            let (on, _) = scaled.capture(&mut scene, &variant.settings, 1)?;
            let off_settings = RenderSettings { contours: Some(false), ..variant.settings.clone() };
            let (off, _) = scaled.capture(&mut scene, &off_settings, 1)?;
            let reference = raycast::render(&scene, &truth, extent);
            let accuracy = compare::compare(&upscale(&on, width, height), Some(&upscale(&off, width, height)), &reference, &variant.settings);
            check_validation(&scaled)?;
            (gpu, cpu, accuracy)
        };
        let silhouette_error_px = variant.fixed_slices.map(|n| silhouette_error(&scene, n, height as f64));
        rows.push(Row { variant: variant.clone(), gpu, cpu, accuracy, silhouette_error_px });
        bar.inc(1);
    }

    // The demo scene: speed per model and the comparison view, against the floor.
    let mut demo_rows = Vec::new();
    let mut demo_scene = demo::demo().map_err(anyhow::Error::msg)?;
    for (name, settings) in [
        ("demo, Blinn-Phong (default)", RenderSettings::default()),
        ("demo, Gooch + contours", RenderSettings { model: Model::Gooch, ..RenderSettings::default() }),
        ("demo, side by side", RenderSettings { compare: true, ..RenderSettings::default() }),
    ] {
        bar.set_message(name);
        let (_, reports) = headless.capture(&mut demo_scene, &settings, (warmup + frames) as u32)?;
        let (gpu, cpu) = speed(&reports, warmup);
        demo_rows.push((name, gpu, cpu));
        bar.inc(1);
    }

    // CPU cost against node count.
    let mut scaling = Vec::new();
    for &n in node_counts {
        bar.set_message(format!("{n} nodes"));
        let mut scene = demo::grid(n);
        let (_, reports) = headless.capture(&mut scene, &RenderSettings::default(), (warmup + frames.min(20)) as u32)?;
        let r = &reports[warmup..];
        let build = Summary::of(&r.iter().map(|r| r.cpu_build_ms).collect::<Vec<_>>());
        let record = Summary::of(&r.iter().map(|r| r.cpu_record_ms).collect::<Vec<_>>());
        let gpu = Summary::of(&r.iter().filter_map(|r| r.gpu.map(|g| g.total_ms)).collect::<Vec<_>>());
        scaling.push((n, build, record, gpu));
        bar.inc(1);
    }
    let bytes_per_pixel = headless.renderer.attachment_bytes_per_pixel() + 4;
    check_validation(&headless)?;
    drop(headless);

    // Process start to first frame: a fresh `illum capture` of one frame.
    bar.set_message("start-up");
    let startup_ms = startup_time(width, height);
    bar.inc(1);
    bar.finish_and_clear();

    let report = write_outputs(args, &device_name, extent, &floor, &rows, &demo_rows, &scaling, bytes_per_pixel, startup_ms)?;
    print!("{report}");
    println!("bench finished in {:.0} s", started.elapsed().as_secs_f64());
    Ok(())
}

fn check_validation(h: &Headless) -> Result<()> {
    let n = h.validation_messages();
    anyhow::ensure!(n == 0, "{n} validation messages during the bench");
    Ok(())
}

fn startup_time(width: u32, height: u32) -> Option<f64> {
    let exe = std::env::current_exe().ok()?;
    let out = std::env::temp_dir().join(format!("illum-startup-{}.png", std::process::id()));
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        let status = std::process::Command::new(&exe)
            .args(["capture", "--frames", "1", "--size", &format!("{width}x{height}"), "--out"])
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .ok()?;
        if !status.success() {
            return None;
        }
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
    }
    let _ = std::fs::remove_file(out);
    Some(best)
}

#[allow(clippy::too_many_arguments)]
fn write_outputs(
    args: &BenchArgs,
    device: &str,
    extent: vk::Extent2D,
    floor: &Summary,
    rows: &[Row],
    demo_rows: &[(&str, Summary, Summary)],
    scaling: &[(usize, Summary, Summary, Summary)],
    bytes_per_pixel: u64,
    startup_ms: Option<f64>,
) -> Result<String> {
    let mut csv = String::from("variant,family,gpu_ms_median,gpu_ms_p10,gpu_ms_p90,cpu_ms_median,ratio_to_floor,mean_error_255,p99_error_255,max_error_255,contour_f1,interior_px,silhouette_error_px\n");
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{:.4},{:.4},{:.4},{:.4},{:.3},{:.4},{:.0},{:.0},{:.4},{},{}",
            r.variant.name, r.variant.family, r.gpu.median, r.gpu.p10, r.gpu.p90, r.cpu.median, r.gpu.median / floor.median, r.accuracy.colour.mean,
            r.accuracy.colour.p99, r.accuracy.colour.max, r.accuracy.contour_f1, r.accuracy.colour.pixels,
            r.silhouette_error_px.map(|e| format!("{e:.3}")).unwrap_or_default()
        );
    }
    for (name, gpu, cpu) in demo_rows {
        let _ = writeln!(csv, "{name},demo,{:.4},{:.4},{:.4},{:.4},{:.3},,,,,,", gpu.median, gpu.p10, gpu.p90, cpu.median, gpu.median / floor.median);
    }
    let _ = writeln!(csv, "clear-and-copy floor,floor,{:.4},{:.4},{:.4},,1.000,,,,,,", floor.median, floor.p10, floor.p90);
    let csv_path = args.out.join("bench.csv");
    std::fs::write(&csv_path, csv).with_context(|| csv_path.display().to_string())?;

    let mut nodes_csv = String::from("nodes,cpu_build_ms,cpu_record_ms,us_per_node,gpu_ms\n");
    for (n, b, r, g) in scaling {
        let _ = writeln!(nodes_csv, "{n},{:.4},{:.4},{:.4},{:.4}", b.median, r.median, (b.median + r.median) * 1e3 / *n as f64, g.median);
    }
    let nodes_csv_path = args.out.join("bench-nodes.csv");
    std::fs::write(&nodes_csv_path, nodes_csv).with_context(|| nodes_csv_path.display().to_string())?;

    let points: Vec<chart::Point> = rows
        .iter()
        .map(|r| chart::Point { label: r.variant.name.clone(), ms: r.gpu.median, error: r.accuracy.colour.mean, highlight: r.variant.family == "default" })
        .collect();
    let chart_path = args.out.join("speed-vs-accuracy.svg");
    let title = format!("illum on {device}, {}x{}: error against frame time (red: default, auto-LOD)", extent.width, extent.height);
    chart::speed_vs_accuracy(&chart_path, &title, &points).map_err(anyhow::Error::msg)?;
    let nodes_chart = args.out.join("cpu-vs-nodes.svg");
    let chart_rows: Vec<(usize, f64, f64)> = scaling.iter().map(|(n, b, r, _)| (*n, b.median, r.median)).collect();
    chart::cost_vs_nodes(&nodes_chart, &chart_rows).map_err(anyhow::Error::msg)?;

    let mut text = String::new();
    let _ = writeln!(text, "device: {device}; {}x{}; floor (clear + copy) {:.2} ms median", extent.width, extent.height, floor.median);
    let _ = writeln!(text, "{:<28} {:>9} {:>15} {:>8} {:>7} {:>9} {:>6} {:>6}", "variant", "GPU ms", "(p10..p90)", "CPU ms", "xfloor", "mean/255", "p99", "F1");
    for r in rows {
        let _ = writeln!(
            text,
            "{:<28} {:>9.2} {:>15} {:>8.3} {:>7.2} {:>9.3} {:>6.0} {:>6.3}",
            r.variant.name, r.gpu.median, format!("({:.1}..{:.1})", r.gpu.p10, r.gpu.p90), r.cpu.median, r.gpu.median / floor.median,
            r.accuracy.colour.mean, r.accuracy.colour.p99, r.accuracy.contour_f1
        );
    }
    for (name, gpu, cpu) in demo_rows {
        let _ = writeln!(text, "{:<28} {:>9.2} {:>15} {:>8.3} {:>7.2}", name, gpu.median, format!("({:.1}..{:.1})", gpu.p10, gpu.p90), cpu.median, gpu.median / floor.median);
    }
    // Model no more than the scene needs: auto-LOD against the fixed tessellations.
    let auto = rows.iter().find(|r| r.variant.family == "default");
    let finest = rows.iter().filter(|r| r.variant.fixed_slices.is_some()).max_by_key(|r| r.variant.fixed_slices);
    let cheapest_ok = rows.iter().filter(|r| r.silhouette_error_px.is_some_and(|e| e <= 0.5)).min_by_key(|r| r.variant.fixed_slices);
    if let (Some(a), Some(f), Some(c)) = (auto, finest, cheapest_ok) {
        let _ = writeln!(
            text,
            "auto-LOD: mean error {:.4} vs finest ({}) {:.4} ({:+.1}%); GPU {:.2} ms vs cheapest within 0.5 px ({}) {:.2} ms",
            a.accuracy.colour.mean, f.variant.name, f.accuracy.colour.mean,
            (a.accuracy.colour.mean / f.accuracy.colour.mean.max(1e-12) - 1.0) * 100.0, a.gpu.median, c.variant.name, c.gpu.median
        );
    }
    for (n, b, r, _) in scaling {
        let _ = writeln!(text, "{n:>6} nodes: CPU build {:.3} ms + record {:.3} ms = {:.3} µs/node", b.median, r.median, (b.median + r.median) * 1e3 / *n as f64);
    }
    let _ = writeln!(text, "attachment memory: {bytes_per_pixel} bytes per pixel (G-buffer, HDR and output)");
    if let Some(ms) = startup_ms {
        let _ = writeln!(text, "process start to first frame written: {ms:.0} ms (best of 3)");
    }
    let _ = writeln!(text, "wrote {}\nwrote {}\nwrote {}\nwrote {}", csv_path.display(), nodes_csv_path.display(), chart_path.display(), nodes_chart.display());
    std::fs::write(args.out.join("bench.txt"), &text).with_context(|| "bench.txt".to_string())?;
    Ok(text)
}
