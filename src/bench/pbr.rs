//! The bench's PBR rows: the physically based model's variants — specular anti-aliasing
//! (subpixel, widened, off) × energy compensation (on, off) — on the metallic × roughness
//! sphere grid (`demo::pbr_spheres`), timed at the bench's size in interleaved rounds with the
//! demo under the same variants, and measured at [`ACCURACY_SIZE`] against the integrated
//! truth of the exact BRDF (the variant's energy compensation, no specular AA); and specular
//! aliasing's case, 24 roughness-0.05 spheres at [`ALIASING_SIZE`] (`demo::pbr_glossy_spheres`):
//! the error beyond rounding over the pixels specular AA acts on. Writes pbr.csv and pbr.svg.

use super::chart;
use crate::accuracy::{changed_inside, excess_error, image_error};
use crate::common::settings::{Model, PbrParams, RenderSettings, SpecularAa};
use crate::reference::integrated::{self, SAMPLES_PER_AXIS};
use crate::render::headless::Headless;
use crate::scene::demo;
use crate::stats::Summary;
use anyhow::Result;
use ash::vk;
use std::fmt::Write as _;
use std::path::Path;

/// Where the grid's accuracy is measured (tests/pbr.rs's size).
pub const ACCURACY_SIZE: vk::Extent2D = vk::Extent2D { width: 384, height: 216 };
/// Where the glossy spheres' highlights are smaller than a pixel (tests/pbr.rs's size).
pub const ALIASING_SIZE: vk::Extent2D = vk::Extent2D { width: 160, height: 120 };
/// Sub-samples per pixel axis of the aliasing case's truth (its lobes are a thirtieth of a
/// pixel wide: the usual count does not resolve them).
const ALIASING_TRUTH_SAMPLES: u32 = 24;

/// One variant: its timings (grid and demo), its grid accuracy and its aliasing-case error.
pub struct PbrRow {
    pub params: PbrParams,
    pub grid_gpu: Summary,
    pub demo_gpu: Summary,
    pub edge_mean: f64,
    pub all_mean: f64,
    pub p99: f64,
    pub aliasing_error: f64,
}

impl PbrRow {
    pub fn name(&self) -> String {
        let compensation = if self.params.energy_compensation { "compensated" } else { "single-scattering" };
        format!("specular AA {}, {compensation}", self.params.specular_aa.name())
    }
}

/// Under the scene's lights alone: the rows measure the BRDF's specular anti-aliasing and
/// energy compensation, which an environment's light would blur into its own error.
fn settings(params: PbrParams) -> RenderSettings {
    RenderSettings {
        model: Model::Pbr,
        pbr: params,
        particle_time: None,
        environment: crate::common::environment::Environment::Off,
        ..RenderSettings::default()
    }
}

fn variants() -> Vec<PbrParams> {
    [true, false]
        .into_iter()
        .flat_map(|energy_compensation| {
            SpecularAa::ALL.map(|specular_aa| PbrParams { specular_aa, energy_compensation })
        })
        .collect()
}

/// Measures every variant with `timing` (the bench's size) and headless renderers of the
/// accuracy sizes made here; writes the CSV and chart into `out` and returns the report.
pub fn measure(
    (timing, extent): (&mut Headless, vk::Extent2D),
    out: &Path,
    (validation, device): (bool, Option<String>),
    frames: usize,
    warmup: usize,
) -> Result<String> {
    let mut grid = demo::pbr_spheres(false);
    let mut scene = demo::demo()?;
    let all: Vec<RenderSettings> = variants().into_iter().map(settings).collect();
    let grid_gpu = super::interleaved_gpu(timing, &mut grid, &all, (frames, warmup))?;
    let demo_gpu = super::interleaved_gpu(timing, &mut scene, &all, (frames, warmup))?;
    let mut accuracy = Headless::new(ACCURACY_SIZE, validation, device.clone())?;
    let mut aliasing = Headless::new(ALIASING_SIZE, validation, device)?;
    let mut glossy = demo::pbr_glossy_spheres(0.05);
    // The truths of the exact BRDF (no specular AA), with energy compensation and without.
    let truths: Vec<_> = [true, false]
        .into_iter()
        .map(|energy_compensation| {
            let exact = settings(PbrParams { specular_aa: SpecularAa::Off, energy_compensation });
            let grid_truth = integrated::render(&grid, &exact, ACCURACY_SIZE, SAMPLES_PER_AXIS);
            (
                energy_compensation,
                grid_truth,
                integrated::render(&glossy, &exact, ALIASING_SIZE, ALIASING_TRUTH_SAMPLES),
            )
        })
        .collect();
    let truth_of = |params: &PbrParams| truths.iter().find(|t| t.0 == params.energy_compensation).expect("both made");
    let mut frames_aliased = Vec::new();
    let mut rows = Vec::new();
    for ((params, grid_gpu), demo_gpu) in variants().into_iter().zip(grid_gpu).zip(demo_gpu) {
        let (image, _) = accuracy.capture(&mut grid, &settings(params), 1)?;
        let e = image_error(&image, &truth_of(&params).1);
        let (aliased, _) = aliasing.capture(&mut glossy, &settings(params), 1)?;
        frames_aliased.push(aliased);
        rows.push(PbrRow {
            params,
            grid_gpu,
            demo_gpu,
            edge_mean: e.edge.mean,
            all_mean: e.all.mean,
            p99: e.all.p99,
            aliasing_error: 0.0,
        });
    }
    // The aliasing case's pixels: inside silhouettes, where any two variants differ.
    let acted = changed_inside(&frames_aliased, &truths[0].2.edge);
    for (row, frame) in rows.iter_mut().zip(&frames_aliased) {
        row.aliasing_error = excess_error(frame, &truth_of(&row.params).2.image, &acted);
    }
    let n = accuracy.validation_messages() + aliasing.validation_messages() + timing.validation_messages();
    anyhow::ensure!(n == 0, "{n} validation messages in the PBR rows");
    write_outputs(out, &rows, extent)?;
    Ok(report(&rows, extent, acted.iter().filter(|&&a| a).count()))
}

