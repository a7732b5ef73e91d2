//! The bench's line rows: Gooch's default view of the demo, fandisk and two scans (the
//! Stanford bunny; Nefertiti's bust, Z-up) with each contour method — object-space lines (the
//! default), the depth-normal detector, the absolute-depth baseline — judged on their line
//! pixels against the lines' own truth (`accuracy::line_truth`: the frame at [`FACTOR`]× the
//! size with lines as many times wider, one sample, box-filtered in linear light): mean and p99
//! over the pixels a line reaches there. Accuracy at [`ACCURACY_SIZE`], GPU time at the
//! bench's size beside the same view without lines, interleaved in rounds. Writes lines.csv and
//! lines.svg.

use super::chart;
use crate::accuracy::{line_error, line_truth};
use crate::common::settings::{ContourDetector, Model, RenderSettings};
use crate::render::headless::Headless;
use crate::scene::staging::{load_with, ObjOptions};
use crate::scene::up::Up;
use crate::scene::Scene;
use crate::stats::Summary;
use anyhow::Result;
use ash::vk;
use std::fmt::Write as _;
use std::path::Path;

/// Where accuracy is measured (tests/lines.rs's size).
pub const ACCURACY_SIZE: vk::Extent2D = vk::Extent2D { width: 384, height: 216 };
/// The truth's scale: pixels and line width.
pub const FACTOR: u32 = 8;

/// The scenes, by name and up axis: "demo" is the built-in scene; the rest are
/// `tests/models/<name>.obj`.
const MODELS: [(&str, Up); 4] = [("demo", Up::Y), ("fandisk", Up::Y), ("stanford-bunny", Up::Y), ("nefertiti", Up::Z)];

/// The methods, in the order they are measured; `None`: no lines (the time they add to).
const METHODS: [Option<ContourDetector>; 4] =
    [None, Some(ContourDetector::Geometry), Some(ContourDetector::DepthNormal), Some(ContourDetector::AbsoluteDepth)];

/// One scene under one contour method.
pub struct LineRow {
    pub model: &'static str,
    pub method: ContourDetector,
    pub line_pixels: usize,
    pub mean: f64,
    pub p99: f64,
    pub gpu: Summary,
    /// The same view without lines.
    pub gpu_without: Summary,
}

fn settings(method: Option<ContourDetector>) -> RenderSettings {
    let mut s = RenderSettings { model: Model::Gooch, contours: Some(method.is_some()), ..RenderSettings::default() };
    s.contour.detector = method.unwrap_or_default();
    s
}

fn load(model: &str, up: Up) -> Result<Scene> {
    Ok(match model {
        "demo" => crate::scene::demo::demo()?,
        name => {
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models").join(format!("{name}.obj"));
            load_with(Some(&path), ObjOptions { up, ..Default::default() })?
        }
    })
}

/// The method's name in the CSV and on the chart.
pub fn method_name(method: ContourDetector) -> &'static str {
    match method {
        ContourDetector::Geometry => "geometry",
        ContourDetector::DepthNormal => "depth-normal",
        ContourDetector::AbsoluteDepth => "absolute-depth",
    }
}

