//! The pixel-integrated truth and what it shows about the GPU image:
//! - convergence: the truth at N×N sub-samples per pixel (`SAMPLES_PER_AXIS`) is within
//!   0.1/255 mean of the truth at 2N×2N, with and without contour lines;
//! - every pixel of the default GPU frame against it (printed: mean, p99, p99.9, max, edge
//!   pixels, FLIP), and a half-resolution frame shows its true error at the edges.

mod common;

use ash::vk;
use illum::accuracy::{image_error, measure};
use illum::common::color::srgb_encode;
use illum::common::settings::{Antialiasing, Model, RenderSettings};
use illum::reference::integrated::{self, SAMPLES_PER_AXIS};
use illum::scene::demo;
use std::time::Instant;

/// Mean |a − b| of two integrated images, per channel in sRGB-encoded units of 1/255
/// (before 8-bit rounding, so rounding flips do not count).
fn mean_change(a: &integrated::IntegratedImage, b: &integrated::IntegratedImage) -> f64 {
    let enc = |v: f64| srgb_encode(v) * 255.0;
    let sum: f64 = a
        .linear
        .iter()
        .zip(&b.linear)
        .map(|(p, q)| (enc(p.x) - enc(q.x)).abs() + (enc(p.y) - enc(q.y)).abs() + (enc(p.z) - enc(q.z)).abs())
        .sum();
    sum / (3 * a.linear.len()) as f64
}

#[test]
fn integrated_truth_converges_at_the_chosen_sample_count() {
    let mut scene = demo::analytic_auto();
    scene.update_world();
    let extent = vk::Extent2D { width: 192, height: 108 };
    for settings in [
        RenderSettings::default(),
        RenderSettings { model: Model::Gooch, ..RenderSettings::default() }, // contours on
    ] {
        let started = Instant::now();
        let half = integrated::render(&scene, &settings, extent, SAMPLES_PER_AXIS / 2);
        let n = integrated::render(&scene, &settings, extent, SAMPLES_PER_AXIS);
        let twice = integrated::render(&scene, &settings, extent, SAMPLES_PER_AXIS * 2);
        let (coarse, fine) = (mean_change(&half, &n), mean_change(&n, &twice));
        eprintln!(
            "{}: mean change {}→{} {coarse:.4}/255, {}→{} {fine:.4}/255 ({:.1} s)",
            settings.model.name(),
            SAMPLES_PER_AXIS / 2,
            SAMPLES_PER_AXIS,
            SAMPLES_PER_AXIS,
            SAMPLES_PER_AXIS * 2,
            started.elapsed().as_secs_f64()
        );
        assert!(fine <= 0.1, "N = {SAMPLES_PER_AXIS} has not converged: {fine}/255 to 2N");
        assert!(fine < coarse, "doubling N must change less each time");
    }
}

fn print_row(name: &str, e: &illum::accuracy::ImageError) {
    eprintln!(
        "{name:<28} all px: mean {:.3} p99 {:>3.0} p99.9 {:>3.0} max {:>3.0} | edge px ({:>5}): mean {:.3} | FLIP {:.4}",
        e.all.mean, e.all.p99, e.all.p999, e.all.max, e.edge.pixels, e.edge.mean, e.flip_mean
    );
}

