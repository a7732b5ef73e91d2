//! Contour lines on scanned meshes: the lines of Gooch's default view of two public scans (the
//! Stanford bunny; Nefertiti's bust, Z-up) and the cow must not break into dashes and dots —
//! at most 2 % of line pixels (pixels at least a quarter covered by a line) in 8-connected
//! fragments under 32 pixels — while fandisk keeps its feature lines (tests/models.rs,
//! F1 ≥ 0.9).

mod common;

use illum::accuracy::{line_pixels, speckle};
use illum::common::settings::{Model, RenderSettings};
use illum::scene::staging::{load_with, ObjOptions};
use illum::scene::up::Up;
use std::path::PathBuf;

#[test]
fn contour_lines_on_scans_do_not_speckle() {
    let Some(mut h) = common::headless(1280, 720) else { return };
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/models");
    let mut failures = Vec::new();
    for (name, up) in [("stanford-bunny", Up::Y), ("nefertiti", Up::Z), ("cow", Up::Y)] {
        let options = ObjOptions { up, ..Default::default() };
        let mut scene = load_with(Some(&dir.join(format!("{name}.obj"))), options).expect("model loads");
        let on = RenderSettings { model: Model::Gooch, particle_time: None, ..RenderSettings::default() };
        let off = RenderSettings { contours: Some(false), ..on.clone() };
        let (lined, _) = h.capture(&mut scene, &on, 1).expect("render");
        let (plain, _) = h.capture(&mut scene, &off, 1).expect("render");
        let line = on.contour.color.map(|c| (illum::common::color::srgb_encode(c) * 255.0).round() as u8);
        let mask = line_pixels(&lined, &plain, line, 0.25);
        let (lines, specks) = speckle(&mask, lined.width, 32);
        let share = specks as f64 / lines.max(1) as f64;
        eprintln!("{name}: {lines} line pixels, {specks} in fragments under 32 px ({:.1} %)", 100.0 * share);
        if share > 0.02 {
            let at = common::write_failure(&format!("speckle-{name}"), &lined, &plain);
            failures.push(format!("{name}: {:.1} % of line pixels in specks (images at {at}-*.png)", 100.0 * share));
        }
    }
    common::finish(h);
    assert!(failures.is_empty(), "{failures:#?}");
}
