//! The GPU particle system under validation, against the f64 reference simulation
//! (`reference::particles`) and the ray-cast reference frame, and where methods fail:
//! stiff drag, tunnelling, a far emitter, pause/resume determinism.

mod common;

use glam::DVec3;
use illum::accuracy::evaluate;
use illum::common::settings::{Model, RenderSettings};
use illum::reference::particles::{ParticleSim, NONE};
use illum::render::particle_data::ParticleSlot;
use illum::scene::demo;
use illum::scene::emitter::{CollisionTest, Emitter, EmitterShape, Integrator};
use illum::scene::graph::{Scene, Shape, Transform};

/// Renders one small frame with the particles at `steps` steps and reads the slots back.
fn gpu_slots(h: &mut common::TestGpu, scene: &mut Scene, steps: u64) -> Vec<ParticleSlot> {
    let time = steps as f64 * scene.simulation.time_step;
    let settings = RenderSettings { particle_time: Some(time), ..RenderSettings::default() };
    h.render_frames(scene, &settings, 1).expect("render");
    assert_eq!(h.renderer.particle_steps(), steps);
    h.renderer.read_particles().expect("read back")
}

fn emitter(node: usize, shape: EmitterShape) -> Emitter {
    Emitter {
        name: "test".into(),
        node,
        shape,
        rate: 600.0,
        lifetime: 10.0,
        speed: 2.0,
        cone_deg: 25.0,
        radius: 0.02,
        material: 0,
        max_count: 512,
        drag: 0.5,
        turbulence: 0.0,
        turbulence_scale: 1.0,
        restitution: 0.5,
        friction: 0.3,
    }
}

/// A floor and an emitter node at `height`, rotated by `pitch_deg` about x (180: pointing down).
fn floor_scene(offset: DVec3, height: f64, pitch_deg: f64, e: impl Fn(usize) -> Emitter) -> Scene {
    let mut s = demo::analytic();
    s.nodes.clear();
    s.add(None, "floor", Transform::at(offset), Some(Shape::Plane { size: 40.0 }), 0);
    let rotation = glam::DQuat::from_rotation_x(pitch_deg.to_radians());
    let node = s.add(
        None,
        "nozzle",
        Transform { translation: offset + DVec3::Y * height, rotation, ..Default::default() },
        None,
        0,
    );
    s.emitters.push(e(node));
    s.update_world();
    s.simulation.origin = s.nodes[node].world().w_axis.truncate();
    s
}

/// After K steps (births, turbulence, bounces off the ball, table and floor of the demo) the
/// GPU's f32 positions stay within a bound that grows linearly with K: each step rounds a
/// position of size X and a displacement V dt once more, K (X + V dt) 2^-24 in all, times a
/// factor for the few operations per step and the amplification at bounces (measured).
#[test]
fn gpu_particles_follow_the_f64_reference() {
    let Some(mut h) = common::headless(64, 36) else { return };
    let mut scene = demo::demo().expect("demo");
    let dt = scene.simulation.time_step;
    for k in [30u64, 120, 360] {
        let gpu = gpu_slots(&mut h, &mut scene, k);
        let mut cpu = ParticleSim::new(&scene);
        cpu.run(k);
        assert_eq!(gpu.len(), cpu.particles.len());
        let mut errors = Vec::new();
        for (g, c) in gpu.iter().zip(&cpu.particles) {
            assert_eq!(g.key, c.key, "the same particles live on both");
            if c.key != NONE {
                errors.push((DVec3::from(g.position.map(f64::from)) - c.position).length());
            }
        }
        errors.sort_by(f64::total_cmp);
        let (x, v) = (3.0, 6.0); // the demo's largest |position| (from the spout) and speed
        let bound = 64.0 * k as f64 * (x + v * dt) * f64::powi(2.0, -24);
        let within = errors.iter().filter(|&&e| e <= bound).count() as f64 / errors.len() as f64;
        let p = |q: f64| errors[((errors.len() - 1) as f64 * q) as usize];
        eprintln!(
            "K = {k}: {} live, |Δx| median {:.2e}, p99 {:.2e}, max {:.2e}; bound {bound:.2e}, {:.1}% within",
            errors.len(),
            p(0.5),
            p(0.99),
            p(1.0),
            within * 100.0
        );
        assert!(errors.len() > 50, "particles are alive");
        assert!(p(0.5) <= bound / 8.0, "typical drift far below the bound");
        assert!(within >= 0.99, "at least 99% of particles within the bound");
    }
    common::finish(h);
}

