//! `illum capture`: headless render to PNG, with timings and the validation count.

use super::cli::CaptureArgs;
use crate::common::settings::RenderSettings;
use crate::render::frame_data::{FrameData, MeshKey};
use crate::render::headless::Headless;
use crate::render::tiled;
use crate::scene::Scene;
use crate::stats::Summary;
use anyhow::{bail, Context, Result};
use ash::vk;
use std::time::Instant;

pub fn run(args: &CaptureArgs) -> Result<()> {
    let start = Instant::now();
    // The output is checked before anything renders: a bad path fails in milliseconds.
    crate::files::check_output(&args.out, "png").map_err(anyhow::Error::msg)?;
    let mut scene = crate::scene::staging::load_with(args.scene.as_deref(), args.settings.obj_options())?;
    let mut settings = RenderSettings::default();
    // A bare OBJ is shown in its neutral material: its wood (sized to it) only when asked.
    settings.wood &= !args.scene.as_deref().is_some_and(crate::scene::staging::is_model);
    super::cli::ViewSettingsArgs::apply_scene(&scene, &mut settings)?;
    args.settings.apply(&mut settings);
    if let (Some(t), Some(_)) = (args.time, settings.particle_time) {
        settings.particle_time = Some(t);
    }
    let extent = vk::Extent2D { width: args.size.width, height: args.size.height };
    // G-buffer and HDR (per G-buffer pixel: 24 bytes, 116 with MSAA's 4 samples; 4 G-buffer
    // pixels per output pixel under supersampling 2x2), output and readback (8): what an
    // untiled capture holds. (A direct frame holds no HDR target, but the background's
    // staging copies, one per frame slot: the same 8 bytes.)
    let s = settings.aa.supersample() as u64;
    let gbuffer = crate::render::targets::Targets::bytes_per_pixel_of(true, settings.aa.samples());
    if args.tile.is_some() || tiled::needs_tiles(extent, gbuffer * s * s + 8) {
        if args.overlay {
            bail!("--overlay draws the panel on untiled captures only (this one is tiled)");
        }
        return capture_tiled(args, &mut scene, &settings, extent);
    }
    let cache = crate::gpu::pipeline_cache::default_path();
    let mut headless = Headless::with_pipeline_cache(extent, args.gpu.validation, args.gpu.device.clone(), cache)?;
    eprintln!(
        "device: {} ({})",
        headless.device.name,
        crate::gpu::device::type_name(headless.device.properties.device_type)
    );
    let setup = start.elapsed();
    // The panel, and side by side the views' labels.
    let mut overlay = match args.overlay || settings.compare {
        true => {
            let validation = args.gpu.validation.then(|| headless.validation_messages());
            let target = (headless.offscreen.image.view, extent);
            let o =
                super::overlay::for_capture(&headless.device, target, &mut scene, &settings, args.overlay, validation)?;
            Some(o)
        }
        false => None,
    };
    if let Some(panel) = overlay.as_ref().filter(|o| o.visible) {
        settings.panel_width = panel.covered_left();
        eprintln!("overlay: the panel covers {} px at the left; the views are beside it", settings.panel_width);
    }
    let capture = match overlay.as_mut() {
        Some(panel) => {
            // SAFETY: called by the renderer while recording the last frame, after its post
            // pass wrote the offscreen image the panel's framebuffer views.
            let mut draw = |cmd| unsafe { panel.record(cmd, 0) };
            headless.render_frames_with(&mut scene, &settings, args.frames, Some(&mut draw))?
        }
        None => headless.render_frames(&mut scene, &settings, args.frames)?,
    };
    // The panel's Vulkan objects before the device's teardown (leak reports count).
    drop(overlay);
    let (image, reports) = (&capture.image, &capture.reports);
    image.write_png(&args.out).map_err(anyhow::Error::msg).context("writing the capture")?;
    let total = start.elapsed();
    let last = reports.last().copied().unwrap_or_default();
    eprintln!(
        "{}x{} {} ({}{}{}): {} frames, {} draws in {} instanced calls, {} culled",
        extent.width,
        extent.height,
        settings.model.name(),
        if settings.wood { "wood" } else { "no wood" },
        if settings.contours_on(settings.model) { ", contours" } else { "" },
        if settings.compare { ", compare" } else { "" },
        reports.len(),
        last.draws,
        last.draw_calls,
        last.culled
    );
    let times: Vec<_> = reports.iter().filter_map(|r| r.gpu).collect();
    if !times.is_empty() {
        let of = |f: fn(&crate::render::GpuTimes) -> f64| Summary::of(&times.iter().map(f).collect::<Vec<_>>());
        let total = of(|g| g.total_ms);
        eprintln!(
            "GPU median over {} frames: {:.2} ms (shadows {:.2} ms, geometry {:.2} ms, shading {:.2} ms, post {:.2} \
             ms); min {:.2} ms",
            times.len(),
            total.median,
            of(|g| g.shadows_ms).median,
            of(|g| g.geometry_ms).median,
            of(|g| g.shading_ms).median,
            of(|g| g.post_ms).median,
            total.min
        );
        if let Some(p) = &capture.frame.particles {
            let alive: u64 = p.emitters.iter().map(|e| e.emitter.alive(p.target_step, p.time_step)).sum();
            eprintln!(
                "particles: {alive} alive of {} slots after {} steps of {:.4} s ({} integrator, {:?} contacts); \
                 GPU median: simulation {:.2} ms, drawing {:.2} ms (splat {:.2} ms)",
                p.slots(),
                p.target_step,
                p.time_step,
                p.integrator.name(),
                p.collisions,
                of(|g| g.simulation_ms).median,
                of(|g| g.particles_ms).median,
                of(|g| g.splat_ms).median
            );
        }
    }
    let (drawn, kept) = reports
        .iter()
        .fold((0u64, 0u64), |(d, k), r| (d + r.shadow_layers_drawn as u64, k + r.shadow_layers_kept as u64));
    if drawn + kept > 0 {
        eprintln!("shadow map layers: {drawn} drawn, {kept} kept unchanged over {} frames", reports.len());
    }
    eprintln!(
        "last frame CPU: build {:.3} ms, record {:.3} ms (the thread's CPU time {:.3}, {:.3} ms); setup {:.0} ms, wall {:.0} ms",
        last.cpu_build_ms,
        last.cpu_record_ms,
        last.cpu_build_thread_ms,
        last.cpu_record_thread_ms,
        setup.as_secs_f64() * 1e3,
        total.as_secs_f64() * 1e3
    );
    // What the start cost: the first frame creates its pipelines; its GPU time includes what a
    // driver compiles at first use (lavapipe: each shader variant, at its first draw).
    let first = reports.first().copied().unwrap_or_default();
    eprintln!(
        "first frame: pipelines created in {:.0} ms of its {:.0} ms of recording, GPU {}",
        first.cpu_pipelines_ms,
        first.cpu_record_ms,
        first.gpu.map_or("not timed".into(), |g| format!("{:.0} ms", g.total_ms))
    );
    if let Some(path) = &args.report {
        let median = |f: fn(&crate::render::GpuTimes) -> f64| {
            (!times.is_empty()).then(|| Summary::of(&times.iter().map(f).collect::<Vec<_>>()))
        };
        let gpu = median(|g| g.total_ms);
        let timings = crate::bench::CaptureTimings {
            frames: reports.len(),
            setup_ms: setup.as_secs_f64() * 1e3,
            wall_ms: total.as_secs_f64() * 1e3,
            first_pipelines_ms: first.cpu_pipelines_ms,
            first_record_ms: first.cpu_record_ms,
            first_gpu_ms: first.gpu.map(|g| g.total_ms),
            gpu_median_ms: gpu.map(|s| s.median),
            gpu_min_ms: gpu.map(|s| s.min),
            last_build_ms: last.cpu_build_ms,
            last_record_ms: last.cpu_record_ms,
            pass_median_ms: (!times.is_empty()).then(|| crate::bench::PassTimes {
                shadows: of_median(&times, |g| g.shadows_ms),
                simulation: of_median(&times, |g| g.simulation_ms),
                particles: of_median(&times, |g| g.particles_ms),
                geometry: of_median(&times, |g| g.geometry_ms),
                shading: of_median(&times, |g| g.shading_ms),
                post: of_median(&times, |g| g.post_ms),
            }),
            shadow_layers_drawn: drawn,
            shadow_layers_kept: kept,
        };
        let json = serde_json::to_string_pretty(&timings).context("the capture's timings")? + "\n";
        crate::files::write_file(path, json.as_bytes()).map_err(anyhow::Error::msg)?;
    }
    let lod = lod_summary(&scene, &capture.frame);
    if !lod.is_empty() {
        eprintln!("sphere tessellation (slices x stacks): {lod}");
    }
    println!("wrote {}", args.out.display());
    headless_report(headless, args.gpu.validation)
}

