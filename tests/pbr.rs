//! The physically based model (glTF 2.0's metallic-roughness BRDF) on the GPU against its f64
//! twin and the pixel-integrated truth:
//! - a grid of spheres sweeping metallic × roughness, under a directional light and under a
//!   point light with inverse-square falloff: inside silhouettes, the GPU with specular
//!   anti-aliasing off (the twin's exact BRDF) within 2/255 of the reference at every pixel;
//!   with the defaults, edge pixels within a mean 1/255 of the integrated truth; no NaN or Inf;
//! - specular anti-aliasing on roughness-0.05 spheres whose highlights are smaller than a pixel
//!   and on a finely tessellated mesh: its error against the integrated truth and the
//!   frame-to-frame change as the camera moves lower than without.

mod common;

use ash::vk;
use illum::accuracy::{changed_inside, excess_error, image_error, measure};
use illum::common::settings::{Model, PbrParams, RenderSettings, SpecularAa};
use illum::image::RgbaImage;
use illum::reference::integrated;
use illum::scene::demo;

const W: u32 = 384;
const H: u32 = 216;

fn pbr(specular_aa: SpecularAa) -> RenderSettings {
    // (Particles off: the bare OBJ's stage has none, the spheres none. No environment: these
    // measure the BRDF under lights, specular AA and energy compensation; tests/environment.rs
    // measures the environment's light.)
    RenderSettings {
        model: Model::Pbr,
        particle_time: None,
        environment: illum::common::environment::Environment::Off,
        pbr: PbrParams { specular_aa, ..PbrParams::default() },
        ..RenderSettings::default()
    }
}

#[test]
fn the_sphere_grid_matches_the_reference_under_a_directional_and_a_point_light() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut failures = Vec::new();
    for point in [false, true] {
        let mut scene = demo::pbr_spheres(point);
        let light = if point { "point" } else { "directional" };
        for compensation in [true, false] {
            // The twin: the exact BRDF (specular AA filters what the integrated truth integrates).
            let mut exact = pbr(SpecularAa::Off);
            exact.pbr.energy_compensation = compensation;
            let (acc, gpu, reference, _) = measure(&mut h, &mut scene, &exact, &exact, None).expect("render");
            let s = acc.colour;
            let name = format!("pbr-grid-{light}-{}", if compensation { "compensated" } else { "single" });
            eprintln!(
                "{name}: interior mean {:.3}/255, p99 {:.0}, max {:.0} over {} px",
                s.mean, s.p99, s.max, s.pixels
            );
            assert_eq!(acc.non_finite_px, 0, "{name}: NaN/Inf pixels");
            assert!(s.pixels > (W * H / 8) as usize, "{name}: too few interior pixels ({})", s.pixels);
            if s.max > 2.0 {
                let at = common::write_failure(&name, &gpu, &reference.image);
                failures.push(format!("{name}: interior max {} > 2/255 ({at}-*.png)", s.max));
            }
        }
        // The defaults (specular AA, analytic AA) against the integrated truth of the exact BRDF.
        let (gpu, _) = h.capture(&mut scene, &pbr(SpecularAa::Subpixel), 1).expect("render");
        let extent = vk::Extent2D { width: W, height: H };
        let truth = integrated::render(&scene, &pbr(SpecularAa::Subpixel), extent, integrated::SAMPLES_PER_AXIS);
        let e = image_error(&gpu, &truth);
        eprintln!(
            "pbr-grid-{light} defaults vs integrated truth: all px mean {:.3}/255 max {:.0}; edge px ({}) mean {:.3}/255",
            e.all.mean, e.all.max, e.edge.pixels, e.edge.mean
        );
        if e.edge.mean > 1.0 {
            let at = common::write_failure(&format!("pbr-grid-{light}-edges"), &gpu, &truth.image);
            failures.push(format!("{light}: edge mean {:.3} > 1/255 ({at}-*.png)", e.edge.mean));
        }
    }
    // The failure modes on the GPU: black metals and roughness 0 under every specular AA,
    // grazing views at every silhouette.
    let mut black = demo::pbr_spheres(true);
    for m in &mut black.materials {
        m.base_color = [0.0; 3];
    }
    for aa in SpecularAa::ALL {
        let (frame, _) = h.capture(&mut black, &pbr(aa), 1).expect("render");
        assert_eq!(illum::accuracy::non_finite_pixels(&frame), 0, "black metals, specular AA {aa:?}: NaN/Inf");
    }
    assert!(failures.is_empty(), "{failures:#?}");
    common::finish(h);
}

/// The frame of `scene` with specular AA `aa` (checked for NaN and Inf).
fn frame(h: &mut common::TestGpu, scene: &mut illum::scene::Scene, aa: SpecularAa) -> RgbaImage {
    let (frame, _) = h.capture(scene, &pbr(aa), 1).expect("render");
    assert_eq!(illum::accuracy::non_finite_pixels(&frame), 0, "{aa:?}: NaN/Inf pixels");
    frame
}

