//! The bench's shadow rows: map size × filter × cascades on the demo, timed at the bench's size
//! in interleaved rounds beside the demo without shadows — a still frame (its maps drawn once
//! and kept) and a frame whose caster moved (every layer redrawn) — and measured at [`ACCURACY_SIZE`]
//! against the reference's visibility rays (`accuracy::shadows`) on the demo and the cube on a
//! floor: the outline's error against the pixel-integrated truth, the shadowed pixels' against
//! the centre-sampled one, and the lit pixels the maps darken. Writes shadows.csv and
//! shadows.svg.

use super::chart;
use crate::accuracy::shadows::measure as shadow_accuracy;
use crate::common::settings::RenderSettings;
use crate::common::shadows::{ShadowFilter, ShadowMode, ShadowParams};
use crate::render::headless::Headless;
use crate::scene::{demo, shadow_scenes, Scene};
use crate::stats::Summary;
use anyhow::Result;
use ash::vk;
use std::fmt::Write as _;
use std::path::Path;

/// Where the accuracy is measured (tests/shadows.rs's size).
pub const ACCURACY_SIZE: vk::Extent2D = vk::Extent2D { width: 384, height: 216 };
/// Sub-samples per pixel axis of the outline's truth.
const TRUTH_SAMPLES: u32 = 8;

pub struct ShadowRow {
    pub params: ShadowParams,
    pub demo_gpu: Summary,
    /// The same frame with a caster moved since the last: every layer drawn again.
    pub redrawn_gpu: Summary,
    /// Outline mean error (/255) on the demo and on the cube scene.
    pub outline: [f64; 2],
    /// Shadowed pixels off the outline, p99 (/255), worst of the two scenes.
    pub shadowed_p99: f64,
    /// Lit pixels darkened beyond 4/255, of both scenes.
    pub acne: usize,
}

impl ShadowRow {
    pub fn name(&self) -> String {
        let p = &self.params;
        format!(
            "{} px, {}, {} cascade{}",
            p.map_size,
            p.filter.name(),
            p.cascades,
            if p.cascades == 1 { "" } else { "s" }
        )
    }
}

fn variants(quick: bool) -> Vec<ShadowParams> {
    let sizes: &[u32] = if quick { &[1024] } else { &[1024, 2048, 4096] };
    let mut all = Vec::new();
    for &map_size in sizes {
        for filter in ShadowFilter::ALL {
            for cascades in [1, crate::common::shadows::MAX_CASCADES] {
                all.push(ShadowParams { mode: ShadowMode::Auto, filter, map_size, cascades });
            }
        }
    }
    all
}

fn settings(shadows: ShadowParams) -> RenderSettings {
    RenderSettings { shadows, particle_time: None, contours: Some(false), ..RenderSettings::default() }
}

/// Measures every variant with `timing` (the bench's size) and a headless renderer at
/// [`ACCURACY_SIZE`] made here; writes the CSV and chart into `out` and returns the report.
pub fn measure(
    (timing, extent): (&mut Headless, vk::Extent2D),
    out: &Path,
    (validation, device): (bool, Option<String>),
    (frames, warmup): (usize, usize),
    quick: bool,
) -> Result<String> {
    let all = variants(quick);
    let off = ShadowParams { mode: ShadowMode::Off, ..Default::default() };
    let timed: Vec<RenderSettings> = std::iter::once(off).chain(all.iter().copied()).map(settings).collect();
    let mut scene = demo::demo()?;
    let summaries = super::interleaved_gpu(timing, &mut scene, &timed, (frames, warmup))?;
    let redrawn = redrawn_gpu(timing, &mut scene, &timed[1..], frames)?;
    let mut accuracy = Headless::new(ACCURACY_SIZE, validation, device)?;
    let mut contact = shadow_scenes::contact(None);
    let mut rows = Vec::new();
    for ((params, demo_gpu), redrawn_gpu) in all.iter().zip(&summaries[1..]).zip(redrawn) {
        let s = settings(*params);
        let a = shadow_accuracy(&mut accuracy, &mut scene, &s, TRUTH_SAMPLES)?;
        let b = shadow_accuracy(&mut accuracy, &mut contact, &s, TRUTH_SAMPLES)?;
        rows.push(ShadowRow {
            params: *params,
            demo_gpu: *demo_gpu,
            redrawn_gpu,
            outline: [a.edge.mean, b.edge.mean],
            shadowed_p99: a.shadowed.p99.max(b.shadowed.p99),
            acne: a.wrongly_shadowed + b.wrongly_shadowed,
        });
    }
    let n = accuracy.validation_messages() + timing.validation_messages();
    anyhow::ensure!(n == 0, "{n} validation messages in the shadow rows");
    write_outputs(out, &rows, summaries[0].median, extent)?;
    Ok(report(&rows, summaries[0].median, extent))
}

