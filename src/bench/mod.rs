//! `illum bench`: speed against accuracy. Each method variant is timed (GPU timestamps:
//! median and spread over the measured frames after warm-up; CPU build + record time) and
//! compared with the f64 reference (mean, 99th percentile and max error, contour F1). Also:
//! the demo scene against a clear-and-copy floor, CPU cost against node count, start-up time.

pub mod chart;
mod chart_text;
pub mod floor;
mod json;
pub mod large_mesh;
pub mod lights;
pub mod lines;
pub mod meshes;
pub mod particles;
pub mod pbr;
pub mod peer_scenes;
pub mod report;
pub mod sections;
pub mod shadows;
mod startup;
pub mod variants;
pub mod windowed;

use crate::accuracy::{self as compare, Accuracy};
use crate::common::settings::{Model, RenderSettings};
use crate::image::RgbaImage;
use crate::reference::integrated::{self, IntegratedImage, SAMPLES_PER_AXIS};
use crate::reference::raycast;
use crate::render::headless::Headless;
use crate::render::targets::Targets;
use crate::render::FrameReport;
use crate::scene::demo;
use crate::stats::Summary;
use anyhow::{Context, Result};
use ash::vk;
use startup::startup_time;
pub use startup::{CaptureTimings, PassTimes, Startup};
use std::path::PathBuf;
use std::time::Instant;
use variants::Variant;

/// What `illum bench` measures and where it writes it.
#[derive(Clone, Debug)]
pub struct BenchConfig {
    /// Folder for the CSV files, the text report and the charts.
    pub out: PathBuf,
    pub width: u32,
    pub height: u32,
    /// Measured frames per variant after warm-up (at least 50 unless `quick`).
    pub frames: u32,
    /// A small, fast sweep (320x180, few frames and variants) for tests.
    pub quick: bool,
    pub validation: bool,
    /// The first Vulkan device whose name contains this text.
    pub device: Option<String>,
    /// The sections to run (`sections::Section`); empty: all.
    pub only: Vec<sections::Section>,
    /// The peers' frame times measured in the same run, for the peer-scene rows' ratios.
    pub peer_times: Option<PathBuf>,
}

/// One measured variant of the analytic scene.
pub struct Row {
    pub variant: Variant,
    pub gpu: Summary,
    pub cpu: Summary,
    pub accuracy: Accuracy,
    pub silhouette_error_px: Option<f64>,
}

