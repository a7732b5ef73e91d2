//! The particle system's rows of `illum bench`: each integrator at several time steps
//! (position error after 1 s of flight against the f64 truth, against the GPU simulation
//! time), where methods fail (stiff drag, tunnelling), and cost against particle count.

use super::chart;
use crate::common::settings::RenderSettings;
use crate::reference::particles::{ParticleSim, NONE};
use crate::render::headless::Headless;
use crate::scene::demo;
use crate::scene::emitter::{CollisionTest, Emitter, EmitterShape, Integrator};
use crate::scene::graph::{Scene, Shape, Transform};
use crate::stats::Summary;
use anyhow::Result;
use glam::DVec3;
use std::fmt::Write as _;
use std::path::Path;

/// The truth's step: RK4 sub-steps of this length (s), with the same births.
const TRUTH_STEP: f64 = 1.0 / 3840.0;

/// A nozzle at the origin over a far floor: free flight in a curl-noise wind with drag.
fn flight(slots: u32, drag: f64, speed: f64, pitch_deg: f64, floor_y: f64) -> Scene {
    let mut s = demo::analytic();
    s.nodes.clear();
    s.add(None, "floor", Transform::at(DVec3::Y * floor_y), Some(Shape::Plane { size: 400.0 }), 0);
    let rotation = glam::DQuat::from_rotation_x(pitch_deg.to_radians());
    let node = s.add(None, "nozzle", Transform { rotation, ..Default::default() }, None, 0);
    s.emitters.push(Emitter {
        name: "bench".into(),
        node,
        shape: EmitterShape::Disc { radius: 0.2 },
        rate: slots as f64 * 2.0,
        lifetime: 10.0,
        speed,
        cone_deg: 30.0,
        radius: 0.02,
        material: 0,
        max_count: slots,
        drag,
        turbulence: 1.0,
        turbulence_scale: 1.0,
        restitution: 0.5,
        friction: 0.3,
    });
    s.update_world();
    s
}

fn settings_at(time: f64) -> RenderSettings {
    RenderSettings { particle_time: Some(time), ..RenderSettings::default() }
}

/// GPU simulation, impostor and whole-frame ms per frame (medians) with the particles moving
/// 1/60 s a frame. The impostors' time comes from a timestamp inside subpass 0, which a
/// rasterizer that defers draws (lavapipe bins them) may attribute late: the frame's total is
/// the number to trust.
fn frame_costs(
    h: &mut Headless,
    scene: &mut Scene,
    settings: &RenderSettings,
    frames: u32,
) -> Result<(Summary, Summary, Summary)> {
    let (_, reports) = h.capture(scene, settings, frames)?;
    let gpu: Vec<_> = reports.iter().skip(1).filter_map(|r| r.gpu).collect();
    let sim = Summary::of(&gpu.iter().map(|g| g.simulation_ms).collect::<Vec<_>>());
    let draw = Summary::of(&gpu.iter().map(|g| g.particles_ms).collect::<Vec<_>>());
    let total = Summary::of(&gpu.iter().map(|g| g.total_ms).collect::<Vec<_>>());
    Ok((sim, draw, total))
}

/// GPU simulation ms per second of simulated time, with the particles moving 1/60 s a frame:
/// the sum over the frames after the first, over the time they simulated.
fn simulation_ms_per_second(
    h: &mut Headless,
    scene: &mut Scene,
    settings: &RenderSettings,
    frames: u32,
) -> Result<f64> {
    let (_, reports) = h.capture(scene, settings, frames)?;
    let sum: f64 = reports.iter().skip(1).filter_map(|r| r.gpu).map(|g| g.simulation_ms).sum();
    Ok(sum / ((frames.max(2) - 1) as f64 / 60.0))
}