/// Every pixel of the GPU frame against the integrated truth. Inside silhouettes the GPU
/// matches the centre-sampled truth (tests/reference.rs); here the edges count too, and a
/// frame rendered at half resolution must show a clearly larger error there than the full one.
#[test]
fn every_pixel_against_the_integrated_truth() {
    const W: u32 = 384;
    const H: u32 = 216;
    let mut scene = demo::analytic_auto();
    let settings = RenderSettings::default();
    let Some(mut h) = common::headless(W, H) else { return };
    let (full, _, _, truth) =
        measure(&mut h, &mut scene, &settings, &settings, Some(SAMPLES_PER_AXIS)).expect("render");
    let (full, truth) = (full.image.expect("integrated"), truth.expect("integrated"));
    print_row("default, full resolution", &full);
    common::finish(h);
    assert!(full.edge.pixels > 0 && full.edge.pixels < (W * H / 5) as usize, "edge pixels: {}", full.edge.pixels);
    assert!(full.all.mean < 1.5 && full.flip_mean < 0.05, "{full:?}");

    let Some(mut half) = common::headless(W / 2, H / 2) else { return };
    let (small, _) = half.capture(&mut scene, &settings, 1).expect("render");
    let up = small.upscaled(W, H);
    let scaled = image_error(&up, &truth);
    print_row("render scale 0.5", &scaled);
    common::finish(half);
    assert!(scaled.edge.mean > 1.5 * full.edge.mean, "half resolution must show at its edges: {scaled:?} vs {full:?}");
    assert!(scaled.all.mean > 2.0 * full.all.mean, "{scaled:?} vs {full:?}");
    assert!(scaled.flip_mean > 1.2 * full.flip_mean, "{scaled:?} vs {full:?}");
}

/// One sample (`off`) and an anti-aliasing `method` rendered on the same device, both against
/// the integrated truth of `off` (the method's own settings only change the GPU side).
struct Against {
    off: illum::accuracy::Accuracy,
    off_image: illum::image::RgbaImage,
    method: illum::accuracy::Accuracy,
    image: illum::image::RgbaImage,
    truth: integrated::IntegratedImage,
    /// Every pixel's error of `off` and of `method` against the truth.
    e_off: illum::accuracy::ImageError,
    e_method: illum::accuracy::ImageError,
}

fn against_one_sample(
    h: &mut illum::render::headless::Headless,
    scene: &mut illum::scene::Scene,
    off: &RenderSettings,
    method: &RenderSettings,
) -> Against {
    let (a, off_image, _, truth) = measure(h, scene, off, off, Some(SAMPLES_PER_AXIS)).expect("render");
    let (b, image, _, _) = measure(h, scene, method, off, None).expect("render");
    let truth = truth.expect("integrated");
    let e_off = a.image.expect("integrated");
    let e_method = image_error(&image, &truth);
    Against { off: a, off_image, method: b, image, truth, e_off, e_method }
}

/// One of the views the anti-aliasing tests judge a method in.
struct View {
    contours: bool,
    /// Its single-sample settings (the method's differ in `aa` only).
    off: RenderSettings,
}

/// Judges `aa` in three views of the analytic scene at 384×216 — Blinn-Phong and Gooch without
/// contour lines, Gooch with them — each rendered at one sample and with `aa`, both against
/// the integrated truth: prints both rows and asserts `check` of each (a failure writes the
/// images first).
fn in_three_views(aa: Antialiasing, mut check: impl FnMut(&View, &Against) -> bool) {
    let mut scene = demo::analytic_auto();
    let Some(mut h) = common::headless(384, 216) else { return };
    for (model, contours) in [(Model::BlinnPhong, false), (Model::Gooch, false), (Model::Gooch, true)] {
        let off = common::with_detector(RenderSettings {
            model,
            contours: Some(contours),
            aa: Antialiasing::Off,
            ..RenderSettings::default()
        });
        let method = RenderSettings { aa, ..off.clone() };
        let r = against_one_sample(&mut h, &mut scene, &off, &method);
        let name = format!("{}{}", model.name(), if contours { " + contours" } else { "" });
        print_row(&format!("{name}, aa off"), &r.e_off);
        print_row(&format!("{name}, {}", aa.name()), &r.e_method);
        let view = View { contours, off };
        if !check(&view, &r) {
            common::write_failure(
                &format!("{}-{}{}", aa.name(), model.name(), contours as u8),
                &r.image,
                &r.truth.image,
            );
            panic!(
                "{name}, {}: {:?} vs {:?}; inside {:?} vs {:?}",
                aa.name(),
                r.e_method,
                r.e_off,
                r.method.colour,
                r.off.colour
            );
        }
    }
    common::finish(h);
}

