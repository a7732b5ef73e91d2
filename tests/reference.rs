//! Every model × texture × contour setting on the GPU against the exact CPU reference, on an
//! analytic scene (spheres and a plane in a hierarchy):
//! - colour inside silhouettes: mean |error| <= 1/255 and 99th percentile <= 4/255;
//! - contour pixels as sets with 1 px tolerance: F1 >= 0.95.
//! Failures write -actual, -expected and -difference PNGs.

mod common;

use illum::reference::compare::evaluate;
use illum::render::settings::{Model, RenderSettings};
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
                let settings = RenderSettings { model, texture, contours: Some(contours), ..RenderSettings::default() };
                let (acc, gpu, reference) = evaluate(&mut h, &mut scene, &settings).expect("render");
                let s = acc.colour;
                let name = format!("reference-{}-{}-{}", model.name(), if texture { "wood" } else { "plain" }, if contours { "contours" } else { "nocontours" });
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
                    failures.push(format!("{name}: mean {:.3}, p99 {}, F1 {:.3} (images at {at}-*.png)", s.mean, s.p99, acc.contour_f1));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    common::finish(h);
}