/// A demo-scene configuration's speed: (name, GPU ms, CPU ms).
pub type DemoRow = (&'static str, Summary, Summary);

/// CPU cost of a grid of nodes: wall times, the building thread's CPU times (without the time
/// the CPU driver's threads held the two cores), the GPU's.
pub struct GridCost {
    pub build: Summary,
    pub record: Summary,
    pub build_thread: Summary,
    pub record_thread: Summary,
    pub gpu: Summary,
    /// Draws of the last frame.
    pub drawn: usize,
}

impl GridCost {
    /// Median build + record per node in µs: (wall, thread CPU).
    pub fn us_per_node(&self, nodes: usize) -> (f64, f64) {
        let per = |ms: f64| ms * 1e3 / nodes.max(1) as f64;
        (per(self.build.median + self.record.median), per(self.build_thread.median + self.record_thread.median))
    }
}

/// CPU cost at one node count.
pub type NodeRow = (usize, GridCost);

/// The largest grid with 90 % of its rows behind the camera: what culling leaves to pay.
pub struct CullRow {
    pub nodes: usize,
    pub cost: GridCost,
}

/// Rounds the variants' (and the demo's) timed frames are split into, interleaved.
const ROUNDS: usize = 4;

/// The GPU time of `scene` under each of `settings`, the frames split into [`ROUNDS`]
/// interleaved rounds (each after `warmup` untimed frames): the variants share the VM's drift.
fn interleaved_gpu(
    h: &mut Headless,
    scene: &mut crate::scene::Scene,
    settings: &[RenderSettings],
    (frames, warmup): (usize, usize),
) -> Result<Vec<Summary>> {
    let per_round = frames.div_ceil(ROUNDS).max(1);
    let mut timed: Vec<Vec<f64>> = vec![Vec::new(); settings.len()];
    for _ in 0..ROUNDS {
        for (s, t) in settings.iter().zip(&mut timed) {
            let (_, reports) = h.capture(scene, s, (warmup + per_round) as u32)?;
            t.extend(reports[warmup.min(reports.len() - 1)..].iter().filter_map(|r| r.gpu.map(|g| g.total_ms)));
        }
    }
    Ok(timed.iter().map(|t| Summary::of(t)).collect())
}

fn speed(reports: &[FrameReport], warmup: usize) -> (Summary, Summary) {
    let r = &reports[warmup.min(reports.len().saturating_sub(1))..];
    let gpu: Vec<f64> = r.iter().filter_map(|r| r.gpu.map(|g| g.total_ms)).collect();
    let cpu: Vec<f64> = r.iter().map(|r| r.cpu_build_ms + r.cpu_record_ms).collect();
    (Summary::of(&gpu), Summary::of(&cpu))
}

/// Largest silhouette error bound (px) of the fixed tessellation `slices` × `slices/2` over
/// the scene's spheres (`lod::uv_sphere_error_px`).
fn silhouette_error(scene: &crate::scene::Scene, slices: u32, height: f64) -> f64 {
    let camera = scene.camera.sanitized();
    scene
        .nodes
        .iter()
        .filter_map(|n| match n.shape {
            Some(crate::scene::Shape::Sphere { radius, .. }) => {
                let rho =
                    crate::render::frame_data::bounds_radius_px(&n.world(), glam::DVec3::ZERO, radius, &camera, height);
                Some(crate::scene::lod::uv_sphere_error_px(rho, slices, slices / 2))
            }
            _ => None,
        })
        .fold(0.0, f64::max)
}

pub fn run(args: &BenchConfig) -> Result<()> {
    let started = Instant::now();
    let (width, height) = if args.quick { (320, 180) } else { (args.width, args.height) };
    let extent = vk::Extent2D { width, height };
    let frames = if args.quick { 6 } else { args.frames.max(50) as usize };
    let warmup = if args.quick { 2 } else { 5 };
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    if !args.wants(sections::Section::Core) {
        sections::run_without_core(args, extent, (frames, warmup))?;
        println!("bench finished in {:.0} s", started.elapsed().as_secs_f64());
        return Ok(());
    }
    let all = variants::all(args.quick);
    let node_counts: &[usize] =
        if args.quick { &[1, 100, 1000] } else { &[1, 10, 100, 1000, 3000, 10_000, 30_000, 100_000] };
    let steps = all.len() as u64 + node_counts.len() as u64 + 14;
    let bar = indicatif::ProgressBar::new(steps);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {msg} [{elapsed}]")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );

    let mut headless = Headless::new(extent, args.validation, args.device.clone())?;
    let device_name = headless.device.name.clone();
    bar.set_message("floor");
    let floor = floor::measure(&headless.device, extent, frames)?;
    bar.inc(1);

    // Variants on the analytic scene (exact reference).
    let mut rows = Vec::new();
    let base_scene = demo::analytic_auto();
    // The integrated truths, one per distinct truth setting (most variants share one).
    let mut truths: Vec<(RenderSettings, IntegratedImage)> = Vec::new();
    // Each variant's GPU image, for the heat maps of the default and the worst.
    let mut images: Vec<(RgbaImage, usize)> = Vec::new();
    // Speed first, in interleaved rounds: each round times every variant for a share of the
    // frames (after a warm-up: pipelines, targets of another size), so the VM's drift over
    // the run spreads over all variants instead of favouring whichever ran in a calm
    // minute; a variant's numbers are over all its rounds.
    let mut scaled_headless: Vec<Option<Headless>> = Vec::new();
    for variant in &all {
        scaled_headless.push(match variant.scale == 1.0 {
            true => None,
            false => {
                let small = vk::Extent2D {
                    width: ((width as f64 * variant.scale) as u32).max(1),
                    height: ((height as f64 * variant.scale) as u32).max(1),
                };
                Some(Headless::new(small, args.validation, args.device.clone())?)
            }
        });
    }
    let per_round = frames.div_ceil(ROUNDS);
    let mut timed: Vec<Vec<FrameReport>> = vec![Vec::new(); all.len()];
    for round in 0..ROUNDS {
        for (i, variant) in all.iter().enumerate() {
            bar.set_message(format!("{} (round {} of {ROUNDS})", variant.name, round + 1));
            let mut scene = base_scene.clone();
            let h = scaled_headless[i].as_mut().unwrap_or(&mut headless);
            let (_, reports) = h.capture(&mut scene, &variant.settings, (warmup + per_round) as u32)?;
            timed[i].extend_from_slice(&reports[warmup.min(reports.len() - 1)..]);
        }
    }
    for (variant, reports) in all.iter().zip(&timed) {
        bar.set_message(variant.name.clone());
        let (gpu, cpu) = speed(reports, 0);
        let mut scene = base_scene.clone();
        let truth = variants::truth(&variant.settings);
        let truth_index = match truths.iter().position(|(s, _)| *s == truth) {
            Some(i) => i,
            None => {
                scene.update_world();
                truths.push((truth.clone(), integrated::render(&scene, &truth, extent, SAMPLES_PER_AXIS)));
                truths.len() - 1
            }
        };
        let i = rows.len();
        let (mut accuracy, image) = if let Some(scaled) = scaled_headless[i].as_mut() {
            let (on, _) = scaled.capture(&mut scene, &variant.settings, 1)?;
            let off_settings = RenderSettings { contours: Some(false), ..variant.settings.clone() };
            let (off, _) = scaled.capture(&mut scene, &off_settings, 1)?;
            let reference = raycast::render(&scene, &truth, extent);
            let image = on.upscaled(width, height);
            let accuracy = compare::compare(&image, Some(&off.upscaled(width, height)), &reference, &variant.settings);
            check_validation(scaled)?;
            (accuracy, image)
        } else {
            let (accuracy, image, _) = compare::evaluate_against(&mut headless, &mut scene, &variant.settings, &truth)?;
            (accuracy, image)
        };
        accuracy.image = Some(compare::image_error(&image, &truths[truth_index].1));
        images.push((image, truth_index));
        let silhouette_error_px = variant.fixed_slices.map(|n| silhouette_error(&scene, n, height as f64));
        rows.push(Row { variant: variant.clone(), gpu, cpu, accuracy, silhouette_error_px });
        bar.inc(1);
    }

    // The demo scene: speed per model and the comparison view, against the floor.
    // The demo scene: speed per model and the comparison view, against the floor (in rounds
    // too).
    let mut demo_scene = demo::demo()?;
    let demo_settings = [
        ("demo, Blinn-Phong (default)", RenderSettings::default()),
        ("demo, Gooch + contours", RenderSettings { model: Model::Gooch, ..RenderSettings::default() }),
        ("demo, PBR", RenderSettings { model: Model::Pbr, ..RenderSettings::default() }),
        ("demo, side by side", RenderSettings { compare: true, ..RenderSettings::default() }),
    ];
    let mut demo_timed: Vec<Vec<FrameReport>> = vec![Vec::new(); demo_settings.len()];
    for round in 0..ROUNDS {
        for ((name, settings), timed) in demo_settings.iter().zip(&mut demo_timed) {
            bar.set_message(format!("{name} (round {} of {ROUNDS})", round + 1));
            let (_, reports) = headless.capture(&mut demo_scene, settings, (warmup + per_round) as u32)?;
            timed.extend_from_slice(&reports[warmup.min(reports.len() - 1)..]);
        }
    }
    let mut demo_rows = Vec::new();
    for ((name, _), reports) in demo_settings.iter().zip(&demo_timed) {
        let (gpu, cpu) = speed(reports, 0);
        demo_rows.push((*name, gpu, cpu));
        bar.inc(1);
    }

    // CPU cost against node count.
    let mut scaling = Vec::new();
    let grid_frames = (warmup + frames.min(20)) as u32;
    for &n in node_counts {
        bar.set_message(format!("{n} nodes"));
        scaling.push((n, grid_cost(&mut headless, &mut demo::grid_overview(n), grid_frames, warmup)?));
        bar.inc(1);
    }
    // Culling: the largest grid with 90 % of its rows moved behind the camera.
    bar.set_message("culling");
    let largest = node_counts.last().copied().unwrap_or(1);
    let mut hidden = demo::grid_overview(largest);
    let row_nodes: Vec<usize> = (0..hidden.nodes.len()).filter(|&i| hidden.nodes[i].parent.is_none()).collect();
    for &row in row_nodes.iter().take(row_nodes.len() * 9 / 10) {
        let mut t = *hidden.nodes[row].local();
        t.translation.y += 2.0 * hidden.camera.eye.y; // above the camera, which looks down
        hidden.set_local(row, t);
    }
    let culling = CullRow { nodes: largest, cost: grid_cost(&mut headless, &mut hidden, grid_frames, warmup)? };
    bar.inc(1);
    let tail = sections::headless_sections(args, &mut headless, extent, (frames, warmup), &bar)?;
    let heat_maps = write_heat_maps(&args.out, &rows, &images, &truths)?;
    // G-buffer and output image; the HDR target only where the post pass runs.
    let bytes_per_pixel = (
        Targets::bytes_per_pixel_of(false, 1) + 4,
        Targets::bytes_per_pixel_of(true, 1) + 4,
        Targets::bytes_per_pixel_of(false, 4) + 4,
    );
    check_validation(&headless)?;
    drop(headless);

    // Process start to first frame: a fresh `illum capture` of one frame.
    bar.set_message("start-up");
    // At the capture's default particle time (2 s: the first frame runs 240 simulation steps)
    // and at 0 s, the viewer's first frame.
    let startup_ms: Vec<_> =
        [2.0, 0.0].into_iter().filter_map(|t| startup_time(width, height, t).map(|ms| (t, ms))).collect();
    bar.set_message("windowed");
    let headless_default = demo_rows.first().map(|r| r.1.median);
    let window_report = sections::windowed_report(args, (width, height), headless_default);
    bar.inc(1);
    bar.finish_and_clear();

    let measured = report::Measured {
        culling: &culling,
        device: &device_name,
        extent,
        floor: &floor,
        rows: &rows,
        demo_rows: &demo_rows,
        scaling: &scaling,
        bytes_per_pixel,
        startup_ms,
        heat_maps: &heat_maps,
    };
    let report = report::write(&args.out, &measured)?;
    // The particles' section after the rest (its CSV and chart are their own files).
    let report = report
        + &window_report
        + &tail.large_mesh
        + &tail.meshes
        + &tail.lines
        + &tail.peer_scenes
        + &tail.pbr
        + &tail.lights
        + &tail.shadows
        + &tail.particles;
    crate::files::write_file(&args.out.join("bench.txt"), report.as_bytes()).map_err(anyhow::Error::msg)?;
    print!("{report}");
    println!("bench finished in {:.0} s", started.elapsed().as_secs_f64());
    Ok(())
}

/// FLIP heat maps of the default variant and of the one with the largest whole-image error.
fn write_heat_maps(
    out: &std::path::Path,
    rows: &[Row],
    images: &[(RgbaImage, usize)],
    truths: &[(RenderSettings, IntegratedImage)],
) -> Result<Vec<(String, PathBuf)>> {
    let mean = |r: &Row| r.accuracy.image.map_or(0.0, |e| e.all.mean);
    let default = rows.iter().position(|r| r.variant.family == "default");
    let worst = (0..rows.len()).max_by(|&a, &b| mean(&rows[a]).total_cmp(&mean(&rows[b])));
    let mut written = Vec::new();
    for (file, index) in [("heat-default.png", default), ("heat-worst.png", worst)] {
        let Some(i) = index else { continue };
        let (image, truth) = &images[i];
        let map = compare::flip_map(&truths[*truth].1.image, image);
        let path = out.join(file);
        compare::heat_map(&map, image.width, image.height).write_png(&path).map_err(anyhow::Error::msg)?;
        written.push((rows[i].variant.name.clone(), path));
    }
    Ok(written)
}

/// What `scene` costs after `warmup` frames.
fn grid_cost(headless: &mut Headless, scene: &mut crate::scene::Scene, frames: u32, warmup: usize) -> Result<GridCost> {
    let (_, reports) = headless.capture(scene, &RenderSettings::default(), frames)?;
    let r = &reports[warmup..];
    let of = |f: fn(&crate::render::renderer::FrameReport) -> f64| Summary::of(&r.iter().map(f).collect::<Vec<_>>());
    Ok(GridCost {
        build: of(|r| r.cpu_build_ms),
        record: of(|r| r.cpu_record_ms),
        build_thread: of(|r| r.cpu_build_thread_ms),
        record_thread: of(|r| r.cpu_record_thread_ms),
        gpu: Summary::of(&r.iter().filter_map(|r| r.gpu.map(|g| g.total_ms)).collect::<Vec<_>>()),
        drawn: reports.last().map_or(0, |r| r.draws),
    })
}

fn check_validation(h: &Headless) -> Result<()> {
    let n = h.validation_messages();
    anyhow::ensure!(n == 0, "{n} validation messages during the bench");
    Ok(())
}
