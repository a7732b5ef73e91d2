//! The bench's sections, and `illum bench --only`: the core (floor, method variants, demo,
//! node scaling and culling, start-up: bench.csv, bench.txt and the charts) and the sections
//! beside it, which write their own CSV and charts. A run without the core leaves bench.txt
//! as it was and prints what it measured.

use super::{large_mesh, lights, lines, meshes, particles, pbr, peer_scenes, shadows, windowed, BenchConfig};
use crate::render::headless::Headless;
use anyhow::Result;
use ash::vk;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Section {
    /// Floor, method variants, demo, node scaling, culling, start-up (bench.csv, bench.txt).
    Core,
    /// Particle integrators and stability (particles.csv, particles.svg).
    Particles,
    /// A 2-million-triangle OBJ loaded and drawn.
    LargeMesh,
    /// Real meshes under every anti-aliasing method (meshes.csv, meshes.svg).
    Meshes,
    /// Contour lines by every method against their own truth (lines.csv, lines.svg).
    Lines,
    /// The demo in a real window.
    Windowed,
    /// The glTF scenes Sascha Willems' examples draw, from their cameras (peer-scenes.json).
    PeerScenes,
    /// The PBR model's variants: specular anti-aliasing × energy compensation (pbr.csv, pbr.svg).
    Pbr,
    /// Frame time against the number of point lights, culled per tile and not (lights.csv, lights.svg).
    Lights,
    /// Shadow map size × filter × cascades against the visibility rays (shadows.csv, shadows.svg).
    Shadows,
}

impl BenchConfig {
    /// Whether the run measures `section` (every section when `only` is empty).
    pub fn wants(&self, section: Section) -> bool {
        self.only.is_empty() || self.only.contains(&section)
    }
}

/// What the sections beside the core measured headless: their report lines (empty when not
/// run).
#[derive(Default)]
pub struct Tail {
    pub particles: String,
    pub large_mesh: String,
    pub meshes: String,
    pub lines: String,
    pub peer_scenes: String,
    pub pbr: String,
    pub lights: String,
    pub shadows: String,
}

/// Runs the headless sections `args` asks for, at `extent` with `frames` timed frames.
pub fn headless_sections(
    args: &BenchConfig,
    h: &mut Headless,
    extent: vk::Extent2D,
    (frames, warmup): (usize, usize),
    bar: &indicatif::ProgressBar,
) -> Result<Tail> {
    let mut tail = Tail::default();
    if args.wants(Section::Particles) {
        bar.set_message("particles");
        tail.particles = particles::measure(h, &args.out, args.quick)?;
    }
    bar.inc(1);
    if args.wants(Section::LargeMesh) {
        bar.set_message("large mesh");
        tail.large_mesh = large_mesh::measure(h, args.quick)?;
    }
    bar.inc(1);
    if args.wants(Section::Meshes) {
        bar.set_message("meshes");
        let gpu = (args.validation, args.device.clone());
        tail.meshes = meshes::measure((h, extent), &args.out, gpu, frames, warmup, args.quick)?;
    }
    bar.inc(1);
    if args.wants(Section::Lines) {
        bar.set_message("contour lines");
        let gpu = (args.validation, args.device.clone());
        tail.lines = lines::measure((h, extent), &args.out, gpu, frames, warmup, args.quick)?;
    }
    bar.inc(1);
    if args.wants(Section::PeerScenes) {
        bar.set_message("peer scenes");
        let peers = args.peer_times.as_deref();
        tail.peer_scenes = peer_scenes::measure((h, extent), &args.out, frames, args.quick, peers)?;
    }
    bar.inc(1);
    if args.wants(Section::Pbr) {
        bar.set_message("PBR");
        let gpu = (args.validation, args.device.clone());
        tail.pbr = pbr::measure((h, extent), &args.out, gpu, frames, warmup)?;
    }
    bar.inc(1);
    if args.wants(Section::Lights) {
        bar.set_message("lights");
        tail.lights = lights::measure((h, extent), &args.out, frames, warmup, args.quick)?;
    }
    bar.inc(1);
    if args.wants(Section::Shadows) {
        bar.set_message("shadows");
        let gpu = (args.validation, args.device.clone());
        tail.shadows = shadows::measure((h, extent), &args.out, gpu, (frames, warmup), args.quick)?;
    }
    bar.inc(1);
    Ok(tail)
}

/// The demo in a real window, and with 262,144 particles (`quick`: 4096): the frame a user
/// sees. `headless_ms`: the core's headless GPU time of the demo, for comparison.
pub fn windowed_report(args: &BenchConfig, (width, height): (u32, u32), headless_ms: Option<f64>) -> String {
    if !args.wants(Section::Windowed) {
        return String::new();
    }
    let beside = headless_ms.map(|ms| format!("; headless GPU {ms:.2} ms")).unwrap_or_default();
    let mut report = match windowed::measure(width, height, if args.quick { 20 } else { 120 }, None, &[]) {
        Ok((frame, gpu)) => format!(
            "demo in a real window (mailbox, {width}x{height}): median frame {frame:.2} ms{}{beside}\n",
            gpu.map(|g| format!(", GPU {g:.2} ms")).unwrap_or_default()
        ),
        Err(why) => format!("demo in a real window: not measured ({why})\n"),
    };
    // The viewer's clock gives the simulation the steps a frame's budget allows
    // (SIM_BUDGET_MS), so this is the frame a user sees.
    let slots = if args.quick { 4096 } else { 262_144 };
    let frames = if args.quick { 20 } else { 120 };
    let particle_window = windowed::particle_demo(&std::env::temp_dir(), slots).and_then(|scene| {
        let measured = windowed::measure(width, height, frames, Some(&scene), &[]);
        let _ = std::fs::remove_file(&scene);
        measured
    });
    report += &match particle_window {
        Ok((frame, gpu)) => format!(
            "demo with {slots} particles in a real window: median frame {frame:.2} ms{}\n",
            gpu.map(|g| format!(", GPU {g:.2} ms")).unwrap_or_default()
        ),
        Err(why) => format!("demo with {slots} particles in a real window: not measured ({why})\n"),
    };
    report
}

/// A run without the core: the sections asked for, printed; bench.txt is left alone.
pub fn run_without_core(args: &BenchConfig, extent: vk::Extent2D, timing: (usize, usize)) -> Result<()> {
    let bar = indicatif::ProgressBar::new(9);
    let mut h = Headless::new(extent, args.validation, args.device.clone())?;
    let tail = headless_sections(args, &mut h, extent, timing, &bar)?;
    drop(h);
    let window = windowed_report(args, (extent.width, extent.height), None);
    bar.finish_and_clear();
    let t = &tail;
    print!("{window}{}{}{}{}{}{}{}", t.large_mesh, t.meshes, t.lines, t.peer_scenes, t.pbr, t.lights, t.particles);
    Ok(())
}