/// The median of `f` over `times`.
fn of_median(times: &[crate::render::GpuTimes], f: fn(&crate::render::GpuTimes) -> f64) -> f64 {
    Summary::of(&times.iter().map(f).collect::<Vec<_>>()).median
}

/// Spheres a capture names with their tessellation; the rest are counted.
const LOD_NAMED: usize = 8;

/// The tessellation each generated sphere got in `frame` ("red ball 28x14, ..."): the first
/// [`LOD_NAMED`], then how many more and how many tessellations they share (a 100,000-node
/// scene would otherwise print a line of megabytes).
fn lod_summary(scene: &Scene, frame: &FrameData) -> String {
    let spheres: Vec<(usize, (u32, u32))> = (frame.draws.iter())
        .filter_map(|draw| match draw.mesh {
            MeshKey::Sphere { slices, stacks } => Some((draw.node_id, (slices, stacks))),
            _ => None,
        })
        .collect();
    let named = spheres
        .iter()
        .take(LOD_NAMED)
        .map(|(node, (slices, stacks))| format!("{} {slices}x{stacks}", crate::files::cut(&scene.nodes[*node].name)));
    let mut text = named.collect::<Vec<_>>().join(", ");
    if spheres.len() > LOD_NAMED {
        let kinds: std::collections::BTreeSet<(u32, u32)> = spheres.iter().map(|s| s.1).collect();
        let range = |pick: fn(&(u32, u32)) -> u32| {
            let v: Vec<u32> = kinds.iter().map(pick).collect();
            (v.iter().copied().min().unwrap_or(0), v.iter().copied().max().unwrap_or(0))
        };
        let ((s0, s1), (t0, t1)) = (range(|k| k.0), range(|k| k.1));
        let more = spheres.len() - LOD_NAMED;
        text.push_str(&format!(", and {more} more ({} tessellations in all, {s0}x{t0} to {s1}x{t1})", kinds.len()));
    }
    text
}