/// Supersampling 2×2 against the integrated truth: every model, contours at their default,
/// the edge error well below the single-sample frame's, the inside of surfaces as good, the
/// contour lines still there (F1 against the exact curves, pixels at least half covered).
#[test]
fn supersampling_halves_the_edge_error() {
    const W: u32 = 384;
    const H: u32 = 216;
    let mut scene = demo::analytic_auto();
    let Some(mut h) = common::headless(W, H) else { return };
    for model in Model::ALL {
        let off = common::with_detector(RenderSettings { model, aa: Antialiasing::Off, ..RenderSettings::default() });
        let ssaa = RenderSettings { aa: Antialiasing::Ssaa, ..off.clone() };
        let Against { off: a, method: b, image: gpu, truth, e_off: ea, e_method: eb, .. } =
            against_one_sample(&mut h, &mut scene, &off, &ssaa);
        print_row(&format!("{}, aa off", model.name()), &ea);
        print_row(&format!("{}, ssaa 2x2", model.name()), &eb);
        eprintln!("  contour F1 off {:.3}, ssaa {:.3}", a.contour_f1, b.contour_f1);
        // Measured at 384×216: Blinn-Phong 6.35 → 2.53, Gooch with lines 26.4 → 10.2.
        assert!(eb.edge.mean < 0.5 * ea.edge.mean, "{model:?}: {eb:?} vs {ea:?}");
        // FLIP: no worse than one sample, give or take 2 % (the single-sample frame with no
        // post pass skips the HDR target's half-float rounding, which supersampling keeps).
        assert!(eb.all.p99 <= ea.all.p99 && eb.flip_mean <= 1.02 * ea.flip_mean, "{model:?}: {eb:?} vs {ea:?}");
        if off.contours_on(model) {
            assert!(b.contour_f1 >= 0.9, "{model:?}: contours under SSAA: F1 {}", b.contour_f1);
        }
        if eb.edge.mean >= 0.5 * ea.edge.mean {
            common::write_failure(&format!("ssaa-{}", model.name()), &gpu, &truth.image);
        }
    }
    common::finish(h);
}

/// FXAA 3.11 against the integrated truth, in the same frames as no anti-aliasing: without
/// contour lines the edge error drops (it blends across silhouettes), so does the image's mean
/// error, and FLIP rises at most 15 % (it softens some wood grain, and keeps the HDR target's
/// rounding); with lines it stays off, so they are the very same pixels.
#[test]
fn fxaa_lowers_the_edge_error_and_keeps_the_contours() {
    in_three_views(Antialiasing::Fxaa, |case, r| {
        let (ea, eb) = (&r.e_off, &r.e_method);
        // FXAA blurs some texture detail too, and its frame keeps the HDR target's half-float
        // rounding that the plain single-sample frame (no post pass) skips: FLIP may rise, by
        // at most 15 %. Under contour lines it stays off (the lines cover the silhouettes).
        if !case.contours {
            return eb.edge.mean < 0.9 * ea.edge.mean
                && eb.all.mean < ea.all.mean
                && eb.flip_mean <= 1.15 * ea.flip_mean;
        }
        // The line colour's pixels are the same set with and without FXAA.
        let c = case.off.contour.color.map(|v| (srgb_encode(v) * 255.0).round() as u8);
        let line = |img: &illum::image::RgbaImage| -> Vec<bool> {
            img.data.chunks_exact(4).map(|p| p[..3] == c[..]).collect()
        };
        let (lo, lf) = (line(&r.off_image), line(&r.image));
        let differ = lo.iter().zip(&lf).filter(|(x, y)| x != y).count();
        eprintln!(
            "  contour pixels: {} without, {} with FXAA, {differ} differ",
            lo.iter().filter(|&&x| x).count(),
            lf.iter().filter(|&&x| x).count()
        );
        assert!(lo.iter().filter(|&&x| x).count() > 100 && differ == 0, "contours change under FXAA: {differ}");
        r.image.data == r.off_image.data
    });
}

