//! The bench's mesh rows: the demo and the real meshes of tests/models (teapot, cow, fandisk,
//! the scanned Stanford bunny) under every anti-aliasing method, wood and contour lines off:
//! edge-pixel mean and full-image p99 against the pixel-integrated truth, FLIP, and GPU time.
//! Accuracy is measured at [`ACCURACY_SIZE`] (the truth traces 8×8 rays a pixel through each
//! mesh's BVH), time at the bench's size, the methods of a model timed in interleaved rounds.
//! Writes meshes.csv and meshes.svg.

use super::chart;
use crate::accuracy::{image_error, measure as measure_accuracy};
use crate::common::settings::{Antialiasing, RenderSettings};
use crate::reference::integrated::SAMPLES_PER_AXIS;
use crate::render::headless::Headless;
use crate::scene::Scene;
use crate::stats::Summary;
use anyhow::Result;
use ash::vk;
use std::fmt::Write as _;
use std::path::Path;

/// Where accuracy is measured (tests/mesh_aa.rs's size).
pub const ACCURACY_SIZE: vk::Extent2D = vk::Extent2D { width: 384, height: 216 };

/// The models, by name: "demo" is the built-in scene; the rest are `tests/models/<name>.obj`.
pub const MODELS: [&str; 5] = ["demo", "teapot", "cow", "fandisk", "stanford-bunny"];

/// One model under one method.
pub struct MeshRow {
    pub model: &'static str,
    pub aa: Antialiasing,
    pub edge_pixels: usize,
    pub edge_mean: f64,
    pub p99: f64,
    pub flip: f64,
    pub gpu: Summary,
}

fn settings(aa: Antialiasing) -> RenderSettings {
    RenderSettings { aa, wood: false, contours: Some(false), particle_time: None, ..RenderSettings::default() }
}

fn load(model: &str) -> Result<Scene> {
    Ok(match model {
        "demo" => crate::scene::demo::demo()?,
        name => {
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models").join(format!("{name}.obj"));
            crate::scene::staging::load(Some(&path))?
        }
    })
}

/// Measures every model (`quick`: the first two, at a quarter of the frames) with `timing`
/// (the bench's size) and a headless renderer of [`ACCURACY_SIZE`] made here; writes the CSV
/// and chart into `out` and returns the report's lines.
pub fn measure(
    (timing, extent): (&mut Headless, vk::Extent2D),
    out: &Path,
    (validation, device): (bool, Option<String>),
    frames: usize,
    warmup: usize,
    quick: bool,
) -> Result<String> {
    let mut accuracy = Headless::new(ACCURACY_SIZE, validation, device)?;
    let models = if quick { &MODELS[..2] } else { &MODELS[..] };
    let rounds = super::ROUNDS;
    let per_round = frames.div_ceil(rounds).max(1);
    let mut rows = Vec::new();
    for &model in models {
        let mut scene = load(model)?;
        let mut timed: Vec<Vec<f64>> = vec![Vec::new(); Antialiasing::ALL.len()];
        for _ in 0..rounds {
            for (i, &aa) in Antialiasing::ALL.iter().enumerate() {
                let (_, reports) = timing.capture(&mut scene, &settings(aa), (warmup + per_round) as u32)?;
                timed[i]
                    .extend(reports[warmup.min(reports.len() - 1)..].iter().filter_map(|r| r.gpu.map(|g| g.total_ms)));
            }
        }
        let off = settings(Antialiasing::Off);
        let (_, _, _, truth) = measure_accuracy(&mut accuracy, &mut scene, &off, &off, Some(SAMPLES_PER_AXIS))?;
        let truth = truth.ok_or_else(|| anyhow::anyhow!("no integrated truth"))?;
        for (i, &aa) in Antialiasing::ALL.iter().enumerate() {
            let (_, image, _, _) = measure_accuracy(&mut accuracy, &mut scene, &settings(aa), &off, None)?;
            let e = image_error(&image, &truth);
            let gpu = Summary::of(&timed[i]);
            rows.push(MeshRow {
                model,
                aa,
                edge_pixels: e.edge.pixels,
                edge_mean: e.edge.mean,
                p99: e.all.p99,
                flip: e.flip_mean,
                gpu,
            });
        }
    }
    let n = accuracy.validation_messages() + timing.validation_messages();
    anyhow::ensure!(n == 0, "{n} validation messages in the mesh rows");
    write_outputs(out, &rows, extent)?;
    Ok(report(&rows, extent))
}

fn write_outputs(out: &Path, rows: &[MeshRow], timed: vk::Extent2D) -> Result<()> {
    let mut csv = String::from("model,aa,edge_pixels,edge_mean_255,p99_255,flip,gpu_median_ms,gpu_p10_ms,gpu_p90_ms\n");
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{:.4},{:.1},{:.5},{:.3},{:.3},{:.3}",
            r.model,
            r.aa.name(),
            r.edge_pixels,
            r.edge_mean,
            r.p99,
            r.flip,
            r.gpu.median,
            r.gpu.p10,
            r.gpu.p90
        );
    }
    crate::files::write_file(&out.join("meshes.csv"), csv.as_bytes()).map_err(anyhow::Error::msg)?;
    let points: Vec<chart::Point> = rows
        .iter()
        .map(|r| chart::Point {
            label: format!("{} {}", r.model, r.aa.name()),
            ms: r.gpu.median,
            error: r.edge_mean,
            highlight: r.aa == RenderSettings::default().aa,
        })
        .collect();
    let title = "Meshes: edge error against GPU time, per model and anti-aliasing method";
    let x = format!("GPU time per frame at {}x{}, median (ms, log)", timed.width, timed.height);
    let y = format!(
        "edge-pixel mean error vs the {SAMPLES_PER_AXIS}x{SAMPLES_PER_AXIS} integrated truth at {}x{} (/255, log)",
        ACCURACY_SIZE.width, ACCURACY_SIZE.height
    );
    chart::speed_vs_accuracy_axes(&out.join("meshes.svg"), title, &points, (&x, &y), false).map_err(anyhow::Error::msg)
}

fn report(rows: &[MeshRow], timed: vk::Extent2D) -> String {
    let mut text = format!(
        "meshes (wood and lines off; accuracy at {}x{} against the {SAMPLES_PER_AXIS}x{SAMPLES_PER_AXIS} integrated truth, \
         GPU time at {}x{}; meshes.csv, meshes.svg):\n",
        ACCURACY_SIZE.width, ACCURACY_SIZE.height, timed.width, timed.height
    );
    let _ = writeln!(
        text,
        "    {:<16} {:<9} {:>10} {:>9} {:>7} {:>10}",
        "model", "aa", "edge mean", "p99", "FLIP", "GPU ms"
    );
    for r in rows {
        let _ = writeln!(
            text,
            "    {:<16} {:<9} {:>10.3} {:>9.0} {:>7.4} {:>10.2}",
            r.model,
            r.aa.name(),
            r.edge_mean,
            r.p99,
            r.flip,
            r.gpu.median
        );
    }
    text
}
