//! `bench.json`: the core run's numbers for programs — the tests read it, not bench.txt's prose.
//! Times in ms, errors in 1/255 of the sRGB-encoded channel; a value not measured is null.

use super::report::Measured;
use super::Startup;
use serde::Serialize;
use std::path::Path;

#[derive(Serialize)]
struct Report<'a> {
    device: &'a str,
    width: u32,
    height: u32,
    floor_gpu_ms: f64,
    variants: Vec<Variant<'a>>,
    demo: Vec<Demo<'a>>,
    nodes: Vec<Nodes>,
    /// Process start to first frame written, per particle time (s).
    startup: Vec<StartupAt>,
}

#[derive(Serialize)]
struct Variant<'a> {
    name: &'a str,
    family: &'a str,
    gpu_median_ms: f64,
    gpu_p10_ms: f64,
    gpu_p90_ms: f64,
    cpu_median_ms: f64,
    /// Inside silhouettes against the centre-sampled f64 truth.
    interior_mean_255: f64,
    interior_p99_255: f64,
    contour_f1: Option<f64>,
    /// Every pixel and the edge pixels against the pixel-integrated truth, and FLIP.
    image_mean_255: Option<f64>,
    image_p99_255: Option<f64>,
    edge_mean_255: Option<f64>,
    flip_mean: Option<f64>,
}

#[derive(Serialize)]
struct Demo<'a> {
    name: &'a str,
    gpu_median_ms: f64,
    cpu_median_ms: f64,
}

#[derive(Serialize)]
struct Nodes {
    nodes: usize,
    build_ms: f64,
    record_ms: f64,
    gpu_ms: f64,
}

#[derive(Serialize)]
struct StartupAt {
    particle_time_s: f64,
    #[serde(flatten)]
    times: Startup,
}

/// Writes `bench.json` into `out`.
pub fn write(out: &Path, m: &Measured<'_>) -> Result<(), String> {
    let finite = |v: f64| v.is_finite().then_some(v);
    let report = Report {
        device: m.device,
        width: m.extent.width,
        height: m.extent.height,
        floor_gpu_ms: m.floor.median,
        variants: (m.rows.iter())
            .map(|r| Variant {
                name: &r.variant.name,
                family: r.variant.family,
                gpu_median_ms: r.gpu.median,
                gpu_p10_ms: r.gpu.p10,
                gpu_p90_ms: r.gpu.p90,
                cpu_median_ms: r.cpu.median,
                interior_mean_255: r.accuracy.colour.mean,
                interior_p99_255: r.accuracy.colour.p99,
                contour_f1: super::report::contours_drawn(r).then_some(r.accuracy.contour_f1).and_then(finite),
                image_mean_255: r.accuracy.image.map(|e| e.all.mean),
                image_p99_255: r.accuracy.image.map(|e| e.all.p99),
                edge_mean_255: r.accuracy.image.map(|e| e.edge.mean),
                flip_mean: r.accuracy.image.map(|e| e.flip_mean),
            })
            .collect(),
        demo: (m.demo_rows.iter())
            .map(|(name, gpu, cpu)| Demo { name, gpu_median_ms: gpu.median, cpu_median_ms: cpu.median })
            .collect(),
        nodes: (m.scaling.iter())
            .map(|(n, c)| Nodes {
                nodes: *n,
                build_ms: c.build.median,
                record_ms: c.record.median,
                gpu_ms: c.gpu.median,
            })
            .collect(),
        startup: m.startup_ms.iter().map(|&(t, times)| StartupAt { particle_time_s: t, times }).collect(),
    };
    let json = serde_json::to_string_pretty(&report).map_err(|e| format!("bench.json: {e}"))? + "\n";
    crate::files::write_file(&out.join("bench.json"), json.as_bytes())
}