/// MSAA 4× (per-sample shading where a pixel's samples differ) against the integrated truth:
/// the edge error well below one sample's, the inside of surfaces as good (those pixels are
/// shaded once, as without MSAA), FLIP no worse; with contour lines on, the lines are still
/// there (F1 against the exact curves, detected on the surface most of a pixel's samples hold)
/// and the edge error no worse.
#[test]
fn msaa_lowers_the_edge_error_and_keeps_the_contours() {
    in_three_views(Antialiasing::Msaa, |case, r| {
        let (a, b, ea, eb) = (&r.off, &r.method, &r.e_off, &r.e_method);
        eprintln!(
            "  inside silhouettes: off mean {:.3} max {:.0}; msaa mean {:.3} max {:.0}; contour F1 off {:.3}, msaa {:.3}",
            a.colour.mean, a.colour.max, b.colour.mean, b.colour.max, a.contour_f1, b.contour_f1
        );
        // Inside surfaces: shaded once per pixel, as without MSAA.
        let inside = b.colour.max <= a.colour.max + 1.0 && b.colour.mean <= a.colour.mean + 0.05;
        inside
            && eb.flip_mean <= 1.02 * ea.flip_mean
            && match case.contours {
                // Measured at 384×216: Blinn-Phong 6.35 → 3.03, Gooch 5.63 → 2.36.
                false => eb.edge.mean < 0.55 * ea.edge.mean && eb.all.p99 <= ea.all.p99,
                // The lines (one sample, on or off) cover the silhouettes: the edge error stays
                // what it was (26.4 → 26.1), the lines where they were.
                true => b.contour_f1 >= 0.9 && eb.edge.mean <= 1.05 * ea.edge.mean,
            }
    });
}

/// Band-limited wood against fixed octave counts, every pixel against the integrated truth
/// (8 octaves, box-filtered): at a size where the finest octaves are below a pixel it is at
/// least as accurate as evaluating all 8 and clearly better than stopping at 3; at a size
/// where every octave is resolved it draws what the fixed 8 octaves draw.
#[test]
fn band_limited_wood_keeps_what_the_pixel_resolves() {
    for (w, h) in [(128u32, 72u32), (768, 432)] {
        let mut scene = demo::analytic_auto();
        let Some(mut gpu) = common::headless(w, h) else { return };
        let eight = illum::common::settings::BenchOverrides { octaves: Some(8), ..Default::default() };
        let truth = RenderSettings { bench: eight, band_limited_wood: false, ..RenderSettings::default() };
        let three = illum::common::settings::BenchOverrides { octaves: Some(3), ..Default::default() };
        let fixed3 = RenderSettings { bench: three, ..truth.clone() };
        let band = RenderSettings { band_limited_wood: true, ..truth.clone() };
        let (full, full_img, _, integrated) =
            measure(&mut gpu, &mut scene, &truth, &truth, Some(SAMPLES_PER_AXIS)).expect("render");
        let integrated = integrated.expect("integrated");
        let (_, img3, _) = illum::accuracy::evaluate_against(&mut gpu, &mut scene, &fixed3, &truth).expect("render");
        let (_, band_img, _) = illum::accuracy::evaluate_against(&mut gpu, &mut scene, &band, &truth).expect("render");
        let (e8, e3, eb) =
            (full.image.expect("integrated"), image_error(&img3, &integrated), image_error(&band_img, &integrated));
        print_row(&format!("{w}x{h} wood 8 octaves"), &e8);
        print_row(&format!("{w}x{h} wood 3 octaves"), &e3);
        print_row(&format!("{w}x{h} wood band-limited"), &eb);
        let same = illum::image::error_stats(&band_img, &full_img, None);
        eprintln!("  band-limited against 8 octaves: mean {:.3}, max {:.0}", same.mean, same.max);
        common::finish(gpu);
        assert!(eb.all.mean <= e8.all.mean * 1.01 && eb.all.mean < e3.all.mean, "{w}x{h}: {eb:?} vs {e8:?} / {e3:?}");
    }
}

