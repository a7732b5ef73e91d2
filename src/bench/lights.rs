//! The bench's light rows: the frame time of `demo::many_lights` against its number of point
//! lights (1 … 1,024, each with a range), culled per cluster (the default: a tile's depth
//! slice), per tile alone, and not at all (every light on every pixel's list), at the bench's
//! size, the counts and the three paths in interleaved rounds. Writes lights.csv and
//! lights.svg.

use super::chart;
use crate::common::settings::{BenchOverrides, RenderSettings};
use crate::render::headless::Headless;
use crate::render::light_tiles::Culling;
use crate::scene::demo;
use crate::stats::Summary;
use anyhow::Result;
use ash::vk;
use std::fmt::Write as _;
use std::path::Path;

/// The light counts measured (`quick`: the first, a middle and the last).
const COUNTS: [usize; 6] = [1, 4, 16, 64, 256, 1024];

/// The three ways of culling, as the report and the chart name them.
const CULLINGS: [(Culling, &str); 3] = [
    (Culling::Clustered, "culled per cluster (the default)"),
    (Culling::Tiled, "culled per tile"),
    (Culling::None, "every light at every pixel"),
];

fn settings(culling: Culling) -> RenderSettings {
    RenderSettings {
        particle_time: None,
        bench: BenchOverrides {
            unculled_lights: culling == Culling::None,
            unsliced_lights: culling == Culling::Tiled,
            ..Default::default()
        },
        ..RenderSettings::default()
    }
}

/// Measures every count both ways with `h` (the bench's size); writes the CSV and chart into
/// `out` and returns the report's lines.
pub fn measure(
    (h, extent): (&mut Headless, vk::Extent2D),
    out: &Path,
    frames: usize,
    warmup: usize,
    quick: bool,
) -> Result<String> {
    let counts: Vec<usize> = if quick { vec![COUNTS[0], COUNTS[3], COUNTS[5]] } else { COUNTS.to_vec() };
    let mut scenes: Vec<_> = counts.iter().map(|&n| demo::many_lights(n)).collect();
    let per_round = frames.div_ceil(super::ROUNDS).max(1);
    let mut timed = vec![[Vec::new(), Vec::new(), Vec::new()]; counts.len()];
    for _ in 0..super::ROUNDS {
        for ((scene, t), &n) in scenes.iter_mut().zip(&mut timed).zip(&counts) {
            for ((culling, _), series) in CULLINGS.into_iter().zip(t.iter_mut()) {
                // Every light at every pixel takes seconds a frame from 256 lights on: a frame a
                // round says it.
                let (warm, frames) = if culling == Culling::None && n >= 256 { (1, 1) } else { (warmup, per_round) };
                let (_, reports) = h.capture(scene, &settings(culling), (warm + frames) as u32)?;
                let gpu = reports[warm.min(reports.len() - 1)..].iter().filter_map(|r| r.gpu.map(|g| g.total_ms));
                series.extend(gpu);
            }
        }
    }
    let rows: Vec<(usize, [Summary; 3])> =
        counts.iter().zip(&timed).map(|(&n, t)| (n, [0, 1, 2].map(|k| Summary::of(&t[k])))).collect();
    // How well each culls: the lights a cluster lists, over the clusters that list any, and a
    // tile's (the global list included).
    let listed: Vec<(f64, f64)> = scenes
        .iter()
        .map(|scene| (listed(scene, extent, Culling::Clustered), listed(scene, extent, Culling::Tiled)))
        .collect();
    let n = h.validation_messages();
    anyhow::ensure!(n == 0, "{n} validation messages in the light rows");
    let mut csv = String::from(
        "lights,clustered_gpu_median_ms,clustered_gpu_p10_ms,clustered_gpu_p90_ms,tiled_gpu_median_ms,unculled_gpu_median_ms,lights_per_cluster,lights_per_tile\n",
    );
    for ((n, [c, t, u]), (lc, lt)) in rows.iter().zip(&listed) {
        let _ = writeln!(
            csv,
            "{n},{:.3},{:.3},{:.3},{:.3},{:.3},{lc:.2},{lt:.2}",
            c.median, c.p10, c.p90, t.median, u.median
        );
    }
    crate::files::write_file(&out.join("lights.csv"), csv.as_bytes()).map_err(anyhow::Error::msg)?;
    let series: Vec<(&str, Vec<(f64, f64)>)> =
        (0..3).map(|k| (CULLINGS[k].1, rows.iter().map(|r| (r.0 as f64, r.1[k].median)).collect())).collect();
    let y = format!("GPU time per frame at {}x{}, median (ms, log)", extent.width, extent.height);
    chart::series_log_log(
        &out.join("lights.svg"),
        "Frame time against the number of point lights",
        ("point lights, each with a range (log)", &y),
        &series,
    )
    .map_err(anyhow::Error::msg)?;
    let one = rows.first().map_or(f64::NAN, |r| r.1[0].median);
    let mut text = format!(
        "lights (demo::many_lights: a floor and 16 spheres, point lights with ranges; GPU time at {}x{}; lights.csv, lights.svg):\n",
        extent.width, extent.height
    );
    let _ = writeln!(
        text,
        "    {:>6} {:>13} {:>10} {:>10} {:>12} {:>17} {:>14}",
        "lights", "clustered ms", "vs 1 light", "tiled ms", "unculled ms", "lights a cluster", "lights a tile"
    );
    for ((n, [c, t, u]), (lc, lt)) in rows.iter().zip(&listed) {
        let _ = writeln!(
            text,
            "    {n:>6} {:>13.2} {:>9.2}x {:>10.2} {:>12.2} {lc:>17.1} {lt:>14.1}",
            c.median,
            c.median / one,
            t.median,
            u.median
        );
    }
    Ok(text)
}

/// The lights a pixel's list holds on average under `culling`, the global list included: over
/// the clusters (or tiles) that list any light.
fn listed(scene: &crate::scene::Scene, extent: vk::Extent2D, culling: Culling) -> f64 {
    let t = crate::render::frame_data::build(scene, &settings(culling), extent).light_tiles;
    let clusters = (t.tiles.0 * t.tiles.1 * crate::shader_interface::LIGHT_SLICES) as usize;
    if clusters == 0 || t.data.len() < 2 * clusters {
        return scene.lights.len() as f64;
    }
    let counts: Vec<usize> = (0..clusters).map(|c| t.data[2 * c + 1] as usize).filter(|&n| n > 0).collect();
    counts.iter().sum::<usize>() as f64 / counts.len().max(1) as f64 + t.global.1 as f64
}
