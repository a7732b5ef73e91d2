//! Mesh anti-aliasing (the default, `passes::mesh_edges`) against the pixel-integrated truth:
//! the demo and each shared model, wood and contour lines off, 384×216, at one sample and with
//! the default; the default's edge-pixel mean must be ≤ 2/255 and every pixel's p99 ≤ 3/255,
//! and below one sample's edge error.

mod common;

use illum::accuracy::{image_error, measure};
use illum::common::settings::{Antialiasing, RenderSettings};
use illum::reference::integrated::SAMPLES_PER_AXIS;
use std::path::PathBuf;

fn row(name: &str, e: &illum::accuracy::ImageError) {
    eprintln!(
        "{name:<22} edge px ({:>5}): mean {:.3} | all px: mean {:.3} p99 {:>3.0} | FLIP {:.4}",
        e.edge.pixels, e.edge.mean, e.all.mean, e.all.p99, e.flip_mean
    );
}

#[test]
fn meshes_meet_the_edge_bounds_by_default() {
    let Some(mut h) = common::headless(384, 216) else { return };
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models");
    let mut failures = Vec::new();
    let scenes = ["demo", "teapot", "cow", "fandisk", "stanford-bunny"];
    for name in scenes {
        let mut scene = match name {
            "demo" => illum::scene::demo::demo().expect("demo"),
            _ => illum::scene::staging::load(Some(&dir.join(format!("{name}.obj")))).expect("model loads"),
        };
        let default =
            RenderSettings { wood: false, contours: Some(false), particle_time: None, ..RenderSettings::default() };
        assert_eq!(default.aa, Antialiasing::Analytic);
        let off = RenderSettings { aa: Antialiasing::Off, ..default.clone() };
        let (a, off_image, _, truth) = measure(&mut h, &mut scene, &off, &off, Some(SAMPLES_PER_AXIS)).expect("render");
        let truth = truth.expect("integrated");
        let e_off = a.image.expect("integrated");
        let (_, image, _, _) = measure(&mut h, &mut scene, &default, &off, None).expect("render");
        let e = image_error(&image, &truth);
        row(&format!("{name}, aa off"), &e_off);
        row(&format!("{name}, default"), &e);
        if e.edge.mean > 2.0 || e.all.p99 > 3.0 || e.edge.mean >= e_off.edge.mean {
            let at = common::write_failure(&format!("mesh-aa-{name}"), &image, &truth.image);
            let _ = off_image.write_png(&common::artifacts_dir().join(format!("mesh-aa-{name}-off.png")));
            failures.push(format!("{name}: edge mean {:.3}, p99 {} (images at {at}-*.png)", e.edge.mean, e.all.p99));
        }
    }
    common::finish(h);
    assert!(failures.is_empty(), "{failures:#?}");
}