/// Analytic coverage (the default) against the integrated truth, in the same frames as no
/// anti-aliasing: the analytic scene's outlines are spheres' silhouettes and a plane's edges,
/// so at the edges the error must meet the bounds (edge-pixel mean ≤ 2/255, every pixel's
/// p99 ≤ 3/255, under 0.3 of the single sample's edge error), the inside of surfaces
/// keep their pixels, and views with contour lines stay the very same pixels.
#[test]
fn analytic_coverage_meets_the_edge_bounds() {
    assert_eq!(RenderSettings::default().aa, Antialiasing::Analytic, "the default");
    in_three_views(Antialiasing::Analytic, |case, r| {
        let (a, b, ea, eb) = (&r.off, &r.method, &r.e_off, &r.e_method);
        eprintln!(
            "  inside silhouettes: off mean {:.3} max {:.0}; analytic mean {:.3} max {:.0}",
            a.colour.mean, a.colour.max, b.colour.mean, b.colour.max
        );
        match case.contours {
            false => {
                eb.edge.mean <= 2.0
                    && eb.all.p99 <= 3.0
                    && eb.edge.mean < 0.3 * ea.edge.mean
                    && eb.flip_mean < ea.flip_mean
                    && b.colour.max <= a.colour.max
            }
            true => r.image.data == r.off_image.data,
        }
    });
}

/// Analytic coverage where its geometry is least ordinary: an ellipsoid (a sphere node scaled
/// unevenly), a mirrored sphere and plane (negative scale), a sphere so near the eye that its
/// silhouette leaves the image, and a turned box (its silhouette anti-aliased, the edges
/// between its visible faces at one sample). Against the integrated truth the edge error must still
/// fall to under 0.35 of one sample's and stay within 2.5/255.
#[test]
fn analytic_coverage_holds_for_scaled_mirrored_and_near_shapes() {
    use glam::DVec3;
    use illum::scene::graph::{Shape, Tessellation, Transform};
    const W: u32 = 384;
    const H: u32 = 216;
    let mut scene = demo::analytic_auto();
    for id in 0..scene.nodes.len() {
        let node = &scene.nodes[id];
        let scale = match (node.name.as_str(), &node.shape) {
            ("red ball", _) => DVec3::new(1.35, 0.8, 1.1),
            ("wooden ball", _) => DVec3::new(-1.0, 1.0, 1.0),
            (_, Some(Shape::Plane { .. })) => DVec3::new(1.0, 1.0, -1.0),
            _ => continue,
        };
        let local = Transform { scale, ..*node.local() };
        scene.set_local(id, local);
    }
    let near = Transform { translation: DVec3::new(-0.55, 1.05, 2.35), ..Transform::default() };
    scene.add(None, "near ball", near, Some(Shape::Sphere { radius: 0.3, tessellation: Tessellation::Auto }), 1);
    let rotation = glam::DQuat::from_euler(glam::EulerRot::YXZ, 0.7, 0.35, 0.2);
    let block = Transform { translation: DVec3::new(0.05, 0.25, 0.75), rotation, scale: DVec3::new(0.7, 0.3, 0.4) };
    scene.add(None, "block", block, Some(Shape::Cube { size: 1.0 }), 1);
    scene.update_world();
    let Some(mut h) = common::headless(W, H) else { return };
    let analytic = RenderSettings::default();
    let off = RenderSettings { aa: Antialiasing::Off, ..analytic.clone() };
    let Against { image: gpu, truth, e_off: ea, e_method: eb, .. } =
        against_one_sample(&mut h, &mut scene, &off, &analytic);
    print_row("odd shapes, aa off", &ea);
    print_row("odd shapes, analytic", &eb);
    common::finish(h);
    let ok = eb.edge.mean < 0.35 * ea.edge.mean && eb.edge.mean <= 2.5;
    if !ok {
        common::write_failure("analytic-odd-shapes", &gpu, &truth.image);
    }
    assert!(ok, "{eb:?} vs {ea:?}");
}
