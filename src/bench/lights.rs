//! The bench's light rows: the frame time of `demo::many_lights` against its number of point
//! lights (1 … 1,024, each with a range), culled per tile and not (every light on every
//! pixel's list), at the bench's size, the counts and both paths in interleaved rounds.
//! Writes lights.csv and lights.svg.

use super::chart;
use crate::common::settings::{BenchOverrides, RenderSettings};
use crate::render::headless::Headless;
use crate::scene::demo;
use crate::stats::Summary;
use anyhow::Result;
use ash::vk;
use std::fmt::Write as _;
use std::path::Path;

/// The light counts measured (`quick`: the first, a middle and the last).
const COUNTS: [usize; 6] = [1, 4, 16, 64, 256, 1024];

fn settings(culled: bool) -> RenderSettings {
    RenderSettings {
        particle_time: None,
        bench: BenchOverrides { unculled_lights: !culled, ..Default::default() },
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
    let mut timed = vec![[Vec::new(), Vec::new()]; counts.len()];
    for _ in 0..super::ROUNDS {
        for ((scene, t), &n) in scenes.iter_mut().zip(&mut timed).zip(&counts) {
            for (culled, series) in [true, false].into_iter().zip(t.iter_mut()) {
                // Every light at every pixel takes seconds a frame from 256 lights on: a frame a
                // round says it.
                let (warm, frames) = if !culled && n >= 256 { (1, 1) } else { (warmup, per_round) };
                let (_, reports) = h.capture(scene, &settings(culled), (warm + frames) as u32)?;
                let gpu = reports[warm.min(reports.len() - 1)..].iter().filter_map(|r| r.gpu.map(|g| g.total_ms));
                series.extend(gpu);
            }
        }
    }
    let rows: Vec<(usize, Summary, Summary)> =
        counts.iter().zip(&timed).map(|(&n, [c, u])| (n, Summary::of(c), Summary::of(u))).collect();
    // How well the tiles cull: the lights a tile lists, on average (the global list included).
    let listed: Vec<f64> = scenes
        .iter()
        .map(|scene| {
            let t = crate::render::frame_data::build(scene, &settings(true), extent).light_tiles;
            let tiles = (t.tiles.0 * t.tiles.1) as usize;
            let lists: usize = (0..tiles).map(|i| t.data.get(2 * i + 1).copied().unwrap_or(0) as usize).sum();
            if tiles == 0 || t.data.is_empty() {
                scene.lights.len() as f64
            } else {
                lists as f64 / tiles as f64 + t.global.1 as f64
            }
        })
        .collect();
    let n = h.validation_messages();
    anyhow::ensure!(n == 0, "{n} validation messages in the light rows");
    let mut csv = String::from(
        "lights,culled_gpu_median_ms,culled_gpu_p10_ms,culled_gpu_p90_ms,unculled_gpu_median_ms,lights_per_tile\n",
    );
    for ((n, c, u), l) in rows.iter().zip(&listed) {
        let _ = writeln!(csv, "{n},{:.3},{:.3},{:.3},{:.3},{l:.2}", c.median, c.p10, c.p90, u.median);
    }
    crate::files::write_file(&out.join("lights.csv"), csv.as_bytes()).map_err(anyhow::Error::msg)?;
    let series = [
        ("culled per tile (the default)", rows.iter().map(|r| (r.0 as f64, r.1.median)).collect()),
        ("every light at every pixel", rows.iter().map(|r| (r.0 as f64, r.2.median)).collect()),
    ];
    let y = format!("GPU time per frame at {}x{}, median (ms, log)", extent.width, extent.height);
    chart::series_log_log(
        &out.join("lights.svg"),
        "Frame time against the number of point lights",
        ("point lights, each with a range (log)", &y),
        &series,
    )
    .map_err(anyhow::Error::msg)?;
    let one = rows.first().map_or(f64::NAN, |r| r.1.median);
    let mut text = format!(
        "lights (demo::many_lights: a floor and 16 spheres, point lights with ranges; GPU time at {}x{}; lights.csv, lights.svg):\n",
        extent.width, extent.height
    );
    let _ = writeln!(
        text,
        "    {:>6} {:>12} {:>10} {:>14} {:>15}",
        "lights", "culled ms", "vs 1 light", "unculled ms", "lights a tile"
    );
    for ((n, c, u), l) in rows.iter().zip(&listed) {
        let _ = writeln!(text, "    {n:>6} {:>12.2} {:>9.2}x {:>14.2} {l:>15.1}", c.median, c.median / one, u.median);
    }
    Ok(text)
}
