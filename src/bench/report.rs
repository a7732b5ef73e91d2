//! The bench's outputs: `bench.json` (`json.rs`), `bench.csv` (one row per variant and demo configuration),
//! `bench-nodes.csv` (CPU cost against node count), `bench.txt` (the same as a table, with
//! the auto-LOD summary) and the two SVG charts.

use super::{chart, CullRow, DemoRow, NodeRow, Row};
use crate::stats::Summary;
use anyhow::Result;
use ash::vk;
use std::fmt::Write as _;
use std::path::Path;

/// Everything one bench run measured.
pub struct Measured<'a> {
    pub device: &'a str,
    pub extent: vk::Extent2D,
    /// The clear-and-copy floor's GPU time.
    pub floor: &'a Summary,
    pub rows: &'a [Row],
    pub demo_rows: &'a [DemoRow],
    pub scaling: &'a [NodeRow],
    pub culling: &'a CullRow,
    /// Attachment bytes per pixel: (a direct frame, a frame with the post pass, MSAA 4×'s
    /// direct frame).
    pub bytes_per_pixel: (u64, u64, u64),
    /// Process start to first frame per particle time (s), cold to warm.
    pub startup_ms: Vec<(f64, super::Startup)>,
    /// FLIP heat maps written: (variant, path).
    pub heat_maps: &'a [(String, std::path::PathBuf)],
}