fn write_outputs(out: &Path, rows: &[PbrRow], timed: vk::Extent2D) -> Result<()> {
    let mut csv = String::from(
        "specular_aa,energy_compensation,grid_gpu_median_ms,demo_gpu_median_ms,edge_mean_255,all_mean_255,p99_255,aliasing_error_255\n",
    );
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{:.3},{:.3},{:.4},{:.4},{:.1},{:.4}",
            r.params.specular_aa.name(),
            r.params.energy_compensation,
            r.grid_gpu.median,
            r.demo_gpu.median,
            r.edge_mean,
            r.all_mean,
            r.p99,
            r.aliasing_error
        );
    }
    crate::files::write_file(&out.join("pbr.csv"), csv.as_bytes()).map_err(anyhow::Error::msg)?;
    let points: Vec<chart::Point> = rows
        .iter()
        .map(|r| chart::Point {
            label: r.name(),
            ms: r.demo_gpu.median,
            error: r.aliasing_error,
            highlight: r.params == PbrParams::default(),
        })
        .collect();
    let title = "PBR: specular aliasing's error against the demo's GPU time, per variant";
    let x = format!("the demo under PBR, GPU time per frame at {}x{}, median (ms, log)", timed.width, timed.height);
    let y = format!(
        "roughness-0.05 spheres at {}x{}: error beyond rounding vs the {ALIASING_TRUTH_SAMPLES}x{ALIASING_TRUTH_SAMPLES} truth (/255, log)",
        ALIASING_SIZE.width, ALIASING_SIZE.height
    );
    chart::speed_vs_accuracy_axes(&out.join("pbr.svg"), title, &points, (&x, &y), false).map_err(anyhow::Error::msg)
}

fn report(rows: &[PbrRow], timed: vk::Extent2D, acted: usize) -> String {
    let mut text = format!(
        "PBR (the sphere grid's accuracy at {}x{} against the {SAMPLES_PER_AXIS}x{SAMPLES_PER_AXIS} integrated truth; \
         specular aliasing: roughness-0.05 spheres at {}x{}, error beyond rounding over the {acted} px specular AA acts on; \
         GPU time at {}x{}; pbr.csv, pbr.svg):\n",
        ACCURACY_SIZE.width, ACCURACY_SIZE.height, ALIASING_SIZE.width, ALIASING_SIZE.height, timed.width, timed.height
    );
    let _ = writeln!(
        text,
        "    {:<44} {:>10} {:>9} {:>6} {:>9} {:>9} {:>9}",
        "variant", "edge mean", "all mean", "p99", "aliasing", "grid ms", "demo ms"
    );
    let base = rows.iter().find(|r| r.params.specular_aa == SpecularAa::Off && r.params.energy_compensation);
    for r in rows {
        let ratio = base.map(|b| format!(" ({:.2}x)", r.demo_gpu.median / b.demo_gpu.median)).unwrap_or_default();
        let _ = writeln!(
            text,
            "    {:<44} {:>10.3} {:>9.3} {:>6.0} {:>9.3} {:>9.2} {:>9.2}{ratio}",
            r.name(),
            r.edge_mean,
            r.all_mean,
            r.p99,
            r.aliasing_error,
            r.grid_gpu.median,
            r.demo_gpu.median
        );
    }
    text
}