/// The GPU time of frames whose caster (the demo's red ball) moves by a micrometre each
/// frame, so that every shadow map layer is drawn again, per settings in `settings`, in
/// interleaved rounds; the ball is put back after.
fn redrawn_gpu(
    h: &mut Headless,
    scene: &mut Scene,
    settings: &[RenderSettings],
    frames: usize,
) -> Result<Vec<Summary>> {
    let ball = scene.nodes.iter().position(|n| n.name == "red ball").ok_or_else(|| anyhow::anyhow!("no red ball"))?;
    let at = *scene.nodes[ball].local();
    let per_round = frames.div_ceil(super::ROUNDS).max(1);
    let mut timed: Vec<Vec<f64>> = vec![Vec::new(); settings.len()];
    for _ in 0..super::ROUNDS {
        for (s, t) in settings.iter().zip(&mut timed) {
            for k in 0..=per_round {
                let mut moved = at;
                moved.translation.y += 1e-6 * (1 + k % 2) as f64;
                scene.set_local(ball, moved);
                scene.update_world();
                let (_, reports) = h.capture(scene, s, 1)?;
                // The first frame of a settings makes its maps (and on a CPU driver compiles).
                if k > 0 {
                    t.extend(reports.iter().filter_map(|r| r.gpu.map(|g| g.total_ms)));
                }
            }
        }
    }
    scene.set_local(ball, at);
    scene.update_world();
    Ok(timed.iter().map(|t| Summary::of(t)).collect())
}

fn write_outputs(out: &Path, rows: &[ShadowRow], off_ms: f64, timed: vk::Extent2D) -> Result<()> {
    let mut csv = String::from(
        "map_size,filter,cascades,demo_gpu_median_ms,redrawn_gpu_median_ms,no_shadows_gpu_median_ms,demo_outline_mean_255,contact_outline_mean_255,shadowed_p99_255,acne_px\n",
    );
    for r in rows {
        let p = &r.params;
        let _ = writeln!(
            csv,
            "{},{},{},{:.3},{:.3},{off_ms:.3},{:.4},{:.4},{:.1},{}",
            p.map_size,
            p.filter.name(),
            p.cascades,
            r.demo_gpu.median,
            r.redrawn_gpu.median,
            r.outline[0],
            r.outline[1],
            r.shadowed_p99,
            r.acne
        );
    }
    crate::files::write_file(&out.join("shadows.csv"), csv.as_bytes()).map_err(anyhow::Error::msg)?;
    let points: Vec<chart::Point> = rows
        .iter()
        .map(|r| chart::Point {
            label: r.name(),
            ms: r.demo_gpu.median,
            error: r.outline[0],
            highlight: r.params == ShadowParams::default(),
        })
        .collect();
    let title = "Shadows: the demo's shadow outlines' error against its GPU time, per map size, filter and cascades";
    let x = format!("the demo with shadows, GPU time per frame at {}x{}, median (ms, log)", timed.width, timed.height);
    let y = format!(
        "outline pixels at {}x{}: mean error vs the {TRUTH_SAMPLES}x{TRUTH_SAMPLES} integrated visibility-ray truth (/255, log)",
        ACCURACY_SIZE.width, ACCURACY_SIZE.height
    );
    chart::speed_vs_accuracy_axes(&out.join("shadows.svg"), title, &points, (&x, &y), false).map_err(anyhow::Error::msg)
}

fn report(rows: &[ShadowRow], off_ms: f64, timed: vk::Extent2D) -> String {
    let mut text = format!(
        "shadows (outline and shadowed pixels at {}x{} against the reference's visibility rays, the outline against \
         the {TRUTH_SAMPLES}x{TRUTH_SAMPLES} integrated truth; the demo's GPU time at {}x{}, {off_ms:.2} ms without \
         shadows; still: the maps drawn once and kept, redrawn: a caster moved every frame; shadows.csv, shadows.svg):\n",
        ACCURACY_SIZE.width, ACCURACY_SIZE.height, timed.width, timed.height
    );
    let _ = writeln!(
        text,
        "    {:<32} {:>13} {:>15} {:>12} {:>6} {:>16} {:>16}",
        "variant", "demo outline", "contact outline", "shadowed p99", "acne", "still ms", "redrawn ms"
    );
    for r in rows {
        let _ = writeln!(
            text,
            "    {:<32} {:>13.3} {:>15.3} {:>12.0} {:>6} {:>9.2} ({:.2}x) {:>9.2} ({:.2}x)",
            r.name(),
            r.outline[0],
            r.outline[1],
            r.shadowed_p99,
            r.acne,
            r.demo_gpu.median,
            r.demo_gpu.median / off_ms,
            r.redrawn_gpu.median,
            r.redrawn_gpu.median / off_ms
        );
    }
    text
}
