//! Many lights, culled per cluster (render/light_tiles.rs), on the GPU against the f64 reference,
//! which sums every light:
//! - 1,024 point lights with ranges over a floor and spheres, every model: inside silhouettes
//!   mean ≤ 1/255 and p99 ≤ 4/255 (as tests/reference.rs), no NaN or Inf;
//! - culling changes no pixel: per cluster (the default) and per tile, the same frames as with
//!   every light on every pixel's list, under
//!   side by side, supersampling, MSAA, a tile of a larger image and a directional light among
//!   point lights.

mod common;

use illum::accuracy::evaluate;
use illum::common::settings::{Antialiasing, BenchOverrides, Model, RenderSettings, Tile};
use illum::scene::demo;
use illum::scene::light::Light;

const W: u32 = 384;
const H: u32 = 216;

#[test]
fn a_thousand_lights_match_the_reference_under_every_model() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::many_lights(1024);
    let mut failures = Vec::new();
    for model in Model::ALL {
        let settings =
            RenderSettings { model, contours: Some(false), particle_time: None, ..RenderSettings::default() };
        let (acc, gpu, reference) = evaluate(&mut h, &mut scene, &settings).expect("render");
        let s = acc.colour;
        let name = format!("lights-1024-{}", model.name());
        eprintln!("{name}: interior mean {:.3}/255, p99 {:.0}, max {:.0} over {} px", s.mean, s.p99, s.max, s.pixels);
        assert_eq!(acc.non_finite_px, 0, "{name}: NaN/Inf pixels");
        assert!(s.pixels > (W * H / 3) as usize, "{name}: {} interior pixels", s.pixels);
        if s.mean > 1.0 || s.p99 > 4.0 {
            let at = common::write_failure(&name, &gpu, &reference.image);
            failures.push(format!("{name}: mean {:.3}, p99 {} ({at}-*.png)", s.mean, s.p99));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    common::finish(h);
}

#[test]
fn culling_lights_per_cluster_or_tile_changes_no_pixel() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::many_lights(256);
    // A directional light among them: on every pixel's list.
    scene.lights.push(Light { intensity: 0.3, ..Light::default() });
    let base = RenderSettings { contours: Some(false), particle_time: None, ..RenderSettings::default() };
    for settings in [
        base.clone(),
        RenderSettings { compare: true, ..base.clone() },
        RenderSettings { aa: Antialiasing::Ssaa, ..base.clone() },
        RenderSettings { aa: Antialiasing::Msaa, model: Model::Pbr, ..base.clone() },
        // A tile of an image twice the size: its views' projections are cropped.
        RenderSettings { tile: Some(Tile { width: 2 * W, height: 2 * H, x: W / 2, y: H / 3 }), ..base.clone() },
    ] {
        let with = |bench: BenchOverrides| RenderSettings { bench, ..settings.clone() };
        let (unculled, _) = h
            .capture(&mut scene, &with(BenchOverrides { unculled_lights: true, ..Default::default() }), 1)
            .expect("render");
        let tiled = with(BenchOverrides { unsliced_lights: true, ..Default::default() });
        for (name, culled) in [("per cluster", settings.clone()), ("per tile", tiled)] {
            let (culled, _) = h.capture(&mut scene, &culled, 1).expect("render");
            let worst = culled.data.iter().zip(&unculled.data).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
            eprintln!(
                "aa {}, compare {}: culled {name} against unculled, max difference {worst}/255",
                settings.aa.name(),
                settings.compare
            );
            assert!(
                worst <= 1,
                "culling {name} changed a pixel by {worst}/255 (aa {:?}, compare {})",
                settings.aa,
                settings.compare
            );
        }
    }
    common::finish(h);
}