/// Particles are surfaces like any other: a frame of the analytic scene with an emitter's
/// particles in it against the ray-cast reference (which traces the reference simulation's
/// spheres), inside silhouettes, under both models, with wood and contours.
#[test]
fn a_frame_with_particles_matches_the_reference() {
    let Some(mut h) = common::headless(384, 216) else { return };
    let mut scene = demo::analytic();
    let stand = scene.nodes.iter().position(|n| n.name == "red ball").expect("red ball");
    let wood = scene.materials.iter().position(|m| m.wood).expect("wood");
    let mut e = emitter(stand, EmitterShape::Sphere { radius: 0.6 });
    (e.radius, e.rate, e.max_count, e.material, e.speed) = (0.07, 60.0, 64, wood, 1.2);
    scene.emitters.push(e);
    scene.simulation.origin = scene.nodes[stand].world().w_axis.truncate();
    for model in Model::ALL {
        let settings =
            common::with_detector(RenderSettings { model, particle_time: Some(0.5), ..RenderSettings::default() });
        let (acc, gpu, reference) = evaluate(&mut h, &mut scene, &settings).expect("render");
        let s = acc.colour;
        let name = format!("particles-{}", model.name());
        eprintln!(
            "{name}: mean {:.3}/255, p99 {:.0}/255 over {} interior px; F1 {:.3}",
            s.mean, s.p99, s.pixels, acc.contour_f1
        );
        if s.mean > 1.0 || s.p99 > 4.0 {
            let at = common::write_failure(&name, &gpu, &reference.image);
            panic!("{name}: mean {:.3}, p99 {} (images at {at}-*.png)", s.mean, s.p99);
        }
        let without = RenderSettings { particle_time: None, ..settings.clone() };
        let (_, plain, _) = evaluate(&mut h, &mut scene, &without).expect("render");
        assert_ne!(plain.data, gpu.data, "{name}: the particles are in the image");
        if model == Model::Gooch {
            assert!(acc.contour_f1 >= 0.9, "{name}: contours around particles, F1 {:.3}", acc.contour_f1);
        }
    }
    common::finish(h);
}

/// Drag k = 60/s at dt = 1/30 s (k dt = 2): explicit Euler's velocity factor 1 − k dt = −1
/// never decays and at k = 90/s (factor −2) diverges; the exact step stays at the terminal velocity.
#[test]
fn stiff_drag_breaks_explicit_euler_not_the_exact_step() {
    let Some(mut h) = common::headless(64, 36) else { return };
    let mut results = Vec::new();
    for integrator in [Integrator::ExplicitEuler, Integrator::Exact] {
        let mut scene =
            floor_scene(DVec3::ZERO, 50.0, 0.0, |n| Emitter { drag: 90.0, ..emitter(n, EmitterShape::Point) });
        scene.simulation.time_step = 1.0 / 30.0;
        scene.simulation.integrator = integrator;
        let gpu = gpu_slots(&mut h, &mut scene, 30);
        let speed = gpu
            .iter()
            .filter(|s| s.key != NONE)
            .map(|s| glam::Vec3::from(s.velocity).length())
            .fold(0.0f32, |m, v| if v.is_finite() { m.max(v) } else { f32::INFINITY });
        eprintln!("{}: largest speed after 1 s {speed:e}", integrator.name());
        results.push(speed);
    }
    let terminal = 9.81 / 90.0;
    assert!(results[0] > 1e6, "explicit Euler diverges");
    assert!(results[1] < terminal * 1.5 + 1e-3, "the exact step settles at g / k");
    common::finish(h);
}

/// 50 units/s straight down at dt = 1/60: 0.83 units per step, 40 times the radius. The
/// discrete (overlap) test loses particles through the floor; the swept test loses none.
#[test]
fn swept_contacts_never_tunnel() {
    let Some(mut h) = common::headless(64, 36) else { return };
    let mut lost = Vec::new();
    for test in [CollisionTest::Discrete, CollisionTest::Swept] {
        let mut scene = floor_scene(DVec3::ZERO, 1.0, 180.0, |n| Emitter {
            speed: 50.0,
            cone_deg: 5.0,
            drag: 0.0,
            ..emitter(n, EmitterShape::Disc { radius: 0.3 })
        });
        scene.simulation.time_step = 1.0 / 60.0;
        scene.simulation.collisions = test;
        let gpu = gpu_slots(&mut h, &mut scene, 60);
        let origin = scene.simulation.origin;
        let live: Vec<_> = gpu.iter().filter(|s| s.key != NONE).collect();
        let below = live.iter().filter(|s| origin.y + (s.position[1] as f64) < 0.0).count();
        let mut cpu = ParticleSim::new(&scene).with_collisions(test);
        cpu.run(60);
        let cpu_below = cpu.spheres().iter().filter(|s| s.0.y < 0.0).count();
        eprintln!("{test:?}: {below} of {} particles below the floor (reference: {cpu_below})", live.len());
        lost.push(below);
    }
    assert!(lost[0] > 100, "the discrete test tunnels");
    assert_eq!(lost[1], 0, "the swept test never does");
    common::finish(h);
}