/// Mean distance of the GPU's live particles from the f64 truth after `steps`.
fn position_error(h: &mut Headless, scene: &mut Scene, steps: u64) -> Result<f64> {
    h.capture(scene, &settings_at(steps as f64 * scene.simulation.time_step), 1)?;
    let gpu = h.renderer.read_particles()?;
    let substeps = (scene.simulation.time_step / TRUTH_STEP).round() as u32;
    let mut truth = ParticleSim::new(scene).with_integrator(Integrator::Rk4, substeps);
    truth.run(steps);
    let (mut sum, mut n) = (0.0, 0);
    for (g, t) in gpu.iter().zip(&truth.particles) {
        if g.key != NONE && g.key == t.key {
            sum += (DVec3::from(g.position.map(f64::from)) - t.position).length();
            n += 1;
        }
    }
    Ok(if n > 0 { sum / n as f64 } else { f64::NAN })
}

/// Runs every particle measurement; returns the report's section and writes
/// `bench-particles.csv` and `particles.svg` into `out`.
pub fn measure(h: &mut Headless, out: &Path, quick: bool) -> Result<String> {
    let mut csv = String::from("case,integrator,time_step_s,particles,sim_ms,draw_ms_median,value,unit\n");
    let mut text = String::from("\nParticles (GPU medians per frame at 60 frames/s of simulated time)\n");
    let frames = if quick { 4 } else { 20 };
    // 1. Integrators × time steps: error after 1 s of flight (drag 2/s, wind 1 unit/s).
    let steps_list: &[f64] =
        if quick { &[1.0 / 60.0, 1.0 / 30.0] } else { &[1.0 / 240.0, 1.0 / 120.0, 1.0 / 60.0, 1.0 / 30.0] };
    let (error_slots, timing_slots) = if quick { (32, 1024) } else { (256, 65_536) };
    let mut points = Vec::new();
    let _ = writeln!(text, "  integrator, step: mean |Δx| after 1 s vs f64 RK4 at {TRUTH_STEP:.2e} s ({error_slots} particles); simulation ms ({timing_slots} particles)");
    for &dt in steps_list {
        for integrator in Integrator::ALL {
            let mut scene = flight(error_slots, 2.0, 3.0, 0.0, -1000.0);
            scene.simulation.time_step = dt;
            scene.simulation.integrator = integrator;
            let steps = scene.simulation.steps_for(1.0);
            let error = position_error(h, &mut scene, steps)?;
            let mut timing = flight(timing_slots, 2.0, 3.0, 0.0, -1000.0);
            timing.simulation.time_step = dt;
            timing.simulation.integrator = integrator;
            // Per simulated second, not per frame: frames 1/60 s apart take no step half the
            // time at dt 1/30 (a median frame of none), and four at 1/240.
            let per_second = simulation_ms_per_second(h, &mut timing, &settings_at(1.0), frames)?;
            let name = integrator.name();
            let _ = writeln!(
                text,
                "    {name:<20} dt 1/{:<4.0} error {error:.2e}  sim {per_second:.2} ms per simulated s",
                1.0 / dt
            );
            let _ = writeln!(csv, "integrator,{name},{dt:.6},{timing_slots},{per_second:.4},,{error:.4e},units");
            points.push(chart::Point {
                label: format!("{name} 1/{:.0}", 1.0 / dt),
                ms: per_second,
                error,
                highlight: integrator == Integrator::Exact && (dt - 1.0 / 120.0).abs() < 1e-9,
            });
        }
    }
    let svg = out.join("particles.svg");
    let title =
        format!("Particle integrators: position error after 1 s against simulation time ({timing_slots} particles)");
    chart::speed_vs_accuracy_axes(
        &svg,
        &title,
        &points,
        (
            "GPU simulation time per second of simulated time (ms)",
            "mean |position error| after 1 s vs f64 RK4 (units, log)",
        ),
        true,
    )
    .map_err(anyhow::Error::msg)?;

    // 2. Where methods fail: stiff drag (k dt = 3) and tunnelling (0.83 units per step).
    for integrator in Integrator::ALL {
        let mut scene = flight(512, 90.0, 2.0, 0.0, -1000.0);
        // Still air (the terminal velocity is then g / k) and no slot reused within the second.
        (scene.emitters[0].turbulence, scene.emitters[0].rate) = (0.0, 512.0);
        scene.simulation.time_step = 1.0 / 30.0;
        scene.simulation.integrator = integrator;
        h.capture(&mut scene, &settings_at(1.0), 1)?;
        let fastest = h
            .renderer
            .read_particles()?
            .iter()
            .filter(|s| s.key != NONE)
            .map(|s| glam::Vec3::from(s.velocity).length())
            .fold(0.0f32, |m, v| if v.is_finite() { m.max(v) } else { f32::INFINITY });
        let _ = writeln!(text, "  stiff drag k = 90/s at dt 1/30 (k dt = 3): {:<20} largest speed after 1 s {fastest:.3e} (terminal g/k = 0.109)", integrator.name());
        let _ = writeln!(csv, "stiff-drag,{},{:.6},512,,,{fastest:.4e},units/s", integrator.name(), 1.0 / 30.0);
    }
    for test in [CollisionTest::Discrete, CollisionTest::Swept] {
        let mut scene = flight(512, 0.0, 50.0, 180.0, -1.0);
        scene.emitters[0].cone_deg = 5.0;
        scene.simulation.time_step = 1.0 / 60.0;
        scene.simulation.collisions = test;
        h.capture(&mut scene, &settings_at(1.0), 1)?;
        let slots = h.renderer.read_particles()?;
        let live = slots.iter().filter(|s| s.key != NONE).count();
        let lost = slots.iter().filter(|s| s.key != NONE && s.position[1] < -1.0).count();
        let _ = writeln!(
            text,
            "  tunnelling at 50 units/s, dt 1/60: {test:?} test loses {lost} of {live} particles through the floor"
        );
        let _ = writeln!(csv, "tunnelling,{test:?},{:.6},{live},,,{lost},particles lost", 1.0 / 60.0);
    }

    // 3. Scale: the demo scene with its emitter at 1k … 1M slots, all alive.
    let counts: &[u32] = if quick { &[1024, 4096] } else { &[1024, 4096, 16_384, 65_536, 262_144, 1_048_576] };
    let _ = writeln!(
        text,
        "  demo scene, particles: simulation ms, drawing ms (the splat's compute pass + impostor and resolve draws, \
         timestamps in subpass 0), whole frame ms, simulation ns per particle; \"rasterized\": the splat off, every \
         particle an impostor"
    );
    for &n in counts {
        let mut scene = demo::demo()?;
        let e = &mut scene.emitters[0];
        (e.max_count, e.rate) = (n, n as f64 / 0.5);
        // Fewer frames where one takes seconds on a CPU rasterizer.
        let frames = if n > 65_536 { frames.min(6) } else { frames };
        let splat = settings_at(0.6);
        let raster = RenderSettings { particle_splat: false, ..splat.clone() };
        let variants: &[(&str, &RenderSettings)] =
            if n >= 65_536 && !quick { &[("", &splat), (" rasterized", &raster)] } else { &[("", &splat)] };
        for (label, settings) in variants {
            let (sim, draw, total) = frame_costs(h, &mut scene, settings, frames)?;
            let per = sim.median * 1e6 / n as f64;
            let _ = writeln!(
                text,
                "    {n:>8}{label}: simulation {:>8.3} ms, drawing {:>8.3} ms, frame {:>8.2} ms, {per:.1} ns per particle",
                sim.median, draw.median, total.median
            );
            let _ = writeln!(
                csv,
                "{},exact,{:.6},{n},{:.4},{:.4},{per:.3},simulation ns per particle (frame {:.3} ms)",
                if label.is_empty() { "scale" } else { "scale-rasterized" },
                scene.simulation.time_step,
                sim.median,
                draw.median,
                total.median
            );
        }
    }
    crate::files::write_file(&out.join("bench-particles.csv"), csv.as_bytes()).map_err(anyhow::Error::msg)?;
    Ok(text)
}