/// Measures every scene (`quick`: the first two, at a quarter of the frames) with `timing`
/// (the bench's size) and headless renderers of [`ACCURACY_SIZE`] and [`FACTOR`] times it,
/// made here one after the other; writes the CSV and chart into `out` and returns the
/// report's lines.
pub fn measure(
    (timing, extent): (&mut Headless, vk::Extent2D),
    out: &Path,
    (validation, device): (bool, Option<String>),
    frames: usize,
    warmup: usize,
    quick: bool,
) -> Result<String> {
    let models = if quick { &MODELS[..2] } else { &MODELS[..] };
    let per_round = frames.div_ceil(super::ROUNDS).max(1);
    let mut timed: Vec<Vec<Vec<f64>>> = vec![vec![Vec::new(); METHODS.len()]; models.len()];
    let mut images = Vec::new();
    let mut small = Headless::new(ACCURACY_SIZE, validation, device.clone())?;
    for (m, &(model, up)) in models.iter().enumerate() {
        let mut scene = load(model, up)?;
        for _ in 0..super::ROUNDS {
            for (i, &method) in METHODS.iter().enumerate() {
                let (_, reports) = timing.capture(&mut scene, &settings(method), (warmup + per_round) as u32)?;
                let gpu = reports[warmup.min(reports.len() - 1)..].iter().filter_map(|r| r.gpu.map(|g| g.total_ms));
                timed[m][i].extend(gpu);
            }
        }
        // Judged as loaded, as the truth below renders it (timing drew it at another size).
        let mut scene = load(model, up)?;
        let frames: Vec<_> = METHODS[1..]
            .iter()
            .map(|&method| small.capture(&mut scene, &settings(method), 1).map(|c| c.0))
            .collect::<Result<_, _>>()?;
        images.push(frames);
    }
    let n = small.validation_messages();
    drop(small);
    let size = vk::Extent2D { width: ACCURACY_SIZE.width * FACTOR, height: ACCURACY_SIZE.height * FACTOR };
    let mut big = Headless::new(size, validation, device)?;
    let mut rows = Vec::new();
    for (m, &(model, up)) in models.iter().enumerate() {
        let mut scene = load(model, up)?;
        for (i, &method) in METHODS.iter().enumerate().skip(1) {
            let Some(method) = method else { continue };
            let truth = line_truth(&mut big, &mut scene, &settings(Some(method)), FACTOR)?;
            let e = line_error(&images[m][i - 1], &truth);
            rows.push(LineRow {
                model,
                method,
                line_pixels: e.pixels,
                mean: e.mean,
                p99: e.p99,
                gpu: Summary::of(&timed[m][i]),
                gpu_without: Summary::of(&timed[m][0]),
            });
        }
    }
    let n = n + big.validation_messages() + timing.validation_messages();
    anyhow::ensure!(n == 0, "{n} validation messages in the line rows");
    write_outputs(out, &rows, extent)?;
    Ok(report(&rows, extent))
}

fn write_outputs(out: &Path, rows: &[LineRow], timed: vk::Extent2D) -> Result<()> {
    let mut csv =
        String::from("model,method,line_pixels,line_mean_255,line_p99_255,gpu_median_ms,gpu_without_lines_ms\n");
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{:.3},{:.0},{:.3},{:.3}",
            r.model,
            method_name(r.method),
            r.line_pixels,
            r.mean,
            r.p99,
            r.gpu.median,
            r.gpu_without.median
        );
    }
    crate::files::write_file(&out.join("lines.csv"), csv.as_bytes()).map_err(anyhow::Error::msg)?;
    let points: Vec<chart::Point> = rows
        .iter()
        .map(|r| chart::Point {
            label: format!("{} {}", r.model, method_name(r.method)),
            ms: r.gpu.median,
            error: r.mean,
            highlight: r.method == ContourDetector::default(),
        })
        .collect();
    let title = "Contour lines: line-pixel error against GPU time, per scene and method (Gooch)";
    let x = format!("GPU time per frame at {}x{}, median (ms, log)", timed.width, timed.height);
    let y = format!(
        "line-pixel mean error vs the lines' {FACTOR}x truth at {}x{} (/255, log)",
        ACCURACY_SIZE.width, ACCURACY_SIZE.height
    );
    chart::speed_vs_accuracy_axes(&out.join("lines.svg"), title, &points, (&x, &y), false).map_err(anyhow::Error::msg)
}

fn report(rows: &[LineRow], timed: vk::Extent2D) -> String {
    let mut text = format!(
        "contour lines (Gooch; line pixels at {}x{} against the lines' {FACTOR}x truth, GPU time at {}x{} \
         beside the view without lines; lines.csv, lines.svg):\n",
        ACCURACY_SIZE.width, ACCURACY_SIZE.height, timed.width, timed.height
    );
    let _ = writeln!(
        text,
        "    {:<16} {:<15} {:>9} {:>9} {:>6} {:>9} {:>12}",
        "model", "method", "line px", "mean", "p99", "GPU ms", "without ms"
    );
    for r in rows {
        let _ = writeln!(
            text,
            "    {:<16} {:<15} {:>9} {:>9.2} {:>6.0} {:>9.2} {:>12.2}",
            r.model,
            method_name(r.method),
            r.line_pixels,
            r.mean,
            r.p99,
            r.gpu.median,
            r.gpu_without.median
        );
    }
    text
}
