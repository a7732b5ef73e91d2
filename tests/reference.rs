//! Every model × texture × contour setting on the GPU against the exact CPU reference, on an
//! analytic scene (spheres and a plane in a hierarchy):
//! - colour inside silhouettes: mean |error| <= 1/255 and 99th percentile <= 4/255;
//! - contour pixels as sets with 1 px tolerance: F1 >= 0.95.
//! Failures write -actual, -expected and -difference PNGs.

mod common;

use ash::vk;
use illum::image::{contour_f1, error_stats, RgbaImage};
use illum::reference::raycast;
use illum::render::settings::{Model, RenderSettings};
use illum::scene::demo;

const W: u32 = 384;
const H: u32 = 216;

/// Pixels inside a silhouette: the reference hit the same node in the whole 3×3 block, and
/// neither image draws a contour within 1 px (contours are compared as sets instead).
fn interior_mask(reference: &raycast::ReferenceImage, gpu_contour: &[bool]) -> Vec<bool> {
    let (w, h) = (W as i32, H as i32);
    let mut mask = vec![false; (W * H) as usize];
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let Some(node) = reference.node[i] else { continue };
            let mut ok = true;
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx >= w || ny >= h {
                        ok = false;
                        continue;
                    }
                    let j = (ny * w + nx) as usize;
                    ok &= reference.node[j] == Some(node) && !reference.contour[j] && !gpu_contour[j];
                }
            }
            mask[i] = ok;
        }
    }
    mask
}

/// GPU contour pixels: black with contours on, not black with them off.
fn contour_pixels(on: &RgbaImage, off: &RgbaImage) -> Vec<bool> {
    on.data
        .chunks_exact(4)
        .zip(off.data.chunks_exact(4))
        .map(|(a, b)| a[..3] == [0, 0, 0] && b[..3] != [0, 0, 0])
        .collect()
}

#[test]
fn gpu_matches_reference_for_every_combination() {
    let Some(mut h) = common::headless(W, H) else { return };
    let mut scene = demo::analytic();
    let mut failures = Vec::new();
    for model in Model::ALL {
        for texture in [false, true] {
            let mut settings = RenderSettings { model, texture, contours: Some(false), ..RenderSettings::default() };
            let (off, _) = h.capture(&mut scene, &settings, 1).expect("capture");
            for contours in [false, true] {
                settings.contours = Some(contours);
                let gpu = if contours { h.capture(&mut scene, &settings, 1).expect("capture").0 } else { off.clone() };
                let reference = raycast::render(&scene, &settings, vk::Extent2D { width: W, height: H });
                let gpu_contour = if contours { contour_pixels(&gpu, &off) } else { vec![false; (W * H) as usize] };
                let mask = interior_mask(&reference, &gpu_contour);
                let stats = error_stats(&gpu, &reference.image, Some(&mask));
                let (precision, recall, f1) = contour_f1(&reference.contour, &gpu_contour, W, H, 1);
                let name = format!("reference-{}-{}-{}", model.name(), if texture { "wood" } else { "plain" }, if contours { "contours" } else { "nocontours" });
                eprintln!(
                    "{name}: mean {:.3}/255, p99 {:.0}/255, max {:.0}/255 over {} interior px; contour F1 {:.3} (precision {:.3}, recall {:.3}, {} reference px)",
                    stats.mean, stats.p99, stats.max, stats.pixels, f1, precision, recall,
                    reference.contour.iter().filter(|&&c| c).count()
                );
                assert!(stats.pixels > (W * H / 4) as usize, "{name}: too few interior pixels");
                let contour_ok = !contours || f1 >= 0.95;
                if stats.mean > 1.0 || stats.p99 > 4.0 || !contour_ok {
                    let at = common::write_failure(&name, &gpu, &reference.image);
                    failures.push(format!("{name}: mean {:.3}, p99 {}, F1 {f1:.3} (images at {at}-*.png)", stats.mean, stats.p99));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    common::finish(h);
}