/// How much each sphere of `demo::pbr_glossy_spheres` flickers as the camera steps a quarter
/// pixel sideways a frame (eight frames): the standard deviation of the sum of the pixels
/// around each sphere (following it), in 1/255, averaged over the spheres.
fn flicker(h: &mut common::TestGpu, scene: &mut illum::scene::Scene, aa: SpecularAa, (w, hgt): (f64, f64)) -> f64 {
    let camera = scene.camera;
    let distance = (camera.eye - camera.target).length();
    let focal = hgt / 2.0 / (camera.fov_y_deg.to_radians() / 2.0).tan();
    let centres: Vec<glam::DVec3> = scene.nodes.iter().map(|n| n.world().w_axis.truncate()).collect();
    let mut sums = vec![Vec::new(); centres.len()];
    for k in 0..8 {
        let shift = 0.25 * k as f64;
        let offset = glam::DVec3::X * (shift * distance / focal);
        scene.camera.eye = camera.eye + offset;
        scene.camera.target = camera.target + offset;
        let image = frame(h, scene, aa);
        for (sum, c) in sums.iter_mut().zip(&centres) {
            let (cx, cy) = (w / 2.0 + focal * c.x / distance - shift, hgt / 2.0 - focal * c.y / distance);
            let mut s = 0.0;
            for y in (cy as u32 - 7)..(cy as u32 + 8) {
                for x in (cx as u32 - 7)..(cx as u32 + 8) {
                    s += image.pixel(x, y)[..3].iter().map(|&v| v as f64).sum::<f64>();
                }
            }
            sum.push(s);
        }
    }
    scene.camera = camera;
    let sd = |v: &Vec<f64>| {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / v.len() as f64).sqrt()
    };
    sums.iter().map(sd).sum::<f64>() / sums.len() as f64
}

/// Specular aliasing's cases: 24 spheres of roughness 0.05 a dozen pixels across, whose
/// highlights are smaller than a pixel and fall at every sub-pixel position, and a finely
/// tessellated mesh (the Stanford bunny, several triangles a pixel) of the same roughness,
/// against the integrated truth of the exact BRDF, over the pixels specular AA acts on (inside
/// silhouettes, where the variants' frames differ by more than 1/255). Averaging the lobe over
/// the pixel's normals must lower the spheres' error and their flicker as the camera moves;
/// the rest is measured.
#[test]
fn specular_antialiasing_on_subpixel_highlights() {
    const SW: u32 = 160;
    const SH: u32 = 120;
    const TRUTH_SAMPLES: u32 = 24;
    let Some(mut h) = common::headless(SW, SH) else { return };
    let extent = vk::Extent2D { width: SW, height: SH };
    let bunny = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/stanford-bunny.obj");
    let mut mesh = illum::scene::staging::load_with(Some(&bunny), Default::default()).expect("the bunny");
    for m in &mut mesh.materials {
        m.roughness = Some(0.05);
    }
    mesh.update_world();
    for (name, mut scene) in [("spheres", demo::pbr_glossy_spheres(0.05)), ("bunny", mesh)] {
        let truth = integrated::render(&scene, &pbr(SpecularAa::Off), extent, TRUTH_SAMPLES);
        let frames: Vec<RgbaImage> = SpecularAa::ALL.iter().map(|&aa| frame(&mut h, &mut scene, aa)).collect();
        let acted = changed_inside(&frames, &truth.edge);
        let pixels = acted.iter().filter(|&&a| a).count();
        let errors: Vec<(SpecularAa, f64)> =
            SpecularAa::ALL.iter().zip(&frames).map(|(aa, f)| (*aa, excess_error(f, &truth.image, &acted))).collect();
        let of = |aa| errors.iter().find(|e| e.0 == aa).map_or(f64::NAN, |e| e.1);
        eprintln!(
            "{name}, roughness 0.05, {pixels} px where specular AA acts: error beyond rounding subpixel {:.3}/255, \
             widened {:.3}/255, off {:.3}/255",
            of(SpecularAa::Subpixel),
            of(SpecularAa::Widened),
            of(SpecularAa::Off)
        );
        assert!(pixels > 0, "{name}: specular AA changed nothing");
        if name == "spheres" {
            let steady: Vec<f64> =
                SpecularAa::ALL.iter().map(|&aa| flicker(&mut h, &mut scene, aa, (SW as f64, SH as f64))).collect();
            eprintln!(
                "spheres, quarter-pixel camera steps: flicker (sd of each sphere's pixel sum) subpixel {:.1}/255, \
                 widened {:.1}/255, off {:.1}/255",
                steady[0], steady[1], steady[2]
            );
            assert!(of(SpecularAa::Subpixel) < of(SpecularAa::Off), "subpixel must lower the highlights' error");
            assert!(steady[0] < 0.8 * steady[2], "subpixel must steady the highlights: {steady:?}");
        }
    }
    common::finish(h);
}