/// Tears down (so leak reports count) and reports the validation messages.
fn headless_report(headless: Headless, validation: bool) -> Result<()> {
    let instance = headless.instance.clone();
    drop(headless);
    if validation {
        let n = instance.canary().count();
        println!("{n} validation messages");
        if n != 0 {
            bail!("{n} validation messages (see above)");
        }
    }
    Ok(())
}

/// A capture too large for one frame (or asked for in tiles), streamed to the PNG.
fn capture_tiled(args: &CaptureArgs, scene: &mut Scene, settings: &RenderSettings, extent: vk::Extent2D) -> Result<()> {
    let started = Instant::now();
    let tile = args.tile.unwrap_or(tiled::DEFAULT_TILE);
    let device = args.gpu.device.clone();
    let report = tiled::capture(scene, settings, extent, tile, args.gpu.validation, device, &args.out)?;
    let r = report.render_extent;
    eprintln!(
        "{}x{} {} in {} tiles of up to {tile}x{tile} (rendered {}x{} each, with margins): {:.1} s",
        extent.width,
        extent.height,
        settings.model.name(),
        report.tiles,
        r.width,
        r.height,
        started.elapsed().as_secs_f64()
    );
    println!("wrote {}", args.out.display());
    if args.gpu.validation {
        let n = report.validation_messages;
        println!("{n} validation messages");
        if n != 0 {
            bail!("{n} validation messages (see above)");
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    /// 10,000 spheres: the line names eight and counts the rest, in well under a kilobyte.
    #[test]
    fn the_tessellation_line_stays_short() {
        let mut scene = crate::scene::demo::grid(10_000);
        scene.update_world();
        let extent = ash::vk::Extent2D { width: 320, height: 180 };
        let frame = crate::render::frame_data::build(&scene, &crate::render::RenderSettings::default(), extent);
        let line = super::lod_summary(&scene, &frame);
        let drawn = frame.draws.len();
        assert!(drawn > 1_000, "{drawn} spheres drawn");
        assert!(line.len() < 600, "{} bytes: {line}", line.len());
        assert!(line.contains(&format!("and {} more", drawn - super::LOD_NAMED)), "{line}");
    }
}