/// Reruns, pauses and far emitters: the state after n steps depends on n alone (two runs and
/// a run that stops at 60 and goes on to 90 are equal bit for bit), and an emitter 10⁶ units
/// from the origin moves its particles as one at the origin does (positions are kept relative
/// to the simulation origin).
#[test]
fn steps_are_deterministic_and_far_emitters_keep_precision() {
    let Some(mut h) = common::headless(64, 36) else { return };
    let make = |offset| {
        floor_scene(offset, 1.0, 0.0, |n| Emitter {
            turbulence: 0.8,
            ..emitter(n, EmitterShape::Sphere { radius: 0.1 })
        })
    };
    let mut scene = make(DVec3::ZERO);
    let straight = gpu_slots(&mut h, &mut scene, 90);
    let mut scene = make(DVec3::ZERO);
    scene.simulation.seed = 2; // another scene: the renderer starts over
    gpu_slots(&mut h, &mut scene, 10);
    let mut scene = make(DVec3::ZERO);
    gpu_slots(&mut h, &mut scene, 60);
    gpu_slots(&mut h, &mut scene, 60); // paused: no step
    let resumed = gpu_slots(&mut h, &mut scene, 90);
    // Bytes, not floats: empty slots hold NaN positions (the fill pattern), equal as bits.
    let bytes = |s: &[ParticleSlot]| bytemuck::cast_slice::<ParticleSlot, u8>(s).to_vec();
    assert!(bytes(&straight) == bytes(&resumed), "pause and resume give the same state as a straight run");
    let mut far = make(DVec3::new(1e6, 0.0, -1e6));
    let far_slots = gpu_slots(&mut h, &mut far, 90);
    let worst = straight
        .iter()
        .zip(&far_slots)
        .filter(|(a, _)| a.key != NONE)
        .map(|(a, b)| (glam::Vec3::from(a.position) - glam::Vec3::from(b.position)).length())
        .fold(0.0f32, f32::max);
    eprintln!("emitter at 10^6: largest difference from the emitter at the origin {worst:e}");
    assert!(worst < 1e-4, "the far emitter keeps f32 precision");
    common::finish(h);
}

/// The splat (small particles kept per pixel by a compute shader, resolved once per pixel)
/// and the rasterized impostors draw the same particles: a dense cloud of small particles
/// (splatted) and one of large ones (too large to splat, rasterized even with the splat on),
/// side by side in two views, supersampled (a G-buffer twice the size), with wood. Pixels
/// may differ only where two particles' hits tie or a ray grazes a silhouette (the splat's
/// ray through the pixel centre against the impostor's interpolated one); and a splatted
/// frame is the same bytes when rendered again (the nearest-hit minimum ignores order).
#[test]
fn the_splat_and_the_impostors_draw_the_same_particles() {
    let Some(mut h) = common::headless(320, 180) else { return };
    let mut scene = demo::demo().expect("demo");
    let mut large = scene.emitters[0].clone();
    (large.name, large.radius, large.max_count) = ("large".into(), 0.45, 64);
    let small = &mut scene.emitters[0];
    (small.max_count, small.rate) = (4096, 8192.0);
    scene.emitters.push(large);
    let settings = RenderSettings {
        compare: true,
        aa: illum::common::settings::Antialiasing::Ssaa,
        particle_time: Some(0.6),
        ..RenderSettings::default()
    };
    let raster = RenderSettings { particle_splat: false, ..settings.clone() };
    let (splat, _) = h.capture(&mut scene, &settings, 1).expect("render");
    let (again, _) = h.capture(&mut scene, &settings, 1).expect("render");
    let (impostors, _) = h.capture(&mut scene, &raster, 1).expect("render");
    let (none, _) =
        h.capture(&mut scene, &RenderSettings { particle_time: None, ..settings.clone() }, 1).expect("render");
    assert_eq!(splat.data, again.data, "the splat is deterministic");
    let differ = |a: &illum::image::RgbaImage, b: &illum::image::RgbaImage, by: u8| {
        a.data
            .chunks_exact(4)
            .zip(b.data.chunks_exact(4))
            .filter(|(p, q)| (0..3).any(|i| p[i].abs_diff(q[i]) > by))
            .count()
    };
    let particles = differ(&splat, &none, 0);
    let (off, far_off) = (differ(&splat, &impostors, 1), differ(&splat, &impostors, 24));
    eprintln!(
        "splat vs impostors: {off} px differ by > 1/255, {far_off} by > 24/255, of {particles} px the particles change"
    );
    assert!(particles > 2000, "the particles cover {particles} px");
    if off * 100 > particles || far_off * 400 > particles {
        let at = common::write_failure("particle-splat", &splat, &impostors);
        panic!("splat and impostors differ at {off} px (> 1/255), {far_off} px (> 24/255) of {particles} (images at {at}-*.png)");
    }
    common::finish(h);
}
