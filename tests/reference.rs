//! Every model × texture × contour setting on the GPU against the exact CPU reference, on an
//! analytic scene (spheres and a plane in a hierarchy):
//! - colour inside silhouettes: mean |error| <= 1/255 and 99th percentile <= 4/255;
//! - contour pixels as sets with 1 px tolerance: F1 >= 0.95 (the image-space detector, whose
//!   f64 twin the reference runs: `common::with_detector`).
//!
//! Failures write -actual, -expected and -difference PNGs.

mod common;

use illum::accuracy::evaluate;
use illum::common::environment::Environment::Off;
use illum::common::settings::{Model, RenderSettings};
use illum::scene::demo;

const W: u32 = 384;
const H: u32 = 216;

#[test]
fn gpu_matches_reference_for_every_combination() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::analytic();
    let mut failures = Vec::new();
    for model in Model::ALL {
        for texture in [false, true] {
            for contours in [false, true] {
                let settings = common::with_detector(RenderSettings {
                    model,
                    wood: texture,
                    contours: Some(contours),
                    ..RenderSettings::default()
                });
                let (acc, gpu, reference) = evaluate(&mut h, &mut scene, &settings).expect("render");
                let s = acc.colour;
                let name = format!(
                    "reference-{}-{}-{}",
                    model.name(),
                    if texture { "wood" } else { "plain" },
                    if contours { "contours" } else { "nocontours" }
                );
                eprintln!(
                    "{name}: mean {:.3}/255, p99 {:.0}/255, max {:.0}/255 over {} interior px; contour F1 {:.3} (precision {:.3}, recall {:.3}, {} reference px)",
                    s.mean, s.p99, s.max, s.pixels, acc.contour_f1, acc.contour_precision, acc.contour_recall, acc.reference_contour_px
                );
                assert!(s.pixels > (W * H / 4) as usize, "{name}: too few interior pixels");
                assert_eq!(acc.non_finite_px, 0, "{name}: NaN/Inf pixels");
                if contours {
                    assert!(acc.reference_contour_px > 200, "{name}: the reference draws contours");
                }
                if s.mean > 1.0 || s.p99 > 4.0 || (contours && acc.contour_f1 < 0.95) {
                    let at = common::write_failure(&name, &gpu, &reference.image);
                    failures.push(format!(
                        "{name}: mean {:.3}, p99 {}, F1 {:.3} (images at {at}-*.png)",
                        s.mean, s.p99, acc.contour_f1
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    common::finish(h);
}

/// Contour line width and colour are parameters: a 2 px red line still matches the reference.
#[test]
fn contour_width_and_colour_match_reference() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::analytic();
    let mut thin = common::with_detector(RenderSettings { model: Model::Gooch, ..RenderSettings::default() });
    thin.contour.color = [1.0, 0.0, 0.0];
    let mut wide = thin.clone();
    wide.contour.width = 2;
    let (a, _, _) = evaluate(&mut h, &mut scene, &thin).expect("render");
    let (b, _, _) = evaluate(&mut h, &mut scene, &wide).expect("render");
    eprintln!(
        "width 1: {} px, F1 {:.3}; width 2: {} px, F1 {:.3}",
        a.gpu_contour_px, a.contour_f1, b.gpu_contour_px, b.contour_f1
    );
    assert!(a.contour_f1 >= 0.95 && b.contour_f1 >= 0.95, "{a:?} {b:?}");
    assert!(b.gpu_contour_px as f64 > a.gpu_contour_px as f64 * 1.5, "a 2 px line covers more pixels");
    assert!(b.colour.mean <= 1.0 && b.colour.p99 <= 4.0);
    common::finish(h);
}

/// Auto-LOD spheres under point lights, the key light (Gooch's) a point light too: the
/// shaded point must be the exact sphere point, not the inscribed mesh's, or point-light
/// directions are off (a Gooch highlight was 19/255 off). Interior max <= 4/255, mean <= 1/255.
#[test]
fn auto_lod_spheres_under_point_lights_match_reference() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::analytic_auto();
    scene.lights.reverse(); // the point light first: the key light of Gooch
    scene.lights[0].intensity = 0.9;
    let mut failures = Vec::new();
    for model in Model::ALL {
        // Under the lights alone: the environment's light is tests/environment.rs' subject.
        let settings =
            RenderSettings { model, wood: false, contours: Some(false), environment: Off, ..RenderSettings::default() };
        let (acc, gpu, reference) = evaluate(&mut h, &mut scene, &settings).expect("render");
        let s = acc.colour;
        let name = format!("reference-point-lights-{}", model.name());
        eprintln!(
            "{name}: mean {:.3}/255, p99 {:.0}/255, max {:.0}/255 over {} interior px",
            s.mean, s.p99, s.max, s.pixels
        );
        if s.mean > 1.0 || s.max > 4.0 {
            let at = common::write_failure(&name, &gpu, &reference.image);
            failures.push(format!("{name}: mean {:.3}, max {} (images at {at}-*.png)", s.mean, s.max));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    common::finish(h);
}

/// Spot and point lights with KHR_lights_punctual's inverse-square falloff, a range window and
/// a spot's cone on the analytic scene, both models, clamped and tone-mapped (Khronos PBR
/// Neutral): the GPU's one lighting path and display mapping against the reference's. Interior max <= 4/255, mean <= 1/255; the spot's pool of light is visible
/// (a pixel in the cone brighter than one outside it by more than 30/255).
#[test]
fn spot_and_falling_off_point_lights_match_reference() {
    use illum::scene::light::{Light, LightKind};
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::analytic_auto();
    scene.lights = vec![
        Light {
            kind: LightKind::Spot,
            vector: glam::DVec3::new(0.0, 3.0, 1.0),
            direction: glam::DVec3::new(0.0, -1.0, -0.2),
            intensity: 6.0,
            falloff: true,
            range: Some(8.0),
            inner_cone_deg: 12.0,
            outer_cone_deg: 24.0,
            ..Light::default()
        },
        Light {
            kind: LightKind::Point,
            vector: glam::DVec3::new(-2.0, 1.5, 2.0),
            color: [0.6, 0.7, 1.0],
            intensity: 2.0,
            falloff: true,
            ..Light::default()
        },
        Light { intensity: 0.15, ..Light::default() },
    ];
    let mut failures = Vec::new();
    use illum::common::color::ToneMap;
    for (model, tone_map) in Model::ALL.iter().flat_map(|&m| [(m, ToneMap::Off), (m, ToneMap::Neutral)]) {
        let settings = RenderSettings {
            model,
            tone_map,
            wood: false,
            contours: Some(false),
            environment: Off,
            ..RenderSettings::default()
        };
        let (acc, gpu, reference) = evaluate(&mut h, &mut scene, &settings).expect("render");
        let s = acc.colour;
        let name = format!("reference-spot-lights-{}-tone-{tone_map:?}", model.name());
        let luma = |p: [u8; 4]| p[0] as i32 + p[1] as i32 + p[2] as i32;
        let (lo, hi) = reference.image.data.chunks_exact(4).fold((i32::MAX, 0), |(lo, hi), p| {
            let l = luma([p[0], p[1], p[2], p[3]]);
            (lo.min(l), hi.max(l))
        });
        eprintln!(
            "{name}: mean {:.3}/255, p99 {:.0}/255, max {:.0}/255 over {} interior px; reference luma {lo}..{hi}",
            s.mean, s.p99, s.max, s.pixels
        );
        assert!(hi - lo > 90, "{name}: the spot's pool stands out ({lo}..{hi})");
        if s.mean > 1.0 || s.max > 4.0 {
            let at = common::write_failure(&name, &gpu, &reference.image);
            failures.push(format!("{name}: mean {:.3}, max {} (images at {at}-*.png)", s.mean, s.max));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    common::finish(h);
}

/// Gooch's highlight means what the material's specular says: with every material at specular
/// 0 the GPU frame matches the reference (which then has no highlight) and no pixel differs by
/// more than 1/255 from the same frame with highlights switched off.
#[test]
fn gooch_with_specular_zero_has_no_highlight() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::analytic();
    for m in &mut scene.materials {
        m.specular = 0.0;
    }
    let settings =
        RenderSettings { model: Model::Gooch, wood: false, contours: Some(false), ..RenderSettings::default() };
    let (acc, gpu, reference) = evaluate(&mut h, &mut scene, &settings).expect("render");
    let mut off = settings.clone();
    off.gooch.highlight = false;
    let (_, gpu_off, _) = evaluate(&mut h, &mut scene, &off).expect("render");
    let brighter = gpu.data.iter().zip(&gpu_off.data).filter(|(a, b)| a.abs_diff(**b) > 1).count();
    let s = acc.colour;
    eprintln!(
        "specular 0: mean {:.3}/255, p99 {:.0}/255 against the reference; {brighter} channels differ from no highlight",
        s.mean, s.p99
    );
    if s.mean > 1.0 || s.p99 > 4.0 || brighter > 0 {
        let at = common::write_failure("reference-gooch-specular-0", &gpu, &reference.image);
        panic!("mean {:.3}, p99 {}, {brighter} channels with a highlight (images at {at}-*.png)", s.mean, s.p99);
    }
    common::finish(h);
}