/// Writes every output into `out` (bench.json too) and returns the text report.
pub fn write(out: &Path, m: &Measured<'_>) -> Result<String> {
    super::json::write(out, m).map_err(anyhow::Error::msg)?;
    let (device, extent, floor, rows, demo_rows, scaling) =
        (m.device, m.extent, m.floor, m.rows, m.demo_rows, m.scaling);
    let (bytes_per_pixel, startup_ms) = (m.bytes_per_pixel, m.startup_ms.clone());
    let mut csv = String::from("variant,family,gpu_ms_median,gpu_ms_p10,gpu_ms_p90,cpu_ms_median,ratio_to_floor,mean_error_255,p99_error_255,max_error_255,contour_f1,interior_px,silhouette_error_px,image_mean_255,image_p99_255,image_p999_255,image_max_255,edge_mean_255,edge_px,flip_mean\n");
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{:.4},{:.4},{:.4},{:.4},{:.3},{:.4},{:.0},{:.0},{},{},{},{}",
            // One field: a comma in a name would shift the row's columns.
            r.variant.name.replace(',', ";"),
            r.variant.family,
            r.gpu.median,
            r.gpu.p10,
            r.gpu.p90,
            r.cpu.median,
            r.gpu.median / floor.median,
            r.accuracy.colour.mean,
            r.accuracy.colour.p99,
            r.accuracy.colour.max,
            f1_of(r, |f| format!("{f:.4}"), ""),
            r.accuracy.colour.pixels,
            r.silhouette_error_px.map(|e| format!("{e:.3}")).unwrap_or_default(),
            r.accuracy
                .image
                .map(|e| format!(
                    "{:.4},{:.0},{:.0},{:.0},{:.4},{},{:.5}",
                    e.all.mean, e.all.p99, e.all.p999, e.all.max, e.edge.mean, e.edge.pixels, e.flip_mean
                ))
                .unwrap_or_else(|| ",,,,,,".into())
        );
    }
    for (name, gpu, cpu) in demo_rows {
        let _ = writeln!(
            csv,
            "{name},demo,{:.4},{:.4},{:.4},{:.4},{:.3},,,,,,,,,,,,,",
            gpu.median,
            gpu.p10,
            gpu.p90,
            cpu.median,
            gpu.median / floor.median
        );
    }
    let _ = writeln!(
        csv,
        "clear-and-copy floor,floor,{:.4},{:.4},{:.4},,1.000,,,,,,,,,,,,,",
        floor.median, floor.p10, floor.p90
    );
    let csv_path = out.join("bench.csv");
    crate::files::write_file(&csv_path, csv.as_bytes()).map_err(anyhow::Error::msg)?;

    let mut nodes_csv = String::from(
        "nodes,cpu_build_ms,cpu_record_ms,us_per_node,thread_build_ms,thread_record_ms,thread_us_per_node,gpu_ms\n",
    );
    for (n, c) in scaling {
        let (wall, thread) = c.us_per_node(*n);
        let _ = writeln!(
            nodes_csv,
            "{n},{:.4},{:.4},{wall:.4},{:.4},{:.4},{thread:.4},{:.4}",
            c.build.median, c.record.median, c.build_thread.median, c.record_thread.median, c.gpu.median
        );
    }
    let nodes_csv_path = out.join("bench-nodes.csv");
    crate::files::write_file(&nodes_csv_path, nodes_csv.as_bytes()).map_err(anyhow::Error::msg)?;

    let points: Vec<chart::Point> = rows
        .iter()
        .map(|r| chart::Point {
            label: r.variant.name.clone(),
            ms: r.gpu.median,
            // Edge pixels: where the methods differ and a viewer sees it (chart.rs says why).
            error: r.accuracy.image.map_or(r.accuracy.colour.mean, |e| e.edge.mean),
            highlight: r.variant.family == "default",
        })
        .collect();
    let chart_path = out.join("speed-vs-accuracy.svg");
    let title = format!(
        "illum on {device}, {}x{}: error against frame time (red: default, auto-LOD)",
        extent.width, extent.height
    );
    for path in [&chart_path, &out.join("cpu-vs-nodes.svg")] {
        crate::files::replaceable(path).map_err(anyhow::Error::msg)?;
    }
    chart::speed_vs_accuracy(&chart_path, &title, &points).map_err(anyhow::Error::msg)?;
    let nodes_chart = out.join("cpu-vs-nodes.svg");
    let chart_rows: Vec<(usize, f64, f64, f64)> = (scaling.iter())
        .map(|(n, c)| (*n, c.build.median, c.record.median, c.build_thread.median + c.record_thread.median))
        .collect();
    chart::cost_vs_nodes(&nodes_chart, &chart_rows).map_err(anyhow::Error::msg)?;

    let mut text = String::new();
    let _ = writeln!(
        text,
        "device: {device}; {}x{}; floor (clear + copy) {:.2} ms median",
        extent.width, extent.height, floor.median
    );
    let _ = writeln!(
        text,
        "{:<28} {:>9} {:>15} {:>8} {:>7} | {:>8} {:>4} | {:>8} {:>4} {:>6} {:>9} {:>7} | {:>6}",
        "variant",
        "GPU ms",
        "(p10..p90)",
        "CPU ms",
        "xfloor",
        "interior",
        "p99",
        "image",
        "p99",
        "p99.9",
        "edge mean",
        "FLIP",
        "F1"
    );
    for r in rows {
        let _ = writeln!(
            text,
            "{:<28} {:>9.2} {:>15} {:>8.3} {:>7.2} | {:>8.3} {:>4.0} | {:>8} {:>4} {:>6} {:>9} {:>7} | {:>6}",
            r.variant.name,
            r.gpu.median,
            format!("({:.1}..{:.1})", r.gpu.p10, r.gpu.p90),
            r.cpu.median,
            r.gpu.median / floor.median,
            r.accuracy.colour.mean,
            r.accuracy.colour.p99,
            image_of(r, |e| format!("{:.3}", e.all.mean)),
            image_of(r, |e| format!("{:.0}", e.all.p99)),
            image_of(r, |e| format!("{:.0}", e.all.p999)),
            image_of(r, |e| format!("{:.3}", e.edge.mean)),
            image_of(r, |e| format!("{:.4}", e.flip_mean)),
            f1_of(r, |f| format!("{f:.3}"), "-")
        );
    }
    for (name, gpu, cpu) in demo_rows {
        let _ = writeln!(
            text,
            "{:<28} {:>9.2} {:>15} {:>8.3} {:>7.2}",
            name,
            gpu.median,
            format!("({:.1}..{:.1})", gpu.p10, gpu.p90),
            cpu.median,
            gpu.median / floor.median
        );
    }
    // Model no more than the scene needs: auto-LOD against the fixed tessellations.
    let auto = rows.iter().find(|r| r.variant.family == "default");
    let finest = rows.iter().filter(|r| r.variant.fixed_slices.is_some()).max_by_key(|r| r.variant.fixed_slices);
    let cheapest_ok =
        rows.iter().filter(|r| r.silhouette_error_px.is_some_and(|e| e <= 0.5)).min_by_key(|r| r.variant.fixed_slices);
    if let (Some(a), Some(f), Some(c)) = (auto, finest, cheapest_ok) {
        let _ = writeln!(
            text,
            "auto-LOD: mean error {:.4} vs finest ({}) {:.4} ({:+.1}%); GPU {:.2} ms vs cheapest within 0.5 px ({}) {:.2} ms",
            a.accuracy.colour.mean, f.variant.name, f.accuracy.colour.mean,
            (a.accuracy.colour.mean / f.accuracy.colour.mean.max(1e-12) - 1.0) * 100.0, a.gpu.median, c.variant.name, c.gpu.median
        );
    }
    for (n, c) in scaling {
        let (wall, thread) = c.us_per_node(*n);
        let _ = writeln!(
            text,
            "{n:>6} nodes: CPU build {:.3} ms + record {:.3} ms = {wall:.3} µs/node; the thread's CPU time {:.3} + {:.3} ms = {thread:.3} µs/node",
            c.build.median, c.record.median, c.build_thread.median, c.record_thread.median
        );
    }
    let c = m.culling;
    if let Some((_, all)) = scaling.iter().find(|row| row.0 == c.nodes) {
        let wall = |g: &super::GridCost| g.build.median + g.record.median;
        let _ = writeln!(
            text,
            "{:>6} nodes, 90 % of rows behind the camera: {} drawn; CPU {:.3} ms ({:.0} % of all in view), GPU {:.2} ms ({:.0} %)",
            c.nodes,
            c.cost.drawn,
            wall(&c.cost),
            wall(&c.cost) / wall(all).max(1e-9) * 100.0,
            c.cost.gpu.median,
            c.cost.gpu.median / all.gpu.median.max(1e-9) * 100.0
        );
    }
    let _ = writeln!(
        text,
        "(nodes: median wall time of building and of uploading + recording a frame, and the same as the thread's CPU \
         time, which leaves out the time the CPU driver's threads — the previous frame's rasterizing — held the cores)"
    );
    if let Some(e) = rows.iter().find_map(|r| r.accuracy.image) {
        let _ = writeln!(
            text,
            "interior: pixels inside silhouettes against the centre-sampled f64 truth; image: every pixel (background \
             and silhouettes included) against the truth box-filtered over {n}x{n} samples per pixel; edge: the {} \
             pixels whose 3x3 block is not one surface; errors per channel in 1/255; FLIP: mean NVIDIA FLIP (0..1)",
            e.edge.pixels,
            n = e.samples_per_axis
        );
    }
    for (variant, path) in m.heat_maps {
        let _ = writeln!(text, "FLIP heat map of {variant}: {}", path.display());
    }
    let _ = writeln!(
        text,
        "attachment memory: {} bytes per pixel for the default (direct) frame: G-buffer and output; {} with the post pass's HDR target; {} for MSAA 4x's direct frame",
        bytes_per_pixel.0, bytes_per_pixel.1, bytes_per_pixel.2
    );
    for (time, s) in startup_ms {
        let _ = writeln!(
            text,
            "process start to first frame written, particles at {time} s: {:.0} ms cold (no pipeline cache file, an empty driver shader cache; the first frame's pipelines {:.0} ms, its GPU time {:.0} ms), {:.0} ms with the driver's shader cache only, {:.0} ms warm (both caches, best of 2; of it setup {:.0} ms, the first frame's pipelines {:.0} ms, its GPU time {:.0} ms); the driver's pipeline cache data: {:.0} bytes",
            s.cold_ms,
            s.cold_pipelines_ms,
            s.cold_gpu_ms,
            s.driver_cache_ms,
            s.warm_ms,
            s.warm_setup_ms,
            s.warm_pipelines_ms,
            s.warm_gpu_ms,
            s.pipeline_cache_bytes
        );
    }
    let _ = writeln!(
        text,
        "wrote {}\nwrote {}\nwrote {}\nwrote {}",
        csv_path.display(),
        nodes_csv_path.display(),
        chart_path.display(),
        nodes_chart.display()
    );
    crate::files::write_file(&out.join("bench.txt"), text.as_bytes()).map_err(anyhow::Error::msg)?;
    Ok(text)
}

/// A row's whole-image error, formatted, or "-" where it was not measured.
fn image_of(r: &Row, format: impl Fn(&crate::accuracy::ImageError) -> String) -> String {
    r.accuracy.image.as_ref().map_or_else(|| "-".to_string(), format)
}

/// A row's contour F1, formatted, or `none` where the variant draws no contours.
/// Whether the variant draws contour lines (its F1 means something).
pub fn contours_drawn(r: &Row) -> bool {
    let s = &r.variant.settings;
    s.viewport_models().iter().any(|&m| s.contours_on(m))
}

fn f1_of(r: &Row, format: impl Fn(f64) -> String, none: &str) -> String {
    if contours_drawn(r) {
        format(r.accuracy.contour_f1)
    } else {
        none.to_string()
    }
}
